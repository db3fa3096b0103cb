"""The renderer: owns the GL context and every GL resource, and runs the passes.

Scene data (``gloam.scene``) holds no GL; this module turns it into buffers,
textures and programs, caches them across frames, and releases them on
:meth:`Renderer.close`. The passes of one frame are, in order:

1. technique pre-passes (shadow buffers, environment captures: later issues),
2. the forward pass (``mesh.vert`` + ``forward.frag``) into an sRGB target,
   multisampled when ``samples > 1`` and resolved,
3. optional AOV pass (``aov.frag``) into float targets, one sample per pixel.

See ``docs/architecture.md``.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field

import numpy as np
from pydantic import ValidationError

from . import camera as cam
from .colors import srgb_to_linear
from .context import create_context, gl_info
from .envmap.gpu import ENV_UNIT, EnvTextures
from .errors import GloamError, SceneError, warn
from .fog import FogPasses
from .images import RenderedImage
from .meshes import MeshPart, fit_matrix, mesh_key, object_parts
from .scene import PRIMITIVES, Camera, Scene, SceneObject, world_matrices
from .shaderlib import ProgramCache
from .shadows.maps import ShadowMaps, caster_signature
from .shadows.planar import homogeneous_light
from .shadows.screen import ScreenState, ScreenVisibility
from .transforms import normal_matrix

GL_FRAMEBUFFER_SRGB = 0x8DB9
#: fog modes whose sky is exactly the fog colour (f = 0 at infinite distance)
FLAT_SKY = ("linear", "exp", "exp2")
#: texture units of the fog passes (0: diffuse map, 1-8: shadow buffers, 9: screen visibility)
FOG_UNITS = {"volume": 11, "dist": 12}
NORMAL_MAP_UNIT = 13
KIND_INDEX = {
    "cube": 0,
    "sphere": 1,
    "equirect": 2,
}  # ENV_KIND (envmap.glsl); unit 14  # the fog table: FogPasses.TABLE_UNIT (10)
GL_SRGB8_ALPHA8 = 0x8C43
AOV_NAMES = ("depth", "normal", "albedo", "position", "visibility")
SHADINGS = ("blinn-phong", "bare")


def _checked_camera(camera: Camera) -> Camera:
    """The camera validated again (``model_copy(update=...)`` skips validation)."""
    from .scene_file import format_validation_error

    try:
        return Camera.model_validate(camera.model_dump())
    except ValidationError as exc:
        raise SceneError(format_validation_error(exc, "camera")) from None


def _mesh_name(obj: SceneObject) -> str:
    return repr(obj.mesh) if isinstance(obj.mesh, str) else f"(a {type(obj.mesh).__name__})"


def _mat4(m: np.ndarray) -> bytes:
    return np.ascontiguousarray(m.T, dtype="f4").tobytes()  # GL is column-major


def _mat3(m: np.ndarray) -> bytes:
    return np.ascontiguousarray(m.T, dtype="f4").tobytes()


@dataclass
class _GpuPart:
    """One mesh part's buffers and its lazily built VAOs (one per program)."""

    part: MeshPart
    buffers: dict[str, object]
    ibo: object
    vaos: dict[int, object] = field(default_factory=dict)

    def vao(self, ctx, prog):
        vao = self.vaos.get(prog.glo)
        if vao is None:
            content = [
                (buf, fmt, name) for name, (buf, fmt) in self.buffers.items() if name in prog
            ]
            vao = self.vaos[prog.glo] = ctx.vertex_array(prog, content, self.ibo)
        return vao

    def release(self) -> None:
        for vao in self.vaos.values():
            vao.release()
        for buf, _fmt in self.buffers.values():
            buf.release()
        self.ibo.release()


@dataclass
class Draw:
    """One draw of one mesh part: the per-object state of the forward pass."""

    obj: SceneObject
    gpu: _GpuPart
    model: np.ndarray
    diffuse: tuple[float, float, float]  # linear
    ambient: tuple[float, float, float]  # linear
    specular: tuple[float, float, float]  # linear
    texture: object | None
    normal_texture: object | None = None  # linear RGB normal map
    normal_object_space: bool = False
    normal_green: float = 1.0  # +1 green up, -1 green down
    normal_scale: float = 1.0

    def defines(self) -> dict[str, object]:
        """The material's compile-time features (one program per combination)."""
        d: dict[str, object] = {}
        if self.texture is not None:
            d["HAS_DIFFUSE_MAP"] = True
        if self.gpu.part.colors is not None:
            d["HAS_VERTEX_COLOR"] = True
        if self.normal_texture is not None:
            d["HAS_NORMAL_MAP"] = True
            if self.normal_object_space:
                d["NORMAL_MAP_OBJECT"] = True
        return d


@dataclass
class _ShadowState:
    defines: dict[str, object]
    uniforms: dict[str, object]
    screen: ScreenState = field(default_factory=ScreenState)

    def uniforms_for(self, obj) -> dict[str, object]:
        """The per-draw shadow uniforms of ``obj``."""
        u: dict[str, object] = {"u_receive_shadows": bool(obj.receive_shadows)}
        if self.screen.channels:
            u["u_screen_vis_mask"] = self.screen.mask_for(obj)
        return u


@dataclass
class _Target:
    size: tuple[int, int]
    samples: int
    fbo: object  # where the pass draws
    resolve: object  # single-sample fbo read back (same as fbo when samples == 1)
    resources: list

    def release(self) -> None:
        for r in self.resources:
            r.release()


class Renderer:
    """Renders scenes; keeps its GL context and resources across frames.

    >>> with Renderer() as r:
    ...     image = r.render(scene)        # (H, W, 3) uint8, row 0 at the top
    """

    def __init__(self, backend: str | None = None) -> None:
        self.backend = backend
        self.ctx = create_context(backend)
        self.programs = ProgramCache(self.ctx)
        self._meshes: dict[tuple, list[_GpuPart]] = {}
        self._textures: dict[object, object] = {}
        self._targets: dict[tuple, _Target] = {}
        self._float_targets: dict[tuple, list] = {}  # AOV targets: [fbo, textures..., zbuf]
        #: counters a test or a benchmark can read (frames, draws, shadow_passes ...)
        self.stats: Counter = Counter()
        #: optional callable(done, total) for long CPU work (ray-traced shadows)
        self.progress = None
        self.max_texture_size = int(self.ctx.info["GL_MAX_TEXTURE_SIZE"])
        self.shadow_maps = ShadowMaps(self)
        self.screen_visibility = ScreenVisibility(self)
        self.fog = FogPasses(self)
        self._empty_vaos: dict[int, object] = {}
        self.env = EnvTextures(self)
        self._closed = False

    # --- lifetime ---------------------------------------------------------------

    def _activate(self) -> None:
        """Make this renderer's context current: several renderers (or a window)
        may live in one process, and GL calls go to whichever is current."""
        if self._closed:
            raise GloamError("this Renderer is closed")
        self.ctx.__enter__()

    def close(self) -> None:
        """Release every GL resource and the context. Safe to call twice."""
        if self._closed:
            return
        self.ctx.__enter__()
        self.shadow_maps.release()
        self.screen_visibility.release()
        self.fog.release()
        self.env.release()
        for vao in self._empty_vaos.values():
            vao.release()
        self._empty_vaos.clear()
        for parts in self._meshes.values():
            for gpu in parts:
                gpu.release()
        for tex in self._textures.values():
            tex.release()
        for target in self._targets.values():
            target.release()
        for resources in self._float_targets.values():
            for res in resources:
                res.release()
        self._float_targets.clear()
        self._meshes.clear()
        self._textures.clear()
        self._targets.clear()
        self.programs.release()
        self.ctx.release()
        self._closed = True

    def __enter__(self) -> Renderer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def info(self) -> dict[str, object]:
        return gl_info(self.ctx, self.backend)

    # --- resources --------------------------------------------------------------

    def _mesh(
        self, scene: Scene, index: int, obj: SceneObject, tangents: bool = False
    ) -> list[_GpuPart]:
        """The object's mesh parts on the GPU; ``tangents``: a copy with tangents
        (from the file, else generated; see gloam.normalmap) for normal maps."""
        if tangents:
            base = self._mesh(scene, index, obj)
            key = ("tangents", id(base[0]))
            parts = self._meshes.get(key)
            if parts is None:
                from .normalmap import with_tangents

                parts = self._meshes[key] = [self._upload(with_tangents(g.part)) for g in base]
            return parts
        key = mesh_key(scene, obj)
        parts = self._meshes.get(key)
        if parts is None:
            parts = self._meshes[key] = [self._upload(p) for p in object_parts(scene, index, obj)]
        return parts

    def _upload(self, part: MeshPart) -> _GpuPart:
        ctx = self.ctx
        uvs = part.uvs if part.uvs is not None else np.zeros((len(part.positions), 2), "f4")
        buffers = {
            "in_position": (ctx.buffer(part.positions.astype("f4").tobytes()), "3f"),
            "in_normal": (ctx.buffer(part.normals.astype("f4").tobytes()), "3f"),
            "in_uv": (ctx.buffer(uvs.astype("f4").tobytes()), "2f"),
        }
        if part.colors is not None:
            buffers["in_color"] = (ctx.buffer(part.colors.astype("f4").tobytes()), "4f")
        if part.tangents is not None:
            buffers["in_tangent"] = (ctx.buffer(part.tangents.astype("f4").tobytes()), "4f")
        ibo = ctx.buffer(part.indices.astype("u4").tobytes())
        return _GpuPart(part, buffers, ibo)

    def _texture(
        self, key, image: np.ndarray | None = None, path=None, srgb: bool = True, where=""
    ):
        """A mipmapped texture from an image array or file (row 0 = top): sRGB for
        colour, linear (``srgb=False``) for data such as normal maps. ``where``
        names the scene file and key in errors."""
        tex = self._textures.get(key)
        if tex is not None:
            return tex
        if image is None:
            from .images import read_image_rgba8

            image = read_image_rgba8(path, where)
        rgba = np.ascontiguousarray(image[::-1])  # GL's t = 0 is the bottom row
        h, w = rgba.shape[:2]
        fmt = {"internal_format": GL_SRGB8_ALPHA8} if srgb else {}
        tex = self.ctx.texture((w, h), 4, rgba.tobytes(), **fmt)
        tex.build_mipmaps()
        tex.repeat_x = tex.repeat_y = True
        self._textures[key] = tex
        return tex

    def _target(self, width: int, height: int, samples: int) -> _Target:
        key = (width, height, samples)
        target = self._targets.get(key)
        if target is not None:
            return target
        ctx = self.ctx
        size = (width, height)
        color = ctx.texture(size, 4, internal_format=GL_SRGB8_ALPHA8)
        resolve = ctx.framebuffer([color])
        resources = [color, resolve]
        if samples > 1:
            ms_color = ctx.texture(size, 4, samples=samples, internal_format=GL_SRGB8_ALPHA8)
            ms_depth = ctx.depth_renderbuffer(size, samples=samples)
            fbo = ctx.framebuffer([ms_color], ms_depth)
            resources += [ms_color, ms_depth, fbo]
        else:
            depth = ctx.depth_renderbuffer(size)
            resolve.release()
            resources.remove(resolve)
            fbo = resolve = ctx.framebuffer([color], depth)
            resources += [depth, fbo]
        target = self._targets[key] = _Target(size, samples, fbo, resolve, resources)
        return target

    # --- scene -> draws -----------------------------------------------------------

    def draws(self, scene: Scene) -> list[Draw]:
        """The draw list of a scene: one entry per visible mesh part."""
        out: list[Draw] = []
        worlds = world_matrices(scene)
        for i, obj in enumerate(scene.objects):
            if not obj.visible:
                continue
            parts = self._mesh(scene, i, obj)
            mat = obj.material
            wants = mat.normal_map is not None or mat.height_map is not None
            if mat.normal_space == "tangent" and (
                wants or any(g.part.normal_texture is not None for g in parts)
            ):
                parts = self._mesh(scene, i, obj, tangents=True)
            model = worlds[i]
            if obj.fit is not None:
                model = model @ fit_matrix([g.part for g in parts], obj.fit)
            for gpu in parts:
                out.append(self._draw(scene, i, obj, gpu, model))
        return out

    def _draw(self, scene: Scene, i: int, obj: SceneObject, gpu: _GpuPart, model) -> Draw:
        mat, part = obj.material, gpu.part
        explicit = mat.model_fields_set
        texture = None
        if mat.texture is not None:
            texture = self._texture(
                ("file", str(scene.resolve(mat.texture))),
                path=scene.resolve(mat.texture),
                where=f"{scene.source}: objects[{i}].material.texture",
            )
        elif part.texture is not None and "texture" not in explicit:
            texture = self._texture(("part", id(part)), image=part.texture)
        if texture is not None and part.uvs is None:
            raise SceneError(
                f"{scene.source}: objects[{i}].material.texture: mesh {_mesh_name(obj)} has no UVs"
            )
        if "diffuse" in explicit or part.diffuse_linear is None:
            diffuse = (
                (1.0, 1.0, 1.0)
                if (texture is not None or part.colors is not None) and "diffuse" not in explicit
                else tuple(srgb_to_linear(mat.diffuse))
            )
        else:
            diffuse = part.diffuse_linear
        ambient = tuple(srgb_to_linear(mat.ambient)) if mat.ambient is not None else diffuse
        normal_tex = self._normal_texture(scene, i, obj, part)
        aniso = min(float(scene.render.anisotropy), float(self.ctx.max_anisotropy))
        for tex in (texture, normal_tex):
            if tex is not None and tex.anisotropy != aniso:
                tex.anisotropy = aniso
        if normal_tex is not None and part.uvs is None:
            key = "normal_map" if mat.normal_map is not None else "height_map"
            raise SceneError(
                f"{scene.source}: objects[{i}].material.{key}: mesh {_mesh_name(obj)} has no UVs"
            )
        return Draw(
            obj,
            gpu,
            model,
            tuple(map(float, diffuse)),
            tuple(map(float, ambient)),
            tuple(map(float, srgb_to_linear(mat.specular))),
            texture,
            normal_tex,
            mat.normal_space == "object",
            1.0 if mat.normal_green == "+y" else -1.0,
            float(mat.normal_scale),
        )

    def _normal_texture(self, scene: Scene, i: int, obj: SceneObject, part: MeshPart):
        """The material's normal map: its file, one derived from its height map, or
        the mesh file's own (glTF normalTexture); a linear texture."""
        mat = obj.material
        if mat.normal_map is not None:
            path = scene.resolve(mat.normal_map)
            where = f"{scene.source}: objects[{i}].material.normal_map"
            return self._texture(("normal", str(path)), path=path, srgb=False, where=where)
        if mat.height_map is not None:
            from .normalmap import encode_normals, height_to_normal, read_height

            path = scene.resolve(mat.height_map)
            key = ("height", str(path), float(mat.height_scale))
            if key not in self._textures:
                where = f"{scene.source}: objects[{i}].material.height_map"
                n = height_to_normal(read_height(path, where), mat.height_scale, wrap=True)
                rgb = encode_normals(n)
                rgba = np.concatenate([rgb, np.full(rgb.shape[:2] + (1,), 255, np.uint8)], 2)
                return self._texture(key, image=rgba, srgb=False)
            return self._textures[key]
        if part.normal_texture is not None and mat.normal_space == "tangent":
            img = part.normal_texture
            rgba = np.concatenate([img, np.full(img.shape[:2] + (1,), 255, np.uint8)], 2)
            return self._texture(("part-normal", id(part)), image=rgba, srgb=False)
        return None

    # --- uniforms -------------------------------------------------------------------

    @staticmethod
    def set_uniform(prog, name: str, value) -> None:
        """Set a uniform if the program has it: bytes are written as they are, a
        numpy 4x4 / 3x3 array is a matrix for column vectors (transposed for GL)."""
        u = prog.get(name, None)
        if u is None:
            return
        if isinstance(value, np.ndarray):
            value = np.ascontiguousarray(value.T, dtype="f4").tobytes()
        if isinstance(value, bytes):
            # a compiler may trim an array's unused trailing elements: write what is active
            u.write(value[: u.array_length * 4 * u.dimension])
        else:
            u.value = value

    _set = set_uniform

    def _frame_uniforms(self, prog, frame: dict[str, object], seen: set[int]) -> None:
        """Set a pass's per-frame uniforms once per program (``seen``: programs done)."""
        if prog.glo in seen:
            return
        seen.add(prog.glo)
        for name, value in frame.items():
            self._set(prog, name, value)

    def _light_uniforms(self, scene: Scene) -> tuple[dict[str, object], int]:
        ambient = np.zeros(3)
        pos, color, atten, spot, inner = [], [], [], [], []
        for light in scene.lights:
            rgb = srgb_to_linear(light.color) * light.intensity
            if light.type == "ambient":
                ambient += rgb
                continue
            pos.append(tuple(map(float, homogeneous_light(light))))  # w = 0: a direction
            atten.append(
                (1.0, 0.0, 0.0) if light.type == "directional" else tuple(light.attenuation)
            )
            if light.type == "spot":
                spot.append((*light.axis(), math.cos(math.radians(light.outer))))
                inner.append(math.cos(math.radians(light.inner)))
            else:
                spot.append((0.0, 0.0, 0.0, -2.0))
                inner.append(-1.0)
            color.append(tuple(rgb))
        u: dict[str, object] = {"u_ambient": tuple(ambient)}
        n = len(pos)
        if n:
            u["u_light_position"] = np.array(pos, "f4").tobytes()
            u["u_light_color"] = np.array(color, "f4").tobytes()
            u["u_light_atten"] = np.array(atten, "f4").tobytes()
            u["u_light_spot"] = np.array(spot, "f4").tobytes()
            u["u_light_spot_inner"] = np.array(inner, "f4").tobytes()
        return u, n

    # --- frame ------------------------------------------------------------------------

    def _settings(self, scene, width, height, samples) -> tuple[int, int, int]:
        w = int(scene.render.width if width is None else width)
        h = int(scene.render.height if height is None else height)
        s = int(scene.render.samples if samples is None else samples)
        src = scene.source
        if w < 1 or h < 1 or s < 1:
            raise GloamError(f"{src}: image size {w}x{h} with {s} samples: each must be at least 1")
        limit = self.max_texture_size
        if w > limit or h > limit:
            raise GloamError(f"{src}: image size {w}x{h} exceeds this GL's maximum of {limit}")
        allowed = self.allowed_samples()
        if s not in allowed:
            what = "exceeds this GL's maximum" if s > allowed[-1] else "is not a power of two"
            raise GloamError(
                f"{src}: render.samples: {s} {what} (allowed here: {', '.join(map(str, allowed))})"
            )
        return w, h, s

    @staticmethod
    def _warn_about(scene: Scene, camera: Camera, draws: list[Draw]) -> None:
        """Likely mistakes that still render: warned once each (GloamWarning)."""
        if not draws:
            warn(f"{scene.source}: the scene has no visible objects: only the background renders")
        mirrors = any(d.obj.material.reflect > 0 or d.obj.material.refract > 0 for d in draws)
        if not scene.lights and draws and not mirrors:
            warn(f"{scene.source}: the scene has no lights: every object renders black")
        eye = np.asarray(camera.position, np.float64)
        index = {id(o): i for i, o in enumerate(scene.objects)}
        for d in draws:
            if isinstance(d.obj.mesh, str) and d.obj.mesh in PRIMITIVES:
                continue  # imported models only: a room built of primitives is on purpose
            lo, hi = d.gpu.part.bounds()
            corners = np.array(
                [
                    [x, y, z, 1.0]
                    for x in (lo[0], hi[0])
                    for y in (lo[1], hi[1])
                    for z in (lo[2], hi[2])
                ]
            )
            world = (corners @ d.model.T)[:, :3]
            if np.all(eye > world.min(axis=0)) and np.all(eye < world.max(axis=0)):
                i = index[id(d.obj)]
                size = float((world.max(axis=0) - world.min(axis=0)).max())
                warn(
                    f"{scene.source}: objects[{i}]: the camera is inside this mesh's bounding "
                    f"box ({size:.3g} units across); is its scale right? (fit = SIZE scales "
                    "it to SIZE and stands it on the ground)"
                )

    def allowed_samples(self) -> list[int]:
        """The MSAA sample counts this GL supports: powers of two up to GL_MAX_SAMPLES."""
        out, n = [1], 2
        while n <= int(self.ctx.max_samples):
            out.append(n)
            n *= 2
        return out

    def render(
        self,
        scene: Scene,
        camera: Camera | None = None,
        *,
        width: int | None = None,
        height: int | None = None,
        samples: int | None = None,
        shading: str = "blinn-phong",
    ) -> np.ndarray:
        """Render a frame: (H, W, 3) uint8 sRGB, row 0 at the top (a numpy array that
        Jupyter displays inline).

        ``camera`` overrides the scene's camera; ``shading="bare"`` draws the same
        geometry in flat colour (the benchmark's fill-rate floor)."""
        if shading not in SHADINGS:
            raise GloamError(f"shading: expected one of {', '.join(SHADINGS)}, got {shading!r}")
        self._activate()
        w, h, s = self._settings(scene, width, height, samples)
        camera = _checked_camera(camera or scene.camera)
        draws = self.draws(scene)
        self._warn_about(scene, camera, draws)
        ctx = self.ctx
        view = cam.view_matrix(camera)
        proj = cam.projection_matrix(camera, w / h)
        envs = self._env_state(scene, draws, view) if shading != "bare" else {}
        shadow = self._shadow_state(scene, draws, camera, w, h, view, proj)
        lights, n_lights = self._light_uniforms(scene)
        frame = {
            "u_view": _mat4(view),
            "u_proj": _mat4(proj),
            "u_eye": tuple(map(float, camera.position)),
            "u_ortho": camera.type == "orthographic",
            "u_view_dir": tuple(map(float, cam.forward(camera))),
            **lights,
            **shadow.uniforms,
        }
        fog = scene.fog if shading != "bare" else None
        fog_defines: dict[str, object] = {}
        frame.update(self._view_ray_uniforms(camera, view, proj))
        if fog is not None:
            fog_defines, fog_uniforms = self.fog.state(scene)
            frame.update(fog_uniforms)
            if fog.mode == "volumetric":
                frame.update(self._volumetric(scene, draws, camera, w, h, frame, shadow, n_lights))
        target = self._target(w, h, s)

        target.fbo.use()
        ctx.viewport = (0, 0, w, h)
        ctx.enable_only(ctx.DEPTH_TEST)
        ctx.enable_direct(GL_FRAMEBUFFER_SRGB)
        bg = srgb_to_linear(scene.render.background)
        sky_fogged = fog is not None and fog.background
        flat_fog_sky = sky_fogged and fog.mode in FLAT_SKY
        clear = srgb_to_linear(fog.color) if flat_fog_sky else bg
        target.fbo.clear(float(clear[0]), float(clear[1]), float(clear[2]), 1.0, depth=1.0)
        skybox = envs.get("sky") if not flat_fog_sky else None

        seen: set[int] = set()
        for d in draws:
            if shading == "bare":
                prog = self.programs.get("mesh.vert", "bare.frag")
            else:
                defines: dict[str, object] = {
                    "NUM_LIGHTS": n_lights,
                    **shadow.defines,
                    **fog_defines,
                    **d.defines(),
                }
                env = envs.get(id(d))
                if env is not None:
                    defines.update(env[0])
                prog = self.programs.get("mesh.vert", "forward.frag", defines)
            self._frame_uniforms(prog, frame, seen)
            if shading != "bare" and envs.get(id(d)) is not None:
                self._bind_env(prog, *envs[id(d)][1:])
            for name, value in shadow.uniforms_for(d.obj).items():
                self._set(prog, name, value)
            if fog is not None:
                self._set(prog, "u_fog_enabled", bool(d.obj.fog))
            self._draw_object(prog, d)
        if skybox is not None or (sky_fogged and not flat_fog_sky):
            self._background(fog_defines if sky_fogged else {}, frame, bg, skybox)
        if target.resolve is not target.fbo:
            ctx.copy_framebuffer(target.resolve, target.fbo)
        data = target.resolve.read(components=3, alignment=1)
        ctx.disable_direct(GL_FRAMEBUFFER_SRGB)
        self.stats["frames"] += 1
        image = np.frombuffer(data, np.uint8).reshape(h, w, 3)
        # GL rows are bottom-up: flip once, here; shown inline by Jupyter
        return RenderedImage.of(image[::-1])

    # --- fog ----------------------------------------------------------------------

    @staticmethod
    def _view_ray_uniforms(camera, view, proj) -> dict[str, object]:
        return {
            "u_inv_view_proj": _mat4(np.linalg.inv(proj @ view)),
            "u_near": float(camera.near),
        }

    def _fullscreen(self, prog) -> None:
        vao = self._empty_vaos.get(prog.glo)
        if vao is None:
            vao = self._empty_vaos[prog.glo] = self.ctx.vertex_array(prog, [])
        vao.render(vertices=3)

    def _background(self, fog_defines, frame, bg, skybox=None) -> None:
        """The sky (the environment map as a skybox, or the background colour) seen
        through the fog: drawn after the geometry at the far plane with a <= depth
        test, so only pixels no surface covers shade it."""
        defines = {**fog_defines, "VIEW_RAY": True}
        if skybox is not None:
            defines.update(skybox[0], USE_ENVMAP=True)
        prog = self.programs.get("fullscreen.vert", "background.frag", defines)
        for name, value in frame.items():
            self._set(prog, name, value)
        if skybox is not None:
            self._bind_env(prog, *skybox[1:])
        self._set(prog, "u_fog_enabled", True)
        self._set(prog, "u_background", tuple(map(float, bg)))
        ctx = self.ctx
        ctx.disable(ctx.CULL_FACE)
        ctx.depth_func = "<="
        ctx.depth_mask = False
        self._fullscreen(prog)
        ctx.depth_mask = True
        ctx.depth_func = "<"

    # --- environment mapping ------------------------------------------------------------

    def _env_state(self, scene, draws, view) -> dict:
        """Per reflective draw (by id) and for the sky: (defines, GpuEnv, uniforms).
        Dynamic objects are re-captured here, before anything else of the frame."""
        out: dict = {}
        genv = self.env.scene_env(scene)
        if genv is not None:
            u = self.env.uniforms(scene, view, genv)
            entry = ({"ENV_KIND": KIND_INDEX[genv.kind]}, genv, u)
            if scene.environment.background:
                out["sky"] = entry
        index = {id(o): i for i, o in enumerate(scene.objects)}
        for d in draws:
            m = d.obj.material
            if m.reflect <= 0 and m.refract <= 0:
                continue
            c_obj, r_obj = d.gpu.part.bounding_sphere
            centre = d.model[:3, :3] @ c_obj + d.model[:3, 3]
            radius = r_obj * float(np.linalg.norm(d.model[:3, :3], ord=2))  # largest scale
            if m.env == "dynamic":
                i = index[id(d.obj)]
                key = (i, id(d.gpu))
                size = scene.environment.dynamic_size if scene.environment else 256
                g = self.env.dynamic(key, scene, centre, size, exclude=i)
                u = {
                    "u_env_rotation": np.eye(3),
                    "u_env_view": np.ascontiguousarray(view[:3, :3]),
                    "u_env_intensity": 1.0,
                    "u_env_max_lod": g.max_lod,
                }
                base = ({"ENV_KIND": 0}, g, u)
            else:
                base = ({"ENV_KIND": KIND_INDEX[genv.kind]}, genv, u)
            flags = (1 if m.fresnel else 0) | (
                {"mix": 0, "multiply": 1, "add": 2}[m.env_blend] << 1
            )
            if m.refraction == "solid":
                flags |= 8
            mat_u = {
                **base[2],
                "u_env_solid": (*map(float, centre), radius),
                "u_env_material": (
                    float(m.reflect),
                    float(m.refract),
                    float(m.ior),
                    float(m.roughness),
                ),
                "u_env_flags": flags,
            }
            out[id(d)] = ({**base[0], "ENV_MATERIAL": True}, base[1], mat_u)
        return out

    def _bind_env(self, prog, genv, uniforms) -> None:
        genv.use(ENV_UNIT)
        self._set(prog, "u_env_cube" if genv.kind == "cube" else "u_env_2d", ENV_UNIT)
        for name, value in uniforms.items():
            self._set(prog, name, value)

    def _volumetric(self, scene, draws, camera, w, h, frame, shadow, n_lights) -> dict:
        """Volumetric fog: march length per low-resolution pixel, then the march
        (volumetric.frag); returns the uniforms the lit pass composites it with."""
        fog = scene.fog
        ctx = self.ctx
        # at least 160 pixels across (a small image marched at a quarter would be blocky)
        res = max(float(fog.resolution), min(1.0, 160.0 / w))
        lw, lh = max(1, round(w * res)), max(1, round(h * res))
        far = float(fog.max_distance or camera.far)
        # 1. distance to the surface along each ray (the sky: far)
        fbo, dist_tex = self._float_target(lw, lh, 1)
        fbo.use()
        ctx.viewport = (0, 0, lw, lh)
        ctx.enable_only(ctx.DEPTH_TEST)
        fbo.clear(far, 0.0, 0.0, 0.0, depth=1.0)
        prog = self.programs.get("mesh.vert", "distance.frag")
        for name in ("u_view", "u_proj", "u_eye", "u_ortho"):
            self._set(prog, name, frame[name])
        for d in draws:
            self._draw_object(prog, d)
        # 2. the march, through the shadow buffers
        vfbo, vol = self.fog.volume_target(lw, lh)
        vfbo.use()
        ctx.viewport = (0, 0, lw, lh)
        ctx.enable_only(0)
        defines = {k: v for k, v in shadow.defines.items() if k != "USE_SCREEN_VISIBILITY"}
        prog = self.programs.get(
            "fullscreen.vert",
            "volumetric.frag",
            {"NUM_LIGHTS": n_lights, "VIEW_RAY": True, **defines},
        )
        for name, value in frame.items():
            self._set(prog, name, value)
        dist_tex.filter = (ctx.NEAREST, ctx.NEAREST)
        dist_tex.repeat_x = dist_tex.repeat_y = False
        dist_tex.use(FOG_UNITS["dist"])
        self._set(prog, "u_vol_dist", FOG_UNITS["dist"])
        self._set(
            prog,
            "u_vol_params",
            (float(fog.density), float(fog.albedo), float(fog.anisotropy), float(fog.steps)),
        )
        rng = np.random.default_rng(fog.seed)
        self._set(prog, "u_vol_seed", tuple(map(float, rng.uniform(0, 1024, 2))))
        self._fullscreen(prog)
        # 3. a depth-aware 3 x 3 blur of the jittered march, into a second target
        bfbo, blurred = self.fog.volume_target(lw, lh, 1)
        bfbo.use()
        prog = self.programs.get("fullscreen.vert", "volumetric_blur.frag")
        vol.use(FOG_UNITS["volume"])
        self._set(prog, "u_vol_raw", FOG_UNITS["volume"])
        self._set(prog, "u_vol_dist", FOG_UNITS["dist"])
        self._fullscreen(prog)
        self.stats["volumetric_passes"] += 1
        blurred.use(FOG_UNITS["volume"])
        return {
            "u_vol": FOG_UNITS["volume"],
            "u_vol_dist": FOG_UNITS["dist"],
            "u_vol_scale": (lw / w, lh / h),
            "u_vol_max": far,
        }

    def _shadow_state(self, scene, draws, camera, w, h, view, proj) -> _ShadowState:
        """Shadow buffers and screen visibility brought up to date, and the defines
        and uniforms that use them.

        Slot codes per non-ambient light (shadows.glsl): >= 0 shadow-buffer slot,
        <= -2 screen-visibility channel -code - 2 (planar, raytraced), -1 none."""
        signature = caster_signature([d for d in draws if d.obj.cast_shadows])
        slots = self.shadow_maps.update(scene, draws, signature)
        screen = self.screen_visibility.update(scene, draws, camera, w, h, view, proj, signature)
        if not slots and not screen.channels:
            return _ShadowState({}, {})
        code = {i: k for k, (i, _m) in enumerate(slots)}
        code.update({c.light_index: -2 - c.channel for c in screen.channels})
        codes = [code.get(i, -1) for i, light in enumerate(scene.lights) if light.type != "ambient"]
        uniforms: dict[str, object] = {"u_light_shadow_slot": np.array(codes, "i4").tobytes()}
        defines: dict[str, object] = {}
        if slots:
            uniforms.update(self.shadow_maps.uniforms(slots))
            defines.update(self.shadow_maps.defines(slots))
        if screen.channels:
            unit = 1 + 2 * len(slots)
            self.screen_visibility.texture.use(unit)
            uniforms["u_screen_vis"] = unit
            defines["USE_SCREEN_VISIBILITY"] = True
        return _ShadowState(defines, uniforms, screen)

    def _draw_object(self, prog, d: Draw) -> None:
        mat = d.obj.material
        self._set(prog, "u_model", _mat4(d.model))
        self._set(prog, "u_normal_matrix", _mat3(normal_matrix(d.model)))
        self._set(prog, "u_diffuse", d.diffuse)
        self._set(prog, "u_ambient_reflectance", d.ambient)
        self._set(prog, "u_specular", d.specular)
        self._set(prog, "u_shininess", float(mat.shininess))
        self._set(prog, "u_double_sided", bool(mat.double_sided))
        if d.texture is not None and "u_diffuse_map" in prog:
            d.texture.use(0)
            self._set(prog, "u_diffuse_map", 0)
        if d.normal_texture is not None and "u_normal_map" in prog:
            d.normal_texture.use(NORMAL_MAP_UNIT)
            self._set(prog, "u_normal_map", NORMAL_MAP_UNIT)
            self._set(prog, "u_normal_scale", d.normal_scale)
            self._set(prog, "u_normal_green", d.normal_green)
            self._set(prog, "u_handedness", -1.0 if np.linalg.det(d.model[:3, :3]) < 0 else 1.0)
        # single-sided materials cull back faces; a mirrored transform flips the
        # winding, so the front face follows it (gl_FrontFacing stays right too)
        self.ctx.front_face = "cw" if np.linalg.det(d.model[:3, :3]) < 0 else "ccw"
        if mat.double_sided:
            self.ctx.disable(self.ctx.CULL_FACE)
        else:
            self.ctx.enable(self.ctx.CULL_FACE)
        d.gpu.vao(self.ctx, prog).render()
        self.stats["draws"] += 1
        self.ctx.front_face = "ccw"

    def render_aovs(
        self,
        scene: Scene,
        names=AOV_NAMES,
        camera: Camera | None = None,
        *,
        width: int | None = None,
        height: int | None = None,
    ) -> dict[str, np.ndarray]:
        """Float buffers, one sample per pixel centre, row 0 at the top:
        ``depth`` (H, W) linear view depth (-z_eye; inf where no surface),
        ``normal`` (H, W, 3) unit world normal, ``albedo`` (H, W, 3) linear,
        ``position`` (H, W, 3) world position (nan where no surface),
        ``visibility`` -> one ``visibilityN`` (H, W) array in [0, 1] per non-ambient
        light N (its index in ``scene.lights``), 1 where no surface is."""
        if isinstance(names, str):
            names = [names]
        unknown = [n for n in names if n not in AOV_NAMES]
        if unknown:
            raise GloamError(f"unknown AOV {unknown[0]!r} (expected: {', '.join(AOV_NAMES)})")
        self._activate()
        w, h, _ = self._settings(scene, width, height, 1)
        camera = camera or scene.camera
        ctx = self.ctx
        fbo, depth_tex, *others = self._float_target(w, h, 4)
        fbo.use()
        ctx.viewport = (0, 0, w, h)
        ctx.enable_only(ctx.DEPTH_TEST)
        ctx.disable_direct(GL_FRAMEBUFFER_SRGB)
        fbo.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
        frame = {
            "u_view": _mat4(cam.view_matrix(camera)),
            "u_proj": _mat4(cam.projection_matrix(camera, w / h)),
        }
        seen: set[int] = set()
        for d in self.draws(scene):
            prog = self.programs.get("mesh.vert", "aov.frag", d.defines())
            self._frame_uniforms(prog, frame, seen)
            self._draw_object(prog, d)
        bufs = [np.frombuffer(depth_tex.read(), "f4").reshape(h, w)[::-1]]
        bufs += [np.frombuffer(t.read(), "f4").reshape(h, w, 4)[::-1] for t in others]
        covered = bufs[1][..., 3] > 0.5
        out: dict[str, np.ndarray] = {}
        if "depth" in names:
            out["depth"] = np.where(covered, bufs[0], np.inf).astype("f4")
        for name, buf in zip(("normal", "albedo", "position"), bufs[1:], strict=True):
            if name in names:
                arr = np.array(buf[..., :3])
                arr[~covered] = np.nan if name == "position" else 0.0
                out[name] = arr
        if "visibility" in names:
            out.update(self._render_visibility(scene, camera, w, h, covered))
        self.stats["aov_frames"] += 1
        return out

    def _render_visibility(self, scene, camera, w, h, covered) -> dict[str, np.ndarray]:
        ctx = self.ctx
        draws = self.draws(scene)
        view = cam.view_matrix(camera)
        proj = cam.projection_matrix(camera, w / h)
        shadow = self._shadow_state(scene, draws, camera, w, h, view, proj)
        lights, n_lights = self._light_uniforms(scene)
        fbo, tex = self._float_target(w, h, 1)
        frame = {
            "u_view": _mat4(view),
            "u_proj": _mat4(proj),
            **lights,
            **shadow.uniforms,
        }
        out: dict[str, np.ndarray] = {}
        lit = [i for i, light in enumerate(scene.lights) if light.type != "ambient"]
        for k, index in enumerate(lit):
            fbo.use()
            ctx.viewport = (0, 0, w, h)
            ctx.enable_only(ctx.DEPTH_TEST)
            fbo.clear(1.0, 0.0, 0.0, 0.0, depth=1.0)
            seen: set[int] = set()
            for d in draws:
                defines = {"NUM_LIGHTS": n_lights, "VISIBILITY_OUTPUT": True, **shadow.defines}
                prog = self.programs.get("mesh.vert", "forward.frag", defines)
                self._frame_uniforms(prog, frame, seen)
                self._set(prog, "u_visibility_light", k)
                for name, value in shadow.uniforms_for(d.obj).items():
                    self._set(prog, name, value)
                self._draw_object(prog, d)
            vis = np.frombuffer(tex.read(), "f4").reshape(h, w)[::-1]
            out[f"visibility{index}"] = np.where(covered, vis, 1.0).astype("f4")
        return out

    def _float_target(self, w: int, h: int, layers: int) -> list:
        """A cached float framebuffer: [fbo, R32F texture, (layers - 1) RGBA32F textures].

        Cached rather than released after use: moderngl restores the previous
        framebuffer binding when it creates one, and a deleted one is an error."""
        key = (w, h, layers)
        target = self._float_targets.get(key)
        if target is None:
            ctx = self.ctx
            texs = [ctx.texture((w, h), 1, dtype="f4")]
            texs += [ctx.texture((w, h), 4, dtype="f4") for _ in range(layers - 1)]
            zbuf = ctx.depth_renderbuffer((w, h))
            target = self._float_targets[key] = [ctx.framebuffer(texs, zbuf), *texs, zbuf]
        return target[:-1]
