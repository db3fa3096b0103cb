"""The moment filters on examples/shadows.toml's floor under the pole's shadow, at
the example's own size (1280x720, one sample a pixel: the pixels seen at 1:1),
against the ray-traced visibility.

The point light sees that floor at a grazing angle, and the pole's far penumbra
is wide there. It showed blocks: straight bands and a rectangular step across
the far end of the shadow (x 185-325, y 620-650), and a bright notch beside the
shadow nearer the pole (x 355-375, y 500-510). Their causes (techniques/shadows/
moments.py, shadows/moments.glsl): the moments' depth was the casters' range
mapped to [0, 1] and clamped beyond it, so a floor that crossed the farthest
caster's depth read as its own blocker along that line (bands, steps where the
blocker search changed region across it); and the blocker search chose one
region, so the penumbra's width jumped where P crossed a region's threshold
(the notch, a hard edge where the outer penumbra turned lit). Two regions of the
frame are judged:

- ``far``: x 150-400, y 580-700, the far end of the shadow (28 536 floor pixels);
- ``near``: x 330-430, y 440-520, the shadow a metre from the pole's foot
  (7 296 floor pixels; the foot itself, a contact shadow every filter puts a
  pixel off, is left out).

The reference: 256 stratified rays per pixel, box-filtered 5x5 (the filters'
output is smooth; the box's own bias on these penumbrae, 10-60 pixels wide, is
below 0.005). Measured against a second seed: at most 0.012 apart (far) and
0.010 (near), its jump measure (below) 0.005: both far below the tolerances.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import gloam
from gloam.techniques.shadows.family import box5, erode
from gloam.techniques.shadows.raytraced import visibility

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "shadows.toml"
#: rows y0:y1, columns x0:x1 of the 1280x720 frame
REGIONS = {"far": (580, 700, 150, 400), "near": (440, 520, 330, 430)}
RAYS = 256
LIGHT = 1  # the point light


def jump(v: np.ndarray, mask: np.ndarray) -> float:
    """The largest step between two neighbouring pixels (along rows or columns)
    beyond the larger of the steps two pixels before and after it: about the
    step's height where the field jumps, about 0 where it is smooth however steep
    (a slope that changes by d per pixel gives 4 d). What a 4x zoom shows as an
    edge that the penumbra's gradient does not explain."""
    out = 0.0
    for a, m in ((v, mask), (v.T, mask.T)):
        d = np.abs(np.diff(a, axis=1))
        ok = m[:, 1:] & m[:, :-1]
        j = d[:, 2:-2] - np.maximum(d[:, :-4], d[:, 4:])
        good = ok[:, 2:-2] & ok[:, :-4] & ok[:, 4:]
        out = max(out, float(j[good].max()))
    return out


@pytest.fixture(scope="module")
def example_floor(_session_renderer):
    """(scene, {region: (floor mask, reference, the reference with another seed)},
    {filter: visibility}): the scene at its own 1280x720, one sample a pixel."""
    s = gloam.load_scene(EXAMPLE)
    s.render.samples = 1
    assert (s.render.width, s.render.height) == (1280, 720)
    aov = _session_renderer.render_aovs(s, ["position", "normal"])
    regions = {}
    for name, (y0, y1, x0, x1) in REGIONS.items():
        pos = aov["position"][y0:y1, x0:x1]
        nrm = aov["normal"][y0:y1, x0:x1]
        floor = (np.abs(np.nan_to_num(pos[..., 1], nan=1.0)) < 1e-3) & (nrm[..., 1] > 0.99)
        refs = [box5(visibility(s, LIGHT, pos, nrm, RAYS, seed=seed)) for seed in (1, 2)]
        regions[name] = (erode(floor, 2), *refs)
    return s, regions, {}


def _visibility(renderer, example_floor, filt: str) -> np.ndarray:
    s, _regions, cache = example_floor
    if filt not in cache:
        t = s.model_copy(deep=True)
        t.lights[LIGHT].shadow = t.lights[LIGHT].shadow.model_copy(update={"filter": filt})
        cache[filt] = renderer.render_aovs(t, ["visibility"])[f"visibility{LIGHT}"]
    return cache[filt]


def test_the_reference_is_quieter_than_the_tolerances(example_floor):
    """Two seeds of the reference: measured at most 0.012 (far) / 0.010 (near) apart,
    jump 0.005 / 0.030 (near: the box filter's own trace of a 5-pixel penumbra)."""
    _s, regions, _cache = example_floor
    for name, (mask, ref, other) in regions.items():
        assert mask.sum() > (20000 if name == "far" else 5000), name
        assert np.abs(ref - other)[mask].max() < 0.02, name  # a fifth of 0.1
    mask, ref, _other = regions["far"]
    assert jump(ref, mask) < 0.01  # a fifth of 0.05


@pytest.mark.parametrize("filt", ["vsm", "evsm", "msm"])
def test_the_floor_under_the_pole_matches_the_reference(_session_renderer, example_floor, filt):
    """At 1:1: the share of the floor's pixels 0.1 or more off (darker or lighter)
    in each region, at most 0.1 %. Measured vsm / evsm / msm, far: 101 / 967 / 954
    of 28 536 pixels before (0.35 / 3.4 / 3.3 %: the bands and the step), 0 each
    now; near: 17 / 22 / 33 of 7 296 (the notch), 1 / 3 / 1 now. Mean |V - V_ref|
    far 0.016 / 0.030 / 0.021 -> 0.010 / 0.007 / 0.007 (pcss: 0.005)."""
    vis = _visibility(_session_renderer, example_floor, filt)
    _s, regions, _cache = example_floor
    for name, (mask, ref, _other) in regions.items():
        y0, y1, x0, x1 = REGIONS[name]
        err = np.abs(vis[y0:y1, x0:x1] - ref)[mask]
        assert (err > 0.1).mean() <= 0.001, (name, int((err > 0.1).sum()), float(err.mean()))


@pytest.mark.parametrize("filt", ["vsm", "evsm", "msm"])
def test_the_far_floor_has_no_steps(_session_renderer, example_floor, filt):
    """At 4x: the far floor's largest jump between neighbouring pixels beyond the
    local slope (:func:`jump`) at most 0.05, about five 8-bit steps of the floor's
    colour at the penumbra's middle. Measured vsm / evsm / msm: 0.116 / 0.107 /
    0.365 before (the bands' and the step's edges), 0.038 / 0.008 / 0.008 now
    (vsm: a one-pixel kink where the blocker search's finest region first sees
    the pole); pcss 0.012, the reference 0.005."""
    vis = _visibility(_session_renderer, example_floor, filt).astype(np.float64)
    _s, regions, _cache = example_floor
    mask, _ref, _other = regions["far"]
    y0, y1, x0, x1 = REGIONS["far"]
    assert jump(vis[y0:y1, x0:x1], mask) <= 0.05
