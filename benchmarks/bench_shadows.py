"""Shadow techniques on the reference scene at 1280x720, samples = 1.

Median ms/frame (readback included) for planar shadows and the shadow buffer
(cached) with each filter (pcf and pcss with and without their screen-space
filter, ``denoise``), as a ratio to the same scene without shadows timed in the
same round (the median and range over the rounds), for a point light at
(-3, 4, -2) and a directional light travelling along (1, -2, 1); then the cost of one
shadow-buffer render at 1024/2048/4096, the moment filters' prefilter (moments,
Gaussian blur, mipmaps) and the soft filters' depth-bounds pyramid per buffer
render.

    .venv/bin/python benchmarks/bench_shadows.py [--frames 10] [--rounds 5]
"""

from __future__ import annotations

import argparse
import statistics
import time

from bench_frame import REFERENCE, median_ms

import gloam
from gloam.core.frame import Frame

LIGHTS = {
    "point": {"type": "point", "position": (-3, 4, -2), "intensity": 25, "radius": 0.3},
    "directional": {"type": "directional", "direction": (1, -2, 1), "angle": 2.0},
}


def with_light(scene, light: dict, shadow: dict | None):
    s = scene.model_copy(deep=True)
    s.lights = [
        s.lights[0],
        gloam.scene_from_dict(
            {
                "lights": [{**light, "shadow": shadow}],
                "objects": [{"name": "ground", "mesh": "plane"}],  # a planar receiver's name
            }
        ).lights[0],
    ]
    return s


def build_ms(r, scene, part: str) -> float:
    """Median build time (ms, its own timer) of the shadow map's ``part`` ("moments"
    or "bounds") over 4 buffer renders: a changed light re-renders the buffer."""
    times = []
    for k in range(5):
        scene.lights[1].intensity = 1 + k
        r.prepared(scene)
        frame = Frame(r, scene, scene.camera, 1280, 720)
        slots = r.feature("shadows").maps.update(frame)
        times.append(getattr(slots[0][1], part).ms)
    return statistics.median(times[1:])


def per_light_table(title: str, columns, cell) -> None:
    """A markdown table: a row per light of LIGHTS, a column per value of
    ``columns``, each cell ``cell(light, column)``."""
    print(f"| {title} | " + " | ".join(str(c) for c in columns) + " |")
    print("|---|" + "---|" * len(columns))
    for name, light in LIGHTS.items():
        print(f"| {name} | " + " | ".join(cell(light, c) for c in columns) + " |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=10, help="frames per timing (median)")
    ap.add_argument("--rounds", type=int, default=5, help="rounds of every configuration")
    args = ap.parse_args()
    if args.frames < 1 or args.rounds < 1:
        ap.error("--frames and --rounds must be at least 1")
    base = gloam.load_scene(REFERENCE)
    kw = {"width": 1280, "height": 720, "samples": 1}
    with gloam.Renderer() as r:
        print(
            f"renderer: {r.info()['renderer']}  (1280x720, samples 1, {args.rounds} rounds of "
            f"{args.frames}-frame medians, shadow buffers cached; ms: median, ratio to no "
            "shadows in the same round: median, range)"
        )
        print(
            "| light | none ms | planar | hard | pcf (16 taps) | pcf, denoise off | pcss (16 taps) "
            "| pcss, denoise off | vsm | evsm | msm |"
        )
        print("|---|---|---|---|---|---|---|---|---|---|---|")
        for name, light in LIGHTS.items():
            # rounds: each times "none" and then every configuration (a median of
            # --frames frames, its buffer rendered in the warm-up and cached), and
            # a ratio is taken within its round; the table gives each ratio's median
            # over the rounds (a shared machine drifts by more than the effects
            # between rounds) and the median ms
            configs = {
                "planar": {"technique": "planar", "receiver": "ground"},
                "hard": {"filter": "hard"},
                "pcf": {"filter": "pcf"},
                "pcf raw": {"filter": "pcf", "denoise": False},
                "pcss": {"filter": "pcss"},
                "pcss raw": {"filter": "pcss", "denoise": False},
                "vsm": {"filter": "vsm"},
                "evsm": {"filter": "evsm"},
                "msm": {"filter": "msm"},
            }
            ms: dict[str, list[float]] = {c: [] for c in ("none", *configs)}
            ratio: dict[str, list[float]] = {c: [] for c in configs}
            for _ in range(args.rounds):
                none = median_ms(r, with_light(base, light, None), args.frames, **kw)
                ms["none"].append(none)
                for c, sh in configs.items():
                    t = median_ms(r, with_light(base, light, sh), args.frames, **kw)
                    ms[c].append(t)
                    ratio[c].append(t / none)
            cells = [
                f"{statistics.median(ms[c]):.1f} ({statistics.median(ratio[c]):.2f}x, "
                f"{min(ratio[c]):.2f}-{max(ratio[c]):.2f})"
                for c in configs
            ]
            print(f"| {name} | {statistics.median(ms['none']):.1f} | " + " | ".join(cells) + " |")
        print()

        def buffer_ms(light: dict, size: int) -> str:
            if light["type"] == "point" and 3 * size > r.max_texture_size:
                return "n/a"
            times = []
            for k in range(7):
                s = with_light(base, light, {"filter": "hard", "size": size})
                s.lights[1].intensity = 1 + k  # a changed light: the buffer is re-rendered
                r.prepared(s)
                frame = Frame(r, s, s.camera, 1280, 720)
                r.ctx.finish()
                t0 = time.perf_counter()
                r.feature("shadows").maps.update(frame)
                r.ctx.finish()
                times.append((time.perf_counter() - t0) * 1000)
            return f"{statistics.median(times[2:]):.1f} ms"

        per_light_table("shadow-buffer render", (1024, 2048, 4096), buffer_ms)
        print()
        def built_ms(part: str, light: dict, shadow: dict) -> str:
            return f"{build_ms(r, with_light(base, light, shadow), part):.1f} ms"

        per_light_table(
            "moment prefilter per buffer render (2048)",
            ("vsm", "evsm", "msm"),
            lambda light, f: built_ms("moments", light, {"filter": f}),
        )
        print()
        # the soft filters' depth-bounds pyramid (techniques/shadows/bounds.py): made
        # with the buffer for pcss and for the moment filters with a light size
        per_light_table(
            "depth-bounds pyramid per buffer render",
            (1024, 2048),
            lambda light, n: built_ms("bounds", light, {"filter": "pcss", "size": n}),
        )


if __name__ == "__main__":
    main()
