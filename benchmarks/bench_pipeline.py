"""Pipeline overhead: the reference scene (examples/reference.toml) at 1280x720,
samples = 1, drawn three ways in one process and read back to numpy:

- ``raw``: the same triangles (plane, cube, sphere, their model matrices) drawn by
  a bare moderngl script: a minimal shader, an RGBA8 target, back faces culled,
  one draw per mesh, ``read(components=3)`` and the row flip: the floor;
- ``gloam bare``: ``Renderer.render(shading="bare")``: gloam's whole pipeline with a
  flat-colour shader;
- ``gloam lit``: the scene as it is (Blinn-Phong, two lights, no shadows).

Prints the median ms of each and the ratios to ``raw`` (targets: bare <= 1.15x,
lit <= 2x), then the per-pass table of both gloam frames (``--profile``).

    .venv/bin/python benchmarks/bench_pipeline.py [--frames 30] [--size 1280x720] [--profile]
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

import gloam
from gloam import camera as cam
from gloam.meshes import object_parts
from gloam.profile import Profiler

REFERENCE = Path(__file__).resolve().parents[1] / "examples" / "reference.toml"

RAW_VS = """#version 330
in vec3 in_position;
uniform mat4 u_mvp;
void main() { gl_Position = u_mvp * vec4(in_position, 1.0); }
"""
RAW_FS = """#version 330
out vec4 color;
void main() { color = vec4(0.8, 0.8, 0.8, 1.0); }
"""


def median_ms(fn, frames: int, warmup: int = 3) -> float:
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(frames):
        t0 = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t0) * 1000)
    return statistics.median(times)


def raw_ms(scene, w: int, h: int, frames: int) -> float:
    import moderngl

    from gloam.transforms import trs

    ctx = moderngl.create_context(standalone=True, backend="egl")
    try:
        vp = cam.projection_matrix(scene.camera, w / h) @ cam.view_matrix(scene.camera)
        prog = ctx.program(vertex_shader=RAW_VS, fragment_shader=RAW_FS)
        draws = []
        for i, obj in enumerate(scene.objects):
            model = trs(obj.position, obj.rotation, obj.scale)
            for part in object_parts(scene, i, obj):
                vbo = ctx.buffer(part.positions.astype("f4").tobytes())
                ibo = ctx.buffer(part.indices.astype("u4").tobytes())
                vao = ctx.vertex_array(prog, [(vbo, "3f", "in_position")], ibo)
                draws.append((vao, np.ascontiguousarray((vp @ model).T, "f4").tobytes()))
        fbo = ctx.framebuffer([ctx.texture((w, h), 4)], ctx.depth_renderbuffer((w, h)))
        fbo.use()
        ctx.enable(ctx.DEPTH_TEST | ctx.CULL_FACE)  # back faces culled, as gloam does

        def frame():
            fbo.clear(0.05, 0.05, 0.07, 1.0)
            for vao, mvp in draws:
                prog["u_mvp"].write(mvp)
                vao.render()
            np.frombuffer(fbo.read(components=3), np.uint8).reshape(h, w, 3)[::-1].copy()

        return median_ms(frame, frames)
    finally:
        ctx.release()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=30)
    ap.add_argument("--size", default="1280x720")
    ap.add_argument("--profile", action="store_true", help="print the per-pass tables")
    args = ap.parse_args()
    w, h = (int(v) for v in args.size.split("x"))
    scene = gloam.load_scene(REFERENCE)
    raw = raw_ms(scene, w, h, args.frames)
    with gloam.Renderer() as r:
        kw = {"width": w, "height": h, "samples": 1}
        bare = median_ms(lambda: r.render(scene, shading="bare", **kw), args.frames)
        lit = median_ms(lambda: r.render(scene, **kw), args.frames)
        tables = {}
        if args.profile:
            for shading in ("bare", "blinn-phong"):
                r.profiler = Profiler()
                for _ in range(6):
                    r.render(scene, shading=shading, **kw)
                tables[shading] = r.profiler.table()
                r.profiler = None
        renderer = r.info()["renderer"]
    print(f"reference scene, {w}x{h}, samples 1, {renderer}; median of {args.frames} frames")
    print(f"| frame | ms | vs raw |\n|---|---|---|\n| raw moderngl | {raw:.2f} | 1.00x |")
    print(f"| gloam bare | {bare:.2f} | {bare / raw:.2f}x |")
    print(f"| gloam lit | {lit:.2f} | {lit / raw:.2f}x |")
    for k, t in tables.items():
        print(f"\ngloam {k}:\n{t}")


if __name__ == "__main__":
    main()
