"""``gloam view``: an interactive window on a scene (glfw; ``pip install 'gloam[viewer]'``).

Frames come from the same :class:`gloam.Renderer` as ``gloam render`` (offscreen,
then shown in the window), so a screenshot has exactly the pixels ``gloam
render`` gives for that camera and size. The scene file is watched: an edit is
loaded on the next frame with the camera kept; a broken edit keeps the last good
scene and shows the error.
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
    ("Y", "shadow-map filter: hard, pcf, pcss"),
    ("G", "fog: scene, none, linear, exp, exp2, height, volumetric"),
    ("H", "fog distance: radial, planar"),
    ("N", "environment map on/off"),
    ("V", "view: colour, depth, normal, visibility, shadow buffer"),
    ("P", "save a screenshot (what gloam render gives for this camera)"),
    ("O", "overlay on/off"),
    ("M", "MSAA: the viewer's samples (1 on a software renderer) / the scene's"),
    ("R", "reset the camera"),
    ("Esc", "quit"),
]
SHADOWS = ("scene", "none", "map", "planar", "raytraced")
FILTERS = ("hard", "pcf", "pcss")
FOGS = ("scene", "none", "linear", "exp", "exp2", "height", "volumetric")
VIEWS = ("colour", "depth", "normal", "visibility", "shadow buffer")


def keys_help() -> str:
    return "keys:\n" + "\n".join(f"  {k:<18} {v}" for k, v in KEYS)


class ViewState:
    """What the keys changed: applied to the loaded scene every frame."""

    def __init__(self, scene) -> None:
        self.shadow = 0
        self.filter = 1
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
        if technique != "scene":
            s = with_shadows(s, technique, FILTERS[self.filter])
        elif self.filter != 1:
            s = with_map_filter(s, FILTERS[self.filter])
        if FOGS[self.fog] != "scene":
            s = apply_fog_override(s, FOGS[self.fog])
        if s.fog is not None and self.fog_planar:
            s.fog = s.fog.model_copy(update={"distance": "planar"})
        if not self.env:
            s = without_environment(s)
        return s

    def describe(self, scene) -> str:
        shadows = sorted(
            {
                getattr(x, "shadow", None).technique
                for x in scene.lights
                if getattr(x, "shadow", None) is not None
            }
        ) or ["none"]
        fog = scene.fog.mode + f" ({scene.fog.distance})" if scene.fog else "none"
        env = scene.environment is not None
        return (
            f"shadows {'/'.join(shadows)} [{FILTERS[self.filter]}]  fog {fog}  "
            f"env {'on' if env else 'off'}  view {VIEWS[self.view]}"
        )


def _aov_image(renderer, scene, view: str, w: int, h: int) -> np.ndarray | None:
    from .outputs import aov_preview

    if view == "depth":
        return np.repeat(
            aov_preview(
                "depth", renderer.render_aovs(scene, ["depth"], width=w, height=h)["depth"]
            )[..., None],
            3,
            2,
        )
    if view == "normal":
        n = renderer.render_aovs(scene, ["normal"], width=w, height=h)["normal"]
        return aov_preview("normal", n)
    if view == "visibility":
        vis = renderer.render_aovs(scene, ["visibility"], width=w, height=h)
        keys = sorted(k for k in vis if k.startswith("visibility"))
        if not keys:
            return None
        return np.repeat(np.round(vis[keys[0]] * 255).astype(np.uint8)[..., None], 3, 2)
    if view == "shadow buffer":
        cached_maps = renderer.feature("shadows").maps.maps.values()
        maps = [m for cached in cached_maps for m in cached.values()]
        if not maps:
            return None
        depth = np.frombuffer(maps[-1].texture.read(), "f4").reshape(maps[-1].frustum.atlas[::-1])
        img = np.round((1 - depth[::-1]) ** 0.5 * 255).astype(np.uint8)
        from PIL import Image

        return np.asarray(Image.fromarray(img).convert("RGB").resize((w, h)))
    return None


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
    no messages on reloads and screenshots (errors are still printed).
    ``samples``: MSAA samples of the window's frames (default: 1 on a software
    renderer, where 4x MSAA costs half the frame rate, else the scene's); the M
    key switches to the scene's and back. Screenshots always have the scene's."""
    try:
        import glfw
    except ImportError:
        raise GloamError("the viewer needs glfw: pip install 'gloam[viewer]'") from None
    import moderngl

    from .images import write_image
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
    glfw.window_hint(glfw.CONTEXT_VERSION_MAJOR, 3)
    glfw.window_hint(glfw.CONTEXT_VERSION_MINOR, 3)
    glfw.window_hint(glfw.OPENGL_PROFILE, glfw.OPENGL_CORE_PROFILE)
    glfw.window_hint(glfw.RESIZABLE, True)
    window = glfw.create_window(width, height, f"gloam: {path.name}", None, None)
    if not window:
        glfw.terminate()
        raise GloamError("could not open a window with OpenGL 3.3; use gloam render")
    glfw.make_context_current(window)
    glfw.swap_interval(0)
    wctx = moderngl.create_context()
    prog = wctx.program(
        vertex_shader="""#version 330 core
        out vec2 uv;
        void main() {
            vec2 p = vec2(float((gl_VertexID & 1) << 2) - 1.0, float((gl_VertexID & 2) << 1) - 1.0);
            uv = vec2(p.x * 0.5 + 0.5, 0.5 - p.y * 0.5);
            gl_Position = vec4(p, 0.0, 1.0);
        }""",
        fragment_shader="""#version 330 core
        uniform sampler2D image; in vec2 uv; out vec4 color;
        void main() { color = texture(image, uv); }""",
    )
    vao = wctx.vertex_array(prog, [])
    tex = None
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

    glfw.set_key_callback(window, on_key)
    glfw.set_mouse_button_callback(window, on_button)
    glfw.set_cursor_pos_callback(window, on_move)
    glfw.set_scroll_callback(window, on_scroll)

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
    renderer = Renderer()
    from .devices import is_software

    interactive = samples if samples is not None else (
        1 if is_software(str(renderer.info()["renderer"])) else None
    )  # fmt: skip
    use_interactive = interactive is not None
    try:
        while not glfw.window_should_close(window):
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
                    keys_move[k] = glfw.get_key(window, g) == glfw.PRESS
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
                    glfw.set_window_should_close(window, True)
                elif key == "t":
                    state.shadow = (state.shadow + 1) % len(SHADOWS)
                elif key == "y":
                    state.filter = (state.filter + 1) % len(FILTERS)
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
            fw, fh = glfw.get_framebuffer_size(window)
            fw, fh = max(fw, 1), max(fh, 1)
            try:
                s = state.apply(scene)
                t0 = time.perf_counter()
                n = interactive if use_interactive else None
                img = renderer.render(s, width=fw, height=fh, samples=n)
                view = VIEWS[state.view]
                if view != "colour":
                    img = _aov_image(renderer, s, view, fw, fh)
                    if img is None:
                        img = renderer.render(s, width=fw, height=fh)
                ms = (time.perf_counter() - t0) * 1000
                desc = state.describe(s) + f"  msaa {n or s.render.samples}"
                if save and view == "colour" and n not in (None, s.render.samples):
                    img = renderer.render(s, width=fw, height=fh)  # the scene's samples
            except GloamError as exc:
                error = str(exc)
                img = np.zeros((fh, fw, 3), np.uint8)
                desc = ""
            if save:
                out = shots / f"screenshot_{shot:03d}.png"
                write_image(out, img)
                if not quiet:
                    print(f"gloam view: wrote {out}", file=sys.stderr, flush=True)
                shot += 1
            shown = img
            if state.overlay:
                lines = [f"{ms:.1f} ms  {fw}x{fh}  {desc}"]
                if error:
                    lines.append(f"error: {error}"[:160])
                shown = _overlay(np.ascontiguousarray(img), lines)
            glfw.make_context_current(window)
            if tex is None or tex.size != (fw, fh):
                if tex is not None:
                    tex.release()
                tex = wctx.texture((fw, fh), 3)
            tex.write(np.ascontiguousarray(shown).tobytes())
            wctx.screen.use()
            wctx.viewport = (0, 0, fw, fh)
            tex.use(0)
            vao.render(vertices=3)
            glfw.swap_buffers(window)
            frame += 1
    finally:
        renderer.close()
        glfw.make_context_current(window)
        if tex is not None:
            tex.release()
        vao.release()
        prog.release()
        glfw.destroy_window(window)
        glfw.terminate()
    return 0
