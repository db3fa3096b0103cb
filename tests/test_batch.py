"""gloam batch: local workers and Ray give the same bytes as gloam render; the
manifest resumes; crashes are retried; bad input is one line, exit 2."""

from __future__ import annotations

import json
import os
import re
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


# --- keys given twice, limits, dry run, shipped job files (issues #30, #31) ---------------

REPO = Path(__file__).resolve().parents[1]
SMALL = '[sweep]\nscenes = ["a.toml"]\n"camera.orbit" = [0, 45, 90]\n'


def _cli(*args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    """gloam in a subprocess (a timeout turns a batch that would run forever into a failure)."""
    return subprocess.run([sys.executable, "-m", "gloam", *args], capture_output=True, text=True,
                          timeout=timeout)  # fmt: skip


@pytest.mark.parametrize(
    "jobs_text, expected",
    [
        # the docs' old example: the random value silently replaced the list's
        ('[sweep]\nscenes = ["a.toml"]\n"camera.orbit" = [0, 90]\n'
         '[sweep.random]\ncount = 2\n"camera.orbit" = [0, 360]\n',
         "sweep: 'camera.orbit' is given twice, in [sweep] and in [sweep.random]"),
        # a table and a key inside it
        ('[sweep]\nscenes = ["a.toml"]\n"camera" = [{ fov = 40 }]\n'
         '[sweep.random]\ncount = 2\n"camera.orbit" = [0, 360]\n',
         "'camera' in [sweep] and 'camera.orbit' in [sweep.random] set the same key "
         "(camera.orbit)"),
        ('[[jobs]]\nscene = "a.toml"\n'
         'overrides = { camera.fov = 40, "camera.position" = [1, 2, 3] }\n',
         "'camera' and 'camera.position' in jobs[0].overrides set the same key (camera.position"),
        # two spellings of one key: an object by name and by index, an index with a zero
        ('[[jobs]]\nscene = "a.toml"\n'
         'overrides = { "objects.box.position" = [0, 1, 0], "objects[1].position" = [1, 1, 0] }\n',
         "'objects.box.position' and 'objects[1].position' in jobs[0].overrides set the same "
         "key (objects[1].position of a.toml)"),
        ('[sweep]\nscenes = ["a.toml"]\n'
         '"lights[01].intensity" = [4]\n"lights[1].intensity" = [5]\n',
         "'lights[01].intensity' and 'lights[1].intensity' in [sweep] set the same key"),
    ],
)  # fmt: skip
def test_a_key_given_twice_is_one_line_naming_both(batch_dir, capsys, jobs_text, expected):
    (batch_dir / "twice.toml").write_text(jobs_text)
    with pytest.raises(gloam.GloamError, match=re.escape(expected)):
        load_jobs(batch_dir / "twice.toml")
    rc = main(["batch", str(batch_dir / "twice.toml"), "-o", str(batch_dir / "out"), "-q"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and "twice.toml: " in err[0] and expected in err[0], err
    assert not (batch_dir / "out").exists()


def test_orbit_with_a_position_is_not_a_key_given_twice(batch_dir):
    (batch_dir / "j.toml").write_text(
        '[[jobs]]\nscene = "a.toml"\noverrides = { "camera.position" = [0, 2, 4], '
        '"camera.orbit" = 90 }\n'
    )
    (job,) = load_jobs(batch_dir / "j.toml")
    assert np.allclose(job.data["camera"]["position"], [4, 2, 0])  # about the target


@pytest.mark.parametrize(
    "sweep",
    [
        '[sweep.random]\ncount = 1000000000\n"camera.orbit" = [0, 360]\n',  # ran until killed
        '"camera.orbit" = [{0}]\n"camera.fov" = [{0}]\n"lights[1].intensity" = [{0}]\n'.format(
            ", ".join(str(v) for v in range(1, 1001))  # 7.5 GB, then a MemoryError
        ),
    ],
    ids=["random-count", "three-lists"],
)
def test_a_huge_batch_is_refused_before_its_jobs_are_built(batch_dir, sweep):
    text = '[sweep]\nscenes = ["a.toml"]\n' + sweep.replace("[sweep.random]", "\n[sweep.random]")
    (batch_dir / "huge.toml").write_text(text)
    t0 = time.perf_counter()
    p = _cli("batch", str(batch_dir / "huge.toml"), "-o", str(batch_dir / "out"), timeout=60)
    err = p.stderr.strip().splitlines()
    assert p.returncode == 2 and len(err) == 1, p.stderr
    # 48x36 a job; the image (3 bytes a pixel) and its manifest line
    assert "1,000,000,000 jobs of 1 scene, 1.73 terapixels, output up to 6.21 TB" in err[0]
    assert "--yes" in err[0] and "max_jobs" in err[0]
    assert time.perf_counter() - t0 < 30 and not (batch_dir / "out").exists()
    with pytest.raises(gloam.batch.BatchTooLarge):
        load_jobs(batch_dir / "huge.toml")
    # --yes goes beyond the limits, not beyond the machine's memory
    p = _cli("batch", str(batch_dir / "huge.toml"), "-o", str(batch_dir / "out"), "--yes",
             timeout=60)  # fmt: skip
    err = p.stderr.strip().splitlines()
    assert p.returncode == 2 and len(err) == 1 and "split the job file" in err[0], p.stderr
    assert not (batch_dir / "out").exists()


def test_limits_from_the_job_file_and_yes(batch_dir, capsys):
    jobs = batch_dir / "j.toml"
    out = batch_dir / "out"
    jobs.write_text("max_jobs = 2\n" + SMALL)
    assert main(["batch", str(jobs), "-o", str(out), "-q"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "3 jobs of 1 scene" in err[0] and "over the limit of 2 jobs" in err[0]
    assert "output up to" in err[0] and "set max_jobs in the job file" in err[0], err
    assert not out.exists()
    assert main(["batch", str(jobs), "-o", str(out), "-q", "--yes"]) == 0
    assert len(list(out.glob("*.png"))) == 3
    assert [r["status"] for r in run(jobs, out, allow_large=True)] == ["skipped"] * 3
    jobs.write_text("max_output_gb = 0.00001\n" + SMALL)  # 10 kB: three 48x36 images are more
    with pytest.raises(gloam.batch.BatchTooLarge, match="over the limit of 10 kB of output"):
        run(jobs, batch_dir / "o2")
    jobs.write_text("max_jobs = 0\n" + SMALL)
    assert main(["batch", str(jobs), "-o", str(out)]) == 2
    assert "max_jobs: expected a positive integer, got 0" in capsys.readouterr().err


def test_dry_run_counts_lists_and_writes_nothing(batch_dir):
    out = batch_dir / "out"
    p = _cli("batch", "--dry-run", str(batch_dir / "jobs.toml"), "-o", str(out))
    assert p.returncode == 0, p.stderr
    lines = p.stdout.splitlines()
    # 20 jobs of 48x36 and 20 of 40x30; image, depth (.npy and preview), id (.npy and preview)
    px = 20 * 48 * 36 + 20 * 40 * 30
    size = px * (3 + 4 + 1 + 2 + 3) + 40 * (1024 + 2 * 128)  # manifest lines, .npy headers
    assert lines[0] == (f"{batch_dir / 'jobs.toml'}: 40 jobs of 2 scenes, {px:,} pixels, "
                        f"output up to {size / 1000:.3g} kB; 40 distinct")  # fmt: skip
    assert lines[1].split() == ["a-000", "a.toml", "48x36", "camera.orbit", "=", "0,",
                                "lights[1].shadow.filter", "=", '"hard"']  # fmt: skip
    assert len(lines) == 1 + 5 + 3 and lines[6] == "  ... and 35 more"
    assert lines[7] == f"{out}: 0 current, 40 to render"
    assert not out.exists()
    # after a run: how many are current, still writing nothing
    small = batch_dir / "small.toml"
    small.write_text(SMALL)
    run(small, out, workers=1)
    (out / "a-001.png").unlink()
    before = sorted(out.iterdir())
    p = _cli("batch", "--dry-run", str(small), "-o", str(out), "--width", "64", "--height", "36")
    assert p.returncode == 0 and f"{out}: 0 current, 3 to render" in p.stdout  # other size
    p = _cli("batch", "--dry-run", str(small), "-o", str(out))
    assert p.returncode == 0 and f"{out}: 2 current, 1 to render" in p.stdout, p.stdout
    assert sorted(out.iterdir()) == before
    # over the limits: counted, the first jobs shown, nothing else built
    (batch_dir / "huge.toml").write_text(SMALL.replace("[0, 45, 90]", "[0, 45]")
                                         + '[sweep.random]\ncount = 100000000\n'
                                           '"camera.elevation" = [10, 60]\n')  # fmt: skip
    p = _cli("batch", "--dry-run", str(batch_dir / "huge.toml"), timeout=60)
    assert p.returncode == 0, p.stderr
    assert "200,000,000 jobs of 1 scene" in p.stdout and "distinct" not in p.stdout.splitlines()[0]
    assert "... and 199,999,995 more" in p.stdout and "over the limit of 10,000 jobs" in p.stdout


def test_dry_run_reports_a_bad_job_file_like_a_run(batch_dir):
    (batch_dir / "bad.toml").write_text(
        '[[jobs]]\nscene = "a.toml"\noverrides = { "lights[1].shdow.filter" = "pcf" }\n'
    )
    p = _cli("batch", "--dry-run", str(batch_dir / "bad.toml"))
    assert p.returncode == 2 and "lights[1].shdow: unknown key" in p.stderr and not p.stdout


def test_a_rerun_with_every_job_current_says_so(batch_dir):
    small = batch_dir / "small.toml"
    small.write_text(SMALL)
    out = batch_dir / "out"
    assert _cli("batch", str(small), "-o", str(out), "--workers", "1").returncode == 0
    p = _cli("batch", str(small), "-o", str(out), "--workers", "1")
    assert p.returncode == 0
    assert p.stderr.strip() == f"gloam batch: all 3 jobs current in {out}, nothing rendered"


def test_jobs_rendering_the_same_image_are_a_warning(batch_dir):
    (batch_dir / "j.toml").write_text('[sweep]\nscenes = ["a.toml"]\n"camera.fov" = [40, 50, 40]\n')
    with pytest.warns(gloam.GloamWarning, match=r"1 of 3 jobs .* \(a-002 = a-000\): 2 distinct"):
        load_jobs(batch_dir / "j.toml")


def test_random_samples_are_the_seeded_sequence_for_every_combination(batch_dir):
    """Counting first did not change the jobs: a rerun of an older manifest stays current."""
    (batch_dir / "j.toml").write_text(
        '[sweep]\nscenes = ["a.toml", "b.toml"]\n"camera.fov" = [40, 50]\nseed = 3\n'
        '[sweep.random]\ncount = 3\n"camera.orbit" = [0, 360]\n"camera.elevation" = [10, 60]\n'
    )
    jobs = load_jobs(batch_dir / "j.toml")
    rng = np.random.default_rng(3)
    want = [(rng.uniform(0, 360), rng.uniform(10, 60)) for _ in range(3)]
    got = [(j.overrides["camera.orbit"], j.overrides["camera.elevation"]) for j in jobs]
    assert got == want * 4
    assert [j.name for j in jobs] == [f"{s}-{i:03d}" for s in "ab" for i in range(6)]


# --- the shipped job files and the docs that show them ----------------------------------

SHIPPED = sorted((REPO / "examples" / "batch").glob("*.toml"))
DOCS = REPO / "docs" / "batch.md"


def _toml_blocks(text: str) -> list[str]:
    return re.findall(r"^```toml\n(.*?)^```$", text, re.S | re.M)


def test_the_docs_job_files_are_the_shipped_ones():
    assert len(SHIPPED) >= 2
    blocks = _toml_blocks(DOCS.read_text())
    by_name = {}
    for b in blocks:
        first = b.splitlines()[0]
        assert first.startswith("# examples/batch/"), f"not a shipped job file: {first}"
        by_name[first[2:].split(":")[0]] = b
    assert sorted(by_name) == [str(p.relative_to(REPO)) for p in SHIPPED]
    for p in SHIPPED:
        assert by_name[str(p.relative_to(REPO))] == p.read_text(), p


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_a_shipped_job_file_runs(path, tmp_path):
    """Each job file of examples/batch/ renders (at 64x36 here), as many jobs as its
    first line says, within the default limits."""
    from PIL import Image

    plan = gloam.batch.plan_jobs(path)
    said = re.search(r"\((\d+) jobs", path.read_text().splitlines()[0])
    assert said and int(said.group(1)) == plan.count
    assert plan.over_limits() is None and plan.count <= 100
    out = tmp_path / "out"
    p = _cli("batch", str(path), "-o", str(out), "--width", "64", "--height", "36",
             "--workers", "1", "-q", timeout=300)  # fmt: skip
    assert p.returncode == 0 and not p.stderr, p.stderr
    rows = [json.loads(x) for x in (out / "manifest.jsonl").read_text().splitlines()]
    assert len(rows) == plan.count and all(r["status"] == "ok" for r in rows)
    images = [out / f"{r['name']}.png" for r in rows]
    assert all(Image.open(f).size == (64, 36) for f in images)
    for name in plan.aov:
        assert len(list(out.glob(f"*.{name}.npy"))) == plan.count


def test_the_docs_error_lines_are_what_gloam_prints(tmp_path):
    """The two errors docs/batch.md quotes: a key given twice in its old example, and
    the old example's size (its scenes named, so that a new example scene does not
    change the numbers)."""
    text = DOCS.read_text()
    quoted = re.findall(r"^gloam: error: jobs\.toml: (.*)$", text, re.M)
    assert len(quoted) == 2
    scenes = ["envmap_cube", "envmap_equirect", "envmap_sphere", "normal_mirror_test",
              "normal_wall", "reference", "shadows", "turntable"]  # fmt: skip
    old = (
        'aov = ["depth", "id"]\n[[jobs]]\nname = "shadows-front"\n'
        f'scene = "{REPO}/examples/shadows.toml"\n'
        'overrides = { "camera.position" = [0, 3, 6], "lights[1].shadow.filter" = "pcss", '
        '"render.width" = 640 }\n[sweep]\n'
        f"scenes = {json.dumps([f'{REPO}/examples/{s}.toml' for s in scenes])}\n"
        '"camera.orbit" = [0, 90, 180, 270]\n"lights[1].shadow.filter" = ["hard", "pcf"]\n'
        'seed = 7\n[sweep.random]\ncount = 100\n"camera.orbit" = [0, 360]\n'
        '"camera.elevation" = [10, 60]\n'
    )
    jobs = tmp_path / "jobs.toml"
    jobs.write_text(old)
    with pytest.raises(gloam.batch.BatchError) as twice:
        gloam.batch.plan_jobs(jobs)
    jobs.write_text(old.replace('"camera.orbit" = [0, 360]\n', ""))
    with pytest.raises(gloam.batch.BatchTooLarge) as large:
        load_jobs(jobs)
    assert [str(twice.value), str(large.value)] == [f"{jobs}: {q}" for q in quoted]
