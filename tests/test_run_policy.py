"""The suite's own rules, run on a copy of its conftest in a temporary tree:
goldens are rewritten only on request and a regenerating run fails; a skip
whose reason is not allow-listed fails the run."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

from .conftest import REPO

HERE = Path(__file__).parent


def _tree(tmp: Path) -> Path:
    tests = tmp / "tests"
    (tests / "golden").mkdir(parents=True)
    (tmp / "examples").mkdir()
    for name in ("__init__.py", "conftest.py", "test_examples.py"):
        shutil.copy(HERE / name, tests / name)
    (tests / "allowed_skips.txt").write_text("# none\n")
    shutil.copy(REPO / "examples" / "reference.toml", tmp / "examples" / "reference.toml")
    return tests


def _pytest(tmp: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "tests", *args],
        cwd=tmp,
        capture_output=True,
        text=True,
        timeout=300,
    )


def test_goldens_are_regenerated_only_on_request_and_that_run_fails(tmp_path, monkeypatch):
    tests = _tree(tmp_path)
    golden = tests / "golden" / "reference.png"
    # no golden: a failure that says how to make it (an environment value changes nothing)
    monkeypatch.setenv("GLOAM_REGENERATE", "1")
    p = _pytest(tmp_path, "-k", "screenshot")
    assert p.returncode == 1 and "--regenerate-goldens" in p.stdout and not golden.exists()
    monkeypatch.delenv("GLOAM_REGENERATE")
    p = _pytest(tmp_path, "-k", "screenshot", "--regenerate-goldens")
    assert p.returncode == 1 and "regenerated reference.png" in p.stdout and golden.is_file()
    assert _pytest(tmp_path, "-k", "screenshot").returncode == 0
    # a changed golden is caught
    from PIL import Image

    Image.new("RGB", Image.open(golden).size, (255, 0, 255)).save(golden)
    assert _pytest(tmp_path, "-k", "screenshot").returncode == 1


def test_a_skip_not_on_the_allow_list_fails_the_run(tmp_path):
    tests = _tree(tmp_path)
    (tests / "test_skipper.py").write_text(
        "import pytest\n\ndef test_s():\n    pytest.skip('needs the moon')\n"
    )
    p = _pytest(tmp_path, "-rs", "-k", "skipper")
    assert p.returncode == 1 and "needs the moon" in p.stdout and "allowed_skips" in p.stdout
    (tests / "allowed_skips.txt").write_text("# allowed\nneeds the moon\n")
    assert _pytest(tmp_path, "-rs", "-k", "skipper").returncode == 0
