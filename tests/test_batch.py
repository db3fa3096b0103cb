"""gloam batch: local workers and Ray give the same bytes as gloam render; the
manifest resumes; crashes are retried; bad input is one line, exit 2."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import gloam
from gloam.batch import load_jobs, run
from gloam.cli import main

SCENE_A = """[render]
width = 48
height = 36
samples = 1
[camera]
position = [3, 2.5, 4]
target = [0, 0.4, 0]
[[lights]]
type = "ambient"
intensity = 0.3
[[lights]]
type = "point"
position = [2, 4, 1]
intensity = 25
radius = 0.3
shadow = { filter = "hard", size = 256 }
[[objects]]
name = "ground"
mesh = "plane"
size = 6
[[objects]]
name = "box"
mesh = "cube"
position = [0, 0.5, 0]
material = { diffuse = [0.8, 0.3, 0.2] }
"""
SCENE_B = """[render]
width = 40
height = 30
samples = 1
[camera]
position = [0, 3, 5]
target = [0, 0.3, 0]
[[lights]]
type = "ambient"
intensity = 0.2
[[lights]]
type = "spot"
position = [-2, 4, 2]
target = [0, 0, 0]
intensity = 40
radius = 0.5
shadow = { filter = "hard", size = 256 }
[[objects]]
name = "floor"
mesh = "plane"
size = 6
[[objects]]
name = "ring"
mesh = "torus"
radius = 0.6
tube = 0.2
position = [0, 0.2, 0]
"""
JOBS_40 = """aov = ["depth", "id"]
[sweep]
scenes = ["a.toml", "b.toml"]
"camera.orbit" = [0, 90, 180, 270]
"lights[1].shadow.filter" = ["hard", "pcf", "pcss", "vsm", "msm"]
"""


@pytest.fixture
def batch_dir(tmp_path) -> Path:
    (tmp_path / "a.toml").write_text(SCENE_A)
    (tmp_path / "b.toml").write_text(SCENE_B)
    (tmp_path / "jobs.toml").write_text(JOBS_40)
    return tmp_path


def outputs(folder: Path) -> dict[str, bytes]:
    files = sorted(folder.iterdir())
    return {p.name: p.read_bytes() for p in files if p.suffix in (".png", ".npy")}


def test_forty_jobs_identical_across_engines_and_gloam_render(batch_dir):
    import tomli_w

    jobs = load_jobs(batch_dir / "jobs.toml")
    assert len(jobs) == 40 and len({j.name for j in jobs}) == 40
    rows1 = run(batch_dir / "jobs.toml", batch_dir / "w1", workers=1)
    rows2 = run(batch_dir / "jobs.toml", batch_dir / "w2", workers=2)
    assert all(r["status"] == "ok" for r in rows1 + rows2)
    assert {r["worker"] for r in rows2} == {"local-0", "local-1"}
    one, two = outputs(batch_dir / "w1"), outputs(batch_dir / "w2")
    assert len(one) == 40 * 5 and one == two
    # gloam render of each job's scene with the overrides applied
    single = batch_dir / "single"
    single.mkdir()
    for j in jobs:
        f = batch_dir / f".{j.name}.toml"
        f.write_text(tomli_w.dumps(j.data))
        assert main(["render", str(f), "-o", str(single / f"{j.name}.png"), "-q",
                     "--aov", "depth,id"]) == 0  # fmt: skip
    assert outputs(single) == one
    # the shadow settings and orbits did change the pictures
    assert len({one[f"{j.name}.png"] for j in jobs}) == 40


def test_ray_engine_gives_the_same_bytes(batch_dir):
    pytest.importorskip("ray")
    rows = run(batch_dir / "jobs.toml", batch_dir / "ray", engine="ray", workers=2)
    assert all(r["status"] == "ok" for r in rows)
    assert {r["worker"] for r in rows} <= {"ray-0", "ray-1"}
    run(batch_dir / "jobs.toml", batch_dir / "local", workers=2)
    assert outputs(batch_dir / "ray") == outputs(batch_dir / "local")


def test_ray_ships_the_files_a_scene_names(tmp_path):
    """No shared filesystem assumed: a texture and a mesh travel to the actor."""
    pytest.importorskip("ray")
    from .conftest import ASSETS

    scene = SCENE_A + (
        f'[[objects]]\nmesh = "{ASSETS / "meshes" / "spot" / "spot_triangulated.obj"}"\n'
        "fit = 1\nposition = [1.2, 0, 0]\n"
        f'material = {{ texture = "{ASSETS / "meshes" / "spot" / "spot_texture.png"}" }}\n'
    )
    (tmp_path / "s.toml").write_text(scene)
    (tmp_path / "j.toml").write_text('[[jobs]]\nscene = "s.toml"\n')
    run(tmp_path / "j.toml", tmp_path / "ray", engine="ray", workers=1)
    run(tmp_path / "j.toml", tmp_path / "local", workers=1)
    assert outputs(tmp_path / "ray") == outputs(tmp_path / "local")


def test_rerun_skips_current_jobs_and_renders_changed_ones(batch_dir):
    jobs_file = batch_dir / "small.toml"
    jobs_file.write_text('[sweep]\nscenes = ["a.toml"]\n"camera.orbit" = [0, 45, 90]\n')
    out = batch_dir / "o"
    assert [r["status"] for r in run(jobs_file, out, workers=2)] == ["ok"] * 3
    assert [r["status"] for r in run(jobs_file, out, workers=2)] == ["skipped"] * 3
    (out / "a-001.png").write_bytes(b"damaged")  # an output no longer matching the manifest
    text = SCENE_A.replace("intensity = 25", "intensity = 30")
    rows = run(jobs_file, out, workers=2)
    assert [r["status"] for r in rows] == ["skipped", "ok", "skipped"]
    (batch_dir / "a.toml").write_text(text)  # the scene changed: every job is stale
    assert [r["status"] for r in run(jobs_file, out, workers=2)] == ["ok"] * 3


def test_a_worker_killed_mid_job_is_retried_elsewhere(batch_dir, monkeypatch):
    monkeypatch.setenv("GLOAM_BATCH_FAULT", "crash:a-002")
    jobs_file = batch_dir / "small.toml"
    jobs_file.write_text('[sweep]\nscenes = ["a.toml"]\n"camera.orbit" = [0, 45, 90, 135]\n')
    rows = run(jobs_file, batch_dir / "o", workers=2)
    assert [r["status"] for r in rows] == ["ok"] * 4
    crashed = next(r for r in rows if r["name"] == "a-002")
    assert crashed["attempts"] == 2
    monkeypatch.delenv("GLOAM_BATCH_FAULT")
    run(jobs_file, batch_dir / "ref", workers=1)
    assert outputs(batch_dir / "o") == outputs(batch_dir / "ref")


def test_a_job_failing_every_retry_is_recorded_and_the_rest_complete(batch_dir, monkeypatch):
    monkeypatch.setenv("GLOAM_BATCH_FAULT", "crash:a-001")  # its first attempt dies
    jobs_file = batch_dir / "small.toml"
    jobs_file.write_text('[sweep]\nscenes = ["a.toml"]\n"camera.orbit" = [0, 45, 90]\n')
    rows = run(jobs_file, batch_dir / "o", workers=2, retries=0)
    status = {r["name"]: r["status"] for r in rows}
    assert status == {"a-000": "ok", "a-001": "failed", "a-002": "ok"}
    failed = next(r for r in rows if r["status"] == "failed")
    assert "died" in failed["error"] and failed["attempts"] == 1
    lines = (batch_dir / "o" / "manifest.jsonl").read_text().splitlines()
    assert len(lines) == 3 and all(json.loads(x)["name"] for x in lines)


def test_sigkill_of_the_driver_loses_only_jobs_in_flight(batch_dir):
    jobs_file = batch_dir / "jobs.toml"
    out = batch_dir / "k"
    env = {**os.environ, "GLOAM_BATCH_FAULT": "sleep:0.15"}
    cmd = [sys.executable, "-m", "gloam", "batch", str(jobs_file), "-o", str(out),
           "--workers", "2", "-q"]  # fmt: skip
    p = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    manifest = out / "manifest.jsonl"
    deadline = time.time() + 120
    while time.time() < deadline:
        if manifest.is_file() and len(manifest.read_text().splitlines()) >= 8:
            break
        time.sleep(0.05)
    p.send_signal(signal.SIGKILL)
    p.wait()
    before = [json.loads(x)["name"] for x in manifest.read_text().splitlines()]
    assert 8 <= len(before) < 40
    for f in out.iterdir():  # every visible output is whole: a PNG that decodes
        if f.suffix == ".png":
            from PIL import Image

            with Image.open(f) as im:
                im.load()
    rows = run(jobs_file, out, workers=2)
    rendered = {r["name"] for r in rows if r["status"] == "ok"}
    assert rendered == {j.name for j in load_jobs(jobs_file)} - set(before)
    assert not [f for f in out.iterdir() if f.name.endswith(".tmp")]
    time.sleep(0.5)  # the orphaned workers of the killed driver exit on their closed pipes
    assert outputs(out) == outputs_after_clean_run(batch_dir)


def outputs_after_clean_run(batch_dir: Path) -> dict[str, bytes]:
    run(batch_dir / "jobs.toml", batch_dir / "clean", workers=2)
    return outputs(batch_dir / "clean")


@pytest.mark.parametrize(
    "jobs_text, expected",
    [
        ('[[jobs]]\nscene = "a.toml"\noverrides = { "lights[1].shdow.filter" = "pcf" }\n',
         "job 'a-000' (a.toml): lights[1].shdow: unknown key (did you mean 'shadow'?)"),
        ('[sweep]\nscenes = ["nothing-*.toml"]\n', "matches no file"),
        ('[[jobs]]\nscene = "a.toml"\noverrides = { "objects.nobody.position" = [0, 0, 0] }\n',
         "no object named 'nobody'"),
        ("[[jobs]\n", "invalid TOML"),
        ('[[jobs]]\nscene = "a.toml"\nname = "../x"\n', "expected a file name"),
    ],
)  # fmt: skip
def test_bad_job_files_are_one_line_exit_2(batch_dir, capsys, jobs_text, expected):
    (batch_dir / "bad.toml").write_text(jobs_text)
    rc = main(["batch", str(batch_dir / "bad.toml"), "-o", str(batch_dir / "out")])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and expected in err[0], err
    assert not (batch_dir / "out").exists()


def test_unwritable_outdir(batch_dir, capsys):
    if os.geteuid() == 0:
        target = Path("/proc/gloam-batch-out")  # even root cannot make files there
    else:
        target = batch_dir / "ro"
        target.mkdir()
        target.chmod(0o500)
    rc = main(["batch", str(batch_dir / "jobs.toml"), "-o", str(target)])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and "output folder" in err[0], err


def test_intrinsics_project_a_world_point_onto_its_pixel(tmp_path):
    """K and the OpenCV world-to-camera matrix put a small sphere's centre on the
    centroid of its pixels in the id AOV (and the OpenGL matrices agree)."""
    centre = np.array([0.7, 0.45, -0.3])
    scene = (
        "[render]\nwidth = 160\nheight = 120\nsamples = 1\n"
        "[camera]\nposition = [1.5, 1.2, 3]\ntarget = [0, 0.3, 0]\nfov = 50\n"
        '[[lights]]\ntype = "ambient"\n'
        '[[objects]]\nname = "dot"\nmesh = "sphere"\nradius = 0.1\nsegments = 48\nrings = 24\n'
        f"position = [{centre[0]}, {centre[1]}, {centre[2]}]\n"
    )
    (tmp_path / "s.toml").write_text(scene)
    (tmp_path / "j.toml").write_text('aov = ["id"]\n[[jobs]]\nname = "p"\nscene = "s.toml"\n')
    row = run(tmp_path / "j.toml", tmp_path / "o", workers=1)[0]
    ids = np.load(tmp_path / "o" / "p.id.npy")
    assert row["objects"] == {"1": "dot"}
    rows, cols = np.nonzero(ids == 1)
    assert len(rows) > 10
    cam = row["camera"]
    k, rt = np.array(cam["K"]), np.array(cam["world_to_camera_opencv"])
    x = rt @ [*centre, 1.0]
    u, v, w = k @ x[:3]
    assert abs(u / w - cols.mean()) < 0.3 and abs(v / w - rows.mean()) < 0.3
    gl = np.array(cam["projection_opengl"]) @ np.array(cam["world_to_camera_opengl"])
    clip = gl @ [*centre, 1]
    ndc = clip[:3] / clip[3]
    px = ((ndc[0] + 1) / 2 * 160 - 0.5, (1 - ndc[1]) / 2 * 120 - 0.5)
    assert abs(px[0] - u / w) < 1e-6 and abs(px[1] - v / w) < 1e-6


def test_id_aov_from_python(renderer):
    s = gloam.scene_from_dict(
        {"camera": {"position": [0, 0, 4], "target": [0, 0, 0]},
         "lights": [{"type": "ambient"}],
         "objects": [{"mesh": "cube", "position": [-0.8, 0, 0], "size": 0.5},
                     {"mesh": "sphere", "position": [0.8, 0, 0], "radius": 0.3}]}
    )  # fmt: skip
    ids = renderer.render_aovs(s, ["id"], width=64, height=32)["id"]
    assert ids.dtype == np.uint16 and set(np.unique(ids)) == {0, 1, 2}
    assert ids[16, 24] == 1 and ids[16, 40] == 2 and ids[0, 0] == 0  # x = -0.8 and 0.8


def test_ctrl_c_stops_cleanly_and_a_rerun_resumes(batch_dir):
    jobs_file = batch_dir / "jobs.toml"
    out = batch_dir / "c"
    env = {**os.environ, "GLOAM_BATCH_FAULT": "sleep:0.15"}
    cmd = [sys.executable, "-m", "gloam", "batch", str(jobs_file), "-o", str(out),
           "--workers", "2", "-q"]  # fmt: skip
    # SIGINT at its default in the child: a shell without job control starts its
    # background commands with SIGINT ignored, which the child would inherit
    # (Python then raises no KeyboardInterrupt, and the batch runs to its end)
    p = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    manifest = out / "manifest.jsonl"
    deadline = time.time() + 120
    while time.time() < deadline:
        if manifest.is_file() and len(manifest.read_text().splitlines()) >= 6:
            break
        time.sleep(0.05)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=60)
    assert p.returncode == 130 and err.strip() == "gloam: interrupted", err
    before = {json.loads(x)["name"] for x in manifest.read_text().splitlines()}
    rows = run(jobs_file, out, workers=2)
    assert {r["name"] for r in rows if r["status"] == "ok"} == {
        j.name for j in load_jobs(jobs_file)
    } - before
