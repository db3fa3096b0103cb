"""``gloam view`` under Xvfb: scripted and xdotool keys, screenshots against
``gloam render``, live reload, and the no-display error."""

from __future__ import annotations

import os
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
