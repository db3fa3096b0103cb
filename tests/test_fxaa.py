"""render.aa = "fxaa": less edge error than no anti-aliasing against a 16-sample
supersampled reference, on a seeded family of scenes; a one-pixel checkerboard
texture keeps its contrast."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

import gloam
from gloam.colors import srgb_to_linear

from .conftest import scene

W, H = 160, 96


def family(n: int, seed: int = 0):
    """Boxes, spheres and tori at random places, sizes and turns on a ground, lit
    from random directions: edges at every angle and contrast."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        objs = [{"mesh": "plane", "size": 20, "material": {"diffuse": [0.7, 0.7, 0.7]}}]
        for _k in range(int(rng.integers(3, 7))):
            mesh = str(rng.choice(["cube", "sphere", "torus"]))
            o = {
                "mesh": mesh,
                "position": [float(rng.uniform(-2.5, 2.5)), float(rng.uniform(0.3, 1.5)),
                             float(rng.uniform(-2.5, 2.5))],
                "rotation": [float(v) for v in rng.uniform(0, 360, 3)],
                "material": {"diffuse": [float(v) for v in rng.uniform(0.05, 1.0, 3)]},
            }  # fmt: skip
            if mesh == "torus":
                o.update(radius=0.5, tube=0.15)
            objs.append(o)
        d = rng.normal(size=3)
        d[1] = -abs(d[1]) - 0.5
        out.append(
            scene(
                render={"width": W, "height": H, "samples": 1},
                camera={
                    "position": [float(rng.uniform(-6, 6)), float(rng.uniform(2, 5)), 7.0],
                    "target": [0, 0.5, 0],
                },
                lights=[
                    {"type": "ambient", "intensity": 0.25},
                    {"type": "directional", "direction": d.tolist(), "intensity": 1.0},
                ],
                objects=objs,
            )  # fmt: skip
        )
    return out


def edge_error(renderer, s) -> dict[str, float]:
    """Mean |linear error| over the pixels where plain rendering is off the 16-sample
    reference (> 0.02: the aliased edges), for none, fxaa and 4x MSAA."""
    big = renderer.render(s, width=4 * W, height=4 * H, samples=1)
    ref = srgb_to_linear(big / 255.0).reshape(H, 4, W, 4, 3).mean((1, 3))
    out, edges = {}, None
    for name, aa, samples in (("none", "none", 1), ("fxaa", "fxaa", 1), ("msaa4", "none", 4)):
        s.render.aa = aa
        img = renderer.render(s, width=W, height=H, samples=samples)
        err = np.abs(srgb_to_linear(img / 255.0) - ref).max(-1)
        if edges is None:
            edges = err > 0.02
        out[name] = float(err[edges].mean())
    s.render.aa = "none"
    out["edge_pixels"] = int(edges.sum())
    return out


@pytest.fixture(scope="module")
def family_errors(_session_renderer):
    _session_renderer._activate()
    return [edge_error(_session_renderer, s) for s in family(6)]


def test_fxaa_reduces_edge_error_on_every_scene(family_errors):
    for e in family_errors:
        assert e["edge_pixels"] > 100
        assert e["fxaa"] <= 0.85 * e["none"], e
        assert e["msaa4"] < e["fxaa"], e  # MSAA knows the coverage; FXAA guesses it


def test_fxaa_on_average(family_errors):
    ratio = np.mean([e["fxaa"] / e["none"] for e in family_errors])
    assert ratio <= 0.8, ratio


def test_one_pixel_checkerboard_keeps_its_contrast(renderer, tmp_path):
    """A 64 x 64 checkerboard texture seen 1 texel : 1 pixel (orthographic, from
    above): FXAA keeps at least 95 % of its contrast (a plain FXAA keeps 18 %)."""
    n = 64
    board = (np.indices((n, n)).sum(0) % 2 * 255).astype(np.uint8)
    Image.fromarray(np.stack([board] * 3, -1)).save(tmp_path / "checker.png")
    s = scene(
        render={"width": n, "height": n, "samples": 1, "anisotropy": 1},
        camera={"type": "orthographic", "position": [0, 5, 0], "target": [0, 0, 0],
                "up": [0, 0, -1], "ortho_height": 2.0},
        lights=[{"type": "ambient", "intensity": 1.0}],
        objects=[{"mesh": "plane", "size": 2.0,
                  "material": {"texture": str(tmp_path / "checker.png"),
                               "diffuse": [1, 1, 1], "specular": [0, 0, 0]}}],
    )  # fmt: skip

    def contrast(img):
        g = img[4:-4, 4:-4, 1].astype(float)
        return float(g.max() - g.min()) / 255 if g.size else 0.0

    plain = renderer.render(s)
    s.render.aa = "fxaa"
    fx = renderer.render(s)
    assert contrast(plain) > 0.5  # the pattern is resolved without anti-aliasing
    inner = (slice(4, -4), slice(4, -4))
    kept = (
        np.abs(fx[inner].astype(float) - 127.5).mean()
        / np.abs(plain[inner].astype(float) - 127.5).mean()
    )
    assert kept >= 0.95, kept


def test_fxaa_with_msaa_and_the_key():
    s = gloam.scene_from_dict({"render": {"aa": "fxaa", "samples": 4}})
    assert s.render.aa == "fxaa"
    with pytest.raises(gloam.SceneError, match="render.aa"):
        gloam.scene_from_dict({"render": {"aa": "smaa"}})
