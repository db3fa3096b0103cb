"""``gloam view`` under Xvfb: what the window itself shows (the X screen) against
``gloam render``, scripted and xdotool keys, screenshots against ``gloam render``
in each view, the exit summary, live reload, and the no-display error."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from .conftest import REPO

SCENE = REPO / "examples" / "shadows.toml"
SIZE = ["--width", "320", "--height", "180"]


@pytest.fixture(scope="module")
def display():
    pytest.importorskip("glfw")
    if shutil.which("Xvfb") is None:
        pytest.skip("Xvfb is not installed")
    for n in range(90, 120):
        if not Path(f"/tmp/.X11-unix/X{n}").exists() and not Path(f"/tmp/.X{n}-lock").exists():
            break
    proc = subprocess.Popen(
        ["Xvfb", f":{n}", "-screen", "0", "1024x768x24", "-nolisten", "tcp"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    for _ in range(50):
        if Path(f"/tmp/.X11-unix/X{n}").exists():
            break
        time.sleep(0.1)
    probe = subprocess.run(
        [
            sys.executable,
            "-c",
            "import glfw,sys; glfw.ERROR_REPORTING='ignore'; "
            "sys.exit(0 if glfw.init() and glfw.create_window(8, 8, 'p', None, None) else 1)",
        ],
        env={**os.environ, "DISPLAY": f":{n}"},
        timeout=60,
    )
    if probe.returncode != 0:
        proc.terminate()
        pytest.skip("no OpenGL window on Xvfb (GLX libraries missing?)")
    yield f":{n}"
    proc.terminate()
    proc.wait(timeout=10)


def gloam(*args, env=None, **kw):
    return subprocess.run(
        [sys.executable, "-m", "gloam.cli", *args],
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
        **kw,
    )


def with_display(display):
    return {**os.environ, "DISPLAY": display}


def shot(folder: Path, k: int) -> np.ndarray:
    return np.asarray(Image.open(folder / f"screenshot_{k:03d}.png")).astype(int)


def window_geometry(display: str, title: str) -> tuple[int, int, int, int]:
    """(x, y, width, height) of the window called ``title`` on ``display``."""
    env = with_display(display)
    wid = subprocess.run(
        ["xdotool", "search", "--sync", "--onlyvisible", "--name", title],
        env=env, timeout=120, check=True, capture_output=True, text=True,
    ).stdout.split()[0]  # fmt: skip
    out = subprocess.run(
        ["xdotool", "getwindowgeometry", "--shell", wid],
        env=env, timeout=30, check=True, capture_output=True, text=True,
    ).stdout  # fmt: skip
    g = dict(line.split("=", 1) for line in out.split())
    return int(g["X"]), int(g["Y"]), int(g["WIDTH"]), int(g["HEIGHT"])


def grab(display: str, box: tuple[int, int, int, int]) -> np.ndarray:
    """The X screen's pixels in ``box`` (x, y, w, h): what the window shows."""
    from PIL import ImageGrab

    x, y, w, h = box
    return np.asarray(ImageGrab.grab(bbox=(x, y, x + w, y + h), xdisplay=display))[..., :3]


# The window shows the renderer's 8-bit sRGB bytes through an RGB8 texture with
# nearest filtering, no sRGB conversion and a 24-bit visual: it adds nothing to
# them. What remains is gloam render's own tolerance between two processes, the
# 2 steps the screenshot tests allow (a black window is off by up to 255).
WINDOW_TOLERANCE = 2


@pytest.mark.parametrize("api", ["egl", "native"])
def test_the_window_shows_what_gloam_render_gives(display, tmp_path, api):
    """Read the X screen (what a user sees), not the screenshots: the window's
    frame, overlay off (O), equals gloam render of the same camera, size and
    samples, with the window's context on EGL (the default) and on GLX (native,
    the fallback). It was black: the renderer's EGL context could not be made
    current while the window's GLX context was (libglvnd refuses to mix the two
    APIs on a thread), so the renderer drew in the window's context and left its
    depth test on for the window's draw."""
    if shutil.which("xdotool") is None:
        pytest.skip("xdotool is not installed")
    ref_path = tmp_path / "ref.png"
    assert gloam("render", str(SCENE), "-o", str(ref_path), *SIZE, "--samples", "1",
                 "-q").returncode == 0  # fmt: skip
    ref = np.asarray(Image.open(ref_path).convert("RGB")).astype(int)
    scene = tmp_path / "window.toml"
    scene.write_text(SCENE.read_text())
    log = open(tmp_path / "stderr.txt", "w")
    proc = subprocess.Popen(
        [sys.executable, "-m", "gloam.cli", "view", str(scene), *SIZE, "--samples", "1",
         "--keys", "o", "--frames", "100000", "--screenshots", str(tmp_path)],
        env={**with_display(display), "GLOAM_VIEWER_CONTEXT": api}, stderr=log,
    )  # fmt: skip
    diffs: list[np.ndarray] = []
    try:
        box = window_geometry(display, "gloam: window.toml")
        assert box[2:] == (320, 180), box
        deadline = time.time() + 90  # startup: imports, context, shaders
        while time.time() < deadline and proc.poll() is None:
            shown = grab(display, box)
            diff = np.abs(shown.astype(int) - ref)
            if diff.max() <= WINDOW_TOLERANCE:
                diffs.append(diff)
                if len(diffs) == 3:  # and it stays so, frame after frame
                    break
            time.sleep(0.5)
        Image.fromarray(shown).save(tmp_path / "window.png")
        assert proc.poll() is None, "the viewer quit"
    finally:
        if proc.poll() is None:
            proc.terminate()
            proc.wait(timeout=30)
        log.close()
    assert len(diffs) == 3, (
        f"the window is not gloam render's frame: max diff {diff.max()}, mean "
        f"{diff.mean():.1f}, window mean {shown.mean():.1f} (ref {ref.mean():.1f}); "
        f"see {tmp_path / 'window.png'}"
    )


BLIT_CHECK = """
import ctypes, sys
import glfw, moderngl, numpy as np
from _moderngl import DefaultLoader
import gloam
from gloam.viewer import _Blit, _Window

glfw.ERROR_REPORTING = "ignore"
assert glfw.init()
win = _Window(glfw, 64, 48, "blit check")
win.make_current()
ctx = moderngl.create_context(context=DefaultLoader())
blit = _Blit(ctx)
win.release()
r = gloam.Renderer()
r.render(gloam.load_scene(sys.argv[1]), width=64, height=48, samples=1)
assert not win._is_current(), "the renderer's context is current after a render"
win.make_current()
assert win._is_current()
# state another context's user could leave, in raw GL (moderngl's cache knows none of it)
gl = ctypes.CDLL("libGL.so.1")
other = ctx.simple_framebuffer((8, 8))
prog = ctx.program(vertex_shader="#version 330 core\\nvoid main() { gl_Position = vec4(0); }",
                   fragment_shader="#version 330 core\\nout vec4 c; void main() { c = vec4(0); }")
ctx.screen.use()
ctx.clear(0.0, 0.0, 0.0, depth=0.0)  # a depth test fails everywhere
for cap in (0x0B71, 0x0B44, 0x0BE2, 0x0C11, 0x0B90, 0x8037, 0x3000):
    gl.glEnable(cap)  # depth, cull, blend, scissor, stencil, polygon offset, clip distance 0
gl.glDepthFunc(0x0200)  # GL_NEVER
gl.glStencilFunc(0x0200, 0, 0xFF)
gl.glCullFace(0x0408)  # GL_FRONT_AND_BACK
gl.glBlendFunc(0, 0)
gl.glScissor(0, 0, 1, 1)
gl.glViewport(0, 0, 1, 1)
gl.glColorMask(0, 0, 0, 0)
ctx.sampler(filter=(moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)).use(0)  # incomplete
gl.glUseProgram(prog.glo)
gl.glActiveTexture(0x84C0 + 5)
gl.glBindFramebuffer(0x8D40, other.glo)
img = np.random.default_rng(1).integers(0, 256, (48, 64, 3), dtype=np.uint8)
blit.draw(img)
got = np.frombuffer(ctx.screen.read(components=3, alignment=1), np.uint8).reshape(48, 64, 3)
d = np.abs(got[::-1].astype(int) - img)  # the back buffer, before the swap
print(win.api, int(d.max()), int((d > 0).any(-1).sum()))
"""


@pytest.mark.parametrize("api", ["egl", "native"])
def test_the_windows_draw_sets_all_the_state_it_needs(display, api):
    """The window's draw holds whatever state its context was left in: after a
    render (the renderer's context current) and raw GL calls moderngl's cache
    does not know about (depth test with GL_NEVER, culling of both faces, blend
    to zero, a 1-pixel scissor and viewport, colour mask off, an incomplete
    sampler, another framebuffer bound), the back buffer holds a random image
    byte for byte (no conversion on the way: 0 steps)."""
    p = subprocess.run(
        [sys.executable, "-c", BLIT_CHECK, str(SCENE)],
        env={**with_display(display), "GLOAM_VIEWER_CONTEXT": api},
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert p.returncode == 0, p.stderr
    got_api, max_diff, differing = p.stdout.split()
    assert got_api == api
    assert (int(max_diff), int(differing)) == (0, 0), p.stdout


def test_exit_summary_says_frames_fps_and_screenshots(display, tmp_path):
    """Without keys the viewer used to write nothing and print nothing."""
    shots = tmp_path / "shots"
    p = gloam("view", str(SCENE), *SIZE, "--frames", "5", "--screenshots", str(shots),
              env=with_display(display))  # fmt: skip
    assert p.returncode == 0, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1, p.stderr
    m = re.fullmatch(r"gloam view: 5 frames in (\d+\.\d\d) s \((\d+\.\d) fps\), (.*)", lines[0])
    assert m, lines[0]
    seconds, fps = float(m[1]), float(m[2])  # printed to 0.01 s and 0.1 fps
    assert seconds > 0.005 and 5 / (seconds + 0.005) - 0.05 <= fps <= 5 / (seconds - 0.005) + 0.05
    assert m[3] == f"no screenshots (P writes them to {shots})"
    p = gloam("view", str(SCENE), *SIZE, "--frames", "5", "--keys", "p p",
              "--screenshots", str(shots), env=with_display(display))  # fmt: skip
    assert p.returncode == 0, p.stderr
    assert p.stderr.strip().splitlines()[-1].endswith(f", 2 screenshots written to {shots}")
    assert sorted(x.name for x in shots.iterdir()) == ["screenshot_000.png", "screenshot_001.png"]
    q = gloam("view", str(SCENE), *SIZE, "--frames", "2", "-q", env=with_display(display))
    assert q.returncode == 0 and q.stderr == "", q.stderr


def test_p_saves_what_each_view_shows_as_gloam_render_writes_it(display, tmp_path):
    """P saves what the view shows (the key help says so): gloam render's image
    in the colour view, and in the depth, normal and visibility views the
    preview PNG gloam render --aov writes for that buffer, under its name."""
    shots = tmp_path / "shots"
    p = gloam("view", str(SCENE), *SIZE, "--screenshots", str(shots),
              "--keys", "p v p v p v p v p quit", "-q", env=with_display(display))  # fmt: skip
    assert p.returncode == 0, p.stderr
    ref = tmp_path / "ref.png"
    assert gloam("render", str(SCENE), "-o", str(ref), *SIZE, "--aov",
                 "depth,normal,visibility", "-q").returncode == 0  # fmt: skip
    pairs = {
        "screenshot_000.png": "ref.png",
        "screenshot_001.depth.png": "ref.depth.png",
        "screenshot_002.normal.png": "ref.normal.png",
        "screenshot_003.visibility1.png": "ref.visibility1.png",  # light 1 (0 is ambient)
    }
    assert sorted(x.name for x in shots.iterdir()) == sorted(
        [*pairs, "screenshot_004.shadowbuffer.png"]
    )
    for name, twin in pairs.items():
        a, b = Image.open(shots / name), Image.open(tmp_path / twin)
        assert (a.mode, a.size) == (b.mode, b.size), name
        d = np.abs(np.asarray(a).astype(int) - np.asarray(b).astype(int))
        assert d.max() <= WINDOW_TOLERANCE, (name, d.max())
    colour, depth = shot(shots, 0), np.asarray(Image.open(shots / "screenshot_001.depth.png"))
    assert depth.shape != colour.shape  # a grey buffer, not the colour image
    sb = Image.open(shots / "screenshot_004.shadowbuffer.png")
    assert sb.size == (320, 180) and np.asarray(sb).std() > 5


def test_scripted_keys_change_what_the_screenshots_show(display, tmp_path):
    p = gloam(
        "view",
        str(SCENE),
        *SIZE,
        "--screenshots",
        str(tmp_path),
        "--keys",
        "p t p g g g g p quit",
        env=with_display(display),
    )
    assert p.returncode == 0, p.stderr
    ref = tmp_path / "ref.png"
    assert gloam("render", str(SCENE), "-o", str(ref), *SIZE, "-q").returncode == 0
    first, no_shadow, fogged = shot(tmp_path, 0), shot(tmp_path, 1), shot(tmp_path, 2)
    assert np.abs(first - np.asarray(Image.open(ref)).astype(int)).max() <= 2
    ground_shadow = (slice(110, 150), slice(190, 240))  # the ball's shadow on the ground
    assert np.abs(no_shadow[ground_shadow] - first[ground_shadow]).max() > 60
    far = (slice(0, 40), slice(0, 320))  # the background, far away
    assert np.abs(fogged[far] - no_shadow[far]).mean() > 40


def test_msaa_key_and_screenshots_keep_the_scenes_samples(display, tmp_path):
    """The window renders at --samples 1 (the default on a software renderer); M
    switches to the scene's (examples/shadows.toml: 4); a screenshot in either
    mode has gloam render's pixels, the scene's samples."""
    p = gloam("view", str(SCENE), *SIZE, "--samples", "1", "--screenshots", str(tmp_path),
              "--keys", "p m p quit", env=with_display(display))  # fmt: skip
    assert p.returncode == 0, p.stderr
    ref, one = tmp_path / "ref.png", tmp_path / "one.png"
    assert gloam("render", str(SCENE), "-o", str(ref), *SIZE, "-q").returncode == 0
    assert gloam("render", str(SCENE), "-o", str(one), *SIZE, "--samples", "1",
                 "-q").returncode == 0  # fmt: skip
    ref_img = np.asarray(Image.open(ref)).astype(int)
    # the scene's MSAA shows: a screenshot of the 1-sample window frame would differ
    assert np.abs(ref_img - np.asarray(Image.open(one)).astype(int)).max() > 20
    for k in (0, 1):
        assert np.abs(shot(tmp_path, k) - ref_img).max() <= 2, k


def test_xdotool_reload_and_a_broken_edit(display, tmp_path):
    if shutil.which("xdotool") is None:
        pytest.skip("xdotool is not installed")
    scene = tmp_path / "scene.toml"
    text = SCENE.read_text()
    scene.write_text(text)
    log = open(tmp_path / "stderr.txt", "w")
    env = with_display(display)
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "gloam.cli",
            "view",
            str(scene),
            *SIZE,
            "--screenshots",
            str(tmp_path),
        ],
        env=env,
        stderr=log,
    )

    def key(name: str, expect_shot: int | None = None) -> None:
        wid = subprocess.run(
            ["xdotool", "search", "--sync", "--name", "gloam: scene.toml"],
            env=env,
            timeout=60,
            check=True,
            capture_output=True,
            text=True,
        ).stdout.split()[0]
        for _attempt in range(5):  # no window manager: focus, then type (XTEST)
            focus = subprocess.run(
                ["xdotool", "windowfocus", wid], env=env, timeout=30, capture_output=True
            )
            sent = subprocess.run(
                ["xdotool", "key", name], env=env, timeout=30, capture_output=True
            )
            if focus.returncode == 0 and sent.returncode == 0:
                break
            time.sleep(0.5)
        else:
            raise AssertionError(f"xdotool could not send {name}: {sent.stderr!r}")
        if expect_shot is not None:
            deadline = time.time() + 30
            while not (tmp_path / f"screenshot_{expect_shot:03d}.png").exists():
                assert time.time() < deadline, "no screenshot"
                assert proc.poll() is None, "the viewer quit"
                time.sleep(0.1)
            time.sleep(0.3)  # written atomically; let the frame finish

    try:
        key("p", 0)
        scene.write_text(text.replace("intensity = 30", "intensity = 30\ncolor = [1.0, 0.2, 0.2]"))
        # the viewer says when it has reloaded (a fixed wait lost the race on a
        # loaded machine: the second screenshot was taken before the reload)
        deadline = time.time() + 30
        while "gloam view: reloaded" not in (tmp_path / "stderr.txt").read_text():
            assert time.time() < deadline, "no reload"
            assert proc.poll() is None, "the viewer quit"
            time.sleep(0.1)
        time.sleep(0.3)  # the reloaded scene's frame
        key("p", 1)
        scene.write_text(text.replace("[camera]", "[camera\n"))  # broken TOML
        time.sleep(1.5)
        key("p", 2)
        assert proc.poll() is None  # still alive
        key("Escape")
        assert proc.wait(timeout=30) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
        log.close()
    a, b, c = shot(tmp_path, 0), shot(tmp_path, 1), shot(tmp_path, 2)
    red = (b[..., 0] - b[..., 1]).mean() - (a[..., 0] - a[..., 1]).mean()
    assert red > 20  # the light turned red on reload
    assert np.array_equal(b, c)  # the broken edit kept the last good scene
    err = (tmp_path / "stderr.txt").read_text()
    assert "reloaded" in err and "invalid TOML" in err


def test_no_display_is_one_line_and_exit_2(tmp_path):
    pytest.importorskip("glfw")
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    p = gloam("view", str(SCENE), env=env)
    assert p.returncode == 2
    assert "use gloam render" in p.stderr and len(p.stderr.strip().splitlines()) == 1


def test_help_lists_the_keys():
    p = gloam("view", "--help")
    assert p.returncode == 0
    for word in ("orbit", "shadow technique", "fog", "screenshot", "Esc"):
        assert word in p.stdout


def test_y_starts_from_the_scenes_filter_and_every_press_changes_it(display, tmp_path):
    """The scene's own filter until Y is pressed, then the next one in turn (the
    first press used to pick pcss, the third of three, and on a pcss scene change
    nothing)."""
    scene = gloam_scene_with_filter(tmp_path, "pcss")
    p = gloam("view", str(scene), *SIZE, "--screenshots", str(tmp_path), "--keys",
              "p y p quit", env=with_display(display))  # fmt: skip
    assert p.returncode == 0, p.stderr
    for k, filt in ((0, "pcss"), (1, "vsm")):
        ref = tmp_path / f"ref{k}.png"
        r = gloam("render", str(scene), "-o", str(ref), *SIZE, "-q", "--set",
                  f"lights[1].shadow.filter={filt}")  # fmt: skip
        assert r.returncode == 0, r.stderr
        assert np.abs(shot(tmp_path, k) - np.asarray(Image.open(ref)).astype(int)).max() <= 2
    assert np.abs(shot(tmp_path, 1) - shot(tmp_path, 0)).max() > 20


def gloam_scene_with_filter(folder: Path, filt: str) -> Path:
    text = (REPO / "examples" / "shadows.toml").read_text()
    out = folder / "scene.toml"
    out.write_text(text.replace('filter = "pcss"', f'filter = "{filt}"'))
    return out
