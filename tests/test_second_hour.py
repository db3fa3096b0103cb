"""What a new user hits in the hour after the quick start (issue #30): the
small things that must behave."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from PIL import Image

import gloam

from .conftest import REPO
from .test_cli import run
from .test_viewer import display  # noqa: F401

REF = str(REPO / "examples" / "reference.toml")  # 1280x720


# --- --width alone keeps the aspect ratio -------------------------------------------------


@pytest.mark.parametrize(
    "flags, size",
    [
        (["--width", "64"], (64, 36)),
        (["--height", "27"], (48, 27)),
        (["--width", "50"], (50, 28)),  # 28.125 rounds to 28
        (["--width", "64", "--height", "64"], (64, 64)),  # both: that size, no warning
    ],
)
def test_one_size_flag_keeps_the_scenes_aspect(tmp_path, flags, size):
    out = tmp_path / "w.png"
    p = run("render", REF, "-o", str(out), "--samples", "1", *flags)
    assert p.returncode == 0, p.stderr
    assert "warning" not in p.stderr
    assert Image.open(out).size == size


def test_the_api_keeps_the_aspect_too(renderer):
    s = gloam.load_scene(REF)
    assert renderer.render(s, width=64, samples=1).shape == (36, 64, 3)
    assert renderer.render(s, height=18, samples=1).shape == (18, 32, 3)
    assert renderer.render_aovs(s, ["depth"], width=32)["depth"].shape == (18, 32)
    assert s.render.frame_size() == (1280, 720)
    assert s.render.frame_size(1, None) == (1, 1)  # never 0 rows


def test_another_aspect_keeps_the_vertical_field_of_view(renderer):
    """Given both sizes with another aspect, the vertical fov holds: the ball
    covers the same share of the image's height in a wide and a narrow frame."""
    s = gloam.Scene(
        camera=gloam.Camera(position=(0, 0, 5), target=(0, 0, 0), fov=40),
        objects=[gloam.SceneObject(mesh="sphere", radius=1.0, segments=64, rings=32)],
    )
    rows = []
    for w in (48, 96, 160):
        ids = renderer.render_aovs(s, ["id"], width=w, height=72)["id"]
        rows.append(int((ids[:, w // 2] > 0).sum()))
    # the sphere's angular radius asin(1/5) over the half fov 20 degrees
    expected = 72 * np.tan(np.arcsin(0.2)) / np.tan(np.radians(20))
    assert max(rows) - min(rows) <= 1, rows
    assert abs(rows[0] - expected) <= 2, (rows, expected)


# --- a camera inside a primitive -------------------------------------------------------------


@pytest.mark.parametrize(
    "obj",
    [
        {"mesh": "cube", "size": 4},
        {"mesh": "sphere", "radius": 3},
        {"mesh": "cylinder", "radius": 3, "height": 8, "position": (0, 1, 0)},
        {"mesh": "cube", "size": 1, "scale": (10, 10, 10)},
    ],
)
def test_a_camera_inside_a_primitive_is_warned_about(renderer, obj):
    s = gloam.Scene(
        camera=gloam.Camera(position=(0, 0.5, 0.5), target=(0, 0, -1)),
        lights=[gloam.PointLight(position=(0, 0, 0))],
        objects=[gloam.SceneObject(**obj)],
    )
    with pytest.warns(gloam.GloamWarning, match=r"objects\[0\]: the camera is inside this"):
        renderer.render(s, width=16, height=9, samples=1)


def test_a_camera_outside_primitives_is_not_warned_about(renderer):
    s = gloam.load_scene(REF)  # the camera is inside no object's volume
    with warnings.catch_warnings():
        warnings.simplefilter("error", gloam.GloamWarning)
        renderer.render(s, width=16, height=9, samples=1)
    # a ground plane under the camera is no volume, nor a torus's hole
    s = gloam.Scene(
        camera=gloam.Camera(position=(0, 0.0, 0.0), target=(0, 0, -1)),
        lights=[gloam.PointLight()],
        objects=[gloam.SceneObject(mesh="torus", radius=2, tube=0.3),
                 gloam.SceneObject(mesh="plane", size=100)],
    )  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("error", gloam.GloamWarning)
        renderer.render(s, width=16, height=9, samples=1)


# --- --set KEY=VALUE -----------------------------------------------------------------------

SHADOWS = str(REPO / "examples" / "shadows.toml")


def test_set_changes_a_key_as_the_file_would(tmp_path):
    """``--set lights[1].shadow.filter=msm`` renders what a copied file with that
    key renders: the same pixels."""
    text = (REPO / "examples" / "shadows.toml").read_text()
    s = gloam.load_scene(SHADOWS)
    assert s.lights[1].shadow.filter != "msm"
    edited = gloam.load_scene(SHADOWS, {"lights[1].shadow.filter": "msm"})
    assert edited.lights[1].shadow.filter == "msm"
    small = ["--width", "64", "--samples", "1"]
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    p = run("render", SHADOWS, "-o", str(a), *small, "--set", "lights[1].shadow.filter=msm",
            "--set", "objects.ball.position=[0.5, 0.5, 0.5]")  # fmt: skip
    assert p.returncode == 0, p.stderr
    copy = tmp_path / "copy.toml"
    data = gloam.load_scene(SHADOWS, {"lights[1].shadow.filter": "msm",
                                      "objects.ball.position": [0.5, 0.5, 0.5]})  # fmt: skip
    gloam.save_scene(data, copy)
    assert run("render", str(copy), "-o", str(b), *small).returncode == 0
    assert np.array_equal(np.asarray(Image.open(a)), np.asarray(Image.open(b)))
    assert text == (REPO / "examples" / "shadows.toml").read_text()  # the file is untouched


@pytest.mark.parametrize(
    "flag, needles",
    [
        ("lights[1].shadow.filter=soft", ["lights[1].shadow.filter", "soft"]),
        ("objects.nobody.position=[0,0,0]", ["no object named 'nobody'"]),
        ("fog", ["expected KEY=VALUE"]),
        ("lights[9].intensity=2", ["index 9"]),
    ],
)
def test_a_bad_set_is_one_line(tmp_path, flag, needles):
    out = tmp_path / "x.png"
    p = run("render", SHADOWS, "-o", str(out), "--width", "16", "--set", flag)
    assert p.returncode == 2, p.stderr
    err = p.stderr.strip()
    assert "Traceback" not in err and len(err.splitlines()) == 1, err
    for n in needles:
        assert n in err, err
    assert not out.exists()


def test_set_works_for_demo_animate_and_compare(tmp_path):
    p = run("demo", "-o", str(tmp_path / "d.png"), "--width", "32", "--samples", "1",
            "--set", "fog.mode=exp", "--set", "lights[1].shadow.filter=pcf")  # fmt: skip
    assert p.returncode == 0, p.stderr
    p = run("animate", SHADOWS, "-o", str(tmp_path / "a.gif"), "--frames", "2", "--width", "32",
            "--samples", "1", "--set", "camera.orbit=20", "-q")  # fmt: skip
    assert p.returncode == 0, p.stderr
    p = run("compare", SHADOWS, "-o", str(tmp_path / "c.png"), "--width", "32", "--height", "18",
            "--techniques", "hard", "--frames", "1", "--reference-samples", "4",
            "--set", "lights[1].radius=0", "-q")  # fmt: skip
    assert p.returncode == 0, p.stderr


# --- a Renderer whose context another API's context blocks ----------------------------------

FOREIGN = r"""
import sys, glfw, gloam
glfw.init()
glfw.window_hint(glfw.VISIBLE, False)
glfw.window_hint(glfw.CONTEXT_CREATION_API, glfw.NATIVE_CONTEXT_API)  # GLX
glfw.window_hint(glfw.CONTEXT_VERSION_MAJOR, 3)
glfw.window_hint(glfw.CONTEXT_VERSION_MINOR, 3)
glfw.window_hint(glfw.OPENGL_PROFILE, glfw.OPENGL_CORE_PROFILE)
win = glfw.create_window(64, 64, "foreign", None, None)
if sys.argv[1] == "before":   # a GLX context current when the Renderer is made
    glfw.make_context_current(win)
    try:
        gloam.Renderer()
    except gloam.GLUnavailableError as exc:
        print("refused:", exc)
else:                         # made current between two frames
    r = gloam.Renderer()
    s = gloam.Scene(objects=[gloam.SceneObject(mesh="cube")], lights=[gloam.PointLight()])
    r.render(s, width=8, height=8)
    r.ctx.__exit__(None, None, None)  # EGL released (GLX over a current EGL context: BadAccess)
    glfw.make_context_current(win)
    try:
        r.render(s, width=8, height=8)
    except gloam.GloamError as exc:
        print("refused:", exc)
    glfw.make_context_current(None)
    print("after release:", r.render(s, width=8, height=8).shape)
"""


@pytest.mark.parametrize("when", ["before", "between"])
def test_a_foreign_context_is_an_error_not_a_wrong_frame(display, when):  # noqa: F811
    """libglvnd silently refuses to make an EGL context current while a GLX one
    is (the viewer's black window): the Renderer says so instead of drawing into
    the other context."""
    import os
    import subprocess
    import sys

    p = subprocess.run([sys.executable, "-c", FOREIGN, when], capture_output=True, text=True,
                       timeout=120, env={**os.environ, "DISPLAY": display})  # fmt: skip
    assert p.returncode == 0, p.stderr
    assert "refused: this Renderer's OpenGL context could not be made current" in p.stdout, p.stdout
    if when == "between":
        assert "after release: (8, 8, 3)" in p.stdout
