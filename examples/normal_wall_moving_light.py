"""The normal-mapped wall with its light circling in front of it: 12 frames from
one Renderer (the wall's textures and programs are built once), written as a
contact strip. Run from the repository root:

    .venv/bin/python examples/normal_wall_moving_light.py [-o wall-light.png]
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

import gloam
from gloam.images import write_image

HERE = Path(__file__).resolve().parent


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", default="wall-light.png")
    ap.add_argument("--frames", type=int, default=12)
    args = ap.parse_args()
    scene = gloam.load_scene(HERE / "normal_wall.toml")
    lamp = next(light for light in scene.lights if light.name == "lamp")
    frames = []
    with gloam.Renderer() as r:
        for k in range(args.frames):
            a = 2 * math.pi * k / args.frames
            lamp.position = (1.6 * math.cos(a), 0.8 * math.sin(a), 0.8)
            frames.append(r.render(scene, width=320, height=180))
    cols = 4
    rows = [np.concatenate(frames[i : i + cols], 1) for i in range(0, len(frames), cols)]
    write_image(args.output, np.concatenate(rows, 0))
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
