"""Normal mapping on the reference scene at 1280x720, samples = 1: the ground
plane with a tangent-space normal map (derived from the package's tiles height
map, 512 x 512, mipmapped) against the same scene without it, at three
anisotropic-filtering settings. Median ms/frame, readback included.

    cd benchmarks && ../.venv/bin/python bench_normalmap.py [--frames 30]
"""

from __future__ import annotations

import argparse
from importlib import resources
from pathlib import Path

from bench_frame import REFERENCE, median_ms

import gloam


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=30)
    args = ap.parse_args()
    base = gloam.load_scene(REFERENCE)
    mapped = base.model_copy(deep=True)
    height = Path(str(resources.files("gloam").joinpath("data", "tiles_height.png")))
    mapped.objects[0].material.height_map = str(height)
    kw = {"width": 1280, "height": 720, "samples": 1}
    with gloam.Renderer() as r:
        print(f"renderer: {r.info()['renderer']}  (1280x720, samples 1, {args.frames} frames)")
        a0 = median_ms(r, base, args.frames, **kw)
        rows = []
        for aniso in (1.0, 4.0, 8.0):
            mapped.render.anisotropy = aniso
            rows.append((aniso, median_ms(r, mapped, args.frames, **kw)))
        a = (a0 + median_ms(r, base, args.frames, **kw)) / 2
        print("| ground | render.anisotropy | ms/frame | ratio |")
        print("|---|---|---|---|")
        print(f"| plain | - | {a:.1f} | 1.00x |")
        for aniso, b in rows:
            print(f"| normal-mapped | {aniso:g} | {b:.1f} | {b / a:.2f}x |")


if __name__ == "__main__":
    main()
