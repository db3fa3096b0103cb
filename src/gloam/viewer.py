"""``gloam view``: an interactive window on a scene (glfw; ``pip install 'gloam[viewer]'``).

Frames come from the same :class:`gloam.Renderer` as ``gloam render`` (offscreen,
then shown in the window), so a screenshot has exactly the pixels ``gloam
render`` gives for that camera and size. The scene file is watched: an edit is
loaded on the next frame with the camera kept; a broken edit keeps the last good
scene and shows the error.

Two GL contexts live in the process: the renderer's (EGL, headless) and the
window's. Only one is current at a time, and each is released before the other
is made current: libglvnd refuses to make an EGL context current on a thread
while a GLX context is (and the reverse), and a refused switch is silent, so GL
calls meant for one context would go to the other (the window was black: the
renderer drew in the window's context and left its depth test on). The window's
draw sets all the GL state it depends on every frame (:class:`_Blit`).
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

from .errors import GloamError

KEYS = [
    ("mouse left drag", "orbit about the target (fly mode: look around)"),
    ("mouse right drag", "pan"),
    ("scroll", "zoom"),
    ("F", "fly mode on/off (W A S D move, Q/E down/up)"),
    ("T", "shadow technique: scene, none, map, planar, raytraced"),
    ("Y", "shadow-map filter: the scene's, then hard, pcf, pcss, vsm, evsm, msm in turn"),
    ("G", "fog: scene, none, linear, exp, exp2, height, volumetric"),
    ("H", "fog distance: radial, planar"),
    ("N", "environment map on/off"),
    ("V", "view: colour, depth, normal, visibility (the first non-ambient light's), shadow buffer"),
    (
        "P",
        "save what the view shows, without the overlay, in --screenshots DIR:\n"
        "colour: screenshot_NNN.png, gloam render's image (the scene's MSAA);\n"
        "depth, normal, visibility: screenshot_NNN.depth.png, .normal.png,\n"
        ".visibilityN.png: what gloam render --aov writes as OUT.depth.png,\n"
        "OUT.normal.png, OUT.visibilityN.png;\n"
        "shadow buffer: screenshot_NNN.shadowbuffer.png (no gloam render twin)",
    ),
    ("O", "overlay on/off"),
    ("M", "MSAA: the viewer's samples (1 on a software renderer) / the scene's"),
    ("R", "reset the camera"),
    ("Esc", "quit"),
]
SHADOWS = ("scene", "none", "map", "planar", "raytraced")
FILTERS = ("hard", "pcf", "pcss", "vsm", "evsm", "msm")
FOGS = ("scene", "none", "linear", "exp", "exp2", "height", "volumetric")
VIEWS = ("colour", "depth", "normal", "visibility", "shadow buffer")


def keys_help() -> str:
    """The key list ``gloam view --help`` prints (continuation lines indented)."""
    pad = "\n" + " " * 21
    return "keys:\n" + "\n".join(f"  {k:<18} {v.replace(chr(10), pad)}" for k, v in KEYS)


class ViewState:
    """What the keys changed: applied to the loaded scene every frame."""

    def __init__(self, scene) -> None:
        self.shadow = 0
        self.filter: int | None = None  # None: the scene's own filters
        self.fog = 0
        self.fog_planar = False
        self.env = True
        self.view = 0
        self.overlay = True
        self.fly = False
        self.reset_camera(scene)

    def reset_camera(self, scene) -> None:
        c = scene.camera
        self.target = np.asarray(c.target, dtype=np.float64)
        d = np.asarray(c.position, dtype=np.float64) - self.target
        self.distance = float(np.linalg.norm(d))
        self.yaw = math.atan2(d[0], d[2])
        self.pitch = math.asin(np.clip(d[1] / self.distance, -1, 1))

    @property
    def position(self) -> np.ndarray:
        cp = math.cos(self.pitch)
        d = np.array([math.sin(self.yaw) * cp, math.sin(self.pitch), math.cos(self.yaw) * cp])
        return self.target + self.distance * d

    def apply(self, scene):
        from .scene_edits import (
            apply_fog_override,
            with_map_filter,
            with_shadows,
            without_environment,
        )

        s = scene.model_copy(deep=True)
        s.camera.position = tuple(map(float, self.position))
        s.camera.target = tuple(map(float, self.target))
        technique = SHADOWS[self.shadow]
        chosen = None if self.filter is None else FILTERS[self.filter]
        if technique != "scene":
            s = with_shadows(s, technique, chosen or "pcf")
        elif chosen is not None:
            s = with_map_filter(s, chosen)
        if FOGS[self.fog] != "scene":
            s = apply_fog_override(s, FOGS[self.fog])
        if s.fog is not None and self.fog_planar:
            s.fog = s.fog.model_copy(update={"distance": "planar"})
        if not self.env:
            s = without_environment(s)
        return s

    def next_filter(self, scene) -> None:
        """Y: the filter after the one in effect (the scene's first shadow-map
        filter until Y was pressed), so that every press changes the picture."""
        if self.filter is None:
            now = [sh.filter for light in scene.lights
                   if (sh := getattr(light, "shadow", None)) is not None and sh.technique == "map"]
            self.filter = FILTERS.index(now[0]) if now else 0  # fmt: skip
        self.filter = (self.filter + 1) % len(FILTERS)

    def describe(self, scene) -> str:
        shadows = sorted(
            {
                getattr(x, "shadow", None).technique
                for x in scene.lights
                if getattr(x, "shadow", None) is not None
            }
        ) or ["none"]
        filters = "/".join(sorted({
            sh.filter for x in scene.lights
            if (sh := getattr(x, "shadow", None)) is not None and sh.technique == "map"
        }))  # fmt: skip
        fog = scene.fog.mode + f" ({scene.fog.distance})" if scene.fog else "none"
        env = scene.environment is not None
        return (
            f"shadows {'/'.join(shadows)}{f' [{filters}]' if filters else ''}  fog {fog}  "
            f"env {'on' if env else 'off'}  view {VIEWS[self.view]}"
        )


def _aov_image(renderer, scene, view: str, w: int, h: int) -> tuple[str, np.ndarray] | None:
    """The buffer a view shows: (name, 8-bit preview), the preview the same array
    that ``gloam render --aov NAME`` writes as ``OUT.NAME.png`` ((H, W) grey for
    depth and visibility, (H, W, 3) for normals); None where the scene has no such
    buffer. Runs in the renderer's context (current after ``renderer.render``)."""
    from .outputs import aov_preview

    if view in ("depth", "normal"):
        data = renderer.render_aovs(scene, [view], width=w, height=h)[view]
        return view, aov_preview(view, data)
    if view == "visibility":
        vis = renderer.render_aovs(scene, ["visibility"], width=w, height=h)
        keys = sorted((k for k in vis if k.startswith("visibility")), key=lambda k: int(k[10:]))
        if not keys:
            return None
        return keys[0], aov_preview(keys[0], vis[keys[0]])  # the first non-ambient light's
    if view == "shadow buffer":
        cached_maps = renderer.feature("shadows").maps.maps.values()
        maps = [m for cached in cached_maps for m in cached.values()]
        if not maps:
            return None
        depth = np.frombuffer(maps[-1].texture.read(), "f4").reshape(maps[-1].frustum.atlas[::-1])
        img = np.round((1 - depth[::-1]) ** 0.5 * 255).astype(np.uint8)
        from PIL import Image

        return "shadowbuffer", np.asarray(Image.fromarray(img).resize((w, h)))
    return None


def _rgb(img: np.ndarray) -> np.ndarray:
    return np.repeat(img[..., None], 3, 2) if img.ndim == 2 else img


def _overlay(img: np.ndarray, lines: list[str]) -> np.ndarray:
    from PIL import Image, ImageDraw, ImageFont

    im = Image.fromarray(img)
    d = ImageDraw.Draw(im)
    font = ImageFont.load_default(size=14)
    hgt = 18 * len(lines) + 8
    d.rectangle((0, 0, im.width, hgt), fill=(0, 0, 0))
    for k, line in enumerate(lines):
        d.text((6, 4 + 18 * k), line, fill=(235, 235, 235), font=font)
    return np.asarray(im)


_GL_CAPS_OFF = (
    0x0B71,  # GL_DEPTH_TEST
    0x0B44,  # GL_CULL_FACE
    0x0BE2,  # GL_BLEND
    0x0C11,  # GL_SCISSOR_TEST
    0x0B90,  # GL_STENCIL_TEST
    0x8DB9,  # GL_FRAMEBUFFER_SRGB: the image is sRGB bytes already
    0x8037,  # GL_POLYGON_OFFSET_FILL
    0x8C89,  # GL_RASTERIZER_DISCARD
    0x0BF2,  # GL_COLOR_LOGIC_OP
    0x0BD0,  # GL_DITHER
    0x809E,  # GL_SAMPLE_ALPHA_TO_COVERAGE
    *range(0x3000, 0x3008),  # GL_CLIP_DISTANCE0-7 (the blit's vertex shader writes none)
)


class _Blit:
    """Shows an (H, W, 3) uint8 image, row 0 at the top, over the whole window's
    default framebuffer, byte for byte: an RGB8 texture read with nearest filtering
    through a sampler object of its own, no sRGB conversion, depth test, culling,
    blending or scissor. ``draw`` sets every piece of state it depends on each
    time: nothing is taken from moderngl's cache or from what a frame left."""

    def __init__(self, ctx) -> None:
        import moderngl

        self.ctx = ctx
        self.prog = ctx.program(
            vertex_shader="""#version 330 core
            out vec2 uv;
            void main() {
                vec2 p = vec2(float((gl_VertexID & 1) << 2) - 1.0,
                              float((gl_VertexID & 2) << 1) - 1.0);
                uv = vec2(p.x * 0.5 + 0.5, 0.5 - p.y * 0.5);
                gl_Position = vec4(p, 0.0, 1.0);
            }""",
            fragment_shader="""#version 330 core
            uniform sampler2D image; in vec2 uv; out vec4 color;
            void main() { color = vec4(texture(image, uv).rgb, 1.0); }""",
        )
        self.prog["image"].value = 0
        self.vao = ctx.vertex_array(self.prog, [])
        self.sampler = ctx.sampler(
            filter=(moderngl.NEAREST, moderngl.NEAREST), repeat_x=False, repeat_y=False
        )
        self.tex = None

    def draw(self, img: np.ndarray) -> None:
        """Draw ``img`` (the window's framebuffer size) into the back buffer; the
        window's context must be current (:meth:`_Window.make_current`)."""
        ctx = self.ctx
        h, w = img.shape[:2]
        if self.tex is None or self.tex.size != (w, h):
            if self.tex is not None:
                self.tex.release()
            self.tex = ctx.texture((w, h), 3, alignment=1)
        self.tex.write(np.ascontiguousarray(img, dtype=np.uint8).tobytes())
        screen = ctx.screen
        screen.use()  # the default framebuffer
        screen.color_mask = (True, True, True, True)
        screen.depth_mask = False
        ctx.viewport = (0, 0, w, h)
        ctx.scissor = None
        for cap in _GL_CAPS_OFF:
            ctx.disable_direct(cap)
        self.tex.use(0)
        self.sampler.use(0)
        self.vao.render(vertices=3)

    def release(self) -> None:
        for obj in (self.tex, self.sampler, self.vao, self.prog):
            if obj is not None:
                obj.release()


_EGL = None


def _egl():
    """libEGL through ctypes, or None where there is none."""
    global _EGL
    if _EGL is None:
        import ctypes
        import ctypes.util

        try:
            lib = ctypes.CDLL(ctypes.util.find_library("EGL") or "libEGL.so.1")
        except OSError:
            lib = False
        else:
            lib.eglGetCurrentDisplay.restype = ctypes.c_void_p
            lib.eglGetCurrentContext.restype = ctypes.c_void_p
            lib.eglMakeCurrent.argtypes = [ctypes.c_void_p] * 4
        _EGL = lib
    return _EGL or None


def _release_egl() -> None:
    """Release the thread's current EGL context (the renderer's), if any."""
    lib = _egl()
    if lib is not None:
        dpy = lib.eglGetCurrentDisplay()
        if dpy:
            lib.eglMakeCurrent(dpy, None, None, None)


class _Window:
    """The glfw window and its GL context. The context is made current only for
    the window's own draws (:meth:`make_current`) and released (:meth:`release`)
    before the renderer runs: with each released before the other is made
    current, a switch between the renderer's EGL context and a GLX window
    context is never refused.

    The context is EGL where glfw can make one (the renderer's API: a switch
    costs about 0.02 ms on llvmpipe against 5.5 ms with GLX's round trips to the
    X server), else the platform's own; ``GLOAM_VIEWER_CONTEXT=egl|native``
    picks one."""

    def __init__(self, glfw, width: int, height: int, title: str) -> None:
        import importlib.util
        import os

        self.glfw = glfw
        choice = os.environ.get("GLOAM_VIEWER_CONTEXT", "").strip().lower()
        apis = {"": ("egl", "native"), "egl": ("egl",), "native": ("native",)}.get(choice)
        if apis is None:
            raise GloamError(f"GLOAM_VIEWER_CONTEXT: expected egl or native, got {choice!r}")
        if choice == "" and importlib.util.find_spec("_moderngl") is None:
            apis = ("native",)  # moderngl < 5.9 detects only a GLX context (_window_context)
        self.handle = None
        self.api = apis[0]
        for api in apis:
            glfw.default_window_hints()
            glfw.window_hint(glfw.CONTEXT_VERSION_MAJOR, 3)
            glfw.window_hint(glfw.CONTEXT_VERSION_MINOR, 3)
            glfw.window_hint(glfw.OPENGL_PROFILE, glfw.OPENGL_CORE_PROFILE)
            glfw.window_hint(glfw.RESIZABLE, True)
            glfw.window_hint(
                glfw.CONTEXT_CREATION_API,
                glfw.EGL_CONTEXT_API if api == "egl" else glfw.NATIVE_CONTEXT_API,
            )
            self.handle = glfw.create_window(width, height, title, None, None)
            if self.handle:
                self.api = api
                break
        self._current = self._current_check() if self.handle else None

    def make_current(self) -> None:
        """Release the renderer's context, make the window's current, and check
        that it is (a refused switch is otherwise silent)."""
        _release_egl()
        self.glfw.make_context_current(self.handle)
        if not self._is_current():
            raise GloamError("the window's OpenGL context could not be made current")

    def release(self) -> None:
        self.glfw.make_context_current(None)

    def _is_current(self) -> bool:
        """Whether the thread's current context is the window's (True where
        there is no way to ask)."""
        if self._current is None:
            return True
        current, mine = self._current
        return current() == mine

    def _current_check(self):
        """(the current context's address, the window's), or None."""
        from .context import current_context_function

        glfw = self.glfw
        egl = glfw.get_window_attrib(self.handle, glfw.CONTEXT_CREATION_API) == glfw.EGL_CONTEXT_API
        if egl or glfw.get_platform() == glfw.PLATFORM_WAYLAND:  # Wayland's own is EGL
            current, mine = current_context_function("egl"), glfw.get_egl_context(self.handle)
        elif glfw.get_platform() == glfw.PLATFORM_X11:
            current, mine = current_context_function("x11"), glfw.get_glx_context(self.handle)
        else:
            return None
        return None if current is None else (current, _address(mine) or 0)

    def destroy(self) -> None:
        self.glfw.destroy_window(self.handle)


def _window_context(moderngl):
    """A moderngl context on the window's context, which is current: through a
    loader of whichever context is current, EGL or GLX (moderngl >= 5.9), else
    moderngl's detection (GLX)."""
    try:
        from _moderngl import DefaultLoader
    except ImportError:
        return moderngl.create_context()
    return moderngl.create_context(context=DefaultLoader())


def _address(handle) -> int | None:
    """The integer address of a ctypes pointer or c_void_p that glfw returns."""
    import ctypes

    if handle is None:
        return None
    if isinstance(handle, int):
        return handle
    return ctypes.cast(handle, ctypes.c_void_p).value


def run(
    scene_path: str,
    width: int = 960,
    height: int = 540,
    screenshot_dir: str = ".",
    script: list[str] | None = None,
    max_frames: int | None = None,
    quiet: bool = False,
    samples: int | None = None,
) -> int:
    """Open the window and run until it is closed (or the script ends). ``quiet``:
    no messages on reloads and screenshots, and no summary at exit (errors are
    still printed). ``samples``: MSAA samples of the window's frames (default: 1
    on a software renderer, where 4x MSAA costs half the frame rate, else the
    scene's); the M key switches to the scene's and back. Screenshots always
    have the scene's. At exit one line says how many frames ran, at what rate,
    and how many screenshots went where."""
    try:
        import glfw
    except ImportError:
        raise GloamError("the viewer needs glfw: pip install 'gloam[viewer]'") from None
    import moderngl

    from .renderer import Renderer
    from .scene_file import load_scene

    path = Path(scene_path)
    scene = load_scene(path)
    shots = Path(screenshot_dir)
    try:
        shots.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise GloamError(f"--screenshots: cannot create folder {shots}: {exc.strerror}") from None
    import os

    glfw.ERROR_REPORTING = "ignore"  # failures are reported below, in one line
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")) or not glfw.init():
        raise GloamError("no display to open a window on (is DISPLAY set?); use gloam render")
    try:
        window = _Window(glfw, width, height, f"gloam: {path.name}")
    except GloamError:
        glfw.terminate()
        raise
    if not window.handle:
        glfw.terminate()
        raise GloamError("could not open a window with OpenGL 3.3; use gloam render")
    renderer = None
    blit = None
    try:
        window.make_current()
        glfw.swap_interval(0)
        blit = _Blit(_window_context(moderngl))
        window.release()  # the renderer's context is created with none current
        renderer = Renderer()
        status = _loop(glfw, window, blit, renderer, path, scene, shots, script,
                       max_frames, quiet, samples)  # fmt: skip
    finally:
        if renderer is not None:
            window.release()
            renderer.close()
        if blit is not None:
            try:
                window.make_current()
                blit.release()
            except GloamError:
                pass  # the window's objects go with its context, destroyed below
        window.release()
        _release_egl()
        window.destroy()
        glfw.terminate()
    frames, seconds, written = status
    if not quiet:
        fps = frames / seconds if seconds > 0 else 0.0
        saved = (
            f"{written} screenshot{'s' if written != 1 else ''} written to {shots}"
            if written
            else f"no screenshots (P writes them to {shots})"
        )
        print(f"gloam view: {frames} frames in {seconds:.2f} s ({fps:.1f} fps), {saved}",
              file=sys.stderr, flush=True)  # fmt: skip
    return 0


def _loop(glfw, window, blit, renderer, path, scene, shots, script, max_frames, quiet,
          samples) -> tuple[int, float, int]:  # fmt: skip
    """The frame loop: (frames shown, seconds, screenshots written). Each frame
    the renderer works with the window's context released, then the window's
    context is made current for the blit and the swap."""
    from .devices import is_software
    from .images import write_image
    from .scene_file import load_scene

    handle = window.handle
    state = ViewState(scene)
    events: list[tuple] = []
    mouse = {"x": 0.0, "y": 0.0, "left": False, "right": False}

    def on_key(_w, key, _sc, action, _mods):
        if action == glfw.PRESS:
            events.append(("key", key))

    def on_button(_w, button, action, _mods):
        if button == glfw.MOUSE_BUTTON_LEFT:
            mouse["left"] = action == glfw.PRESS
        if button == glfw.MOUSE_BUTTON_RIGHT:
            mouse["right"] = action == glfw.PRESS

    def on_move(_w, x, y):
        dx, dy = x - mouse["x"], y - mouse["y"]
        mouse["x"], mouse["y"] = x, y
        if mouse["left"]:
            state.yaw -= dx * 0.01
            state.pitch = float(np.clip(state.pitch + dy * 0.01, -1.5, 1.5))
        elif mouse["right"]:
            fwd = state.target - state.position
            fwd /= np.linalg.norm(fwd)
            right = np.cross(fwd, (0, 1, 0))
            right /= max(np.linalg.norm(right), 1e-9)
            up = np.cross(right, fwd)
            state.target += (-dx * right + dy * up) * state.distance * 0.002

    def on_scroll(_w, _x, y):
        state.distance = max(0.05, state.distance * (0.9**y))

    glfw.set_key_callback(handle, on_key)
    glfw.set_mouse_button_callback(handle, on_button)
    glfw.set_cursor_pos_callback(handle, on_move)
    glfw.set_scroll_callback(handle, on_scroll)

    names = {
        glfw.KEY_T: "t",
        glfw.KEY_Y: "y",
        glfw.KEY_G: "g",
        glfw.KEY_H: "h",
        glfw.KEY_N: "n",
        glfw.KEY_V: "v",
        glfw.KEY_P: "p",
        glfw.KEY_O: "o",
        glfw.KEY_R: "r",
        glfw.KEY_F: "f",
        glfw.KEY_M: "m",
        glfw.KEY_ESCAPE: "quit",
    }
    script = list(script or [])
    mtime = path.stat().st_mtime_ns
    error = ""
    shot = 0
    frame = 0
    ms = 0.0
    interactive = samples if samples is not None else (
        1 if is_software(str(renderer.info()["renderer"])) else None
    )  # fmt: skip
    use_interactive = interactive is not None
    started = time.perf_counter()
    while not glfw.window_should_close(handle):
        glfw.poll_events()
        pressed = [names[k] for kind, k in events if kind == "key" and k in names]
        events.clear()
        if script:
            pressed.append(script.pop(0))
        elif max_frames is not None and frame >= max_frames:
            break
        # reload the scene file when it changes on disk (camera kept)
        try:
            now = path.stat().st_mtime_ns
        except OSError:
            now = mtime
        if now != mtime:
            mtime = now
            try:
                scene = load_scene(path)
                error = ""
                if not quiet:
                    print(f"gloam view: reloaded {path}", file=sys.stderr, flush=True)
            except GloamError as exc:
                error = str(exc)
                print(f"gloam view: error: {exc}", file=sys.stderr, flush=True)
        keys_move = {"w": 0, "s": 0, "a": 0, "d": 0, "q": 0, "e": 0}
        if state.fly:
            for k, g in (
                ("w", glfw.KEY_W),
                ("s", glfw.KEY_S),
                ("a", glfw.KEY_A),
                ("d", glfw.KEY_D),
                ("q", glfw.KEY_Q),
                ("e", glfw.KEY_E),
            ):
                keys_move[k] = glfw.get_key(handle, g) == glfw.PRESS
            fwd = state.target - state.position
            fwd /= np.linalg.norm(fwd)
            right = np.cross(fwd, (0, 1, 0))
            step = 0.02 * state.distance
            state.target += (
                fwd * (keys_move["w"] - keys_move["s"])
                + right * (keys_move["d"] - keys_move["a"])
                + np.array([0.0, 1.0, 0.0]) * (keys_move["e"] - keys_move["q"])
            ) * step
        save = False
        for key in pressed:
            if key == "quit":
                glfw.set_window_should_close(handle, True)
            elif key == "t":
                state.shadow = (state.shadow + 1) % len(SHADOWS)
            elif key == "y":
                state.next_filter(scene)
            elif key == "g":
                state.fog = (state.fog + 1) % len(FOGS)
            elif key == "h":
                state.fog_planar = not state.fog_planar
            elif key == "n":
                state.env = not state.env
            elif key == "v":
                state.view = (state.view + 1) % len(VIEWS)
            elif key == "o":
                state.overlay = not state.overlay
            elif key == "r":
                state.reset_camera(scene)
            elif key == "f":
                state.fly = not state.fly
            elif key == "m":
                use_interactive = not use_interactive and interactive is not None
            elif key == "p":
                save = True
        fw, fh = glfw.get_framebuffer_size(handle)
        fw, fh = max(fw, 1), max(fh, 1)
        # the renderer's work, with the window's context released
        window.release()
        buffer = None  # a buffer view's (name, preview): what P saves there
        try:
            s = state.apply(scene)
            t0 = time.perf_counter()
            n = interactive if use_interactive else None
            img = renderer.render(s, width=fw, height=fh, samples=n)
            view = VIEWS[state.view]
            if view != "colour":
                buffer = _aov_image(renderer, s, view, fw, fh)
            ms = (time.perf_counter() - t0) * 1000
            desc = state.describe(s) + f"  msaa {n or s.render.samples}"
            if buffer is not None:
                img = _rgb(buffer[1])
            elif save and n not in (None, s.render.samples):
                img = renderer.render(s, width=fw, height=fh)  # the scene's samples
        except GloamError as exc:
            error = str(exc)
            img = np.zeros((fh, fw, 3), np.uint8)
            desc = ""
        if save:
            # what the view shows, as gloam render writes it: the image, or the
            # buffer's preview under gloam render --aov's name for it
            name, data = buffer if buffer is not None else ("", img)
            out = shots / f"screenshot_{shot:03d}{'.' + name if name else ''}.png"
            write_image(out, data)
            if not quiet:
                print(f"gloam view: wrote {out}", file=sys.stderr, flush=True)
            shot += 1
        shown = img
        if state.overlay:
            lines = [f"{ms:.1f} ms  {fw}x{fh}  {desc}"]
            if error:
                lines.append(f"error: {error}"[:160])
            shown = _overlay(np.ascontiguousarray(img), lines)
        window.make_current()
        blit.draw(shown)
        glfw.swap_buffers(handle)
        frame += 1
    return frame, time.perf_counter() - started, shot
