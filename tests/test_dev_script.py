"""The ``./dev`` entry point: its usage text, and setup skipping the reinstall
when the sources are those of the last install (run on a copy, with a stand-in
venv python that records pip calls instead of installing)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

from .conftest import REPO


def test_usage_lists_the_commands_only():
    p = subprocess.run([str(REPO / "dev")], capture_output=True, text=True, timeout=60)
    assert p.returncode == 2
    assert "./dev test" in p.stdout and "./dev demo" in p.stdout and "test-matrix" in p.stdout
    assert "set -e" not in p.stdout and "#" not in p.stdout


def test_setup_reinstalls_only_when_the_sources_change(tmp_path):
    tree = tmp_path / "repo"
    tree.mkdir()
    shutil.copy(REPO / "dev", tree / "dev")
    shutil.copy(REPO / "pyproject.toml", tree / "pyproject.toml")
    shutil.copytree(REPO / "src" / "gloam", tree / "src" / "gloam",
                    ignore=shutil.ignore_patterns("__pycache__"))  # fmt: skip
    log = tmp_path / "pip.log"
    fake = tree / ".venv" / "bin" / "python"
    fake.parent.mkdir(parents=True)
    fake.write_text(
        "#!/bin/sh\n"
        f'if [ "$1" = "-m" ] && [ "$2" = "pip" ]; then echo pip >> "{log}"; exit 0; fi\n'
        f'exec "{sys.executable}" "$@"\n'
    )
    fake.chmod(0o755)
    env = {**os.environ, "PYTHON": sys.executable}

    said: list[str] = []

    def setup() -> int:
        p = subprocess.run([str(tree / "dev"), "setup"], cwd=tree, env=env,
                           capture_output=True, text=True, timeout=120)  # fmt: skip
        assert p.returncode == 0, p.stderr
        said.append(p.stderr)
        return len(log.read_text().splitlines()) if log.exists() else 0

    assert setup() == 1  # first time: installs, and says so before the long pip run
    assert "installing gloam and its dependencies into .venv" in said[-1], said[-1]
    assert setup() == 1  # nothing changed: no pip, and nothing said
    assert said[-1] == "", said[-1]
    chunk = tree / "src" / "gloam" / "shaders" / "fog" / "fog.glsl"
    chunk.write_text(chunk.read_text() + "\n// changed\n")
    assert setup() == 2  # a shader changed: installs again
    assert "the sources changed: reinstalling gloam" in said[-1], said[-1]
    assert setup() == 2
    Path(tree / "pyproject.toml").write_text((tree / "pyproject.toml").read_text() + "\n")
    assert setup() == 3
