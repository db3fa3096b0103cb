"""Soft shadows against the ray-traced reference over a seeded family of scenes
(gloam.techniques.shadows.family: casters resting, floating and a thin pole;
point and spot lights of radius 0.1-0.8, directional of 0.5-5 degrees), each
filter at shadow size 2048. Prints per filter the worst pen_mae, area (the
farthest from 1), grain and bleed over the family, next to the targets, and
the per-scene table with --all.

The reference takes 1024 rays per pixel by default (the suite's reduced family
takes 256, REFERENCE_SAMPLES): a reference's own noise is high-frequency error
the metrics charge to the filter (256 rays against 4096: mean |dV| 0.005-0.006
in the penumbra, nearly all of it "grain"; 1024 against 4096: 0.002-0.0025).

    .venv/bin/python benchmarks/soft_shadows.py [--scenes 20] [--size 256x192] [--rays 1024] [--all]
    .venv/bin/python benchmarks/soft_shadows.py --family slabs --scenes 12 --size 160x120
"""

from __future__ import annotations

import argparse
import json
import time

import gloam
from gloam.techniques.shadows.family import evaluate, slab_family, soft_family

TARGETS = {
    "pcss": {"pen_mae": 0.06, "area": (0.75, 1.33), "grain": 0.02, "bleed": 0.01},
    "vsm": {"pen_mae": 0.10, "area": (0.6, 1.6), "grain": 0.02, "bleed": 0.02},
    "evsm": {"pen_mae": 0.10, "area": (0.6, 1.6), "grain": 0.02, "bleed": 0.02},
    "msm": {"pen_mae": 0.10, "area": (0.6, 1.6), "grain": 0.02, "bleed": 0.02},
}


def worst(rows: list[dict]) -> dict:
    return {
        "pen_mae": max(r["pen_mae"] for r in rows),
        "area": max((r["area"] for r in rows), key=lambda a: max(a, 1 / max(a, 1e-9))),
        "area_min": min(r["area"] for r in rows),
        "area_max": max(r["area"] for r in rows),
        "grain": max(r["grain"] for r in rows),
        "bleed": max(r["bleed"] for r in rows),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", type=int, default=20)
    ap.add_argument("--size", default="256x192")
    ap.add_argument("--filters", default="pcf,pcss,vsm,evsm,msm")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--rays", type=int, default=1024, help="the reference's rays per pixel")
    ap.add_argument("--all", action="store_true", help="print every scene's figures")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--only", default="", help="comma list of scene indices")
    ap.add_argument("--family", choices=("soft", "slabs"), default="soft",
                    help="soft: the family above; slabs: thick boxes floating under large, "
                         "high lights (family.slab_family), the two-layer case")  # fmt: skip
    args = ap.parse_args()
    w, h = (int(v) for v in args.size.split("x"))
    filters = args.filters.split(",")
    family = (soft_family if args.family == "soft" else slab_family)(args.scenes, args.seed, w, h)
    if args.only:
        family = [family[int(k)] for k in args.only.split(",")]
    per: dict[str, list[dict]] = {f: [] for f in filters}
    t0 = time.perf_counter()
    with gloam.Renderer() as r:
        for fam in family:
            ref = mask = None
            for f in filters:
                m, _vis, ref, mask = evaluate(r, fam, f, ref, mask, rays=args.rays)
                per[f].append({"scene": fam.name, **m})
            if args.all:
                print(fam.name, {f: {k: round(v, 3) for k, v in per[f][-1].items()
                                     if k != "scene"} for f in filters}, flush=True)  # fmt: skip
    summary = {f: worst(rows) for f, rows in per.items()}
    if args.json:
        print(json.dumps({"summary": summary, "scenes": per}, indent=2))
        return
    print(f"\n{len(family)} scenes, {w}x{h}, reference {args.rays} rays, "
          f"{time.perf_counter() - t0:.0f} s")  # fmt: skip
    print("| filter | worst pen_mae | area range | worst grain | worst bleed |")
    print("|---|---|---|---|---|")
    for f, s in summary.items():
        t = TARGETS.get(f)

        def mark(ok: bool, t=t) -> str:
            return "" if t is None else (" ok" if ok else " MISSED")

        area_ok = t is not None and t["area"][0] <= s["area_min"] and s["area_max"] <= t["area"][1]
        print(
            f"| {f} | {s['pen_mae']:.3f}{mark(t and s['pen_mae'] <= t['pen_mae'])} | "
            f"{s['area_min']:.2f}-{s['area_max']:.2f}{mark(area_ok)} | "
            f"{s['grain']:.3f}{mark(t and s['grain'] <= t['grain'])} | "
            f"{s['bleed']:.3f}{mark(t and s['bleed'] <= t['bleed'])} |"
        )


if __name__ == "__main__":
    main()
