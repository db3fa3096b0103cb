"""The OpenGL context: headless EGL by default (Mesa llvmpipe on machines without
a GPU, the vendor driver on machines with one)."""

from __future__ import annotations

import os

from .errors import GLUnavailableError

REQUIRED_GL = 330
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


def create_context(backend: str | None = None):
    """A standalone moderngl context, OpenGL 3.3 core or newer."""
    try:
        import moderngl
    except ImportError as exc:  # pragma: no cover - a broken install
        raise GLUnavailableError(
            f"moderngl is not importable ({exc}): pip install moderngl"
        ) from None
    backend = backend or default_backend()
    _separate_shader_cache()
    kwargs = {"standalone": True, "require": REQUIRED_GL}
    if backend != "x11":
        kwargs["backend"] = backend
    try:
        ctx = moderngl.create_context(**kwargs)
    except Exception as exc:
        reason = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise GLUnavailableError(
            f"no usable OpenGL {REQUIRED_GL // 100}.{REQUIRED_GL % 100 // 10} context through "
            f"{backend} ({reason}): {INSTALL_HINT}"
        ) from None
    return ctx


def gl_info(ctx, backend: str | None = None) -> dict[str, object]:
    """The facts ``gloam info`` prints."""
    info = ctx.info
    renderer = str(info.get("GL_RENDERER", "?"))
    return {
        "backend": f"{backend or default_backend()} (headless)",
        "renderer": renderer,
        "vendor": str(info.get("GL_VENDOR", "?")),
        "gl_version": str(info.get("GL_VERSION", "?")),
        "glsl_version": _glsl_version(ctx),
        "software": any(k in renderer.lower() for k in ("llvmpipe", "softpipe", "swrast")),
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
