"""``gloam animate`` throughput against separate ``gloam render`` calls: a camera
orbit of the reference scene with a pcf-shadowed point light at 1280x720
(samples 1). animate keeps one Renderer (programs, meshes, the shadow buffer);
separate renders pay process start, GL context and first-frame costs each time.

    cd benchmarks && ../.venv/bin/python bench_animate.py [--frames 24]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench_frame import REFERENCE

import gloam
from gloam.animation import animate, scene_at


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=24)
    ap.add_argument("--separate", type=int, default=4, help="frames rendered as separate calls")
    args = ap.parse_args()
    s = gloam.load_scene(REFERENCE)
    s.lights[1:] = [gloam.PointLight(position=(-3, 4, -2), intensity=25, shadow={"filter": "pcf"})]
    s.render.width, s.render.height, s.render.samples = 1280, 720, 1
    with tempfile.TemporaryDirectory() as tmp, gloam.Renderer() as r:
        t0 = time.perf_counter()
        out = animate(r, s, f"{tmp}/frames/", frames=args.frames, orbit=180)
        animate_fps = out["rendered"] / (time.perf_counter() - t0)
        passes = r.stats["shadow_passes"]
        name = r.info()["renderer"]
        times = []
        for k in range(args.separate):
            f = scene_at(s.model_copy(update={"animation": None}), k / 24, orbit=180)
            path = Path(tmp) / f"s{k}.toml"
            path.write_text(_toml(f))
            t1 = time.perf_counter()
            subprocess.run(
                [
                    sys.executable,
                    "-m",
                    "gloam.cli",
                    "render",
                    str(path),
                    "-o",
                    f"{tmp}/s{k}.png",
                    "-q",
                ],
                check=True,
            )
            times.append(time.perf_counter() - t1)
    separate_fps = len(times) / sum(times)
    print(f"renderer: {name}  (1280x720, samples 1, orbit of {args.frames} frames)")
    print("| way | frames/s | ratio |")
    print("|---|---|---|")
    print(
        f"| gloam animate ({passes} shadow-buffer render(s)) | {animate_fps:.1f} | "
        f"{animate_fps / separate_fps:.1f}x |"
    )
    print(f"| separate gloam render calls | {separate_fps:.2f} | 1.0x |")


def _toml(scene) -> str:
    """The scene as a TOML file (only what the reference scene uses)."""
    import json

    d = scene.model_dump(mode="json", exclude_none=True)
    lines = []

    def val(v):
        return json.dumps(v)

    for table in ("render", "camera"):
        if table in d:
            lines.append(f"[{table}]")
            lines += [f"{k} = {val(v)}" for k, v in d[table].items()]
    for arr in ("lights", "objects"):
        for item in d.get(arr, []):
            lines.append(f"[[{arr}]]")
            for k, v in item.items():
                if isinstance(v, dict):
                    inner = ", ".join(f"{a} = {val(b)}" for a, b in v.items())
                    lines.append(f"{k} = {{ {inner} }}")
                else:
                    lines.append(f"{k} = {val(v)}")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main()
