"""``gloam compare``: the technique table, the JSON, the contact sheet, and errors."""

from __future__ import annotations

import json

import numpy as np

import gloam
from gloam.cli import main
from gloam.compare import compare, contact_sheet, difference_image

from .conftest import REPO
from .test_cli import run
from .test_shadows import POINT, reference

EXAMPLE = str(REPO / "examples" / "shadows.toml")


def test_compare_cli_json_and_sheet(tmp_path, capsys):
    out = tmp_path / "sheet.png"
    args = ["compare", EXAMPLE, "-o", str(out), "--width", "160", "--height", "90"]
    rc = main([*args, "--techniques", "planar,hard,pcss,msm", "--frames", "2", "--json", "-q"])
    assert rc == 0
    data = json.loads(capsys.readouterr().out)
    assert [t["technique"] for t in data["techniques"]] == ["planar", "hard", "pcss", "msm"]
    for t in data["techniques"]:
        # the thin pole's shadow is soft in the reference (a light of radius 0.3)
        # (and at 160x90 the pole's shadow is a couple of pixels wide: IoU at a 0.5
        # threshold swings; the mean visibility error is the robust check here)
        assert t["ms"] > 0 and 0.65 <= t["iou"] <= 1.0 and t["mae"] < 0.05, t
        assert {"false_shadow_rate", "missed_shadow_rate", "pixels"} <= set(t)
        assert {"pen_mae", "area", "grain", "bleed"} <= set(t)
    from PIL import Image

    sheet = np.asarray(Image.open(out))
    # five panels in three columns of 160 (6 pixels apart), two rows of cells
    assert sheet.shape[1] == 3 * 160 + 2 * 6 and sheet.shape[0] > 4 * 90


def test_compare_table_prints_each_technique(tmp_path, capsys):
    out = tmp_path / "sheet.png"
    assert main(["compare", EXAMPLE, "-o", str(out), "--width", "96", "--height", "54",
                 "--techniques", "hard,pcf", "--frames", "1", "-q"]) == 0  # fmt: skip
    text = capsys.readouterr().out
    assert "| hard |" in text and "| pcf |" in text and "IoU" in text


def test_compare_measures_a_bad_technique_as_bad(renderer):
    """The metrics can fail: a shadow map biased far too much misses most of the shadow."""
    s = reference({**POINT, "shadow": {"bias": 0.5}})
    good = compare(
        renderer, reference(POINT), ["hard"], light_index=1, frames=1, reference_samples=1
    )
    bad = compare(renderer, s, ["hard"], frames=1, reference_samples=1)
    assert good.results[0].metrics["iou"] > 0.95
    assert bad.results[0].metrics["iou"] < 0.5
    assert bad.results[0].metrics["missed_shadow_rate"] > 0.5
    assert contact_sheet(bad).ndim == 3


def test_planar_without_a_plane_is_reported_not_fatal(renderer):
    s = reference(POINT)
    s.objects[0] = gloam.SceneObject(name="ground", mesh="cube", scale=(10, 0.01, 10))
    r = compare(renderer, s, ["planar", "hard"], light_index=1, frames=1, reference_samples=1)
    assert r.results[0].metrics is None and "no plane" in r.results[0].note
    assert r.results[1].metrics is not None
    assert "no plane" in r.table()


def test_difference_image_colours():
    ref = np.array([[1.0, 0.0, 0.5]])
    test = np.array([[0.0, 1.0, 0.5]])
    d = difference_image(test, ref)
    assert tuple(d[0, 0]) == (255, 40, 40)  # false shadow
    assert tuple(d[0, 1]) == (60, 120, 255)  # missed
    assert tuple(d[0, 2]) == (0, 0, 0)


def test_compare_errors_exit_2(tmp_path):
    out = tmp_path / "sheet.png"
    p = run("compare", EXAMPLE, "-o", str(out), "--techniques", "hard,ssm")
    assert p.returncode == 2 and "unknown technique 'ssm'" in p.stderr
    p = run("compare", EXAMPLE, "-o", str(out), "--light", "0")
    assert p.returncode == 2 and "--light 0: expected the index of a non-ambient light" in p.stderr
    assert "Traceback" not in p.stderr
    assert not list(tmp_path.iterdir())


def test_the_sheet_is_a_grid_at_the_readmes_width_and_labels_the_rays(renderer):
    """Nine panels (the reference and eight techniques) in three columns of 320
    pixels, not one row 4 320 wide; the ray-traced panel says how many rays it
    traced (fewer than the reference: its grain is charged to it)."""
    from gloam.compare import TECHNIQUES

    s = gloam.load_scene(EXAMPLE)
    r = compare(renderer, s, list(TECHNIQUES), width=320, height=180, frames=1,
                reference_samples=8)  # fmt: skip
    sheet = contact_sheet(r)
    assert sheet.shape[1] <= 1000 and sheet.shape[1] >= 900, sheet.shape
    assert sheet.shape[0] > sheet.shape[1] * 0.6  # three rows of cells, not one
    traced = [t for t in r.results if t.technique == "raytraced"][0]
    light = s.lights[r.light_index]
    assert traced.rays == (light.shadow.samples if light.radius > 0 else 1)
    assert f"raytraced ({traced.rays} ray" in r.table()
    assert r.as_dict()["techniques"][-1]["rays"] == traced.rays
    assert "rays/pixel" in r.table().splitlines()[0]
