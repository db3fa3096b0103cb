"""Environment maps on the GPU: textures, the sampler probe, capture.

Owned by the renderer (``Renderer.env``); released with it. Cube maps are
``GL_TEXTURE_CUBE_MAP`` with seamless filtering and mipmaps; sphere and
equirectangular maps are 2-D textures (equirect repeats in u). All are
float16, linear. A sphere map's rim is carried outwards first
(:func:`pad_sphere_rim`).
"""

from __future__ import annotations

import json
import math

import numpy as np

from ...colors import srgb_to_linear
from ...constants import EnvKind
from ...core.frame import set_uniform
from ...core.state import PassState
from .io import EnvImage, load_env
from .mapping import FACES

KINDS = {k.name.lower(): int(k) for k in EnvKind}
#: capture cameras per face (forward, up); the rendered image flipped vertically
#: is then the OpenGL face (row 0 = t = 0), see gloam.techniques.envmap.mapping
CAPTURE_VIEWS = {
    "+x": ((1, 0, 0), (0, -1, 0)),
    "-x": ((-1, 0, 0), (0, -1, 0)),
    "+y": ((0, 1, 0), (0, 0, 1)),
    "-y": ((0, -1, 0), (0, 0, -1)),
    "+z": ((0, 0, 1), (0, -1, 0)),
    "-z": ((0, 0, -1), (0, -1, 0)),
}


#: the width in texels of a sphere map's outermost ring that pad_sphere_rim resamples
SPHERE_RIM_RING = 1.0


def pad_sphere_rim(data: np.ndarray) -> np.ndarray:
    """A sphere map (N, N, 3) as uploaded: every texel outside the disc, and in its
    outermost ring (SPHERE_RIM_RING texels), set to the map's value on the same
    radius 2.5 texels inside the rim (bilinear; a copy).

    GL_SPHERE_MAP never addresses (s, t) outside the disc, but filtering does: the
    bilinear taps at the rim and every coarser mip level of a rim texel average
    what lies around the disc, black in a converted map, the photo's background
    in a mirror-ball crop. The rim is one direction (-Z), so the map's value just
    inside the rim, carried outwards along the radius, is its own continuation:
    the rim and its coarse levels (which a pixel's footprint picks near -Z, see
    envmap.glsl) show the directions around -Z and nothing else. The outermost
    ring is resampled too: its texel centres lie at distances from the rim that
    depend on where the circle crosses the grid, and there, where the map crowds
    directions most, a fraction of a texel is several degrees (at N = 512, the
    last texel spans 10 degrees around -Z): read along the rim, neighbouring
    texels jump between directions in a staircase pattern, which shows as a line
    where the rim is tangent to the grid (its top and bottom, left and right)."""
    n, w = data.shape[:2]
    if w != n:
        raise ValueError(f"a sphere map must be square, got {w}x{n}")
    c = np.arange(n) + 0.5 - n / 2  # texel centres, in texels from the disc's centre
    xx, yy = np.meshgrid(c, c)
    rr = np.hypot(xx, yy)
    edge = rr > n / 2 - SPHERE_RIM_RING
    # bilinear taps lie at most sqrt(2) texels from the point read: from 2.5 texels
    # inside the rim (1.5 inside the ring) they all read texels kept as they are
    k = (n / 2 - SPHERE_RIM_RING - 1.5) / rr[edge]
    px = xx[edge] * k + n / 2 - 0.5  # (column, row) in texel indices
    py = yy[edge] * k + n / 2 - 0.5
    i = np.clip(np.floor(py).astype(int), 0, n - 2)
    j = np.clip(np.floor(px).astype(int), 0, n - 2)
    fy = (py - i)[:, None]
    fx = (px - j)[:, None]
    out = data.copy()
    out[edge] = (data[i, j] * (1 - fx) + data[i, j + 1] * fx) * (1 - fy) + (
        data[i + 1, j] * (1 - fx) + data[i + 1, j + 1] * fx
    ) * fy
    return out


def rotation_y(degrees: float) -> np.ndarray:
    a = math.radians(degrees)
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


class GpuEnv:
    """One uploaded environment map."""

    def __init__(self, ctx, env: EnvImage) -> None:
        self.kind = env.kind
        self.hdr = env.hdr
        # float16 textures: values past 65504 (the sun in an HDR) are clipped there
        data = np.ascontiguousarray(np.minimum(env.data, 65504.0), dtype=np.float32)
        if env.kind == "cube":
            n = data.shape[1]
            self.texture = ctx.texture_cube((n, n), 3, data.astype("f2").tobytes(), dtype="f2")
            self.size = n
        else:
            if env.kind == "sphere":
                data = pad_sphere_rim(data)
            h, w = data.shape[:2]
            rows = np.ascontiguousarray(data[::-1])  # t = 0 is the bottom row
            self.texture = ctx.texture((w, h), 3, rows.astype("f2").tobytes(), dtype="f2")
            self.texture.repeat_x = env.kind == "equirect"
            self.texture.repeat_y = False
            self.size = max(w, h)
        self.texture.build_mipmaps()
        self.texture.filter = (ctx.LINEAR_MIPMAP_LINEAR, ctx.LINEAR)
        self.max_lod = float(math.floor(math.log2(self.size)))

    def use(self, unit: int) -> None:
        self.texture.use(unit)

    @property
    def sampler_name(self) -> str:
        """The envmap/envmap.glsl sampler this kind is read through."""
        return "u_env_cube" if self.kind == "cube" else "u_env_2d"

    def release(self) -> None:
        self.texture.release()


class EnvTextures:
    def __init__(self, renderer) -> None:
        self.r = renderer
        self._scene_env: tuple[str, GpuEnv] | None = None
        self._dynamic: dict[object, GpuEnv] = {}
        self._dynamic_state: dict[object, dict] = {}
        self._probe_targets: dict[tuple[int, int], list] = {}

    def release(self) -> None:
        if self._scene_env is not None:
            self._scene_env[1].release()
            self._scene_env = None
        for g in self._dynamic.values():
            g.release()
        self._dynamic.clear()
        self._dynamic_state.clear()
        for res in self._probe_targets.values():
            for x in res:
                x.release()
        self._probe_targets.clear()

    # --- the scene's map -------------------------------------------------------------

    def scene_env(self, scene) -> GpuEnv | None:
        env = scene.environment
        if env is None:
            return None
        key = json.dumps([env.map, env.layout, str(scene.base_dir)], sort_keys=True)
        if self._scene_env is None or self._scene_env[0] != key:
            if self._scene_env is not None:
                self._scene_env[1].release()
            img = load_env(env.map, env.layout, scene.base_dir, f"{scene.source}: environment.map")
            self._scene_env = (key, GpuEnv(self.r.ctx, img))
        return self._scene_env[1]

    def uniforms(self, scene, view: np.ndarray, genv: GpuEnv, rotation: float | None = None):
        env = scene.environment
        rot = env.rotation if rotation is None and env is not None else (rotation or 0.0)
        return {
            "u_env_rotation": rotation_y(-rot),
            "u_env_view": np.ascontiguousarray(view[:3, :3]),
            "u_env_intensity": float(env.intensity) if env is not None else 1.0,
            "u_env_max_lod": genv.max_lod,
        }

    # --- sampling at given directions (conversions, tests) -----------------------------

    def probe(self, genv: GpuEnv, directions: np.ndarray, lod: float = 0.0) -> np.ndarray:
        """(H, W, 3) float32: the GLSL sampler at each direction of ``directions``
        (H, W, 3; map space; zero or NaN rows give black). Rows as given."""
        ctx = self.r.ctx
        self.r._activate()
        h, w = directions.shape[:2]
        key = (w, h)
        if key not in self._probe_targets:
            out = ctx.texture((w, h), 4, dtype="f4")
            dirs = ctx.texture((w, h), 3, dtype="f4")
            dirs.filter = (ctx.NEAREST, ctx.NEAREST)
            self._probe_targets[key] = [ctx.framebuffer([out]), out, dirs]
        fbo, out, dirs = self._probe_targets[key]
        d = np.nan_to_num(np.asarray(directions, dtype=np.float32), nan=0.0)
        dirs.write(np.ascontiguousarray(d).tobytes())  # row i -> texel row i (no flip)
        prog = self.r.programs.get(
            "core/fullscreen.vert", "envmap/env_probe.frag", {"ENV_KIND": KINDS[genv.kind]}
        )
        fbo.use()
        PassState((0, 0, w, h), depth_test=False).apply(ctx)
        units = self.r.units
        s = set_uniform
        s(prog, genv.sampler_name, units.bind(genv.texture, "env"))
        s(prog, "u_directions", units.bind(dirs, "env_directions"))
        s(prog, "u_env_rotation", np.eye(3))
        s(prog, "u_env_view", np.eye(3))
        s(prog, "u_env_intensity", 1.0)
        s(prog, "u_env_max_lod", genv.max_lod)
        s(prog, "u_lod", float(lod))
        self.r.fullscreen(prog)
        return np.frombuffer(out.read(), "f4").reshape(h, w, 4)[..., :3].copy()

    # --- capture ------------------------------------------------------------------------

    def capture(self, scene, at, size: int, exclude: int | None = None, progress=None,
                frame=None, faces=FACES, samples: int | None = None) -> EnvImage:  # fmt: skip
        """The lecture's capture: the scene's six 90-degree views from ``at`` (every
        technique the scene uses), as a linear cube. ``exclude``: an object index
        left out (a reflective object capturing its own surroundings). Each face
        is a view nested in ``frame`` (or a top-level one): no captures inside
        captures, so dynamic mirrors show matte in it, and the nested views use
        the capture's reduced features (see docs/scene-format.md). ``faces``: the
        faces to render (the others are zero); ``samples``: MSAA of each face
        (default: the scene's)."""
        from ...scene import Camera

        if frame is None:
            self.r.prepared(scene)  # a capture of its own: this scene's draws
        at = np.asarray(at, dtype=np.float64)
        near = min(scene.camera.near, 0.05)
        left_out = frozenset() if exclude is None else frozenset([exclude])
        samples = int(scene.render.samples if samples is None else samples)
        out = np.zeros((6, size, size, 3), np.float32)
        for k, f in enumerate(FACES):
            if f not in faces:
                continue
            fwd, up = CAPTURE_VIEWS[f]
            cam = Camera(
                position=tuple(at),
                target=tuple(at + np.asarray(fwd, float)),
                up=up,
                fov=90.0,
                near=near,
                far=scene.camera.far,
            )
            if frame is not None:
                img = frame.subview(cam, size, size, left_out, samples)
            else:
                img = self.r.render_frame(scene, cam, size, size, samples, depth=1,
                                          exclude=left_out)  # fmt: skip
            out[k] = srgb_to_linear(img[::-1] / 255.0)
            self.r.stats["env_capture_faces"] += 1
            if progress is not None:
                progress.update(1, f)
        self.r.stats["env_captures"] += 1
        return EnvImage("cube", out, False, "capture")

    def dynamic(self, key, frame, at, size: int, exclude: int, update: str = "every-frame",
                identity=None) -> GpuEnv:  # fmt: skip
        """The cube of a dynamic reflective object, brought up to date as ``update``
        says ("every-frame", "faces-per-frame:N", "once"). Faces are re-rendered
        only when what the capture sees may have changed: the scene's draws, its
        lights, environment, fog or background, the capture point or size (a
        camera-only move re-uses the cube). ``identity``: the reflective object's
        own revision; when it changes (another scene, or the object itself edited)
        all six faces are captured, whatever ``update`` says. Copies of a scene
        keep revisions, and lights, map and fog are compared by content (the
        viewer rebuilds them every frame): their captures are re-used. Captures
        render one sample per pixel."""
        scene = frame.scene
        seen = (
            self.r.table.revision,
            # by content, not revision: a scene rebuilt each frame with equal lights,
            # map and fog (the viewer's keys) re-uses its captures
            tuple(light.model_dump_json() for light in scene.lights),
            scene.environment.model_dump_json() if scene.environment is not None else None,
            scene.fog.model_dump_json() if scene.fog is not None else None,
            tuple(scene.render.background),
            scene.render.anisotropy,
            tuple(np.round(np.asarray(at, float), 9)),
            size,
            scene.camera.near,
            scene.camera.far,
        )
        st = self._dynamic_state.get(key)
        g = self._dynamic.get(key)
        if g is None or g.size != size or st is None or st["identity"] != identity:
            cube = self.capture(scene, at, size, exclude, frame=frame, samples=1)
            if g is not None:
                g.release()
            g = self._dynamic[key] = GpuEnv(self.r.ctx, cube)
            self._dynamic_state[key] = {"seen": seen, "stale": [], "next": 0, "identity": identity}
            return g
        if update == "once":
            return g
        if seen != st["seen"]:
            st["seen"] = seen
            st["stale"] = list(FACES)  # every face, taking turns from where the last left
        if not st["stale"]:
            return g
        n = 6 if update == "every-frame" else int(update.rsplit(":", 1)[1])
        order = [FACES[(st["next"] + j) % 6] for j in range(6)]
        todo = [f for f in order if f in st["stale"]][:n]
        cube = self.capture(scene, at, size, exclude, frame=frame, faces=todo, samples=1)
        for f in todo:
            k = FACES.index(f)
            g.texture.write(k, np.minimum(cube.data[k], 65504.0).astype("f2").tobytes())
            st["stale"].remove(f)
        st["next"] = (FACES.index(todo[-1]) + 1) % 6
        g.texture.build_mipmaps()
        return g
