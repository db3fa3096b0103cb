"""A soft-shadow filter's expected value against the ray-traced reference: each
family scene (gloam.techniques.shadows.family) rendered with the per-pixel
noise shifted N times (u_noise_offset) and averaged, which removes the taps'
noise and leaves the estimator's bias. Prints per scene pen_mae and area of one
render and of the average.

    PYTHONPATH=src .venv/bin/python benchmarks/soft_expectation.py [--filter pcss] [--n 8]
"""

from __future__ import annotations

import argparse

import numpy as np

import gloam
import gloam.core.frame as frame_module
from gloam.techniques.shadows.family import evaluate, soft_family, soft_metrics


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--filter", default="pcss")
    ap.add_argument("--n", type=int, default=8)
    ap.add_argument("--scenes", type=int, default=20)
    args = ap.parse_args()
    offset = [(0.0, 0.0)]
    bind = frame_module.Frame.bind

    def shifted_bind(self, prog, pass_name):
        bind(self, prog, pass_name)
        if "u_noise_offset" in prog:
            prog["u_noise_offset"].value = offset[0]

    frame_module.Frame.bind = shifted_bind
    rng = np.random.default_rng(3)
    single, expected = [], []
    with gloam.Renderer() as r:
        for fam in soft_family(args.scenes, 0, 256, 192):
            m0, acc, ref, mask = evaluate(r, fam, args.filter)
            for _ in range(args.n - 1):
                offset[0] = tuple(float(v) for v in rng.uniform(0, 300, 2))
                _m, vis, _r, _k = evaluate(r, fam, args.filter, ref, mask)
                acc = acc + vis
            offset[0] = (0.0, 0.0)
            me = soft_metrics(acc / args.n, ref, mask)
            single.append(m0)
            expected.append(me)
            print(
                f"{fam.name}: one render pen_mae {m0['pen_mae']:.3f} area {m0['area']:.2f}; "
                f"expected pen_mae {me['pen_mae']:.3f} area {me['area']:.2f}",
                flush=True,
            )
    for name, rows in (("one render", single), ("expected", expected)):
        pen = [m["pen_mae"] for m in rows]
        area = [m["area"] for m in rows]
        print(f"{name}: pen_mae worst {max(pen):.3f} median {np.median(pen):.3f}, "
              f"area {min(area):.2f}-{max(area):.2f}")  # fmt: skip


if __name__ == "__main__":
    main()
