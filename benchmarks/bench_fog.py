"""Fog modes on the reference scene at 1280x720, samples = 1: median ms/frame
(readback included) as a ratio to the same scene without fog. The volumetric
row has a spot light with a shadow buffer (cached) and 64 steps at the default
march resolution (a quarter of the image size per axis). Then the volumetric
example (examples/fog/volumetric.toml: shafts past two occluders, its ground's
far edge against the sky) at its quarter and at full march resolution, and the
volumetric passes' scaling with steps and resolution.

    cd benchmarks && ../.venv/bin/python bench_fog.py [--frames 20] [--example-only]
"""

from __future__ import annotations

import argparse

from bench_frame import REFERENCE, median_ms

import gloam

EXAMPLE = REFERENCE.parent / "fog" / "volumetric.toml"
MODES = {
    "linear": {"mode": "linear", "start": 2, "end": 20},
    "exp": {"mode": "exp", "density": 0.1},
    "exp2": {"mode": "exp2", "density": 0.08},
    "exp2 + table": {"mode": "exp2", "density": 0.08, "table": True},
    "height": {"mode": "height", "density": 0.3, "height_falloff": 1.0},
    "volumetric (64 steps, 1/4 res)": {"mode": "volumetric", "density": 0.08, "steps": 64},
    "volumetric (64 steps, 1/2 res)": {
        "mode": "volumetric",
        "density": 0.08,
        "steps": 64,
        "resolution": 0.5,
    },
}
SPOT = {
    "type": "spot",
    "position": [-3, 4, -2],
    "target": [0, 0, 0],
    "outer": 40,
    "inner": 35,
    "intensity": 25,
    "shadow": {"filter": "hard"},
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=20)
    ap.add_argument("--example-only", action="store_true", help="the volumetric example only")
    args = ap.parse_args()
    if args.example_only:
        with gloam.Renderer() as r:
            print(f"renderer: {r.info()['renderer']}")
            volumetric_example(r, args.frames)
        return
    base = gloam.load_scene(REFERENCE)
    base.lights = [base.lights[0], gloam.scene_from_dict({"lights": [SPOT]}).lights[0]]
    kw = {"width": 1280, "height": 720, "samples": 1}
    with gloam.Renderer() as r:
        print(f"renderer: {r.info()['renderer']}  (1280x720, samples 1, {args.frames} frames)")
        none0 = median_ms(r, base, args.frames, **kw)
        rows = []
        for name, fog in MODES.items():
            s = base.model_copy(deep=True)
            s.fog = gloam.Fog(**fog)
            rows.append((name, median_ms(r, s, args.frames, **kw)))
        none = (none0 + median_ms(r, base, args.frames, **kw)) / 2
        print("| fog | ms/frame | ratio to no fog |")
        print("|---|---|---|")
        print(f"| none | {none:.1f} | 1.00x |")
        for name, ms in rows:
            print(f"| {name} | {ms:.1f} | {ms / none:.2f}x |")
        volumetric_example(r, args.frames)
        volumetric_scaling(r, base, kw, max(5, args.frames // 4))


def volumetric_example(r, frames: int) -> None:
    """examples/fog/volumetric.toml at 1280x720: median ms/frame at samples 1 and at
    its own 4, the march at its quarter resolution and at every pixel, and the
    fog's passes (the volumetric pre-passes, the camera pass, the sky) per frame."""
    from gloam.profile import Profiler

    scene = gloam.load_scene(EXAMPLE)
    print("\nexamples/fog/volumetric.toml, 1280x720 (steps 64):")
    print("| march resolution | samples | ms/frame | fog passes | forward | sky |")
    print("|---|---|---|---|---|---|")
    for res in (scene.fog.resolution, 1.0):
        s = scene.model_copy(deep=True)
        s.fog.resolution = res
        for samples in (1, 4):
            kw = {"width": 1280, "height": 720, "samples": samples}
            ms = median_ms(r, s, frames, **kw)
            r.profiler = Profiler()
            for _ in range(max(5, frames // 2)):
                r.render(s, **kw)
            m = r.profiler.medians(skip_first=False)
            r.profiler = None
            print(f"| {res} | {samples} | {ms:.1f} | {m.get('fog prepare', 0):.1f} | "
                  f"{m.get('forward', 0):.1f} | {m.get('sky', 0):.1f} |")  # fmt: skip


def volumetric_scaling(r, base, kw, frames: int) -> None:
    """The volumetric passes' time (distance pass, march, blur: the fog's
    ``prepare`` in the per-pass profile) over steps and march resolutions, and a
    least-squares fit ms = fixed + cost x steps x march megapixels."""
    import numpy as np

    from gloam.profile import Profiler

    rows = []
    for res in (0.25, 0.5):
        for steps in (16, 32, 64, 128):
            s = base.model_copy(deep=True)
            s.fog = gloam.Fog(mode="volumetric", density=0.08, steps=steps, resolution=res)
            r.render(s, **kw)
            r.profiler = Profiler()
            for _ in range(frames):
                r.render(s, **kw)
            ms = r.profiler.medians(skip_first=False)["fog prepare"]
            r.profiler = None
            mp = round(kw["width"] * res) * round(kw["height"] * res) / 1e6
            rows.append((res, steps, mp, ms))
    x = np.array([[1.0, st * mp] for _r, st, mp, _ms in rows])
    y = np.array([ms for *_x, ms in rows])
    (fixed, per), *_ = np.linalg.lstsq(x, y, rcond=None)
    print("\nvolumetric passes (distance, march, blur), per-pass profile:")
    print("| resolution | steps | march MP | ms | ms per step per MP |\n|---|---|---|---|---|")
    for res, st, mp, ms in rows:
        print(f"| {res} | {st} | {mp:.3f} | {ms:.1f} | {ms / (st * mp):.1f} |")
    print(f"fit: {fixed:.1f} ms + {per:.1f} ms per step per megapixel of march "
          "(with one shadowed spot light)")  # fmt: skip


if __name__ == "__main__":
    main()
