"""Frame-time benchmark of the forward renderer on the reference scene.

Renders examples/reference.toml (10x10 ground, unit cube, r = 0.5 sphere, one
point light, camera at (4, 3, 6)) at 1280x720 and 1920x1080, each frame read
back to numpy, and prints the median ms/frame of the lit Blinn-Phong frame next
to the same geometry drawn with a bare flat-colour shader (this machine's
fill-rate floor), as a ratio.

    .venv/bin/python benchmarks/bench_frame.py [--frames 30] [--json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

import gloam

REFERENCE = Path(__file__).resolve().parents[1] / "examples" / "reference.toml"


def median_ms(renderer, scene, frames: int, warmup: int = 3, **kw) -> float:
    for _ in range(warmup):
        renderer.render(scene, **kw)
    times = []
    for _ in range(frames):
        t0 = time.perf_counter()
        renderer.render(scene, **kw)
        times.append((time.perf_counter() - t0) * 1000.0)
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=30)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    scene = gloam.load_scene(REFERENCE)
    rows = []
    with gloam.Renderer() as r:
        info = r.info()
        for w, h in ((1280, 720), (1920, 1080)):
            for samples in (1, 4):
                kw = {"width": w, "height": h, "samples": samples}
                bare = median_ms(r, scene, args.frames, shading="bare", **kw)
                lit = median_ms(r, scene, args.frames, **kw)
                rows.append(
                    {
                        "resolution": f"{w}x{h}",
                        "samples": samples,
                        "bare_ms": round(bare, 2),
                        "shaded_ms": round(lit, 2),
                        "ratio": round(lit / bare, 2),
                    }
                )
    if args.json:
        print(json.dumps({"renderer": info["renderer"], "rows": rows}, indent=2))
        return
    print(f"renderer: {info['renderer']}  ({args.frames} frames, median, readback included)")
    print("| resolution | samples | bare ms | shaded ms | shaded / bare |")
    print("|---|---|---|---|---|")
    for row in rows:
        print(
            f"| {row['resolution']} | {row['samples']} | {row['bare_ms']:.1f} | "
            f"{row['shaded_ms']:.1f} | {row['ratio']:.2f}x |"
        )


if __name__ == "__main__":
    main()
