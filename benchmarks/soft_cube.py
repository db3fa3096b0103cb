"""Soft shadows of point lights whose casters surround them, so that their buffer
is the six-face cube atlas (the other families' point lights mostly get one view
fitted to casters below them): seeded scenes of four casters (balls, boxes resting
on the floor, thin poles) spread around a point light of radius 0.1-0.6 that
hangs 0.8-3 m over a floor, their shadows crossing the cube faces' edges.

Per filter, over the floor pixels (the reference ray-traced with 256 rays): the
median, mean and worst pen_mae (mean |V - V_ref| where 0.02 < V_ref < 0.98,
gloam.techniques.shadows.family.soft_metrics) and the worst bleed.

    PYTHONPATH=src .venv/bin/python benchmarks/soft_cube.py [--scenes 12] [--filters msm,pcss]
"""

from __future__ import annotations

import argparse

import numpy as np

import gloam
from gloam.scene_file import scene_from_dict
from gloam.techniques.shadows.family import soft_metrics
from gloam.techniques.shadows.raytraced import visibility_from_renderer


def cube_scene(k: int, filt: str, seed: int = 100):
    rng = np.random.default_rng(seed + k)
    h = float(rng.uniform(0.8, 3.0))
    radius = float(rng.uniform(0.1, 0.6))
    objs = [{"name": "ground", "mesh": "plane", "size": 20.0}]
    for j in range(4):  # one caster per quarter around the light
        a = 2 * np.pi * (j + rng.uniform(0, 0.8)) / 4
        d = rng.uniform(0.8, 2.5)
        x, z = float(d * np.cos(a)), float(d * np.sin(a))
        kind = int(rng.integers(3))
        if kind == 0:
            r = float(rng.uniform(0.2, 0.5))
            y = float(rng.uniform(r, h * 0.8 + r))
            objs.append({"name": f"o{j}", "mesh": "sphere", "radius": r, "position": [x, y, z]})
        elif kind == 1:
            s = float(rng.uniform(0.3, 0.7))
            objs.append({"name": f"o{j}", "mesh": "cube", "size": s, "position": [x, s / 2, z]})
        else:
            height = float(rng.uniform(1.0, 2.5))
            objs.append({"name": f"o{j}", "mesh": "cylinder", "radius": 0.06, "height": height,
                         "position": [x, height / 2, z]})  # fmt: skip
    cam = [float(rng.uniform(-3, 3)), float(rng.uniform(4, 7)), float(rng.uniform(4, 7))]
    return scene_from_dict(
        {
            "render": {"width": 192, "height": 128, "samples": 1},
            "camera": {"position": cam, "target": [0, 0, 0], "fov": 60},
            "lights": [
                {"type": "ambient", "intensity": 0.2},
                {"type": "point", "position": [0, h, 0], "radius": radius, "intensity": 10,
                 "shadow": {"filter": filt}},  # fmt: skip
            ],
            "objects": objs,
        }
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenes", type=int, default=12)
    ap.add_argument("--filters", default="pcss,vsm,evsm,msm")
    args = ap.parse_args()
    filters = args.filters.split(",")
    rows: dict[str, list[dict]] = {f: [] for f in filters}
    with gloam.Renderer() as r:
        for k in range(args.scenes):
            s0 = cube_scene(k, "pcss")
            ref = visibility_from_renderer(r, s0, 1, 256, seed=1)
            pos = r.render_aovs(s0, ["position"])["position"]
            height = np.abs(np.nan_to_num(pos[..., 1], nan=1.0))
            floor = np.isfinite(pos).all(axis=-1) & (height < 1e-3)
            line = [f"scene {k:2d}:"]
            for f in filters:
                v = r.render_aovs(cube_scene(k, f), ["visibility"])["visibility1"]
                m = soft_metrics(v, ref, floor)
                rows[f].append(m)
                line.append(f"{f} {m['pen_mae']:.3f} / {m['bleed']:.3f}")
            print("  ".join(line), flush=True)
    print(f"{args.scenes} point lights among their casters, 192x128, buffer 2048, "
          "reference 256 rays")  # fmt: skip
    print("| filter | pen_mae: median | mean | worst | worst bleed |")
    print("|---|---|---|---|---|")
    for f, rs in rows.items():
        pm = [m["pen_mae"] for m in rs]
        print(f"| {f} | {np.median(pm):.3f} | {np.mean(pm):.3f} | {max(pm):.3f} | "
              f"{max(m['bleed'] for m in rs):.3f} |")  # fmt: skip


if __name__ == "__main__":
    main()
