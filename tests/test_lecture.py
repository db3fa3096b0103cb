"""The lecture companion (gloam.lecture, docs' lecture section): the numbers each
page prints are the lecture's, every code reference exists, every page renders
at a small size like its committed picture, and its script runs."""

from __future__ import annotations

import importlib
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from gloam import lecture

from .conftest import REPO

GOLDEN = Path(__file__).parent / "golden" / "lecture"
SRC = REPO / "src" / "gloam"
NAMES = [p.name for p in lecture.PAGES]


def test_pages_follow_the_lecture_order():
    assert NAMES == ["cubemap-indexing", "cubemap-layout", "sphere-mapping", "capturing",
                     "normal-mapping", "projective-shadows", "shadow-buffer", "soft-shadows",
                     "raytraced-shadows", "fog", "planar-vs-radial"]  # fmt: skip


def test_cube_map_worked_example():
    n = lecture.page("cubemap-indexing").numbers()
    assert n["lecture"] == ("-x", 0.875, 0.375)  # the slide's answer
    assert n["opengl"] == ("-x", 0.375, 0.125)  # OpenGL's face table
    assert np.allclose(n["reflect N=(0,1,0) V=(0.6,0.8,0)"], (-0.6, 0.8, 0.0))  # 2(N.V)N - V


def test_shadow_matrix_worked_example():
    n = lecture.page("projective-shadows").numbers()
    xl, yl, zl = n["light"]
    assert n["P[3][1] = -1/y_l"] == pytest.approx(-1 / yl)
    # V' is where the ray from the light through V meets y = 0
    v = np.array([0.5, 1.0, 0.5])
    t = yl / (yl - v[1])
    expect = np.array([xl, yl, zl]) + t * (v - np.array([xl, yl, zl]))
    assert np.allclose(n["V=(0.5,1,0.5) -> V'"], expect, atol=1e-6) and abs(expect[1]) < 1e-12


def test_fog_worked_numbers():
    n = lecture.page("fog").numbers()
    d = n["distance"]
    assert n["linear (start 2, end 20)"] == pytest.approx((20 - d) / (20 - 2))
    assert n["exp (density 0.05) = Beer's law"] == pytest.approx(np.exp(-0.05 * d))
    assert n["exp2 (density 0.05)"] == pytest.approx(np.exp(-((0.05 * d) ** 2)))
    r = lecture.page("planar-vs-radial").numbers()
    assert r["radial distance z / cos"] == pytest.approx(10 / np.cos(np.radians(27)))


def test_shadow_buffer_is_cached_while_the_eye_moves(_session_renderer):
    _session_renderer._activate()
    n = lecture.measured_numbers(_session_renderer, "shadow-buffer")
    assert n["buffer renders while the eye moves (3 frames)"] == 0
    assert n["buffer renders when the light moves"] == 1


def test_sphere_map_numbers():
    n = lecture.page("sphere-mapping").numbers()
    assert n["sphere map of R=(0,0,1)"] == (0.5, 0.5)  # straight back: the disc's centre
    assert n["equirect of +x"] == (0.75, 0.5)


@pytest.mark.parametrize("ref", sorted({c for p in lecture.PAGES for c in p.code}))
def test_every_code_reference_exists(ref):
    if ref.startswith("shaders/"):
        assert (SRC / ref).is_file(), ref
        return
    module, _, name = ref.partition(":")
    obj = importlib.import_module(module)
    for part in name.split("."):
        obj = getattr(obj, part)
    assert callable(obj) or obj is not None


@pytest.mark.parametrize("name", NAMES)
def test_page_matches_its_picture(_session_renderer, name, request, tmp_path):
    """Each page's pictures side by side at 96x54: a regression check (the
    examples' golden rules: `pytest --regenerate-goldens` rewrites them)."""
    _session_renderer._activate()
    images = lecture.render_page(_session_renderer, name, 96, 54)
    sheet = np.concatenate(list(images.values()), axis=1)
    golden = GOLDEN / f"{name}.png"
    if request.config.getoption("--regenerate-goldens"):
        GOLDEN.mkdir(parents=True, exist_ok=True)
        Image.fromarray(sheet).save(golden)
        pytest.fail(f"regenerated {golden.name}: run again without --regenerate-goldens")
    if not golden.exists():
        pytest.fail(f"no picture {golden}: make it with --regenerate-goldens")
    want = np.asarray(Image.open(golden).convert("RGB")).astype(int)
    assert want.shape == sheet.shape
    diff = np.abs(sheet.astype(int) - want).max(axis=2)
    ok = (diff <= 12).mean() >= 0.99 and diff.mean() < 2.0
    if not ok:
        Image.fromarray(np.clip(diff * 8, 0, 255).astype(np.uint8)).save(tmp_path / "diff.png")
    assert ok, f"{name}: {100 * (diff > 12).mean():.2f} % of pixels off, mean {diff.mean():.2f}"


def test_cli_lists_and_renders(tmp_path):
    from gloam.cli import main

    assert main(["lecture"]) == 0
    assert (
        main(["lecture", "fog", "-o", str(tmp_path), "--width", "64", "--height", "36", "-q"]) == 0
    )
    sheet = Image.open(tmp_path / "fog.png")
    assert sheet.size == (3 * 64 + 2 * 4, 36)
    assert main(["lecture", "nothing"]) == 2


def test_lecture_script_runs(tmp_path):
    script = REPO / "examples" / "lecture" / "projective_shadows.py"
    p = subprocess.run([sys.executable, str(script), "-o", str(tmp_path), "--width", "64",
                        "--height", "36"], capture_output=True, text=True, timeout=300)  # fmt: skip
    assert p.returncode == 0, p.stderr
    assert (
        "P[3][1] = -1/y_l: -0.2857" in p.stdout and (tmp_path / "projective-shadows.png").is_file()
    )
    scripts = sorted((REPO / "examples" / "lecture").glob("*.py"))
    assert {s.stem.replace("_", "-") for s in scripts} == set(NAMES)
