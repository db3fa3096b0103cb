"""Anti-aliasing on a CPU: the reference scene (examples/reference.toml) at 1280x720
without anti-aliasing, with render.aa = "fxaa" (one screen pass) and with 4x MSAA:
median ms/frame, the ratio to no anti-aliasing, and the edge error against a
16-sample supersampled reference (a 4x4 box of the 5120x2880 frame, in linear
light; mean |error| over the pixels where plain rendering is off by > 0.02).

    .venv/bin/python benchmarks/bench_aa.py [--frames 20]
"""

from __future__ import annotations

import argparse

import numpy as np
from bench_pipeline import REFERENCE, median_ms

import gloam
from gloam.colors import srgb_to_linear

W, H = 1280, 720


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=20)
    args = ap.parse_args()
    s = gloam.load_scene(REFERENCE)
    with gloam.Renderer() as r:
        big = r.render(s, width=4 * W, height=4 * H, samples=1)
        ref = srgb_to_linear(big / 255.0).reshape(H, 4, W, 4, 3).mean((1, 3))
        rows, edges = [], None
        for name, aa, samples in (("none", "none", 1), ("fxaa", "fxaa", 1), ("msaa 4x", "none", 4)):
            s.render.aa = aa
            frame = lambda n=samples: r.render(s, width=W, height=H, samples=n)  # noqa: E731
            ms = median_ms(frame, args.frames)
            err = np.abs(srgb_to_linear(frame() / 255.0) - ref).max(-1)
            if edges is None:
                edges = err > 0.02
            rows.append((name, ms, float(err[edges].mean())))
    base_ms, base_err = rows[0][1], rows[0][2]
    print(
        f"reference scene {W}x{H}, median of {args.frames} frames, {int(edges.sum())} edge pixels"
    )
    print("| anti-aliasing | ms | vs none | edge error | vs none |\n|---|---|---|---|---|")
    for name, ms, e in rows:
        print(f"| {name} | {ms:.2f} | {ms / base_ms:.2f}x | {e:.4f} | {e / base_err:.2f} |")


if __name__ == "__main__":
    main()
