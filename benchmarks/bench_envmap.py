"""Environment mapping on the reference scene at 1280x720, samples = 1: the ball
made a mirror and a cube-map skybox (Humus, examples/assets/cubemap) against the
same scene without environment mapping; then the cost of a dynamic capture
(env = "dynamic": six renders of the scene) per frame at 256 and 512 faces.

    cd benchmarks && ../.venv/bin/python bench_envmap.py [--frames 20]
"""

from __future__ import annotations

import argparse
from pathlib import Path

from bench_frame import REFERENCE, median_ms

import gloam

HUMUS = Path(__file__).resolve().parents[1] / "examples" / "assets" / "cubemap" / "humus"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=20)
    args = ap.parse_args()
    base = gloam.load_scene(REFERENCE)
    mirror = base.model_copy(deep=True)
    mirror.environment = gloam.scene.Environment(map=str(HUMUS))
    ball = next(o for o in mirror.objects if o.name == "ball")
    ball.material.reflect = 1.0
    kw = {"width": 1280, "height": 720, "samples": 1}
    with gloam.Renderer() as r:
        print(f"renderer: {r.info()['renderer']}  (1280x720, samples 1, {args.frames} frames)")
        a0 = median_ms(r, base, args.frames, **kw)
        b = median_ms(r, mirror, args.frames, **kw)
        rows = []
        for size in (256, 512):
            dyn = mirror.model_copy(deep=True)
            dyn.environment.dynamic_size = size
            next(o for o in dyn.objects if o.name == "ball").material.env = "dynamic"
            rows.append((size, median_ms(r, dyn, max(5, args.frames // 4), **kw)))
        a = (a0 + median_ms(r, base, args.frames, **kw)) / 2
        print("| scene | ms/frame | ratio to no environment mapping |")
        print("|---|---|---|")
        print(f"| no environment mapping | {a:.1f} | 1.00x |")
        print(f"| mirror ball + cube-map skybox | {b:.1f} | {b / a:.2f}x |")
        for size, ms in rows:
            print(
                f"| mirror ball, dynamic capture {size}x{size} | {ms:.1f} | {ms / a:.2f}x "
                f"(capture about {ms - b:.0f} ms) |"
            )


if __name__ == "__main__":
    main()
