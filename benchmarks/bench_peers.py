"""gloam against its peers on the reference scene, in one process and one run:
the scene of examples/reference.toml (10x10 ground, unit cube, r = 0.5 sphere, a
point light at (2, 4, 2)) plus a directional light travelling along (-1, -2, -1),
drawn by gloam, pyrender (``pip install pyrender``; EGL) and pygfx (``pip install
pygfx``; Debian's ``mesa-vulkan-drivers``) when they are installed: without
shadows, with the sun's shadow map only, and with both lights' (each one's own
shadow maps; gloam: ``pcf``), at 1280x720 and 1920x1080, samples 1 and 4 where
each supports them (pyrender always renders 4x MSAA and has no point-light
shadows: no "both" row; pygfx has no MSAA). Every frame is read back to a numpy
array. Prints the median ms per frame and how many times faster gloam is.

    .venv/bin/python benchmarks/bench_peers.py [--frames 15] [--sizes 1280x720] [--profile]
"""

from __future__ import annotations

import argparse
import math
import os

import numpy as np
from bench_pipeline import REFERENCE, median_ms

import gloam

SUN = (-1.0, -2.0, -1.0)
POINT = (2.0, 4.0, 2.0)


def gloam_scene(shadows: str):
    """shadows: "none", "sun" (the directional light's only) or "both"."""
    s = gloam.load_scene(REFERENCE)
    extra = gloam.scene_from_dict(
        {"lights": [{"type": "directional", "direction": list(SUN), "intensity": 0.5}]}
    ).lights[0]
    s.lights = [*s.lights, extra]
    casting = {"none": [], "sun": s.lights[2:], "both": s.lights[1:]}[shadows]
    for light in casting:
        light.shadow = gloam.scene.Shadow(filter="pcf")
    return s


def time_gloam(r, w, h, samples, shadows, frames, profile=False):
    s = gloam_scene(shadows)
    ms = median_ms(lambda: r.render(s, width=w, height=h, samples=samples), frames)
    table = None
    if profile:
        from gloam.profile import Profiler

        r.profiler = Profiler()
        for _ in range(4):
            r.render(s, width=w, height=h, samples=samples)
        table = r.profiler.table()
        r.profiler = None
    return ms, table


def _look_at_pose(eye, target):
    """Camera-to-world 4x4 (OpenGL: looking down -z, +y up)."""
    eye, target = np.asarray(eye, float), np.asarray(target, float)
    f = target - eye
    f /= np.linalg.norm(f)
    r = np.cross(f, [0.0, 1.0, 0.0])
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    pose = np.eye(4)
    pose[:3, 0], pose[:3, 1], pose[:3, 2], pose[:3, 3] = r, u, -f, eye
    return pose


def time_pyrender(w, h, shadows, frames):
    os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
    if not hasattr(np, "infty"):  # pyrender 0.1.45 (its last release) predates NumPy 2
        np.infty = np.inf
    try:
        import pyrender
        import trimesh
    except ImportError:
        return None
    scene = pyrender.Scene(ambient_light=[0.05, 0.05, 0.05], bg_color=[0.05, 0.05, 0.07, 1.0])

    def mat(rgb):
        return pyrender.MetallicRoughnessMaterial(baseColorFactor=[*rgb, 1.0], metallicFactor=0.0,
                                                  roughnessFactor=0.5)  # fmt: skip

    ground = trimesh.creation.box(extents=(10, 0.001, 10))
    scene.add(pyrender.Mesh.from_trimesh(ground, material=mat((0.8, 0.8, 0.8))))
    box = pyrender.Mesh.from_trimesh(trimesh.creation.box(extents=(1, 1, 1)),
                                     material=mat((0.8, 0.2, 0.2)))  # fmt: skip
    scene.add(box, pose=np.array([[1, 0, 0, 0], [0, 1, 0, 0.5], [0, 0, 1, 0], [0, 0, 0, 1.0]]))
    ball = pyrender.Mesh.from_trimesh(trimesh.creation.uv_sphere(radius=0.5, count=(16, 32)),
                                      material=mat((0.2, 0.4, 0.8)))  # fmt: skip
    scene.add(ball, pose=np.array([[1, 0, 0, 1.5], [0, 1, 0, 0.5], [0, 0, 1, 0.5], [0, 0, 0, 1.0]]))
    pose = np.eye(4)
    pose[:3, 3] = POINT
    scene.add(pyrender.PointLight(color=[1, 1, 1], intensity=20.0), pose=pose)
    sun_pose = _look_at_pose((0, 0, 0), SUN)
    scene.add(pyrender.DirectionalLight(color=[1, 1, 1], intensity=0.5), pose=sun_pose)
    cam = pyrender.PerspectiveCamera(yfov=math.radians(45), aspectRatio=w / h)
    scene.add(cam, pose=_look_at_pose((4, 3, 6), (0, 0.5, 0)))
    r = pyrender.OffscreenRenderer(w, h)
    if shadows == "both":
        return None  # pyrender has no point-light shadows ("not implemented")
    sun_only = pyrender.RenderFlags.SHADOWS_DIRECTIONAL
    flags = sun_only if shadows == "sun" else pyrender.RenderFlags.NONE
    try:
        return median_ms(lambda: r.render(scene, flags=flags), frames)
    finally:
        r.delete()


def time_pygfx(w, h, shadows, frames):
    try:
        import pygfx as gfx
        from rendercanvas.offscreen import RenderCanvas
    except ImportError:
        return None
    try:
        canvas = RenderCanvas(size=(w, h), pixel_ratio=1)
        renderer = gfx.renderers.WgpuRenderer(canvas, pixel_ratio=1)
    except Exception:  # noqa: BLE001 - no Vulkan driver
        return None
    world = gfx.Scene()
    world.add(gfx.AmbientLight(intensity=0.05))
    pl = gfx.PointLight(intensity=20.0)
    pl.local.position = POINT
    sun = gfx.DirectionalLight(intensity=0.5)
    sun.local.position = tuple(-np.asarray(SUN))
    pl.cast_shadow = shadows == "both"
    sun.cast_shadow = shadows in ("sun", "both")
    world.add(pl, sun)

    def mesh(geo, rgb, pos):
        m = gfx.Mesh(geo, gfx.MeshPhongMaterial(color=(*rgb, 1.0)))
        m.local.position = pos
        m.cast_shadow = m.receive_shadow = shadows != "none"
        world.add(m)
        return m

    ground = mesh(gfx.plane_geometry(10, 10), (0.8, 0.8, 0.8), (0, 0, 0))
    ground.local.rotation = (-math.sin(math.pi / 4), 0, 0, math.cos(math.pi / 4))  # -90 deg about x
    mesh(gfx.box_geometry(1, 1, 1), (0.8, 0.2, 0.2), (0, 0.5, 0))
    mesh(gfx.sphere_geometry(0.5, 32, 16), (0.2, 0.4, 0.8), (1.5, 0.5, 0.5))
    camera = gfx.PerspectiveCamera(45, w / h)
    camera.local.position = (4, 3, 6)
    camera.look_at((0, 0.5, 0))
    canvas.request_draw(lambda: renderer.render(world, camera))

    def frame():
        canvas.request_draw(lambda: renderer.render(world, camera))
        np.asarray(canvas.draw())

    return median_ms(frame, frames)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=15)
    ap.add_argument("--sizes", default="1280x720,1920x1080")
    ap.add_argument("--profile", action="store_true", help="print gloam's per-pass tables")
    args = ap.parse_args()
    sizes = [tuple(int(v) for v in s.split("x")) for s in args.sizes.split(",")]
    rows = []
    tables = []
    configs = [(w, h, sh) for w, h in sizes for sh in ("none", "sun", "both")]
    # gloam first, its Renderer closed before the peers: pyrender's OffscreenRenderer
    # terminates the EGL display when deleted, which would take gloam's context too
    got = {}
    with gloam.Renderer() as r:
        device = r.info()["renderer"]
        for w, h, shadows in configs:
            g1, t1 = time_gloam(r, w, h, 1, shadows, args.frames, args.profile)
            g4, t4 = time_gloam(r, w, h, 4, shadows, args.frames, args.profile)
            tables += [(f"gloam {w}x{h} samples 1 shadows={shadows}", t1),
                       (f"gloam {w}x{h} samples 4 shadows={shadows}", t4)]  # fmt: skip
            got[(w, h, shadows)] = (g1, g4)
    for w, h, shadows in configs:
        pr = time_pyrender(w, h, shadows, args.frames)
        pg = time_pygfx(w, h, shadows, args.frames)
        rows.append((w, h, shadows, *got[(w, h, shadows)], pr, pg))
    print(f"reference scene + sun; gloam on {device}; median of {args.frames} frames, readback")
    print("| size | shadows | gloam s1 | gloam s4 | pyrender (4x MSAA) | pygfx (1x) "
          "| gloam s4 vs pyrender | gloam s1 vs pygfx |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|")
    for w, h, sh, g1, g4, pr, pg in rows:
        prs = f"{pr:.1f}" if pr else "n/a"
        pgs = f"{pg:.1f}" if pg else "n/a"
        vs_pr = f"{pr / g4:.2f}x faster" if pr else "n/a"
        vs_pg = f"{pg / g1:.2f}x faster" if pg else "n/a"
        print(f"| {w}x{h} | {sh} | {g1:.1f} | {g4:.1f} | {prs} | {pgs} "
              f"| {vs_pr} | {vs_pg} |")  # fmt: skip
    for name, t in tables:
        if t:
            print(f"\n{name}:\n{t}")


if __name__ == "__main__":
    main()
