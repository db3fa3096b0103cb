"""Soft shadows against the ray-traced reference on seeded random scenes, a
second family beside gloam.techniques.shadows.family (which is one caster on a
floor, the camera looking at its shadow): here one to three casters (spheres,
cubes, tori, thin cylinders) anywhere over a 20 m floor, a point or spot light
of radius 0.05-0.6 anywhere from 0.3 to 6 m up (often close to a caster, or
low), and the camera anywhere above. Judged on every visible pixel that faces
the light (inside a spot's cone), not only the floor, so curved receivers and
huge penumbrae count too.

Per filter: the median, mean and worst over the scenes of the mean |V - V_ref|
on the pixels where either is in penumbra (0.02 < V < 0.98), and of the share of
gross errors (the reference below 0.85 where the filter says lit above 0.99, or
above 0.99 where it says below 0.85).

    PYTHONPATH=src .venv/bin/python benchmarks/soft_random.py [--scenes 30] [--seed 1]
"""

from __future__ import annotations

import argparse
import math

import numpy as np

import gloam
from gloam.scene_file import scene_from_dict
from gloam.techniques.shadows.raytraced import visibility_from_renderer


def random_scene(rng: np.random.Generator, k: int, size: int = 2048):
    kind = ("point", "spot")[k % 2]
    objs = [{"name": "ground", "mesh": "plane", "size": 20.0}]
    for j in range(int(rng.integers(1, 4))):
        mesh = ("sphere", "cube", "torus", "cylinder")[int(rng.integers(4))]
        pos = [float(rng.uniform(-2, 2)), float(rng.uniform(0, 1.5)), float(rng.uniform(-2, 2))]
        o = {"name": f"o{j}", "mesh": mesh, "position": pos}
        if mesh == "cylinder":
            o.update(radius=0.1, height=float(rng.uniform(0.5, 2.5)))
        objs.append(o)
    pos = [float(rng.uniform(-4, 4)), float(rng.uniform(0.3, 6)), float(rng.uniform(-4, 4))]
    light = {"type": kind, "position": pos, "intensity": 10.0,
             "radius": float(rng.uniform(0.05, 0.6)), "shadow": {"size": size}}  # fmt: skip
    if kind == "spot":
        target = [float(rng.uniform(-2, 2)), 0.0, float(rng.uniform(-2, 2))]
        light.update(target=target, inner=30.0, outer=float(rng.uniform(35, 80)))
    cam = [float(rng.uniform(-6, 6)), float(rng.uniform(3, 8)), float(rng.uniform(-6, 6))]
    data = {
        "render": {"width": 128, "height": 96, "samples": 1},
        "camera": {"position": cam, "target": [0, 0, 0], "fov": 50.0},
        "lights": [{"type": "ambient", "intensity": 0.2}, light],
        "objects": objs,
    }
    return scene_from_dict(data, source=f"<soft random {k}>")


def judged(renderer, s) -> np.ndarray:
    """Visible pixels facing the light, inside a spot's cone."""
    light = s.lights[1]
    aov = renderer.render_aovs(s, ["position", "normal"])
    p, n = aov["position"], aov["normal"]
    ok = np.isfinite(p[..., 0])
    to = np.asarray(light.position) - np.nan_to_num(p)
    dist = np.linalg.norm(to, axis=-1)
    m = ok & (np.sum(np.nan_to_num(n) * to, -1) > 0.05 * dist)
    if light.type == "spot":
        d = -to / np.maximum(dist, 1e-9)[..., None]
        m &= d @ np.asarray(light.axis()) > math.cos(math.radians(light.outer))
    return m


def filter_settings(spec: str) -> dict:
    """``"msm:bleeding=0.02:blur=3"`` -> {"filter": "msm", "bleeding": 0.02, "blur": 3.0}."""
    name, *pairs = spec.split(":")
    out: dict = {"filter": name}
    for pair in pairs:
        key, value = pair.split("=")
        out[key] = float(value)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", type=int, default=30)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--filters", default="pcss,msm,vsm",
                    help="comma list; a filter may carry shadow settings: msm:bleeding=0.02")
    ap.add_argument("--rays", type=int, default=64)
    ap.add_argument("--all", action="store_true", help="print every scene's figures")
    args = ap.parse_args()
    filters = args.filters.split(",")
    rng = np.random.default_rng(args.seed)
    maes: dict[str, list[float]] = {f: [] for f in filters}
    gross: dict[str, list[float]] = {f: [] for f in filters}
    with gloam.Renderer() as r:
        for k in range(args.scenes):
            s = random_scene(rng, k)
            ref = visibility_from_renderer(r, s, 1, args.rays, seed=3)
            m = judged(r, s)
            for f in filters:
                t = s.model_copy(deep=True)
                t.lights[1].shadow = t.lights[1].shadow.model_copy(update=filter_settings(f))
                vis = r.render_aovs(t, ["visibility"])["visibility1"]
                pen = m & (((ref > 0.02) & (ref < 0.98)) | ((vis > 0.02) & (vis < 0.98)))
                maes[f].append(float(np.abs(vis - ref)[pen].mean()) if pen.any() else 0.0)
                bad = ((ref < 0.85) & (vis > 0.99)) | ((ref > 0.99) & (vis < 0.85))
                gross[f].append(float((bad & m).sum() / max(m.sum(), 1)))
            if args.all:
                print(f"scene {k:2d}: " + "  ".join(
                    f"{f} {maes[f][-1]:.3f} / {gross[f][-1]:.4f}" for f in filters), flush=True)
    print(f"{args.scenes} random scenes (seed {args.seed}), 128x96, buffer 2048, "
          f"reference {args.rays} rays")  # fmt: skip
    print("| filter | penumbra error: median | mean | worst | gross errors: median | worst |")
    print("|---|---|---|---|---|---|")
    for f in filters:
        a, g = np.array(maes[f]), np.array(gross[f])
        print(f"| {f} | {np.median(a):.3f} | {a.mean():.3f} | {a.max():.3f} "
              f"| {np.median(g):.4f} | {g.max():.4f} |")  # fmt: skip


if __name__ == "__main__":
    main()
