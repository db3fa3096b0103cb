"""Shared fixtures: one GL renderer for the session, analytic camera rays."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import gloam
from gloam.colors import linear_to_srgb, srgb_to_linear

REPO = Path(__file__).resolve().parents[1]
# third-party meshes, textures and environment maps shipped with the repository
# (sources and licences in examples/assets/SOURCES.md)
ASSETS = REPO / "examples" / "assets"


@pytest.fixture(scope="session")
def _session_renderer():
    with gloam.Renderer() as r:
        yield r
        assert r.ctx.error == "GL_NO_ERROR"


@pytest.fixture
def renderer(_session_renderer):
    """The session's renderer, made current: tests that render through the CLI
    create and close renderers of their own, and tests that call GL directly
    (``renderer.ctx``) must not depend on which context was current last."""
    _session_renderer._activate()
    return _session_renderer


@pytest.fixture(scope="session")
def assets() -> Path:
    return ASSETS


def scene_examples() -> list[Path]:
    """Every scene file in examples/ (job files, which have jobs or a sweep,
    are left out: tests/test_batch.py runs them)."""
    from gloam.batch.jobs import is_job_file
    from gloam.scene_file import read_toml

    return [p for p in sorted((REPO / "examples").rglob("*.toml")) if not is_job_file(read_toml(p))]


def scene(**data) -> gloam.Scene:
    return gloam.scene_from_dict(data, source="<test>")


def pixel_rays(cam: dict, width: int, height: int):
    """Independent camera model: world-space ray directions through pixel centres,
    row 0 at the top, for a perspective camera given as a scene-file dict."""
    eye = np.asarray(cam["position"], float)
    f = np.asarray(cam["target"], float) - eye
    f /= np.linalg.norm(f)
    up = np.asarray(cam.get("up", (0, 1, 0)), float)
    r = np.cross(f, up)
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    th = math.tan(math.radians(cam["fov"]) / 2)
    cols = (np.arange(width) + 0.5) / width * 2 - 1
    rows = 1 - (np.arange(height) + 0.5) / height * 2
    x, y = np.meshgrid(cols * th * width / height, rows * th)
    d = f + x[..., None] * r + y[..., None] * u
    return eye, d / np.linalg.norm(d, axis=-1, keepdims=True), f


def hit_plane_y0(eye, dirs):
    """Points where the rays meet y = 0 (nan where they go up)."""
    t = -eye[1] / dirs[..., 1]
    t = np.where(t > 0, t, np.nan)
    return eye + t[..., None] * dirs


def encode(linear) -> np.ndarray:
    """Linear -> sRGB in 0..255 floats (not rounded)."""
    return linear_to_srgb(linear) * 255.0


__all__ = ["encode", "hit_plane_y0", "pixel_rays", "scene", "srgb_to_linear"]


def scene_from_dict_at(toml_text: str, base_dir: Path) -> gloam.Scene:
    from gloam.scene_file import tomllib

    return gloam.scene_from_dict(tomllib.loads(toml_text), source="<doc>", base_dir=base_dir)


# --- run policy: golden regeneration on request only, no unexpected skips ---------------

ALLOWED_SKIPS = Path(__file__).parent / "allowed_skips.txt"


def pytest_addoption(parser):
    parser.addoption(
        "--regenerate-goldens",
        action="store_true",
        help="rewrite tests/golden/*.png from this run's renders; the tests that do fail",
    )


def allowed_skip_reasons() -> list[str]:
    """The skip reasons CI accepts (one substring a line; # comments)."""
    lines = ALLOWED_SKIPS.read_text().splitlines() if ALLOWED_SKIPS.is_file() else []
    return [s.strip() for s in lines if s.strip() and not s.lstrip().startswith("#")]


_skips: list[tuple[str, str]] = []


def pytest_runtest_logreport(report):
    if report.skipped and not hasattr(report, "wasxfail"):
        reason = report.longrepr[2] if isinstance(report.longrepr, tuple) else str(report.longrepr)
        _skips.append((report.nodeid, reason))


def pytest_sessionfinish(session, exitstatus):
    allowed = allowed_skip_reasons()
    bad = [(n, r) for n, r in _skips if not any(a in r for a in allowed)]
    if bad:
        tr = session.config.pluginmanager.get_plugin("terminalreporter")
        if tr is not None:
            tr.write_line(
                f"{len(bad)} test(s) skipped for a reason not in {ALLOWED_SKIPS.name}:", red=True
            )
            for nodeid, reason in bad:
                tr.write_line(f"  {nodeid}: {reason}", red=True)
        session.exitstatus = pytest.ExitCode.TESTS_FAILED
