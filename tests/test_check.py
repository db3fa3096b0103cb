"""gloam check: a scene file or a job file validated as render / batch would before
rendering (every file it names read), without opening OpenGL; one ``ok:`` line,
or the usual one-line error with exit code 2."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import gloam
from gloam.cli import main

from .conftest import REPO

SCENE = """[render]
width = 64
height = 36
[[lights]]
type = "point"
position = [2, 4, 2]
intensity = 20
[[objects]]
name = "ground"
mesh = "plane"
size = 6
[[objects]]
name = "box"
mesh = "cube"
position = [0, 0.5, 0]
"""
EXAMPLES = sorted((REPO / "examples").glob("*.toml")) + sorted(
    (REPO / "examples" / "fog").glob("*.toml")
)
JOB_FILES = sorted((REPO / "examples" / "batch").glob("*.toml"))


@pytest.fixture
def no_gl(monkeypatch):
    """Any attempt to make a GL context fails the test."""
    import gloam.context
    import gloam.renderer

    def refuse(*args, **kwargs):
        raise AssertionError("gloam check opened OpenGL")

    monkeypatch.setattr(gloam.renderer.Renderer, "__init__", refuse)
    monkeypatch.setattr(gloam.context, "create_context", refuse)
    monkeypatch.setattr(gloam.context, "open_context", refuse)


def check(capsys, *args: str) -> tuple[int, list[str], list[str]]:
    rc = main(["check", *map(str, args)])
    cap = capsys.readouterr()
    return rc, cap.out.strip().splitlines(), cap.err.strip().splitlines()


def test_the_examples_and_the_shipped_job_files_are_ok(capsys, no_gl):
    rc, out, err = check(capsys, *EXAMPLES, *JOB_FILES)
    assert rc == 0 and not err, err
    assert [line.split(": ")[1] for line in out] == [str(p) for p in EXAMPLES + JOB_FILES]
    assert all(line.startswith("ok: ") for line in out)
    scene_line = out[[p.name for p in EXAMPLES].index("normal_wall.toml")]
    assert "scene file, 1280x720, 2 lights, 1 object, 2 files read" in scene_line, scene_line
    jobs_line = out[len(EXAMPLES) + [p.name for p in JOB_FILES].index("jobs.toml")]
    assert "job file, 49 jobs of 2 scenes" in jobs_line and "49 distinct" in jobs_line


def _write(folder: Path, scene_extra: str = "", name: str = "s.toml") -> Path:
    p = folder / name
    p.write_text(SCENE + scene_extra)
    return p


def _broken_png(folder: Path) -> Path:
    f = folder / "broken.png"
    f.write_bytes(b"\x89PNG\r\n\x1a\n" + b"not really a png" * 8)
    return f


def _obj_without_uvs(folder: Path) -> Path:
    f = folder / "tri.obj"
    f.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    return f


@pytest.mark.parametrize(
    "extra, expected",
    [
        ('[[lights]]\ntype = "ambient"\nintensty = 1\n', "lights[1].intensty: unknown key"),
        ('[[objects]]\nmesh = "sphere"\nmaterial = { texture = "nothing.png" }\n',
         "objects[2].material.texture: file not found"),
        # files that exist but render would not read: load_scene alone passes them
        ('[[objects]]\nmesh = "sphere"\nmaterial = { texture = "broken.png" }\n',
         "objects[2].material.texture: {tmp}/broken.png: not a readable image"),
        ('[[objects]]\nmesh = "sphere"\nmaterial = { normal_map = "broken.png" }\n',
         "objects[2].material.normal_map: {tmp}/broken.png: not a readable image"),
        ('[[objects]]\nmesh = "plane"\nmaterial = { height_map = "broken.png" }\n',
         "objects[2].material.height_map: {tmp}/broken.png: not a readable image"),
        ('[[objects]]\nmesh = "tri.obj"\nmaterial = { texture = "ok.png" }\n',
         "objects[2].material.texture: mesh 'tri.obj' has no UVs"),
        ('[[objects]]\nmesh = "broken.glb"\n', "objects[2].mesh: {tmp}/broken.glb: not a valid"),
        ('[environment]\nmap = "wide.png"\n',
         "environment.map: {tmp}/wide.png is 30x10: not a cross"),
    ],
)  # fmt: skip
def test_a_bad_scene_is_one_line_exit_2_as_render_gives(tmp_path, capsys, no_gl, extra, expected):
    _broken_png(tmp_path)
    _obj_without_uvs(tmp_path)
    Image.fromarray(np.full((4, 4, 3), 128, np.uint8)).save(tmp_path / "ok.png")
    Image.fromarray(np.full((10, 30, 3), 128, np.uint8)).save(tmp_path / "wide.png")
    (tmp_path / "broken.glb").write_bytes(b"glTF" + b"\0" * 40)
    scene = _write(tmp_path, extra)
    rc, out, err = check(capsys, scene)
    want = f"gloam: error: {scene}: " + expected.format(tmp=tmp_path)
    assert rc == 2 and not out and len(err) == 1 and err[0].startswith(want), err


def test_check_and_render_give_the_same_error(tmp_path, capsys):
    """What check reads, render reads the same way: the same one-line message."""
    _broken_png(tmp_path)
    extra = '[[objects]]\nmesh = "sphere"\nmaterial = { texture = "broken.png" }\n'
    scene = _write(tmp_path, extra)
    rc, _, checked = check(capsys, scene)
    assert rc == 2
    assert main(["render", str(scene), "-o", str(tmp_path / "x.png"), "-q"]) == 2
    rendered = capsys.readouterr().err.strip().splitlines()
    assert checked == rendered and not (tmp_path / "x.png").exists()


def test_a_job_file_is_checked_job_by_job(tmp_path, capsys, no_gl):
    _write(tmp_path, name="a.toml")
    _broken_png(tmp_path)
    jobs = tmp_path / "jobs.toml"
    jobs.write_text('[sweep]\nscenes = ["a.toml"]\n"camera.orbit" = [0, 90]\n'
                    '"objects.box.material.texture" = ["broken.png"]\n')  # fmt: skip
    rc, out, err = check(capsys, jobs)
    assert rc == 2 and not out and len(err) == 1, err
    assert err[0].startswith(
        f"gloam: error: {jobs}: job 'a-000' (a.toml): objects[1].material.texture: "
        f"{tmp_path}/broken.png: not a readable image"
    ), err
    Image.fromarray(np.full((4, 4, 3), 200, np.uint8)).save(tmp_path / "broken.png")
    rc, out, err = check(capsys, jobs)
    assert rc == 0 and not err
    # two 64x36 images (3 bytes a pixel) and their manifest lines (1 kB each)
    want = f"ok: {jobs}: job file, 2 jobs of 1 scene, 4,608 pixels, output up to 15.9 kB"
    assert out == [want + "; 2 distinct, 1 file read"]
    # as gloam batch: keys given twice, the limits (--yes goes beyond)
    jobs.write_text('[sweep]\nscenes = ["a.toml"]\n"camera.orbit" = [0, 90]\n'
                    '[sweep.random]\ncount = 2\n"camera.orbit" = [0, 360]\n')  # fmt: skip
    rc, out, err = check(capsys, jobs)
    assert rc == 2 and len(err) == 1 and "'camera.orbit' is given twice" in err[0]
    jobs.write_text('max_jobs = 1\n[sweep]\nscenes = ["a.toml"]\n"camera.orbit" = [0, 90]\n')
    rc, out, err = check(capsys, jobs)
    assert rc == 2 and len(err) == 1 and "over the limit of 1 jobs" in err[0], err
    rc, out, err = check(capsys, jobs, "--yes")
    assert rc == 0 and out[0].startswith(f"ok: {jobs}: job file, 2 jobs")


def test_what_a_file_is_comes_from_its_content_or_as(tmp_path, capsys, no_gl):
    _write(tmp_path, name="a.toml")
    jobs = tmp_path / "j.toml"
    jobs.write_text('[[jobs]]\nscene = "a.toml"\n')
    rc, out, _ = check(capsys, jobs)
    assert rc == 0 and "job file, 1 job of 1 scene" in out[0]
    rc, out, err = check(capsys, "--as", "scene", jobs)
    assert rc == 2 and len(err) == 1 and f"{jobs}: jobs: unknown key" in err[0], err
    rc, out, err = check(capsys, "--as", "jobs", tmp_path / "a.toml")
    assert rc == 2 and len(err) == 1 and "this looks like a scene file" in err[0], err
    rc, out, err = check(capsys, tmp_path / "missing.toml")
    assert rc == 2 and len(err) == 1 and "missing.toml" in err[0] and "not found" in err[0]
    rc, out, err = check(capsys, "-q", jobs, tmp_path / "a.toml")
    assert rc == 0 and not out and not err


def test_check_is_a_command_in_the_readme_and_the_cli_reference():
    readme = (REPO / "README.md").read_text()
    assert "| `gloam check " in readme
    assert "gloam check" in (REPO / "docs" / "batch.md").read_text()
    assert gloam.cli.build_parser().parse_args(["check", "x.toml"]).command == "check"
