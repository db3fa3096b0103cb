"""What an edit costs the renderer's change tracking: many shared-mesh cubes at
64x36 (the GPU's share nil, so the frame time is the CPU's per-object work),
rendered by one Renderer in turn:

- ``still``: nothing changed since the last frame;
- ``one moving``: one cube moved by an assignment (the change log names it:
  only the objects holding a changed model are compared);
- ``one copied``: one cube replaced by ``model_copy(update=...)`` (a new model:
  identity differs, every revision compared);
- ``camera moving``: a camera copied with another position (the
  camera-inside warnings compare the eye with every part's cached world box).

Printed: the median of each (interleaved, same process), and its cost per
object over the still frame.

    .venv/bin/python benchmarks/bench_edits.py [--objects 10000] [--frames 15]
"""

from __future__ import annotations

import argparse
import statistics
import time

import gloam

W, H = 64, 36


def scene(n: int) -> gloam.Scene:
    side = max(1, int(n**0.5))
    cubes = [
        gloam.SceneObject(mesh="cube", size=0.05,
                          position=((k % side) * 0.1 - 5, 0.05, (k // side) * 0.1 - 5))
        for k in range(n)
    ]  # fmt: skip
    return gloam.Scene(
        render={"width": W, "height": H, "samples": 1},
        lights=[gloam.AmbientLight(), gloam.DirectionalLight(direction=(0.3, -1, 0.2))],
        objects=[gloam.SceneObject(mesh="plane", size=12), *cubes],
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--objects", type=int, default=10_000)
    ap.add_argument("--frames", type=int, default=15)
    args = ap.parse_args()
    if args.objects < 2 or args.frames < 1:
        ap.error("--objects must be at least 2 and --frames at least 1")
    s = scene(args.objects)
    times: dict[str, list[float]] = {"still": [], "one moving": [], "one copied": [],
                                     "camera moving": []}  # fmt: skip
    with gloam.Renderer() as r:
        for _ in range(3):
            r.render(s)

        def timed(name: str, camera=None) -> None:
            t0 = time.perf_counter()
            r.render(s, camera)
            times[name].append((time.perf_counter() - t0) * 1000)

        for k in range(args.frames):
            timed("still")
            s.objects[5].position = (0.01 * k, 0.05, 0.0)
            timed("one moving")
            s.objects[6] = s.objects[6].model_copy(update={"position": (0.01 * k, 0.05, 1.0)})
            timed("one copied")
            timed("camera moving", s.camera.model_copy(update={"position": (4 + 0.01 * k, 3, 6)}))
            r.render(s)  # back to the scene's camera, unmeasured
    print(f"{args.objects} cubes at {W}x{H}, median of {args.frames} frames (ms)")
    still = statistics.median(times["still"])
    for name, ts in times.items():
        m = statistics.median(ts)
        extra = (m - still) * 1000 / args.objects
        print(f"  {name:<14} {m:8.1f}   {extra:+6.2f} us/object over still")


if __name__ == "__main__":
    main()
