"""The ray-traced shadow reference against analytic shadows, and the comparison metrics."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gloam.errors import GloamError
from gloam.techniques.shadows.metrics import compare_visibility
from gloam.techniques.shadows.raytraced import (
    SceneBVH,
    light_samples,
    visibility,
    visibility_from_renderer,
)

from .conftest import scene

W, H = 160, 120
TOP = {  # orthographic, straight down: image x = world +x, image up = world -z
    "type": "orthographic",
    "position": [0, 10, 0],
    "target": [0, 0, 0],
    "up": [0, 0, -1],
    "ortho_height": 4,
}
PX = 4 / H  # world size of a pixel
GROUND = {"name": "ground", "mesh": "plane", "size": 20}
CUBE = {"name": "cube", "mesh": "cube", "size": 1, "position": [0, 0.5, 0]}


def cube_scene(light, camera=TOP, objects=(GROUND, CUBE)):
    return scene(
        render={"width": W, "height": H, "samples": 1},
        camera=camera,
        lights=[{"type": "ambient", "intensity": 0.1}, light],
        objects=list(objects),
    )


def trace(renderer, s, light_index=1, **kw):
    """(visibility, positions) of the scene's camera view."""
    aov = renderer.render_aovs(s, ["position", "normal"])
    v = visibility(s, light_index, aov["position"], aov["normal"], **kw)
    return v, aov["position"]


def ground(p):
    return np.abs(p[..., 1]) < 1e-4


# --- analytic hard shadows ----------------------------------------------------------


def test_point_light_shadow_is_the_projected_top_face(renderer):
    s = cube_scene({"type": "point", "position": [0, 4, 0]})
    v, p = trace(renderer, s, samples=64)
    assert v.shape == (H, W) and v.dtype == np.float32
    assert set(np.unique(v)) <= {0.0, 1.0}  # zero radius: one exact ray per pixel
    half = 0.5 * 4 / (4 - 1)  # the top face (y = 1) projected from y = 4 onto y = 0
    cheb = np.maximum(np.abs(p[..., 0]), np.abs(p[..., 2]))
    g = ground(p)
    inside = g & (cheb < half - PX)
    outside = g & (cheb > half + PX)
    assert inside.sum() > 300 and outside.sum() > 10000
    assert (v[inside] == 0).all()
    assert (v[outside] == 1).all()
    top = np.abs(p[..., 1] - 1) < 1e-4
    assert top.sum() > 500 and (v[top] == 1).all()


def test_directional_light_shadow_shifts_along_the_light(renderer):
    s = cube_scene({"type": "directional", "direction": [1, -1, 0]})
    v, p = trace(renderer, s)
    x, z, g = p[..., 0], p[..., 2], ground(p)
    # a ground point is shadowed when the ray towards (-1, 1, 0) meets the cube:
    # x - t in [-0.5, 0.5] for some height t in [0, 1] and |z| < 0.5
    inside = g & (x > -0.5 + PX) & (x < 1.5 - PX) & (np.abs(z) < 0.5 - PX)
    outside = g & ((x < -0.5 - PX) | (x > 1.5 + PX) | (np.abs(z) > 0.5 + PX))
    assert inside.sum() > 600 and (v[inside] == 0).all()
    assert (v[outside] == 1).all()
    assert np.nanmean(np.where(inside, x, np.nan)) > 0.9  # the shadow lies towards +x
    top = np.abs(p[..., 1] - 1) < 1e-4
    assert (v[top] == 1).all()


def test_background_non_casters_and_ambient(renderer):
    small = {"mesh": "plane", "size": 2}
    s = cube_scene({"type": "point", "position": [0, 4, 0]}, objects=[small, CUBE])
    v, p = trace(renderer, s)
    empty = np.isnan(p[..., 0])
    assert empty.sum() > 1000 and (v[empty] == 1).all()
    assert (v[~empty] == 0).any()
    # an object that casts no shadows is no occluder
    hidden = {**CUBE, "cast_shadows": False}
    s2 = cube_scene({"type": "point", "position": [0, 4, 0]}, objects=[small, hidden])
    v2, _ = trace(renderer, s2)
    assert (v2 == 1).all()
    with pytest.raises(GloamError, match="ambient"):
        visibility(s, 0, p, p)
    with pytest.raises(GloamError, match="light_index"):
        visibility(s, 5, p, p)


def test_from_renderer_matches_and_reuses_the_bvh(renderer):
    s = cube_scene({"type": "point", "position": [0, 4, 0]})
    bvh = SceneBVH(s)
    assert bvh.triangle_count == 2 + 12
    assert bvh.epsilon == pytest.approx(2.0**-16 * 10)  # the floor's half size
    v = visibility_from_renderer(renderer, s, 1, width=40, height=30, bvh=bvh)
    assert v.shape == (30, 40)
    assert (v == 0).any() and (v == 1).any()


def test_occluded_rays():
    bvh = SceneBVH(scene(objects=[{"mesh": "plane", "size": 2}]))
    o = np.array([[0, 1, 0], [0, 1, 0], [0, 1, 0], [5, 1, 0], [0, 1, 0]], float)
    d = np.array([[0, -1, 0], [0, -1, 0], [0, 1, 0], [0, -1, 0], [0, -1, 0]], float)
    t = np.array([2.0, 0.5, 2.0, 2.0, -1.0])
    assert bvh.occluded(o, d, t).tolist() == [True, False, False, False, False]
    assert not SceneBVH(scene()).occluded(o, d, t).any()  # no triangles at all


# --- soft shadows ---------------------------------------------------------------------


def disc_visible(h):
    """Visible fraction of a uniformly bright disc whose centre lies at signed
    distance h (in radii) on the hidden side of a straight occluding edge."""
    h = np.clip(h, -1.0, 1.0)
    return (np.arccos(h) - h * np.sqrt(1 - h * h)) / math.pi


def test_sphere_light_penumbra_matches_the_disc_model(renderer):
    r = 0.3
    cam = {**TOP, "ortho_height": 2}
    px = 2 / H
    s = cube_scene({"type": "point", "position": [0, 4, 0], "radius": r}, camera=cam)
    v, p = trace(renderer, s, samples=64)
    x, z = p[..., 0], p[..., 2]
    # ground beyond the edge (x = 0.5, y = 1), away from the cube's corners
    sel = ground(p) & (x > 0.5) & (np.abs(z) < 0.2)
    g = x[sel]
    # the light centre C = (0, 4) against the plane through the edge and the point:
    # signed distance s (> 0: centre hidden), in angle units relative to the light's size
    dist = np.hypot(g, 4.0)
    s_dist = (2 - 3 * g) / np.hypot(g - 0.5, 1.0)
    h = np.arcsin(s_dist / dist) / np.arcsin(r / dist)
    expected = disc_visible(h)
    got = v[sel]
    margin = 1.5 * px * 3 / r  # about a pixel and a half of h
    assert (got[h > 1 + margin] == 0).all() and (h > 1 + margin).sum() > 30  # umbra
    assert (got[h < -1 - margin] == 1).all()  # fully lit
    mid = (expected > 0.1) & (expected < 0.9)
    assert mid.sum() > 100 and ((got[mid] > 0) & (got[mid] < 1)).all()
    # per image column, the mean over rows beats the per-pixel sampling noise
    cols = np.round(g / px).astype(int)
    for c in np.unique(cols[mid]):
        k = cols == c
        assert abs(got[k].mean() - expected[k].mean()) < 0.03, c
    assert np.abs(got - expected).max() < 0.15


def test_penumbra_widens_with_distance_from_the_occluder(renderer):
    """A sun of angular diameter 4 degrees at 45 degrees behind a tall thin wall:
    the shadow's side edge (the wall's vertical edge at z = 0.5) is soft by
    about 2 * L * tan(2 deg), L the distance along the ray from ground to edge."""
    wall = {"mesh": "cube", "size": 1, "position": [-1.5, 1.5, 0], "scale": [0.2, 3, 1]}
    s = cube_scene(
        {"type": "directional", "direction": [1, -1, 0], "angle": 4}, objects=[GROUND, wall]
    )
    v, p = trace(renderer, s, samples=64)
    x = p[H // 2, :, 0]
    side = p[:, 0, 2] > 0
    widths = []
    for d in (0.5, 1.5, 2.5):  # distance from the wall's face towards the shadow, x = -1.4
        col = int(np.argmin(np.abs(x - (-1.4 + d))))
        counts = [((v[side, c] > 0) & (v[side, c] < 1)).sum() for c in (col - 1, col, col + 1)]
        measured = float(np.mean(counts))
        predicted = 2 * math.sqrt(2) * (x[col] + 1.4) * math.tan(math.radians(2)) / PX
        assert abs(measured - predicted) <= 2.0, (d, measured, predicted)
        widths.append(measured)
    assert widths[0] < widths[1] < widths[2]
    assert widths[2] >= widths[0] + 4


def test_square_sample_counts_stratify_both_dimensions():
    """n = m^2 rays per pixel: one in each cell of an m x m grid of the two
    sampling dimensions (so an edge across the light varies only the m or so cells
    it crosses). On random straight edges across a small directional light the
    mean |V - exact| of 256 rays is about 0.006; the Latin hypercube this replaced
    gave 0.009, independent rays 0.02."""
    from gloam.techniques.shadows.raytraced import _cone, _stratified

    rng = np.random.default_rng(3)
    u1, u2 = _stratified(rng, 500, 256)
    cells = np.floor(u1 * 16) * 16 + np.floor(u2 * 16)
    assert all(len(np.unique(c)) == 256 for c in cells)
    a, b = _stratified(rng, 4, 7)  # not a square: a Latin hypercube
    assert all(sorted(np.floor(x * 7)) == list(range(7)) for x in (*a, *b))

    omc = 1 - math.cos(math.radians(1.0))
    dirs = _cone(np.array([0.0, 0.0, 1.0]), np.float64(omc), *_stratified(rng, 4000, 256))
    ang = rng.random(4000) * 2 * math.pi
    h = rng.uniform(-0.95, 0.95, 4000)  # the edge's distance from the centre, in radii
    side = dirs[..., 0] * np.cos(ang)[:, None] + dirs[..., 1] * np.sin(ang)[:, None]
    got = (side > h[:, None] * math.sin(math.radians(1.0))).mean(axis=1)
    err = np.abs(got - disc_visible(h))
    assert err.mean() < 0.0075, err.mean()


def test_seeded_determinism(renderer):
    s = cube_scene({"type": "point", "position": [0, 4, 0], "radius": 0.3})
    aov = renderer.render_aovs(s, ["position", "normal"], width=80, height=60)
    pos, nrm = aov["position"], aov["normal"]
    bvh = SceneBVH(s)
    a = visibility(s, 1, pos, nrm, samples=32, seed=7, bvh=bvh)
    b = visibility(s, 1, pos, nrm, samples=32, seed=7, bvh=bvh)
    c = visibility(s, 1, pos, nrm, samples=32, seed=8, bvh=bvh)
    assert np.array_equal(a, b)
    diff = np.abs(a - c)
    soft = (a > 0) & (a < 1)
    assert soft.sum() > 50
    assert (diff > 0).sum() > 0.3 * soft.sum()  # other noise ...
    assert diff.max() <= 0.25 and diff[soft].mean() < 0.06  # ... same shadow
    assert (a[(a == 0) | (a == 1)] == c[(a == 0) | (a == 1)]).mean() > 0.99


def test_light_samples():
    rng = np.random.default_rng(0)
    s = scene(
        lights=[
            {"type": "point", "position": [1, 2, 3]},
            {"type": "directional", "direction": [0, -2, 0], "angle": 10},
            {"type": "spot", "position": [0, 5, 0], "radius": 0.5},
            {"type": "ambient"},
        ]
    )
    point, sun, spot, ambient = s.lights
    assert np.array_equal(light_samples(point, 64, rng), [[1, 2, 3]])  # exact: one sample
    dirs = light_samples(sun, 500, rng)
    cos = dirs @ np.array([0, -1.0, 0])
    assert dirs.shape == (500, 3) and np.allclose(np.linalg.norm(dirs, axis=1), 1)
    assert cos.min() >= math.cos(math.radians(5)) - 1e-12
    assert cos.min() < math.cos(math.radians(4.5))  # fills the cone
    centre = np.array([0, 5.0, 0])
    ball = light_samples(spot, 500, rng)
    assert np.linalg.norm(ball - centre, axis=1).max() <= 0.5 + 1e-12
    receiver = np.array([3.0, 0, 0])
    pts = light_samples(spot, 500, rng, receiver=receiver)
    assert np.allclose(np.linalg.norm(pts - centre, axis=1), 0.5)
    assert ((pts - centre) @ (receiver - centre) > 0).all()  # the side the receiver sees
    with pytest.raises(GloamError):
        light_samples(ambient, 4, rng)


# --- metrics ----------------------------------------------------------------------------


def test_metrics_on_known_arrays():
    ref = np.array([[0.0, 0.0, 1.0, 1.0], [0.0, 0.2, 1.0, 1.0]])
    test = np.array([[0.0, 1.0, 0.0, 1.0], [0.0, 0.4, 1.0, 0.6]])
    m = compare_visibility(test, ref)
    # shadowed (< 0.5): ref at (0,0) (0,1) (1,0) (1,1); test at (0,0) (0,2) (1,0) (1,1)
    assert m["pixels"] == 8
    assert m["iou"] == pytest.approx(3 / 5)
    assert m["mae"] == pytest.approx((1 + 1 + 0.2 + 0.4) / 8)
    assert m["false_shadow_rate"] == pytest.approx(1 / 8)  # (0,2), of all 8 pixels
    assert m["missed_shadow_rate"] == pytest.approx(1 / 4)  # (0,1), of ref's 4 shadowed
    mask = np.array([[True, True, False, False], [False, False, True, True]])
    m = compare_visibility(test, ref, mask)
    assert m["pixels"] == 4
    assert m["iou"] == pytest.approx(1 / 2)  # union (0,0) (0,1); both at (0,0)
    assert m["mae"] == pytest.approx((1 + 0.4) / 4)
    assert m["false_shadow_rate"] == 0.0
    assert m["missed_shadow_rate"] == pytest.approx(1 / 2)
    # at 0.7, (1,3) = 0.6 is shadowed in the test too: union 6, intersection 3
    assert compare_visibility(test, ref, threshold=0.7)["iou"] == pytest.approx(3 / 6)


def test_metrics_edge_cases():
    lit = np.ones((3, 3))
    m = compare_visibility(lit, lit)
    assert m == {
        "iou": 1.0,
        "mae": 0.0,
        "false_shadow_rate": 0.0,
        "missed_shadow_rate": 0.0,
        "pixels": 9,
    }
    dark = np.zeros((3, 3))
    m = compare_visibility(lit, dark)
    assert m["iou"] == 0.0 and m["missed_shadow_rate"] == 1.0 and m["false_shadow_rate"] == 0.0
    m = compare_visibility(dark, lit)
    assert m["iou"] == 0.0 and m["false_shadow_rate"] == 1.0 and m["missed_shadow_rate"] == 0.0
    with_nan = dark.copy()
    with_nan[0, 0] = np.nan
    assert compare_visibility(with_nan, dark)["pixels"] == 8
    assert compare_visibility(lit, lit, np.zeros((3, 3), bool))["pixels"] == 0
    with pytest.raises(ValueError):
        compare_visibility(lit, np.ones((2, 3)))
