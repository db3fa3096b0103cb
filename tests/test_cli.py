"""The command line: outputs, AOV files, and exit code 2 with no file on bad input."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from gloam.cli import main

from .conftest import REPO

SMALL = ["--width", "96", "--height", "64", "--samples", "1"]


def run(*args) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "gloam.cli", *args], capture_output=True, text=True, timeout=120
    )


def test_render_writes_png_and_aovs(tmp_path):
    out = tmp_path / "ref.png"
    rc = main(
        [
            "render",
            str(REPO / "examples" / "reference.toml"),
            "-o",
            str(out),
            *SMALL,
            "--aov",
            "depth,normal,albedo",
            "-q",
        ]
    )
    assert rc == 0
    from PIL import Image

    assert Image.open(out).size == (96, 64)
    depth = np.load(tmp_path / "ref.depth.npy")
    assert depth.shape == (64, 96) and depth.dtype == np.float32
    assert np.isfinite(depth).any() and np.isinf(depth).any()  # ground and sky
    for name in ("depth", "normal", "albedo"):
        assert (tmp_path / f"ref.{name}.png").is_file()
    assert not list(tmp_path.glob("*.tmp"))


BAD_SCENES = {
    "unknown key": (
        "[render]\nwidht = 3\n",
        "bad.toml: render.widht: unknown key (did you mean 'width'?)",
    ),
    "wrong type": (
        '[camera]\nfov = "wide"\n',
        "bad.toml: camera.fov: expected a number, got 'wide'",
    ),
    "out of range": (
        '[[lights]]\ntype = "spot"\nouter = 120\n',
        "bad.toml: lights[0].outer: expected a value < 90",
    ),
    "missing mesh": (
        '[[objects]]\nmesh = "nowhere.obj"\n',
        "bad.toml: objects[0].mesh: file not found",
    ),
    "bad toml": ("[camera\n", "bad.toml: invalid TOML"),
    "bad fog": ('[fog]\nmode = "linear"\nstart = 9\nend = 3\n', "bad.toml: fog: end (3.0) must be"),
    "fog mode": ('[fog]\nmode = "smog"\n', "bad.toml: fog.mode: expected 'linear'"),
}


@pytest.mark.parametrize("case", sorted(BAD_SCENES))
def test_scene_errors_exit_2_with_one_line_and_no_output(tmp_path, case):
    text, expected = BAD_SCENES[case]
    (tmp_path / "bad.toml").write_text(text)
    out = tmp_path / "out.png"
    p = run("render", str(tmp_path / "bad.toml"), "-o", str(out))
    assert p.returncode == 2
    assert expected in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1 and "Traceback" not in p.stderr
    assert list(tmp_path.iterdir()) == [tmp_path / "bad.toml"]  # nothing written


def test_output_errors_exit_2(tmp_path):
    scene = str(REPO / "examples" / "reference.toml")
    p = run("render", scene, "-o", str(tmp_path / "out.xyz"))
    assert p.returncode == 2 and "unsupported output format '.xyz'" in p.stderr
    p = run("render", scene, "-o", str(tmp_path / "no" / "out.png"))
    assert p.returncode == 2 and "does not exist" in p.stderr
    p = run("render", scene, "-o", str(tmp_path / "o.png"), "--aov", "dept")
    assert p.returncode == 2 and "unknown AOV 'dept'" in p.stderr
    p = run("render", str(tmp_path / "none.toml"), "-o", str(tmp_path / "o.png"))
    assert p.returncode == 2 and "scene file not found" in p.stderr
    assert not list(tmp_path.iterdir())


def test_demo_and_info(tmp_path):
    out = tmp_path / "demo.png"
    assert main(["demo", "-o", str(out), *SMALL, "-q"]) == 0
    from PIL import Image

    img = np.asarray(Image.open(out))
    assert img.shape == (64, 96, 3) and img.std() > 10
    p = run("info")
    assert p.returncode == 0
    for key in ("renderer", "gl version", "max texture size", "max samples", "backend"):
        assert key in p.stdout


def test_no_gl_gives_one_line_and_exit_2(monkeypatch, capsys):
    import gloam.context as c

    monkeypatch.setenv("GLOAM_BACKEND", "no-such-backend")
    assert main(["info"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("gloam: error: no usable OpenGL 3.3 context") and "apt-get install" in err
    assert "\n" not in err
    assert c.default_backend() == "no-such-backend"


def test_fog_override(tmp_path):
    scene = str(REPO / "examples" / "fog" / "exp2.toml")
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    assert main(["render", scene, "-o", str(a), *SMALL, "-q"]) == 0
    assert main(["render", scene, "-o", str(b), *SMALL, "--fog", "none", "-q"]) == 0
    from PIL import Image

    fogged, clear = np.asarray(Image.open(a)), np.asarray(Image.open(b))
    assert np.abs(fogged.astype(int) - clear.astype(int)).mean() > 10
    c = tmp_path / "c.png"  # the table key is dropped for modes that take none
    assert main(["render", scene, "-o", str(c), *SMALL, "--fog", "height", "-q"]) == 0
    p = run("render", scene, "-o", str(tmp_path / "d.png"), "--fog", "smoke")
    assert p.returncode == 2 and "invalid choice: 'smoke'" in p.stderr


def test_fog_examples_render(tmp_path):
    for path in sorted((REPO / "examples" / "fog").glob("*.toml")):
        out = tmp_path / f"{path.stem}.png"
        assert main(["render", str(path), "-o", str(out), *SMALL, "-q"]) == 0, path


def test_usage_errors_are_one_line(tmp_path):
    scene = str(REPO / "examples" / "reference.toml")
    for args in (
        ["render", scene, "-o", str(tmp_path / "a.png"), "--fog", "foggy"],
        ["render", scene, "-o", str(tmp_path / "a.png"), "--width", "0"],
        ["envmap", "capture", scene, "--at", "0,1", "-o", str(tmp_path / "a.png")],
    ):
        p = run(*args)
        assert p.returncode == 2
        assert len(p.stderr.strip().splitlines()) == 1, p.stderr
        assert "see gloam" in p.stderr
    assert not list(tmp_path.iterdir())
    p = run("--version")
    assert p.returncode == 0 and p.stdout.startswith("gloam ")


def test_api_size_errors(renderer):
    import gloam

    s = gloam.Scene()
    with pytest.raises(gloam.GloamError, match="at least 1"):
        renderer.render(s, width=-5, height=10)
    with pytest.raises(gloam.GloamError, match="at least 1"):
        renderer.render(s, width=0, height=10)


def test_unvalidated_camera_copy_is_a_gloam_error(renderer):
    import gloam

    s = gloam.Scene()
    # model_copy(update=...) validates (pydantic's own skips it) ...
    with pytest.raises(gloam.SceneError, match="position and target must differ"):
        s.camera.model_copy(update={"position": (0, 0.5, 0), "target": (0, 0.5, 0)})
    # ... and a camera built without validation is checked when it renders
    bad = gloam.Camera.model_construct(position=(0, 0.5, 0), target=(0, 0.5, 0))
    with pytest.raises(gloam.SceneError, match="camera: position and target must differ"):
        renderer.render(s, bad, width=8, height=8)
    assert renderer.render_aovs(s, "depth", width=8, height=8)["depth"].shape == (8, 8)


def test_profile_prints_a_per_pass_table(tmp_path, capsys):
    from gloam.cli import main as cli_main

    out = tmp_path / "p.png"
    rc = cli_main(["render", str(REPO / "examples" / "shadows.toml"), "-o", str(out),
                   "--width", "64", "--height", "48", "--profile", "2", "-q"])  # fmt: skip
    err = capsys.readouterr().err
    assert rc == 0 and out.is_file()
    rows = {line.split()[0]: line for line in err.splitlines() if line.strip()}
    assert "(median of 2 frame(s))" in err
    for name in ("forward", "shadows", "readback", "total"):
        assert name in rows, err
    total = float(rows["total"].split()[1])
    parts = [float(line.split()[-2]) for line in err.splitlines()[1:-1]]
    assert abs(sum(parts) - total) < 0.05 * total + 0.1  # the passes add up to the frame
