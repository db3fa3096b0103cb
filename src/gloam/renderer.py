"""The renderer: owns the GL context and every GL resource, and runs the passes.

It knows passes, not techniques. A frame (:class:`gloam.core.frame.Frame`) is:

1. the scene's prepared draws brought up to date (:mod:`gloam.core.table`);
2. every active feature's pre-passes, in feature order (``Feature.prepare``:
   environment captures, shadow buffers, screen visibility, the fog march);
3. the camera pass (``core/mesh.vert`` + ``core/forward.frag``, whose plug points
   the features fill) into an sRGB target, multisampled when ``samples > 1``;
4. the sky pass (``core/background.frag``), when a feature plugs into it;
5. the resolve and the readback (rows flipped once, here: row 0 at the top).

AOVs (:meth:`Renderer.render_aovs`) are the same draws through ``core/aov.frag``
into float targets. Techniques are :class:`gloam.core.feature.Feature`\\s,
loaded by name (:mod:`gloam.features`); see ``docs/architecture.md``.
"""

from __future__ import annotations

import os
import threading
import weakref
from collections import Counter, OrderedDict
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from pydantic import ValidationError

from .colors import srgb_to_linear
from .context import (
    NOT_CURRENT,
    current_context_function,
    default_backend,
    gl_info,
    open_context,
)
from .core.frame import Frame, set_uniform
from .core.state import PassState
from .core.table import DrawTable, GpuMesh
from .core.units import PASS_UNITS, TextureUnits
from .errors import GloamError, SceneError, warn
from .features import default_feature_classes
from .images import RenderedImage
from .meshes import MeshPart, mesh_key, object_parts
from .scene import (
    PRIMITIVES,
    SCENE_CHECK_FIELDS,
    Camera,
    Scene,
    changed_fields_since,
    object_generation,
)
from .shaderlib import ProgramCache

GL_SRGB8_ALPHA8 = 0x8C43
AOV_NAMES = ("depth", "normal", "albedo", "position", "visibility", "id")
SHADINGS = ("blinn-phong", "bare")
FORWARD = "core/forward.frag"
#: render targets kept (the least recently used size goes first)
MAX_TARGETS = 8
#: FXAA (render.aa = "fxaa"): relative edge threshold, absolute minimum (perceptual
#: luma), sub-pixel amount: Lottes' "high quality" preset
FXAA_SETTINGS = (0.125, 0.0312, 0.75)
#: textures kept in the cache beyond those the current scene's draws use
MAX_TEXTURES = 64
#: the most framebuffer memory one frame may ask for (colour, depth and MSAA
#: buffers; AOV buffers are 4-byte floats): a larger request is refused before
#: any work with a one-line error. GLOAM_MAX_TARGET_MB overrides it.
MAX_TARGET_BYTES = 4 << 30


def max_target_bytes() -> int:
    raw = os.environ.get("GLOAM_MAX_TARGET_MB", "").strip()
    try:
        return int(float(raw) * (1 << 20)) if raw else MAX_TARGET_BYTES
    except ValueError:
        raise GloamError(
            f"GLOAM_MAX_TARGET_MB: expected a number of megabytes, got {raw!r}"
        ) from None


def _size(n: int) -> str:
    return f"{n / (1 << 30):.1f} GiB" if n >= 1 << 30 else f"{n / (1 << 20):.2f} MiB"


def target_bytes(w: int, h: int, samples: int, aovs: bool = False) -> int:
    """The framebuffer memory of one frame: sRGBA8 + 32-bit depth per sample and
    the resolved colour; for AOVs one R32F and three RGBA32F layers and depth."""
    if aovs:
        return w * h * (4 + 3 * 16 + 4)
    return w * h * (8 * samples + (4 if samples > 1 else 0))


def _checked_camera(camera: Camera) -> Camera:
    """The camera validated again (``model_copy(update=...)`` skips validation)."""
    from .validation import format_validation_error

    try:
        return Camera.model_validate(camera.model_dump())
    except ValidationError as exc:
        raise SceneError(format_validation_error(exc, "camera", Camera)) from None


@dataclass
class _Target:
    fbo: object  # where the pass draws
    resolve: object  # single-sample fbo read back (same as fbo when samples == 1)
    resources: list
    color: object = None  # the single-sample sRGB colour texture (resolve's attachment)

    def release(self) -> None:
        for r in self.resources:
            r.release()


class MeshCache:
    """Mesh parts on the GPU, by mesh identity (primitive and sizes, resolved
    file, trimesh content) and by variant (e.g. with tangents)."""

    def __init__(self, ctx) -> None:
        self.ctx = ctx
        self._parts: dict[tuple, list[GpuMesh]] = {}
        self._variants: dict[tuple, GpuMesh] = {}
        self.pools: dict[tuple, object] = {}  # vertex layout -> MeshPool

    def _upload(self, part: MeshPart) -> GpuMesh:
        return GpuMesh.upload(self.pools, self.ctx, part)

    def parts(self, scene, index: int, obj) -> list[GpuMesh]:
        key = mesh_key(scene, obj)
        parts = self._parts.get(key)
        if parts is None:
            parts = self._parts[key] = [self._upload(p) for p in object_parts(scene, index, obj)]
        return parts

    def variant(self, key, gpu: GpuMesh, make) -> GpuMesh:
        """``make(part)`` of a mesh part, uploaded once per (key, part)."""
        k = (key, id(gpu))
        v = self._variants.get(k)
        if v is None:
            part = make(gpu.part)
            v = self._variants[k] = gpu if part is gpu.part else self._upload(part)
        return v

    def flush(self) -> None:
        """Upload the staged parts (before anything draws them)."""
        for pool in self.pools.values():
            pool.flush()

    def __len__(self) -> int:
        return len(self._parts)

    def release(self) -> None:
        for pool in self.pools.values():
            pool.release()
        self.pools.clear()
        self._parts.clear()
        self._variants.clear()


_warned_unclosed = [False]


def _collect(ctx, thread: int) -> None:
    """The finalizer of a Renderer dropped without close(): release its context
    (which frees every texture, buffer and framebuffer made in it)."""
    import warnings

    if not _warned_unclosed[0]:
        _warned_unclosed[0] = True
        warnings.warn(
            "a gloam.Renderer was not closed: call close() or use 'with Renderer() as r:' "
            "(its GL context is released now)",
            ResourceWarning,
            stacklevel=2,
        )
    if threading.get_ident() != thread:
        return  # a context cannot be released from another thread; it lives on
    try:
        ctx.release()
    except Exception:  # noqa: BLE001 - best effort in a finalizer
        pass


class Renderer:
    """Renders scenes; keeps its GL context and resources across frames.

    >>> with Renderer() as r:
    ...     image = r.render(scene)        # (H, W, 3) uint8, row 0 at the top

    ``features``: extra :class:`gloam.core.feature.Feature` classes (or
    instances' factories, called with the renderer) to run besides the default
    techniques of :mod:`gloam.features`.

    ``device``: the EGL device to render on (an index of ``gloam info --devices``;
    default ``GLOAM_DEVICE``, else a GPU that ``CUDA_VISIBLE_DEVICES`` allows,
    else the first hardware device, else the software one: see
    :mod:`gloam.devices`). ``require_gpu`` (default ``GLOAM_REQUIRE_GPU``): raise
    :class:`GLUnavailableError` rather than render in software."""

    def __init__(self, backend: str | None = None, features=(), *, device: int | None = None,
                 require_gpu: bool | None = None) -> None:  # fmt: skip
        self.backend = backend
        self.ctx, self.selection = open_context(backend, device, require_gpu)
        self._current = current_context_function(backend or default_backend())
        self._thread = threading.get_ident()
        #: a gloam.profile.Profiler: per-pass times of every frame (``--profile``)
        self.profiler = None
        #: GLOAM_DEBUG=1: glGetError after every pass, a GLStateError naming the pass
        self.debug = os.environ.get("GLOAM_DEBUG", "").strip().lower() in ("1", "true", "yes")
        # dropped without close(): the context (and every GL object in it) is
        # released when the renderer is collected, with a ResourceWarning
        self._finalizer = weakref.finalize(self, _collect, self.ctx, self._thread)
        self._finalizer.atexit = False  # never at interpreter exit (EGL may be gone)
        self.programs = ProgramCache(self.ctx)
        #: counters a test or a benchmark can read (frames, draws, shadow_passes ...)
        self.stats: Counter = Counter()
        #: optional callable(done, total) for long CPU work (ray-traced shadows)
        self.progress = None
        self.max_texture_size = int(self.ctx.info["GL_MAX_TEXTURE_SIZE"])
        self.units = TextureUnits(self.ctx.max_texture_units, self.ctx)
        self.meshes = MeshCache(self.ctx)
        self._textures: dict[object, object] = {}
        self._targets: OrderedDict[tuple, _Target] = OrderedDict()
        self._float_targets: OrderedDict[tuple, list] = OrderedDict()
        self._post_targets: OrderedDict[tuple, list] = OrderedDict()
        self._empty_vaos: dict[int, object] = {}
        self._closed = False
        self._warned_for: tuple | None = None
        self._checked_for: tuple | None = None
        self._boxes: _Boxes | None = None
        self.features = []
        self.table = DrawTable(self)
        for cls in [*default_feature_classes(), *features]:
            self.add_feature(cls)

    # --- features ---------------------------------------------------------------

    def add_feature(self, cls) -> object:
        """Add a feature (a class taking the renderer); features run in ``order``."""
        f = cls(self)
        self.features.append(f)
        self.features.sort(key=lambda x: x.order)
        self.table.release()  # draws are prepared with every feature's say
        return f

    def feature(self, name: str):
        """The feature called ``name`` ("shadows", "fog", "envmap", ...)."""
        for f in self.features:
            if f.name == name:
                return f
        raise KeyError(name)

    def active_features(self, scene) -> list:
        return [f for f in self.features if f.active(scene)]

    # --- lifetime ---------------------------------------------------------------

    def _activate(self) -> None:
        """Make this renderer's context current: several renderers (or a window)
        may live in one process, and GL calls go to whichever is current."""
        if self._closed:
            raise GloamError("this Renderer is closed")
        if threading.get_ident() != self._thread:
            raise GloamError(
                "this Renderer was created in another thread: a GL context works in the "
                "thread that made it; create one Renderer per thread"
            )
        self.ctx.__enter__()
        if self._current is not None and self._current() != self.selection.handle:
            raise GloamError(NOT_CURRENT)

    def _mark(self, name: str, depth: int = 0) -> None:
        """The end of a pass: the GL error check (GLOAM_DEBUG) and its time (profiler)."""
        if self.debug:
            self.check(name)
        if self.profiler is not None:
            self.profiler.mark(self.ctx, name, depth)

    def check(self, where: str) -> None:
        """With GLOAM_DEBUG=1: raise GLStateError if the GL has recorded an error
        (glGetError) since the last check, naming the pass ``where``."""
        if self.debug:
            err = self.ctx.error
            if err != "GL_NO_ERROR":
                from .errors import GLStateError

                raise GLStateError(f"{err} after the {where} pass (GLOAM_DEBUG=1)")

    def close(self) -> None:
        """Release every GL resource and the context. Safe to call twice."""
        if self._closed:
            return
        self._finalizer.detach()
        if threading.get_ident() != self._thread:
            raise GloamError("close() this Renderer in the thread that created it")
        # enter/exit as a pair: closing a renderer that is not current must not
        # leave its (destroyed) context current under another live renderer
        self.ctx.__enter__()
        try:
            self._release_resources()
        finally:
            self.ctx.__exit__(None, None, None)
        self.ctx.release()
        self._closed = True

    def _release_resources(self) -> None:
        for f in self.features:
            f.release()
        self.table.release()
        self.meshes.release()
        for vao in self._empty_vaos.values():
            vao.release()
        self._empty_vaos.clear()
        for tex in self._textures.values():
            tex.release()
        self._textures.clear()
        for target in self._targets.values():
            target.release()
        self._targets.clear()
        for resources in [*self._float_targets.values(), *self._post_targets.values()]:
            for res in resources:
                res.release()
        self._float_targets.clear()
        self._post_targets.clear()
        self.programs.release()

    def __enter__(self) -> Renderer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def resource_counts(self) -> dict[str, int]:
        """The GL objects this renderer's caches hold, by kind (the soak benchmark
        watches them): textures, framebuffer sets, programs, vertex arrays, mesh
        parts and their pools' bytes (pools grow, never shrink: a scene that
        drops its meshes keeps the vertex memory until close())."""
        pools = self.meshes.pools.values()
        return {
            "textures": len(self._textures),
            "targets": len(self._targets) + len(self._float_targets),
            "programs": len(self.programs._programs),  # noqa: SLF001
            "vaos": len(self._empty_vaos),
            "mesh_parts": len(self.meshes),
            "pool_bytes": sum((p.vbo.size + p.ibo.size) if p.vbo is not None else 0 for p in pools),
        }

    def info(self) -> dict[str, object]:
        return gl_info(self.ctx, self.backend, self.selection)

    # --- resources --------------------------------------------------------------

    set_uniform = staticmethod(set_uniform)

    def texture(self, key, image: np.ndarray | None = None, path=None, srgb: bool = True,
                where: str = ""):  # fmt: skip
        """A mipmapped, repeating texture from an image array or file (row 0 =
        top), cached by ``key``: sRGB for colour, linear (``srgb=False``) for data
        such as normal maps. ``where`` names the scene file and key in errors."""
        tex = self._textures.get(key)
        if tex is not None:
            return tex
        if image is None:
            from .images import read_image_rgba8

            image = read_image_rgba8(path, where, self.max_texture_size)
        rgba = np.ascontiguousarray(image[::-1])  # GL's t = 0 is the bottom row
        h, w = rgba.shape[:2]
        if max(w, h) > self.max_texture_size:
            raise GloamError(
                f"{where + ': ' if where else ''}a {w}x{h} texture: this GL's textures are at "
                f"most {self.max_texture_size} pixels a side (GL_MAX_TEXTURE_SIZE)"
            )
        fmt = {"internal_format": GL_SRGB8_ALPHA8} if srgb else {}
        tex = self.ctx.texture(
            (w, h), rgba.shape[2] if rgba.ndim == 3 else 1, rgba.tobytes(), **fmt
        )
        tex.build_mipmaps()
        tex.repeat_x = tex.repeat_y = True
        self._textures[key] = tex
        return tex

    def _trim_textures(self) -> None:
        """Bound the texture cache: over MAX_TEXTURES, release the oldest textures
        no prepared draw of the current scene uses (a long session cycling through
        many texture files keeps a flat memory)."""
        if len(self._textures) <= MAX_TEXTURES:
            return
        used = {
            id(t) for entries in self.table._entries.values() for e in entries  # noqa: SLF001
            for t in e.textures.values()
        }  # fmt: skip
        for key in list(self._textures):
            if len(self._textures) <= MAX_TEXTURES:
                break
            tex = self._textures[key]
            if id(tex) not in used:
                del self._textures[key]
                tex.release()

    def cached_texture(self, key):
        return self._textures.get(key)

    def set_anisotropy(self, tex, anisotropy: float) -> None:
        a = min(float(anisotropy), float(self.ctx.max_anisotropy))
        if tex.anisotropy != a:
            tex.anisotropy = a

    def target(self, width: int, height: int, samples: int) -> _Target:
        key = (width, height, samples)
        target = self._targets.get(key)
        if target is not None:
            self._targets.move_to_end(key)
            return target
        ctx = self.ctx
        size = (width, height)
        made: list = []

        def make(obj):
            made.append(obj)
            return obj

        def build() -> _Target:
            color = make(ctx.texture(size, 4, internal_format=GL_SRGB8_ALPHA8))
            if samples > 1:
                ms = make(ctx.texture(size, 4, samples=samples, internal_format=GL_SRGB8_ALPHA8))
                ms_depth = make(ctx.depth_renderbuffer(size, samples=samples))
                fbo = make(ctx.framebuffer([ms], ms_depth))
                resolve = make(ctx.framebuffer([color]))
                return _Target(fbo, resolve, [fbo, resolve, ms, ms_depth, color], color)
            depth = make(ctx.depth_renderbuffer(size))
            fbo = make(ctx.framebuffer([color], depth))
            return _Target(fbo, fbo, [fbo, depth, color], color)

        try:
            target = self._allocated(build, f"a {width}x{height} framebuffer with {samples} "
                                     f"sample{'s' * (samples > 1)}")  # fmt: skip
        except GloamError:
            for obj in made:
                obj.release()
            raise
        self._targets[key] = target
        while len(self._targets) > MAX_TARGETS:
            self._targets.popitem(last=False)[1].release()
        return target

    def _fxaa(self, target: _Target, w: int, h: int):
        """The resolved frame through FXAA (core/fxaa.frag) into a second sRGB
        target of the same size; returns the framebuffer to read."""
        key = (w, h)
        post = self._post_targets.get(key)
        if post is None:
            post = self._post_targets[key] = self._allocated(
                lambda: self._srgb_target(w, h), f"a {w}x{h} post-process target"
            )
            while len(self._post_targets) > MAX_TARGETS:
                for res in self._post_targets.popitem(last=False)[1]:
                    res.release()
        else:
            self._post_targets.move_to_end(key)
        fbo, _tex, luma_fbo, luma, _depth, color_fbo, depth_fbo = post
        ctx = self.ctx
        src = target.color
        src.filter = (ctx.LINEAR, ctx.LINEAR)
        src.repeat_x = src.repeat_y = False
        # 1. perceptual luma, once per pixel
        luma_fbo.use()
        PassState((0, 0, w, h), depth_test=False, depth_write=False).apply(ctx)
        prog = self.programs.get("core/fullscreen.vert", "core/fxaa_luma.frag")
        set_uniform(prog, "u_color", self.units.bind(src, PASS_UNITS[0]))
        self.fullscreen(prog)
        # 2. the frame copied as it is (a blit); depth 1 where FXAA's contrast test
        #    finds no edge, the cleared 0 on edge pixels
        ctx.copy_framebuffer(color_fbo, target.resolve)
        depth_fbo.use()
        depth_fbo.clear(depth=0.0)
        PassState((0, 0, w, h), depth_func="1").apply(ctx)  # "1": GL_ALWAYS
        prog = self.programs.get("core/fullscreen.vert", "core/fxaa_edges.frag")
        set_uniform(prog, "u_luma", self.units.bind(luma, PASS_UNITS[1]))
        set_uniform(prog, "u_texel", (1.0 / w, 1.0 / h))
        set_uniform(prog, "u_fxaa", FXAA_SETTINGS)
        self.fullscreen(prog)
        # 3. FXAA on the edge pixels only (the depth test rejects the others early)
        fbo.use()
        PassState((0, 0, w, h), depth_func=">", depth_write=False, srgb=True).apply(ctx)
        prog = self.programs.get("core/fullscreen.vert", "core/fxaa.frag")
        set_uniform(prog, "u_color", self.units.bind(src, PASS_UNITS[0]))
        set_uniform(prog, "u_luma", self.units.bind(luma, PASS_UNITS[1]))
        set_uniform(prog, "u_texel", (1.0 / w, 1.0 / h))
        set_uniform(prog, "u_fxaa", FXAA_SETTINGS)
        self.fullscreen(prog)
        return fbo

    def _srgb_target(self, w: int, h: int) -> list:
        """[sRGB fbo with depth, its texture, luma fbo, its R8 texture, the depth,
        the sRGB texture alone, the depth alone] (FXAA's passes)."""
        made = []
        try:
            made.append(self.ctx.texture((w, h), 4, internal_format=GL_SRGB8_ALPHA8))
            made.append(self.ctx.texture((w, h), 1))
            made[1].repeat_x = made[1].repeat_y = False
            made.append(self.ctx.depth_renderbuffer((w, h)))
            ctx = self.ctx
            return [ctx.framebuffer([made[0]], made[2]), made[0], ctx.framebuffer([made[1]]),
                    made[1], made[2], ctx.framebuffer([made[0]]),
                    ctx.framebuffer(depth_attachment=made[2])]  # fmt: skip
        except Exception:
            for t in made:
                t.release()
            raise

    def float_target(self, w: int, h: int, layers: int) -> list:
        """A cached float framebuffer: [fbo, R32F texture, (layers - 1) RGBA32F textures]."""
        key = (w, h, layers)
        target = self._float_targets.get(key)
        if target is None:
            ctx = self.ctx
            made: list = []

            def build() -> list:
                made.append(ctx.texture((w, h), 1, dtype="f4"))
                made.extend(ctx.texture((w, h), 4, dtype="f4") for _ in range(layers - 1))
                texs = list(made)
                made.append(ctx.depth_renderbuffer((w, h)))
                return [ctx.framebuffer(texs, made[-1]), *texs, made[-1]]

            try:
                target = self._allocated(build, f"{w}x{h} float buffers")
            except GloamError:
                for obj in made:
                    obj.release()
                raise
            self._float_targets[key] = target
            while len(self._float_targets) > MAX_TARGETS:
                for res in self._float_targets.popitem(last=False)[1]:
                    res.release()
        else:
            self._float_targets.move_to_end(key)
        return target[:-1]

    def fullscreen(self, prog) -> None:
        vao = self._empty_vaos.get(prog.glo)
        if vao is None:
            vao = self._empty_vaos[prog.glo] = self.ctx.vertex_array(prog, [])
        vao.render(vertices=3)

    def prepared(self, scene: Scene) -> DrawTable:
        """The scene's prepared draws (brought up to date)."""
        self._activate()
        self.table.sync(scene)
        return self.table

    # --- settings and checks --------------------------------------------------------

    def _settings(self, scene, width, height, samples, aovs: bool = False
                  ) -> tuple[int, int, int]:  # fmt: skip
        w, h = scene.render.frame_size(width, height)
        s = int(scene.render.samples if samples is None else samples)
        src = scene.source
        if w < 1 or h < 1 or s < 1:
            raise GloamError(f"{src}: image size {w}x{h} with {s} samples: each must be at least 1")
        limit = self.max_texture_size
        if w > limit or h > limit:
            raise GloamError(f"{src}: image size {w}x{h} exceeds this GL's maximum of {limit}")
        where = f"{src}: render.samples" if samples is None else "samples"
        self.check_samples(s, where)
        self._check_target_memory(src, w, h, s, aovs)
        return w, h, s

    def check_samples(self, samples: int, where: str = "samples") -> None:
        """A GloamError naming ``where`` (a scene key, a flag) unless this GL can
        render ``samples`` MSAA samples."""
        allowed = self.allowed_samples()
        if samples not in allowed:
            what = "exceeds this GL's maximum" if samples > allowed[-1] else "is not a power of two"
            raise GloamError(
                f"{where}: {samples} {what} (allowed here: {', '.join(map(str, allowed))})"
            )

    def _check_target_memory(self, src, w: int, h: int, s: int, aovs: bool) -> None:
        need, limit = target_bytes(w, h, s, aovs), max_target_bytes()
        if need > limit:
            what = "AOV buffers" if aovs else f"framebuffer with {s} sample{'s' * (s > 1)}"
            raise GloamError(
                f"{src}: a {w}x{h} {what} needs {_size(need)}, over the "
                f"{_size(limit)} limit (GLOAM_MAX_TARGET_MB): lower the size"
                + ("" if aovs or s == 1 else " or the samples")
            )

    def _allocated(self, make, what: str):
        """``make()`` (GL buffers), with the GL's refusal as a one-line GloamError."""
        import moderngl

        try:
            return make()
        except moderngl.Error as exc:
            reason = str(exc).strip().splitlines()[0] if str(exc).strip() else "refused"
            raise GloamError(f"cannot allocate {what} on this GL ({reason})") from None

    def allowed_samples(self) -> list[int]:
        """The MSAA sample counts this GL supports: powers of two up to GL_MAX_SAMPLES."""
        out, n = [1], 2
        while n <= int(self.ctx.max_samples):
            out.append(n)
            n *= 2
        return out

    def _check_scene(self, scene: Scene) -> None:
        """The scene's cross-references checked again (:meth:`Scene.check`) when its
        lists or any object may have changed since the last frame: edits in place
        (``scene.objects.pop(i)``, ``obj.name = ...``) are validated model by model,
        not against the rest of the scene."""
        anim = scene.animation
        key = (id(scene), tuple(map(id, scene.objects)),
               tuple(light.revision for light in scene.lights),
               scene.environment is None, anim.revision if anim is not None else None)  # fmt: skip
        last = self._checked_for
        if last is not None and last[0] == key:
            # the same lists: only objects' and materials' assignments since, and
            # only those of fields the check reads, call for it again
            fields = changed_fields_since(last[1])
            if fields is not None and not (fields & SCENE_CHECK_FIELDS):
                self._checked_for = (key, object_generation())
                return
        scene.check()
        self._checked_for = (key, object_generation())

    def _warn_about(self, scene: Scene, camera: Camera) -> None:
        """Likely mistakes that still render: warned once each (GloamWarning).
        Looked at again only when the draws or the camera changed."""
        # what is drawn (a rebuild, another scene) and where (records, the eye)
        what = (id(self.table), scene.source, self.table.rebuilds)
        key = (what, self.table.revision, tuple(camera.position))
        last = self._warned_for
        if key == last:
            return
        structural = last is None or last[0] != what
        self._warned_for = key
        objs = scene.objects
        if structural:
            visible = [o for o in objs if o.visible]
            if not visible:
                warn(f"{scene.source}: the scene has no visible objects: only the background "
                     "renders")  # fmt: skip
            mirrors = any(o.material.reflect > 0 or o.material.refract > 0 for o in visible)
            if not scene.lights and visible and not mirrors:
                warn(f"{scene.source}: the scene has no lights: every object renders black")
        eye = np.asarray(camera.position, np.float64)
        entries, wlo, whi = self._world_boxes()
        for k in np.flatnonzero(np.all((eye > wlo) & (eye < whi), axis=1)):
            i, _gpu, model = entries[k]
            obj = objs[i]
            if isinstance(obj.mesh, str) and obj.mesh in PRIMITIVES:
                if _inside_primitive(obj, model, eye):
                    warn(
                        f"{scene.source}: objects[{i}]: the camera is inside this {obj.mesh} "
                        "(its faces are seen from the inside; the camera's near plane "
                        "cuts them): is that meant?"
                    )
                continue
            size = float((whi[k] - wlo[k]).max())
            warn(
                f"{scene.source}: objects[{i}]: the camera is inside this mesh's bounding "
                f"box ({size:.3g} units across); is its scale right? (fit = SIZE scales "
                "it to SIZE and stands it on the ground)"
            )

    def _world_boxes(self) -> tuple[list, np.ndarray, np.ndarray]:
        """(entries, world-box minima, maxima) of every drawn mesh part, kept
        across frames: a camera move compares the eye with them at numpy's speed,
        a frame where objects moved recomputes their rows only."""
        table, cache = self.table, self._boxes
        rev, dirty = table.last_change
        if cache is not None and cache.revision == table.revision:
            return cache.entries, cache.lo, cache.hi
        one_step = rev == table.revision and cache is not None and cache.revision == rev - 1
        if one_step and dirty is not None:  # only the last revision's objects moved
            changed = list(table.entries(dirty))
            at = [k for i in sorted(dirty) for k in cache.rows.get(i, ())]
            if len(at) == len(changed):
                lo, hi = _boxes_of(changed)
                for k, e, a, b in zip(at, changed, lo, hi, strict=True):
                    cache.entries[k], cache.lo[k], cache.hi[k] = e, a, b
                self._boxes = cache._replace(revision=table.revision)
                return cache.entries, cache.lo, cache.hi
        entries = list(table.entries())
        lo, hi = _boxes_of(entries)
        rows: dict[int, list[int]] = {}
        for k, (i, _g, _m) in enumerate(entries):
            rows.setdefault(i, []).append(k)
        self._boxes = _Boxes(table.revision, entries, lo, hi, rows)
        return entries, lo, hi

    # --- frames -----------------------------------------------------------------------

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
        self.check("previous")  # an error left by the caller or the frame before
        self._check_scene(scene)
        if self.profiler is not None:
            self.profiler.begin(self.ctx)
        self.table.sync(scene)
        self._trim_textures()
        self._warn_about(scene, camera)
        self._mark("scene sync")
        self.units.reset()  # this frame's names only (core/units.py)
        image = self.render_frame(scene, camera, w, h, s, shading=shading)
        if self.profiler is not None:
            self.profiler.mark(self.ctx, "flip")
        return RenderedImage.of(image)

    def render_frame(self, scene, camera, w, h, s, *, shading="blinn-phong", depth=0,
                     exclude=frozenset()) -> np.ndarray:  # fmt: skip
        """One frame (or a view nested in one): (H, W, 3) uint8, row 0 at the top."""
        target = self.target(w, h, s)  # first: a refused framebuffer costs no work
        frame = Frame(self, scene, camera, w, h, s, shading=shading, depth=depth, exclude=exclude)
        self.check("previous")  # an error left by the caller or the frame before
        mark = self._mark
        for f in frame.features:
            f.prepare(frame)
            mark(f"{f.name} prepare", depth)
        ctx = self.ctx
        target = self.target(w, h, s)  # again: captures in prepare() may have evicted it
        target.fbo.use()
        camera_state = PassState((0, 0, w, h), srgb=True)
        camera_state.apply(ctx)
        target.fbo.clear(*frame.clear_color, 1.0, depth=1.0)

        def bind_dynamic(prog, batch) -> None:
            for f in batch.dynamic:
                f.bind_draw(frame, prog, batch)

        if shading == "bare":
            bare = self.programs.get("core/mesh.vert", "core/bare.frag")
            frame.bind(bare, "bare")
            frame.draw_batches(bare, camera_state, per_object_culling=True)
            mark("bare", depth)
        else:
            frame.draw_batches(
                None,
                camera_state,
                per_object_culling=True,
                program_for=lambda b: frame.mesh_program("forward", b, FORWARD),
                before_draw=bind_dynamic,
            )
            mark("forward", depth)
            _defines, plugs = frame.contributions("sky")
            if not frame.flat_sky and any(p.point == "sky" for p in plugs):
                prog = frame.program(
                    "core/fullscreen.vert", "core/background.frag", "sky", {"VIEW_RAY": True}
                )
                PassState((0, 0, w, h), depth_func="<=", depth_write=False, srgb=True).apply(ctx)
                self.fullscreen(prog)
                mark("sky", depth)
        if target.resolve is not target.fbo:
            ctx.copy_framebuffer(target.resolve, target.fbo)
            mark("msaa resolve", depth)
        read_from = target.resolve
        if depth == 0 and scene.render.aa == "fxaa":
            read_from = self._fxaa(target, w, h)
            mark("fxaa", depth)
        data = read_from.read(components=3, alignment=1)
        ctx.disable_direct(0x8DB9)  # GL_FRAMEBUFFER_SRGB
        mark("readback", depth)
        self.stats["frames"] += 1
        image = np.frombuffer(data, np.uint8).reshape(h, w, 3)
        return np.ascontiguousarray(image[::-1])  # GL rows are bottom-up: flipped once, here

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
        light N (its index in ``scene.lights``), 1 where no surface is;
        ``id`` (H, W) uint16: the drawn object's index in ``scene.objects`` plus 1,
        0 for the background (segmentation masks)."""
        if isinstance(names, str):
            names = [names]
        unknown = [n for n in names if n not in AOV_NAMES]
        if unknown:
            raise GloamError(f"unknown AOV {unknown[0]!r} (expected: {', '.join(AOV_NAMES)})")
        self._activate()
        w, h, _ = self._settings(scene, width, height, 1, aovs=True)
        camera = _checked_camera(camera or scene.camera)
        self._check_scene(scene)
        self.table.sync(scene)
        self.units.reset()  # this frame's names only (core/units.py)
        frame = Frame(self, scene, camera, w, h, 1, purpose="aovs", aov_names=tuple(names))
        ctx = self.ctx
        fbo, depth_tex, *others = self.float_target(w, h, 4)
        fbo.use()
        state = PassState((0, 0, w, h))
        fbo.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
        frame.draw_batches(
            None,
            state,
            per_object_culling=True,
            program_for=lambda b: frame.mesh_program("aov", b, "core/aov.frag"),
        )
        self.check("aov")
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
        if "id" in names:  # object index + 1, exact in float32 up to 2^24
            ids = np.where(covered, np.round(bufs[3][..., 3]), 0.0)
            out["id"] = np.clip(ids, 0, 65535).astype(np.uint16)
        if "visibility" in names:
            out.update(self._visibility(frame, covered))
        self.stats["aov_frames"] += 1
        ctx.front_face = "ccw"
        self.check("aov readback")
        return out

    def _visibility(self, frame: Frame, covered: np.ndarray) -> dict[str, np.ndarray]:
        """visibilityN: the forward pass's light_visibility() of each light."""
        scene, w, h = frame.scene, frame.width, frame.height
        for f in frame.features:
            f.prepare(frame)
        fbo, tex = self.float_target(w, h, 1)
        out: dict[str, np.ndarray] = {}
        lit = [i for i, light in enumerate(scene.lights) if light.type != "ambient"]
        for k, index in enumerate(lit):
            fbo.use()
            fbo.clear(1.0, 0.0, 0.0, 0.0, depth=1.0)

            def program_for(b, k=k):
                prog = frame.mesh_program("visibility", b, FORWARD, {"VISIBILITY_OUTPUT": True})
                prog["u_visibility_light"].value = k
                return prog

            frame.draw_batches(None, PassState((0, 0, w, h)),
                               per_object_culling=True, program_for=program_for)  # fmt: skip
            vis = np.frombuffer(tex.read(), "f4").reshape(h, w)[::-1]
            out[f"visibility{index}"] = np.where(covered, vis, 1.0).astype("f4")
        return out


class _Boxes(NamedTuple):
    """The drawn parts' world boxes at a table revision (Renderer._world_boxes)."""

    revision: int
    entries: list  # (object index, GpuMesh, world matrix)
    lo: np.ndarray  # (n, 3)
    hi: np.ndarray
    rows: dict  # object index -> its entries' rows


#: the eight corners of a unit box, (8, 3)
_BOX_CORNERS = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], np.float64)


def _boxes_of(entries: list) -> tuple[np.ndarray, np.ndarray]:
    """The world-space boxes, (n, 3) minima and maxima, of (index, GpuMesh,
    world matrix) entries: each part's own box through its matrix."""
    if not entries:
        return np.zeros((0, 3)), np.zeros((0, 3))
    models = np.stack([m for _, _, m in entries]).astype(np.float64)
    lo = np.stack([g.part.bounds()[0] for _, g, _ in entries]).astype(np.float64)
    hi = np.stack([g.part.bounds()[1] for _, g, _ in entries]).astype(np.float64)
    corners = lo[:, None, :] + (hi - lo)[:, None, :] * _BOX_CORNERS[None]
    world = corners @ models[:, :3, :3].transpose(0, 2, 1) + models[:, None, :3, 3]
    return world.min(axis=1), world.max(axis=1)


def _inside_primitive(obj, model: np.ndarray, eye: np.ndarray) -> bool:
    """Whether ``eye`` (world space) is inside a closed primitive's volume (the
    primitive's own shape in object space, not its bounding box; a plane has
    no volume)."""
    try:
        p = np.linalg.solve(model, np.append(eye, 1.0))[:3]
    except np.linalg.LinAlgError:
        return False
    x, y, z = (float(v) for v in p)
    if obj.mesh == "cube":
        return max(abs(x), abs(y), abs(z)) < 0.5 * (obj.size or 1.0)
    if obj.mesh == "sphere":
        return x * x + y * y + z * z < (obj.radius or 0.5) ** 2
    if obj.mesh == "cylinder":
        r, h = obj.radius or 0.5, obj.height or 1.0
        return x * x + z * z < r * r and abs(y) < h / 2
    if obj.mesh == "torus":
        big, tube = obj.radius or 1.0, obj.tube or 0.25
        return (np.hypot(x, z) - big) ** 2 + y * y < tube * tube
    return False


def linear_background(scene) -> tuple[float, float, float]:
    return tuple(float(c) for c in srgb_to_linear(scene.render.background))


__all__ = ["AOV_NAMES", "MeshPart", "Renderer"]
