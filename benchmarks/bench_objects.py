"""CPU cost per object per frame: many small objects at 64x36, where the GPU's
share is nil, so the frame time is the renderer's per-object work.

Scenes: N cubes in a grid on a ground plane (N = 10, 100, 1 000, 10 000), lit by
an ambient and a directional light, samples = 1:
- ``distinct``: every cube its own mesh (a cube primitive of its own size);
- ``shared``: every cube the same mesh (scaled per object), which gloam draws
  instanced;
each without and with the directional light's shadow map (PCF; the buffer is
cached, so a steady frame pays its lookups, not its rendering).

Printed per row: the first frame (setup: meshes, programs, buffers) and the
median steady frame in ms, and the per-object cost, (t(N) - t(10)) / (N - 10)
in microseconds. On llvmpipe the "GPU" is this CPU: drawing N cubes costs
vertex and triangle work however few pixels they cover, so the ``raw`` column
draws the same N cubes with a bare moderngl script (one instanced call, a
minimal shader, read back): that is the floor, and ``over raw`` is what gloam
adds per object on top of it. With ``--pygfx`` (``pip install pygfx``, Debian's
``mesa-vulkan-drivers``) the same shared and distinct scenes in pygfx's
offscreen canvas, in the same process.

    .venv/bin/python benchmarks/bench_objects.py [--frames 15] [--sizes 10,100,1000,10000]
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import time

from bench_pipeline import median_ms

import gloam

W, H = 64, 36


def grid(n: int) -> list[tuple[float, float]]:
    side = math.ceil(math.sqrt(n))
    step = 20.0 / side
    return [(-10 + step * (k % side + 0.5), -10 + step * (k // side + 0.5)) for k in range(n)]


def scene(n: int, distinct: bool, shadow: bool) -> gloam.Scene:
    objects = [gloam.SceneObject(name="ground", mesh="plane", size=24)]
    for k, (x, z) in enumerate(grid(n)):
        size = 0.3 + 1e-6 * k if distinct else 1.0  # a distinct size: a distinct mesh
        objects.append(
            gloam.SceneObject(
                mesh="cube",
                size=size,
                scale=1.0 if distinct else 0.3,
                position=(x, 0.15, z),
                material={"diffuse": ((k % 7) / 7, 0.5, 0.8)},
            )
        )
    sun = {"direction": (-0.4, -1, -0.3)}
    if shadow:
        sun["shadow"] = {"filter": "pcf", "size": 1024}
    return gloam.Scene(
        render={"width": W, "height": H, "samples": 1},
        camera={"position": (0, 18, 22), "target": (0, 0, 0), "fov": 50},
        lights=[gloam.AmbientLight(intensity=0.3), gloam.DirectionalLight(**sun)],
        objects=objects,
    )


def time_gloam(n: int, distinct: bool, shadow: bool, frames: int) -> tuple[float, float]:
    s = scene(n, distinct, shadow)
    with gloam.Renderer() as r:
        t0 = time.perf_counter()
        r.render(s)
        first = (time.perf_counter() - t0) * 1000
        for _ in range(2):
            r.render(s)
        times = []
        for _ in range(frames):
            t0 = time.perf_counter()
            r.render(s)
            times.append((time.perf_counter() - t0) * 1000)
    return first, statistics.median(times)


RAW_VS = """#version 330
in vec3 in_position;
in vec4 i_offset;
uniform mat4 u_view_proj;
void main() { gl_Position = u_view_proj * vec4(in_position * 0.3 + i_offset.xyz, 1.0); }
"""
RAW_FS = """#version 330
out vec4 c;
void main() { c = vec4(0.8, 0.5, 0.3, 1.0); }
"""


def time_raw(n: int, frames: int) -> float:
    """N cubes and the ground drawn by a bare moderngl script: the floor."""
    import moderngl
    import numpy as np

    from gloam import camera as cam
    from gloam.meshes import primitive

    s = scene(n, False, False)
    ctx = moderngl.create_context(standalone=True, backend="egl")
    try:
        cube = primitive("cube", size=1.0)
        vbo = ctx.buffer(cube.positions.astype("f4").tobytes())
        ibo = ctx.buffer(cube.indices.astype("u4").tobytes())
        offsets = np.array([(*o.position, 0.0) for o in s.objects[1:]], "f4")
        inst = ctx.buffer(offsets.tobytes())
        prog = ctx.program(vertex_shader=RAW_VS, fragment_shader=RAW_FS)
        vp = cam.projection_matrix(s.camera, W / H) @ cam.view_matrix(s.camera)
        prog["u_view_proj"].write(np.ascontiguousarray(vp.T, "f4").tobytes())
        vao = ctx.vertex_array(prog, [(vbo, "3f", "in_position"), (inst, "4f/i", "i_offset")], ibo)
        fbo = ctx.framebuffer([ctx.texture((W, H), 4)], ctx.depth_renderbuffer((W, H)))
        fbo.use()
        ctx.enable(ctx.DEPTH_TEST)

        def frame():
            fbo.clear()
            vao.render(instances=n)
            fbo.read(components=3)

        return median_ms(frame, frames)
    finally:
        ctx.release()


def time_pygfx(n: int, distinct: bool, frames: int) -> float | None:
    try:
        import pygfx as gfx
        from rendercanvas.offscreen import RenderCanvas
    except ImportError:
        return None
    canvas = RenderCanvas(size=(W, H), pixel_ratio=1)
    renderer = gfx.renderers.WgpuRenderer(canvas)
    world = gfx.Scene()
    sun = gfx.DirectionalLight()
    sun.local.position = (0.4, 1, 0.3)
    world.add(gfx.AmbientLight(intensity=0.3), sun)
    world.add(gfx.Mesh(gfx.plane_geometry(24, 24), gfx.MeshPhongMaterial()))
    shared = gfx.box_geometry(1, 1, 1)
    for k, (x, z) in enumerate(grid(n)):
        geo = gfx.box_geometry(0.3, 0.3, 0.3) if distinct else shared
        m = gfx.Mesh(geo, gfx.MeshPhongMaterial(color=((k % 7) / 7, 0.5, 0.8)))
        if not distinct:
            m.local.scale = (0.3, 0.3, 0.3)
        m.local.position = (x, 0.15, z)
        world.add(m)
    camera = gfx.PerspectiveCamera(50, W / H)
    camera.local.position = (0, 18, 22)
    camera.look_at((0, 0, 0))

    def frame():
        renderer.render(world, camera)
        canvas.draw()  # reads the image back

    for _ in range(3):
        frame()
    times = []
    for _ in range(frames):
        t0 = time.perf_counter()
        frame()
        times.append((time.perf_counter() - t0) * 1000)
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=15)
    ap.add_argument("--sizes", default="10,100,1000,10000")
    ap.add_argument("--pygfx", action="store_true", help="also time pygfx (if installed)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    sizes = [int(s) for s in args.sizes.split(",")]
    rows = []
    for distinct in (True, False):
        for shadow in (False, True):
            base = None
            for n in sizes:
                frames = args.frames if n <= 1000 else max(3, args.frames // 3)
                first, ms = time_gloam(n, distinct, shadow, frames)
                if base is None:
                    base = (n, ms)
                per = (ms - base[1]) * 1000 / (n - base[0]) if n > base[0] else float("nan")
                row = {
                    "meshes": "distinct" if distinct else "shared",
                    "shadow": shadow,
                    "objects": n,
                    "first_ms": round(first, 1),
                    "frame_ms": round(ms, 2),
                    "us_per_object": round(per, 2),
                }
                if not shadow and not distinct:
                    raw = time_raw(n, frames)
                    row["raw_ms"] = round(raw, 2)
                    row["over_raw_us"] = round((ms - raw) * 1000 / n, 2)
                if args.pygfx and not shadow:
                    peer = time_pygfx(n, distinct, frames)
                    row["pygfx_ms"] = None if peer is None else round(peer, 2)
                rows.append(row)
                if not args.json:
                    print(row, flush=True)
    if args.json:
        print(json.dumps(rows, indent=2))
        return
    print(f"\n{W}x{H}, samples 1, median of steady frames; per object: (t(N) - t(10)) / (N - 10)")
    head = "| meshes | shadow | objects | first frame ms | frame ms | us/object | raw ms |"
    head += " over raw us/object |"
    if args.pygfx:
        head += " pygfx ms |"
    print(head)
    print("|---" * (head.count("|") - 1) + "|")
    for r in rows:
        line = (
            f"| {r['meshes']} | {'yes' if r['shadow'] else 'no'} | {r['objects']} | "
            f"{r['first_ms']:.0f} | {r['frame_ms']:.1f} | {r['us_per_object']:.1f} |"
        )
        if "raw_ms" in r:
            line += f" {r['raw_ms']:.1f} | {r['over_raw_us']:.2f} |"
        else:
            line += " - | - |"
        if args.pygfx:
            peer = r.get("pygfx_ms")
            line += f" {peer:.1f} |" if peer is not None else " - |"
        print(line)


if __name__ == "__main__":
    main()
