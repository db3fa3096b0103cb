"""The OpenGL context: headless EGL by default (Mesa llvmpipe on machines without
a GPU, the vendor driver on machines with one)."""

from __future__ import annotations

import os
from dataclasses import dataclass, field

from .devices import is_software
from .errors import GLUnavailableError

REQUIRED_GL = 330
#: enabled in every context gloam opens: its cube maps (environment maps, point
#: lights' moment maps) filter across their faces' edges
GL_TEXTURE_CUBE_MAP_SEAMLESS = 0x884F
INSTALL_HINT = (
    "install the EGL and Mesa drivers "
    "(Debian/Ubuntu: apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri libgbm1)"
)


def default_backend() -> str:
    """``GLOAM_BACKEND`` if set (egl, or x11 for a GLX context), else egl."""
    return os.environ.get("GLOAM_BACKEND", "egl")


def _separate_shader_cache() -> None:
    """Mesa 22's llvmpipe keys its on-disk shader cache on the CPU but not on
    ``LP_NATIVE_VECTOR_WIDTH``: code compiled for 256-bit vectors, loaded by a
    process running with 128, corrupts the heap (seen as "double free" aborts).
    A process that sets the width gets a cache folder of its own, unless it
    chose one (``MESA_SHADER_CACHE_DIR``). Must run before the first context."""
    width = os.environ.get("LP_NATIVE_VECTOR_WIDTH")
    if not width or "MESA_SHADER_CACHE_DIR" in os.environ:
        return
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    safe = "".join(c for c in width if c.isalnum())[:16]
    os.environ["MESA_SHADER_CACHE_DIR"] = os.path.join(base, f"mesa_shader_cache_lpvw{safe}")


@dataclass
class Selection:
    """Which EGL device a context went to, and why (``gloam info`` prints it)."""

    index: int | None  # None: the default display (no device enumeration)
    why: str
    devices: list = field(default_factory=list)  # gloam.devices.Device, unprobed
    #: the context's handle (EGLContext / GLXContext) as the thread saw it current
    #: right after it was made, None where that cannot be asked
    handle: int | None = None

    def describe(self) -> str:
        where = "the default display" if self.index is None else f"device {self.index}"
        return f"{where} ({self.why})"


_CURRENT: dict[str, object] = {}


def current_context_function(backend: str):
    """``eglGetCurrentContext`` (backend egl) or ``glXGetCurrentContext`` (x11)
    through ctypes, returning an int (0: none current), or None where the
    library is missing. The library is the one glcontext opens (its environment
    variable, else ``find_library``), so both ask the same one."""
    if backend not in _CURRENT:
        import ctypes
        import ctypes.util

        egl = backend != "x11"
        env, name = ("GLCONTEXT_LINUX_LIBEGL", "EGL") if egl else ("GLCONTEXT_LINUX_LIBGL", "GL")
        path = os.environ.get(env) or ctypes.util.find_library(name)
        try:
            lib = ctypes.CDLL(path or f"lib{name}.so.1")
            fn = lib.eglGetCurrentContext if egl else lib.glXGetCurrentContext
            fn.restype = ctypes.c_void_p
            fn.argtypes = []
            _CURRENT[backend] = lambda: fn() or 0
        except (OSError, AttributeError):
            _CURRENT[backend] = None
    return _CURRENT[backend]


#: the error when another API's context blocks gloam's (libglvnd refuses, silently,
#: to make an EGL context current while a GLX one is, and the other way round)
NOT_CURRENT = (
    "this Renderer's OpenGL context could not be made current: another context is "
    "current on this thread (a GLX window's? release it first, e.g. "
    "glfw.make_context_current(None)); its GL calls would go to that context"
)


def create_context(backend: str | None = None, device: int | None = None,
                   require_gpu: bool | None = None):  # fmt: skip
    """A standalone moderngl context, OpenGL 3.3 core or newer (see
    :func:`open_context`)."""
    return open_context(backend, device, require_gpu)[0]


def open_context(backend: str | None = None, device: int | None = None,
                 require_gpu: bool | None = None):  # fmt: skip
    """(context, :class:`Selection`). ``device``: an EGL device index (default:
    ``GLOAM_DEVICE``, else the rules of :mod:`gloam.devices`); ``require_gpu``
    (default ``GLOAM_REQUIRE_GPU``): a software renderer is an error."""
    try:
        import moderngl
    except ImportError as exc:  # pragma: no cover - a broken install
        raise GLUnavailableError(
            f"moderngl is not importable ({exc}): pip install moderngl"
        ) from None
    from . import devices as dv

    backend = backend or default_backend()
    if require_gpu is None:
        require_gpu = dv.require_gpu()
    _separate_shader_cache()
    kwargs = {"standalone": True, "require": REQUIRED_GL}
    if backend == "x11":
        if device is not None or os.environ.get("GLOAM_DEVICE", "").strip():
            raise GLUnavailableError(
                "device selection needs the egl backend (GLOAM_BACKEND=x11 uses the X display)"
            )
        candidates, selection = [None], Selection(None, "the X display")
    else:
        kwargs["backend"] = backend
        found = dv.enumerate_devices(probe=False) if backend == "egl" else []
        index, why = dv.choose(found, device)
        explicit = device is not None or why.startswith("GLOAM_DEVICE")
        candidates = [index] if explicit or index is None else [index, *dv.fallbacks(found, index)]
        selection = Selection(index, why, found)
    failures = []
    for i, index in enumerate(candidates):
        args = dict(kwargs) if index is None else {**kwargs, "device_index": index}
        try:
            ctx = moderngl.create_context(**args)
        except Exception as exc:
            failures.append((index, _first_line(exc)))
            continue
        if i > 0:
            from .errors import warn

            bad = "; ".join(f"device {j}: {why}" for j, why in failures)
            selection = Selection(index, f"{bad}; so device {index}", selection.devices)
            warn(f"no OpenGL 3.3 context on the chosen device ({bad}): using device {index}")
        break
    else:
        index, reason = failures[0]
        if index is None:
            raise GLUnavailableError(
                f"no usable OpenGL {REQUIRED_GL // 100}.{REQUIRED_GL % 100 // 10} context "
                f"through {backend} ({reason}): {INSTALL_HINT}"
            )
        raise GLUnavailableError(
            f"device {index}: no OpenGL 3.3 core context ({reason}); {dv.names(selection.devices)}"
        )
    current = current_context_function(backend)
    if current is not None:
        selection.handle = current()
        if not selection.handle:  # made, but not current: a foreign context is
            ctx.release()
            raise GLUnavailableError(NOT_CURRENT)
    ctx.enable_direct(GL_TEXTURE_CUBE_MAP_SEAMLESS)
    renderer = str(ctx.info.get("GL_RENDERER", "?"))
    if require_gpu and dv.is_software(renderer):
        ctx.release()
        where = "the default display" if selection.index is None else f"device {selection.index}"
        raise GLUnavailableError(
            f"a GPU is required (--require-gpu, GLOAM_REQUIRE_GPU=1) but {where} is "
            f"{renderer}, a software renderer ({selection.why}); {dv.names(selection.devices)}"
        )
    return ctx, selection


def _first_line(exc: Exception) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


def gl_info(ctx, backend: str | None = None, selection: Selection | None = None
            ) -> dict[str, object]:  # fmt: skip
    """The facts ``gloam info`` prints."""
    info = ctx.info
    renderer = str(info.get("GL_RENDERER", "?"))
    return {
        "backend": f"{backend or default_backend()} (headless)",
        "device": selection.describe() if selection is not None else "?",
        "renderer": renderer,
        "vendor": str(info.get("GL_VENDOR", "?")),
        "gl_version": str(info.get("GL_VERSION", "?")),
        "glsl_version": _glsl_version(ctx),
        "software": is_software(renderer),
        "max_texture_size": int(info.get("GL_MAX_TEXTURE_SIZE", 0)),
        "max_cube_map_size": int(info.get("GL_MAX_CUBE_MAP_TEXTURE_SIZE", 0)),
        "max_samples": int(ctx.max_samples),
        "max_texture_units": int(ctx.max_texture_units),
        "max_anisotropy": float(ctx.max_anisotropy),
    }


def _glsl_version(ctx) -> str:
    """GL_SHADING_LANGUAGE_VERSION (moderngl's info does not carry it)."""
    import ctypes
    import ctypes.util

    try:
        lib = ctypes.CDLL(ctypes.util.find_library("GL") or "libGL.so.1")
        lib.glGetString.restype = ctypes.c_char_p
        value = lib.glGetString(0x8B8C)  # GL_SHADING_LANGUAGE_VERSION
        return value.decode() if value else "?"
    except (OSError, AttributeError):
        return "?"
