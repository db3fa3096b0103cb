"""Every example scene renders, and still looks as it did: a regression check
against committed screenshots (tests/golden/, 160x90, samples 1).

Golden images catch changes, they prove nothing: correctness is tested against
analytic values and the ray-traced reference elsewhere.

Tolerance: at most 0.5 % of the pixels more than 12 8-bit steps off, and a mean
difference under 1.5 steps. llvmpipe's rounding depends on the CPU's SIMD width
and thread count (``./dev test-matrix``): a one-step change of an edge's
coverage or of a texture's mip level moves single pixels by up to a whole
colour step across an edge, which the per-pixel share allows for; a change of
the shading itself moves the mean by several steps and fails. On failure the
difference image is written next to the test's temporary folder. After an
intended change, regenerate explicitly (the regenerating tests fail, so a run
that rewrote goldens never passes):

    .venv/bin/python -m pytest tests/test_examples.py --regenerate-goldens
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import gloam

from .conftest import REPO, scene_examples

GOLDEN = Path(__file__).parent / "golden"
EXAMPLES = scene_examples()


def _name(path: Path) -> str:
    return str(path.relative_to(REPO / "examples").with_suffix("")).replace(os.sep, "__")


@pytest.mark.parametrize("path", EXAMPLES, ids=_name)
def test_example_matches_its_screenshot(renderer, path, tmp_path, request):
    scene = gloam.load_scene(path)
    img = np.asarray(renderer.render(scene, width=160, height=90, samples=1))
    golden = GOLDEN / f"{_name(path)}.png"
    if request.config.getoption("--regenerate-goldens"):
        Image.fromarray(img).save(golden)
        pytest.fail(f"regenerated {golden.name}: run again without --regenerate-goldens")
    if not golden.exists():
        pytest.fail(f"no screenshot {golden}: make it with --regenerate-goldens")
    want = np.asarray(Image.open(golden).convert("RGB")).astype(int)
    diff = np.abs(img.astype(int) - want).max(axis=2)
    ok = (diff <= 12).mean() >= 0.995 and diff.mean() < 1.5
    if not ok:
        Image.fromarray(np.clip(diff * 8, 0, 255).astype(np.uint8)).save(tmp_path / "diff.png")
    off = 100 * (diff > 12).mean()
    assert ok, f"{path.name}: {off:.2f} % of pixels off, mean {diff.mean():.2f}"


# the lecture companion's scripts take other arguments: tests/test_lecture.py runs them
SCRIPTS = sorted(p for p in (REPO / "examples").rglob("*.py") if p.parent.name != "lecture")


@pytest.mark.parametrize("path", SCRIPTS, ids=lambda p: p.stem)
def test_example_script_runs(path, tmp_path):
    """Every example script runs from the repository (no files from outside it)."""
    import subprocess
    import sys

    out = tmp_path / "out.png"
    p = subprocess.run(
        [sys.executable, str(path), "-o", str(out), "--frames", "2"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert p.returncode == 0, p.stderr
    assert Image.open(out).size[0] > 0
