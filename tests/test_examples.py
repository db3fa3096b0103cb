"""Every example scene renders, and still looks as it did: a regression check
against committed screenshots (tests/golden/, 160x90, samples 1).

Golden images catch changes, they prove nothing: correctness is tested against
analytic values and the ray-traced reference elsewhere. Tolerance: 99.5 % of the
pixels within 12 8-bit steps, mean difference under 1.5 steps (llvmpipe on
another CPU may round differently). On failure the difference image is written
next to the test's temporary folder. After an intended change, regenerate with

    GLOAM_REGENERATE=1 .venv/bin/python -m pytest tests/test_examples.py
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import gloam

from .conftest import REPO

GOLDEN = Path(__file__).parent / "golden"
EXAMPLES = sorted((REPO / "examples").rglob("*.toml"))


def _name(path: Path) -> str:
    return str(path.relative_to(REPO / "examples").with_suffix("")).replace(os.sep, "__")


@pytest.mark.parametrize("path", EXAMPLES, ids=_name)
def test_example_matches_its_screenshot(renderer, path, tmp_path):
    scene = gloam.load_scene(path)
    img = np.asarray(renderer.render(scene, width=160, height=90, samples=1))
    golden = GOLDEN / f"{_name(path)}.png"
    if os.environ.get("GLOAM_REGENERATE") or not golden.exists():
        if not os.environ.get("GLOAM_REGENERATE"):
            pytest.fail(f"no screenshot {golden}: regenerate with GLOAM_REGENERATE=1")
        Image.fromarray(img).save(golden)
        return
    want = np.asarray(Image.open(golden).convert("RGB")).astype(int)
    diff = np.abs(img.astype(int) - want).max(axis=2)
    ok = (diff <= 12).mean() >= 0.995 and diff.mean() < 1.5
    if not ok:
        Image.fromarray(np.clip(diff * 8, 0, 255).astype(np.uint8)).save(tmp_path / "diff.png")
    off = 100 * (diff > 12).mean()
    assert ok, f"{path.name}: {off:.2f} % of pixels off, mean {diff.mean():.2f}"
