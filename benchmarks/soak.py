"""Soak: one Renderer for many frames of a changing scene (camera, lights and
objects move; objects and textures are added and removed), printing the
process's RSS and the renderer's GL objects (Renderer.resource_counts) every
``--every`` frames; then ``--renderers`` Renderers created and closed.

    .venv/bin/python benchmarks/soak.py [--frames 10000] [--every 1000] [--renderers 500]

tests/test_soak.py runs a reduced version and asserts the bounds.
"""

from __future__ import annotations

import argparse
import math
import resource
import tempfile
import time
from pathlib import Path

import numpy as np
from PIL import Image

import gloam


def rss_mb() -> float:
    """The resident set size now (Linux /proc), in MiB."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def textures(folder: Path, n: int) -> list[Path]:
    """``n`` distinct small texture files."""
    out = []
    rng = np.random.default_rng(0)
    for k in range(n):
        p = folder / f"t{k:03d}.png"
        Image.fromarray(rng.integers(0, 255, (32, 32, 3), dtype=np.uint8)).save(p)
        out.append(p)
    return out


def frame_scene(k: int, tex: list[Path]) -> dict:
    """Frame ``k``'s scene: a moving camera and lights; a ring of objects whose
    count, primitives and textures change every few frames."""
    a = math.radians(k * 7.0)
    n_obj = 3 + (k // 5) % 6  # objects come and go
    objs = [{"name": "ground", "mesh": "plane", "size": 8}]
    for j in range(n_obj):
        b = a + j * 2 * math.pi / n_obj
        mat = {"texture": str(tex[(k // 3 + j) % len(tex)])} if j % 2 == 0 else {}
        objs.append({
            "name": f"o{j}",
            "mesh": ("sphere", "cube", "torus", "cylinder")[(j + k // 50) % 4],
            "position": [2 * math.cos(b), 0.6 + 0.3 * math.sin(a + j), 2 * math.sin(b)],
            "rotation": [0, (k * 3 + j * 40) % 360, 0],
            "material": mat,
        })  # fmt: skip
    return {
        "render": {"width": 96, "height": 64, "samples": 1},
        "camera": {
            "position": [6 * math.cos(a / 3), 3, 6 * math.sin(a / 3)],
            "target": [0, 0.5, 0],
        },
        "lights": [
            {"type": "ambient", "intensity": 0.2},
            {
                "type": "point",
                "position": [3 * math.cos(-a), 4, 3 * math.sin(-a)],
                "intensity": 25,
                "shadow": {"filter": "pcf", "size": 512},
            },
            {"type": "directional", "direction": [math.sin(a), -2, 1], "intensity": 0.4},
        ],  # fmt: skip
        "objects": objs,
    }


def soak(frames: int, every: int, n_textures: int = 150, log=print) -> list[dict]:
    """Rows {frame, rss_mb, seconds, **resource_counts} at frame 0 and every ``every``."""
    rows = []
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as d, gloam.Renderer() as r:
        tex = textures(Path(d), n_textures)
        for k in range(frames + 1):
            scene = gloam.scene_from_dict(frame_scene(k, tex), source=f"frame {k}")
            r.render(scene)
            if k % every == 0:
                seconds = round(time.perf_counter() - t0, 1)
                row = {"frame": k, "rss_mb": round(rss_mb(), 1), "seconds": seconds}
                row.update(r.resource_counts())
                rows.append(row)
                log(row)
        assert r.ctx.error == "GL_NO_ERROR", r.ctx.error
    return rows


def churn(n: int, log=print) -> tuple[float, float]:
    """RSS (MiB) after the first and after ``n`` Renderers created, used and closed."""
    scene = gloam.scene_from_dict({"lights": [{"type": "ambient"}], "objects": [{"mesh": "cube"}]})
    first = None
    for k in range(n):
        with gloam.Renderer() as r:
            r.render(scene, width=16, height=16, samples=1)
        if k == 0:
            first = rss_mb()
    last = rss_mb()
    log({"renderers": n, "rss_after_first_mb": round(first, 1), "rss_after_all_mb": round(last, 1)})
    return first, last


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=10_000)
    ap.add_argument("--every", type=int, default=1000)
    ap.add_argument("--renderers", type=int, default=500)
    args = ap.parse_args()
    soak(args.frames, args.every)
    churn(args.renderers)


if __name__ == "__main__":
    main()
