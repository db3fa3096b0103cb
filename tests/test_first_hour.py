"""What a new user hits in the first hour: every documented command and option
works, mistakes are one line, and the small things behave (the fresh-clone issue)."""

from __future__ import annotations

import subprocess
import sys
import warnings

import numpy as np
import pytest
from PIL import Image

import gloam
from gloam.cli import main

from .conftest import REPO, scene
from .test_cli import SMALL, run
from .test_viewer import display, with_display  # noqa: F401
from .test_viewer import gloam as gloam_cmd

REF = str(REPO / "examples" / "reference.toml")


def one_line_error(p: subprocess.CompletedProcess, *needles: str) -> None:
    assert p.returncode == 2, (p.returncode, p.stderr)
    err = p.stderr.strip()
    assert "Traceback" not in err and len(err.splitlines()) == 1, err
    for n in needles:
        assert n in err, err


# --- -q everywhere ---------------------------------------------------------------------


def test_every_command_takes_q(tmp_path, display):  # noqa: F811
    p = run("info", "-q")
    assert p.returncode == 0 and p.stdout == "" and p.stderr == ""
    shots = tmp_path / "shots"
    p = gloam_cmd("view", REF, "--width", "64", "--height", "36", "--screenshots", str(shots),
                  "--keys", "p quit", "-q", env=with_display(display))  # fmt: skip
    assert p.returncode == 0 and p.stderr == "", p.stderr
    parser_help = run("--help").stdout
    commands = ["render", "demo", "view", "animate", "compare", "info"]
    assert all(c in parser_help for c in commands)
    for c in commands:
        assert "-q" in run(c, "--help").stdout, c
    for tool in (["normalmap", "from-height"], ["envmap", "convert"], ["envmap", "capture"]):
        assert "-q" in run(*tool, "--help").stdout, tool


def test_screenshots_folder_is_created(tmp_path, display):  # noqa: F811
    shots = tmp_path / "new" / "deeper"
    p = gloam_cmd("view", REF, "--width", "64", "--height", "36", "--screenshots", str(shots),
                  "--keys", "p quit", env=with_display(display))  # fmt: skip
    assert p.returncode == 0, p.stderr
    assert (shots / "screenshot_000.png").is_file()


# --- pipes and outputs ----------------------------------------------------------------------


@pytest.mark.parametrize("args", [["info"], ["--help"], ["render", "--help"]])
def test_piped_into_head_exits_quietly(args):
    p = subprocess.run(
        f"{sys.executable} -m gloam.cli {' '.join(args)} | head -c 1",
        shell=True,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert "Traceback" not in p.stderr and "BrokenPipe" not in p.stderr, p.stderr
    assert p.stderr == ""


def test_output_that_cannot_be_written_is_a_one_line_error(tmp_path):
    one_line_error(run("render", REF, "-o", "/proc/x.png", *SMALL), "/proc/x.png", "cannot write")
    folder = tmp_path / "out.png"
    folder.mkdir()
    one_line_error(run("render", REF, "-o", str(folder), *SMALL), "is a folder")
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        probe = ro / "probe"
        try:
            probe.write_text("x")  # root writes anyway: nothing to test then
            probe.unlink()
        except PermissionError:
            one_line_error(run("render", REF, "-o", str(ro / "x.png"), *SMALL), "cannot write")
    finally:
        ro.chmod(0o700)
    assert not [p for p in tmp_path.rglob("*") if p.is_file()]


# --- samples ------------------------------------------------------------------------------


def test_samples_must_be_a_power_of_two_the_gl_supports(tmp_path, renderer):
    out = str(tmp_path / "o.png")
    allowed = renderer.allowed_samples()
    assert allowed[0] == 1 and all(b == 2 * a for a, b in zip(allowed, allowed[1:], strict=False))
    assert allowed[-1] <= renderer.ctx.max_samples < 2 * allowed[-1]
    # the flag is named when the flag set the samples, the scene key when the file did
    p = run("render", REF, "-o", out, "--width", "32", "--height", "18", "--samples", "3")
    one_line_error(p, "--samples: 3 is not a power of two", "allowed here: 1, 2")
    assert "render.samples" not in p.stderr
    toml = tmp_path / "s.toml"
    toml.write_text("[render]\nsamples = 3\n")
    one_line_error(run("render", str(toml), "-o", out), "render.samples", "power of two")
    too_many = str(allowed[-1] * 2)
    p = run("render", REF, "-o", out, "--width", "32", "--height", "18", "--samples", too_many)
    one_line_error(p, f"--samples: {too_many} exceeds this GL's maximum")
    toml.write_text(f"[render]\nsamples = {too_many}\n")
    one_line_error(run("render", str(toml), "-o", out), f"render.samples: {too_many} exceeds")
    p = run("animate", REF, "-o", str(tmp_path / "a.gif"), "--frames", "1", "--samples", too_many)
    one_line_error(p, f"--samples: {too_many} exceeds this GL's maximum")
    with pytest.raises(gloam.GloamError, match="allowed here"):
        renderer.render(scene(), width=8, height=8, samples=int(too_many))


# --- normal map conventions -------------------------------------------------------------------


def test_normalmap_green_has_names_that_are_not_options(tmp_path):
    h = np.zeros((16, 16), np.uint8)
    h[:, 8:] = 255
    Image.fromarray(h).save(tmp_path / "h.png")
    outs = {}
    for green in ("opengl", "directx", "+y", "-y", "OpenGL"):
        out = tmp_path / f"n{len(outs)}.png"
        flag = ["--green", green] if not green.startswith(("+", "-")) else [f"--green={green}"]
        p = run("normalmap", "from-height", str(tmp_path / "h.png"), "-o", str(out), *flag)
        assert p.returncode == 0, p.stderr
        outs[green] = np.asarray(Image.open(out))
    assert (outs["opengl"] == outs["+y"]).all() and (outs["directx"] == outs["-y"]).all()
    assert (outs["OpenGL"] == outs["opengl"]).all()
    one_line_error(
        run(
            "normalmap",
            "from-height",
            str(tmp_path / "h.png"),
            "-o",
            str(tmp_path / "x.png"),
            "--green",
            "up",
        ),  # fmt: skip
        "opengl or directx",
    )
    # the scene key takes the same names
    m = gloam.Material(normal_green="directx")
    assert m.normal_green == "-y" and gloam.Material(normal_green="opengl").normal_green == "+y"


# --- warnings ---------------------------------------------------------------------------------


def test_no_lights_or_no_visible_objects_warn_once_and_render(renderer):
    dark = scene(objects=[{"mesh": "cube"}])
    with pytest.warns(gloam.GloamWarning, match="no lights"):
        img = renderer.render(dark, width=16, height=16, samples=1)
    assert img.shape == (16, 16, 3)
    with pytest.warns(gloam.GloamWarning, match="no visible objects"):
        renderer.render(scene(lights=[{"type": "ambient"}]), width=16, height=16, samples=1)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        renderer.render(
            scene(lights=[{"type": "ambient"}], objects=[{"mesh": "cube"}]), width=8, height=8
        )


def test_cli_warning_is_one_line_and_still_renders(tmp_path):
    toml = tmp_path / "dark.toml"
    toml.write_text('[[objects]]\nmesh = "cube"\n')
    out = tmp_path / "o.png"
    p = run("render", str(toml), "-o", str(out), "--width", "32", "--height", "18", "-q")
    assert p.returncode == 0 and out.is_file()
    assert p.stderr.strip().startswith("gloam: warning:") and "no lights" in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1, p.stderr


# --- compare --------------------------------------------------------------------------------


def test_compare_without_a_shadowed_light_names_the_lights(tmp_path):
    toml = tmp_path / "s.toml"
    toml.write_text(
        '[[lights]]\ntype = "ambient"\n[[lights]]\nname = "key"\ntype = "point"\n'
        'position = [2, 4, 2]\n[[objects]]\nmesh = "plane"\nsize = 5\n'
    )
    p = run("compare", str(toml), "-o", str(tmp_path / "sheet.png"), "--width", "32",
            "--height", "18")  # fmt: skip
    one_line_error(p, "s.toml", "no light has a shadow", "1 (point 'key')", "--light")
    assert not (tmp_path / "sheet.png").exists()


# --- errors name the scene file and the key ------------------------------------------------------


@pytest.mark.parametrize(
    "obj, needles",
    [
        ('mesh = "cube"\nmaterial = { texture = "bad.png" }', ["objects[0].material.texture",
                                                                "not a readable image"]),
        ('mesh = "cube"\nmaterial = { normal_map = "bad.png" }',
         ["objects[0].material.normal_map"]),
        ('mesh = "cube"\nmaterial = { height_map = "bad.png" }',
         ["objects[0].material.height_map"]),
        ('mesh = "bad.obj"', ["objects[0].mesh", "not a valid OBJ file", "vertex"]),
        ('mesh = "folder.obj"', ["objects[0].mesh", "is a folder, not a mesh file"]),
        ('mesh = "cube"\nmaterial = { texture = "folder.obj" }', ["is a folder, not an image"]),
    ],
    ids=["texture", "normal_map", "height_map", "bad obj", "folder mesh", "folder texture"],
)  # fmt: skip
def test_bad_files_name_the_scene_and_the_key(tmp_path, obj, needles):
    (tmp_path / "bad.png").write_bytes(b"not an image at all")
    (tmp_path / "bad.obj").write_text("v 0 0 0\nv 1 0 0\nf 1 2 3\n")
    (tmp_path / "folder.obj").mkdir()
    toml = tmp_path / "s.toml"
    toml.write_text(f'[[lights]]\ntype = "ambient"\n[[objects]]\n{obj}\n')
    p = run("render", str(toml), "-o", str(tmp_path / "o.png"), "--width", "16", "--height", "16")
    one_line_error(p, "s.toml: ", *needles)
    assert "index" not in p.stderr and "out of bounds" not in p.stderr


def test_missing_environment_map_prints_its_path_once(tmp_path):
    p = run("envmap", "convert", str(tmp_path / "nowhere.hdr"), "-o", str(tmp_path / "x.png"),
            "--to", "cross")  # fmt: skip
    one_line_error(p, "file not found")
    assert p.stderr.count("nowhere.hdr") == 1, p.stderr
    toml = tmp_path / "s.toml"
    toml.write_text(
        '[environment]\nmap = "nowhere.hdr"\n[[lights]]\ntype = "ambient"\n'
        '[[objects]]\nmesh = "cube"\n'
    )
    p = run("render", str(toml), "-o", str(tmp_path / "o.png"), "--width", "16", "--height", "16")
    one_line_error(p, "environment.map", "file not found")
    assert p.stderr.count("nowhere.hdr") == 1, p.stderr


# --- animation outputs -------------------------------------------------------------------------


def test_odd_mp4_size_fails_before_rendering(renderer, tmp_path):
    from gloam.animation import animate

    calls = []
    real = renderer.render

    def counting(*a, **k):
        calls.append(1)
        return real(*a, **k)

    renderer.render = counting
    try:
        with pytest.raises(gloam.GloamError, match="even width and height"):
            animate(renderer, gloam.load_scene(REF), str(tmp_path / "a.mp4"), frames=3,
                    width=33, height=18)  # fmt: skip
    finally:
        del renderer.render
    assert calls == [] and not list(tmp_path.iterdir())


def test_gif_is_dithered_with_one_palette_not_banded(tmp_path):
    """The turntable's shaded blue ball in a GIF: averaged over 4 x 4 pixels (as
    the eye does), the dithered frames keep the gradient's levels and stay within
    about one 8-bit step of the render; a per-frame palette without dithering
    bands the ball (measured before the change: 4.6 steps off, levels lost)."""
    from gloam.animation import scene_at

    toml = REPO / "examples" / "turntable.toml"
    out = tmp_path / "t.gif"
    size = ["--width", "640", "--height", "360", "--samples", "1"]
    assert main(["animate", str(toml), "-o", str(out), "--frames", "2", *size, "-q"]) == 0
    with gloam.Renderer() as r:
        ref = r.render(scene_at(gloam.load_scene(toml), 0.0), width=640, height=360, samples=1)
    ref = np.asarray(ref).astype(float)
    with Image.open(out) as im:
        assert im.n_frames == 2  # frame 0 is the scene at t = 0
        gif = np.asarray(im.convert("RGB")).astype(float)

    def box4(a):
        h, w = a.shape[0] // 4 * 4, a.shape[1] // 4 * 4
        return a[:h, :w].reshape(h // 4, 4, w // 4, 4, -1).mean(axis=(1, 3))

    ball = box4((ref[..., 2] > ref[..., 0] + 20).astype(float)[..., None])[..., 0] == 1
    assert ball.sum() > 20  # the ball is there: 4 x 4 blocks all blue

    def levels(a):
        return len(np.unique(np.round(box4(a)[ball][:, 2])))

    assert levels(gif) >= 0.9 * levels(ref), (levels(gif), levels(ref))
    assert np.abs(box4(gif) - box4(ref))[ball].mean() < 1.5


# --- the rendered image in Jupyter ------------------------------------------------------------


def test_only_the_render_itself_displays_as_an_image(renderer):
    img = renderer.render(scene(lights=[{"type": "ambient"}], objects=[{"mesh": "cube"}]),
                          width=16, height=8, samples=1)  # fmt: skip
    assert img._repr_png_().startswith(b"\x89PNG")
    derived = [img.mean(), img / 255.0, img + 1, img[2:5], img.astype(float), img.copy(),
               img.max(axis=2), np.clip(img, 0, 9), img.reshape(-1, 3), abs(img),
               img.T, img.transpose(1, 0, 2), img.ravel(), img.squeeze()]  # fmt: skip
    for d in derived:
        assert type(d) in (np.ndarray, np.float64, np.uint8), type(d)
        assert getattr(d, "_repr_png_", lambda: None)() is None
