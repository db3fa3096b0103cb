"""Animation (gloam animate), progress lines and inline display."""

from __future__ import annotations

import numpy as np
import pytest

import gloam
from gloam.animation import animate, frame_path, scene_at
from gloam.cli import main
from gloam.errors import SceneError

from .conftest import REPO, scene
from .test_cli import run
from .test_shadows import POINT, reference

TURNTABLE = str(REPO / "examples" / "turntable.toml")


def test_scene_at_interpolates_and_holds():
    s = gloam.load_scene(TURNTABLE)
    a = scene_at(s, 0.0)
    b = scene_at(s, 1.0)  # halfway between the keys at 0 and 2 s
    c = scene_at(s, 5.0)  # past the last key: held
    key = lambda sc: next(x for x in sc.lights if x.name == "key")  # noqa: E731
    assert key(a).position == (-3, 4, -2)
    assert key(b).position == pytest.approx((0, 4, -2))  # smoothstep(0.5) = 0.5
    assert key(c).position == (3, 4, -2)
    assert scene_at(s, 0.5).object("ball").position[2] == pytest.approx(0.5 + 1.5 * 0.15625)
    # the orbit turns the camera about its target, distance kept
    d0 = np.subtract(a.camera.position, a.camera.target)
    d1 = np.subtract(scene_at(s, 2.0).camera.position, s.camera.target)  # the full 90 degrees
    assert np.linalg.norm(d0) == pytest.approx(np.linalg.norm(d1))
    assert d1[0] == pytest.approx(d0[2]) and d1[2] == pytest.approx(-d0[0])


def test_linear_interpolation_and_camera_keys():
    s = scene(
        objects=[{"name": "o", "mesh": "cube"}],
        animation={
            "interpolation": "linear",
            "camera": [
                {"time": 0, "position": [0, 1, 5]},
                {"time": 1, "position": [0, 1, 9], "target": [1, 0, 0]},
            ],
            "objects": {
                "o": [{"time": 0, "rotation": [0, 0, 0]}, {"time": 2, "rotation": [0, 90, 0]}]
            },
        },
    )
    t = scene_at(s, 0.25)
    assert t.camera.position == pytest.approx((0, 1, 6))
    assert t.camera.target == (1, 0, 0)  # one key: held
    assert t.object("o").rotation == pytest.approx((0, 11.25, 0))


def test_camera_orbit_renders_each_shadow_buffer_once(renderer, tmp_path):
    s = reference({**POINT, "shadow": {"filter": "pcf"}})
    before = renderer.stats["shadow_passes"]
    out = animate(renderer, s, str(tmp_path / "f") + "/", frames=6, orbit=60)
    assert out["rendered"] == 6
    assert renderer.stats["shadow_passes"] - before <= 1  # 0 if already cached
    frames = [
        np.asarray(__import__("PIL.Image").Image.open(frame_path(tmp_path / "f", k)))
        for k in range(6)
    ]
    assert not np.array_equal(frames[0], frames[5])  # the camera moved


def test_mp4_has_every_frame(tmp_path):
    out = tmp_path / "orbit.mp4"
    rc = main(
        [
            "animate",
            TURNTABLE,
            "-o",
            str(out),
            "--frames",
            "24",
            "--width",
            "96",
            "--height",
            "64",
            "--samples",
            "1",
            "--orbit",
            "180",
            "-q",
        ]
    )
    assert rc == 0
    import imageio.v2 as iio

    r = iio.get_reader(str(out))
    assert r.count_frames() == 24
    assert r.get_data(0).shape == (64, 96, 3)
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temp left


def test_gif_output(tmp_path):
    out = tmp_path / "a.gif"
    assert (
        main(
            [
                "animate",
                TURNTABLE,
                "-o",
                str(out),
                "--frames",
                "3",
                "--width",
                "48",
                "--height",
                "32",
                "-q",
            ]
        )
        == 0
    )
    from PIL import Image

    assert Image.open(out).n_frames == 3


def test_folder_output_resumes(tmp_path):
    folder = tmp_path / "frames"
    args = [
        "animate",
        TURNTABLE,
        "-o",
        f"{folder}/",
        "--frames",
        "6",
        "--width",
        "48",
        "--height",
        "32",
    ]
    p = run(*args, "-q")
    assert p.returncode == 0, p.stderr
    for k in (2, 4):  # as if killed before these were written
        frame_path(folder, k).unlink()
    kept = frame_path(folder, 0).stat().st_mtime_ns
    p = run(*args)
    assert p.returncode == 0, p.stderr
    assert "6 frames, 2 rendered" in p.stdout
    assert frame_path(folder, 0).stat().st_mtime_ns == kept
    assert "animate: 6/6 frames" in p.stderr  # plain progress lines when not a terminal


@pytest.mark.parametrize(
    "animation, message",
    [
        ({"spin": 3}, "animation.spin: unknown key"),
        (
            {"camera": [{"time": 1, "position": [0, 0, 1]}, {"time": 0.5, "position": [0, 0, 2]}]},
            "keyframe times must increase",
        ),
        ({"objects": {"ghost": [{"time": 0}]}}, "animation.objects: no object is named 'ghost'"),
    ],
)
def test_bad_animation(animation, message):
    with pytest.raises(SceneError, match=message):
        scene(objects=[{"name": "o", "mesh": "cube"}], animation=animation)


def test_bad_output_exits_2(tmp_path):
    p = run("animate", TURNTABLE, "-o", str(tmp_path / "a.avi"))
    assert p.returncode == 2 and "unsupported animation output '.avi'" in p.stderr
    assert not list(tmp_path.iterdir())


def test_render_displays_inline(renderer):
    img = renderer.render(reference(POINT), width=32, height=24)
    png = img._repr_png_()
    assert png.startswith(b"\x89PNG")
    s = reference(POINT)
    assert np.array_equal(gloam.render(s, width=32, height=24), img)  # a Python scene works too


def test_folder_output_renders_again_when_the_scene_changed(tmp_path):
    folder = tmp_path / "frames"
    scene_file = tmp_path / "t.toml"
    text = open(TURNTABLE).read()
    scene_file.write_text(text)
    args = [
        "animate",
        str(scene_file),
        "-o",
        f"{folder}/",
        "--frames",
        "3",
        "--width",
        "48",
        "--height",
        "32",
    ]
    assert run(*args, "-q").returncode == 0
    scene_file.write_text(text.replace("intensity = 30", "intensity = 5"))
    p = run(*args)
    assert p.returncode == 0 and "3 frames, 3 rendered" in p.stdout
    p = run(*args)
    assert "3 frames, 0 rendered" in p.stdout  # unchanged now: all kept
