"""Fog against the formulas: the lecture's three models with planar and radial
distance, the table, height fog against a numerical integral, volumetric fog
against the closed-form single-scattering solution, shafts, and errors."""

from __future__ import annotations

import math
import subprocess
import sys
import warnings

import numpy as np
import pytest

import gloam
from gloam.errors import SceneError
from gloam.techniques import fog as gf

from .conftest import REPO, encode, hit_plane_y0, pixel_rays, scene, srgb_to_linear

W, H = 160, 120
CAM = {"position": [0, 2, 6], "target": [0, 0, -4], "fov": 60}
GROUND_COLOR = 0.8  # sRGB diffuse of the ground; ambient light only: the surface is that
FOG_COLOR = (0.6, 0.65, 0.7)


def flat_scene(fog_settings: dict, **obj):
    """A large ground seen at a slant, lit by a white ambient light only, so the
    surface colour is known exactly (diffuse, linear) at every pixel."""
    return scene(
        render={"width": W, "height": H, "samples": 1, "background": [0, 0, 0]},
        camera=CAM,
        lights=[{"type": "ambient"}],
        objects=[
            {
                "name": "ground",
                "mesh": "plane",
                "size": 400,
                "material": {"diffuse": [GROUND_COLOR] * 3},
                **obj,
            }
        ],  # fmt: skip
        fog={"color": list(FOG_COLOR), **fog_settings},
    )


def expected(f):
    surf = srgb_to_linear(np.array([GROUND_COLOR] * 3))
    fogc = srgb_to_linear(np.array(FOG_COLOR))
    return encode(f[..., None] * surf + (1 - f[..., None]) * fogc)


def ground_points():
    eye, dirs, fwd = pixel_rays(CAM, W, H)
    return eye, hit_plane_y0(eye, dirs), fwd


# --- formulas -------------------------------------------------------------------------


def test_fog_factor_formulas():
    assert gf.fog_factor(5.0, "linear", start=0, end=10) == pytest.approx(0.5)
    assert gf.fog_factor([-1.0, 20.0], "linear", start=0, end=10).tolist() == [1.0, 0.0]
    assert gf.fog_factor(1 / 0.2, "exp", density=0.2) == pytest.approx(math.exp(-1))
    assert gf.fog_factor(1 / 0.2, "exp2", density=0.2) == pytest.approx(math.exp(-1))
    assert gf.fog_factor(3.0, "exp2", density=0.1) == pytest.approx(math.exp(-0.09))
    with pytest.raises(ValueError):
        gf.fog_factor(1.0, "linear", start=5, end=5)


def test_table_agrees_with_the_formula_within_one_8bit_step():
    z = np.linspace(0, 400, 200001)
    for mode, kw in (("linear", {"start": 2, "end": 30}), ("exp", {"density": 0.1}),
                     ("exp2", {"density": 0.07}), ("exp", {"density": 3.0})):  # fmt: skip
        table, rng = gf.fog_table(mode, **kw)
        err = np.abs(gf.table_lookup(table, rng, z) - gf.fog_factor(z, mode, **kw)).max()
        assert err <= 1 / 255, (mode, kw, err)


def test_height_fog_closed_form_matches_a_numerical_integral():
    rng = np.random.default_rng(5)
    d, b, h0 = 0.3, 0.8, 0.5
    for _ in range(20):
        eye = rng.uniform([-5, 0, -5], [5, 6, 5])
        p = rng.uniform([-20, -1, -20], [20, 8, 20])
        t = np.linspace(0, 1, 20001)
        pts = eye + t[:, None] * (p - eye)
        density = d * np.exp(-b * (pts[:, 1] - h0))
        tau = np.trapezoid(density, t) * np.linalg.norm(p - eye)
        f_num = math.exp(-tau)
        f = float(gf.height_fog_factor(eye, p, d, b, h0))
        assert abs(f - f_num) <= 0.01 * max(f_num, 1e-3), (f, f_num)


def test_homogeneous_inscatter_matches_a_numerical_integral():
    sigma, albedo, g, dist, cos_t = 0.3, 0.8, 0.4, 7.0, 0.6
    t = np.linspace(0, dist, 100001)
    integrand = math.pi * albedo * sigma * gf.henyey_greenstein(cos_t, g) * np.exp(-sigma * t)
    num = np.trapezoid(integrand, t)
    got, trans = gf.homogeneous_inscatter(dist, sigma, albedo, g, cos_t, (1.0, 1.0, 1.0))
    assert got[0] == pytest.approx(num, rel=1e-6)
    assert trans == pytest.approx(math.exp(-sigma * dist))
    # the phase function integrates to 1 over the sphere
    c = np.linspace(-1, 1, 200001)
    assert np.trapezoid(gf.henyey_greenstein(c, 0.7), c) * 2 * math.pi == pytest.approx(1, 1e-4)


# --- the GPU against the formulas -------------------------------------------------------


@pytest.mark.parametrize("distance", ["radial", "planar"])
@pytest.mark.parametrize(
    "fog",
    [
        {"mode": "linear", "start": 3, "end": 25},
        {"mode": "exp", "density": 0.12},
        {"mode": "exp2", "density": 0.08},
    ],
    ids=["linear", "exp", "exp2"],
)
def test_fog_models_match_the_formula(renderer, fog, distance):
    img = renderer.render(flat_scene({**fog, "distance": distance})).astype(float)
    eye, p, fwd = ground_points()
    z = gf.fog_distance(p, eye, fwd, distance)
    kw = {k: v for k, v in fog.items() if k != "mode"}
    want = expected(gf.fog_factor(np.nan_to_num(z, nan=1e9), fog["mode"], **kw))
    on = np.isfinite(z)
    err = np.abs(img - want)[on]
    assert err.max() <= 1.0 + 1e-6, err.max()  # within 1/255 after sRGB encoding


def test_radial_and_planar_agree_at_the_centre_and_differ_at_the_edges(renderer):
    """Planar (|z_eye|) and radial distance are equal on the optical axis and
    differ by 1 / cos(angle to the axis) off it. Tolerance: each image is within
    one 8-bit step of its formula (half a step of rounding plus at most half a
    step of GPU float error, as test_fog_models_match_the_formula checks), so
    their difference is within two steps of the predicted difference."""
    fog = {"mode": "exp", "density": 0.15}
    radial = renderer.render(flat_scene({**fog, "distance": "radial"})).astype(float)
    planar = renderer.render(flat_scene({**fog, "distance": "planar"})).astype(float)
    eye, p, fwd = ground_points()
    zr = gf.fog_distance(p, eye, fwd, "radial")
    zp = gf.fog_distance(p, eye, fwd, "planar")
    predicted = expected(gf.fog_factor(zp, "exp", density=0.15)) - expected(
        gf.fog_factor(zr, "exp", density=0.15)
    )
    diff = planar - radial
    tol = 2.0
    # the four pixels around the axis: half a pixel off it, they agree (< 0.01 step)
    centre = (slice(H // 2 - 1, H // 2 + 1), slice(W // 2 - 1, W // 2 + 1))
    assert np.abs(predicted[centre]).max() < 0.01
    assert np.abs(diff[centre]).max() <= tol
    # near the bottom corners, 40 degrees off the axis, radial is foggier by more
    # than the tolerance: the test tells the two apart
    row = H - 5
    assert predicted[row, 0].min() > tol
    assert diff[row, 0].min() > 0 and diff[row, 0].max() >= predicted[row, 0].max() - tol
    on = np.isfinite(zr)
    assert np.abs(diff - predicted)[on].max() <= tol  # by the predicted amount everywhere


@pytest.mark.parametrize("mode", ["linear", "exp", "exp2"])
def test_fog_table_render_matches_analytic_render(renderer, mode):
    fog = {"mode": mode, "start": 1, "end": 30, "density": 0.1}
    a = renderer.render(flat_scene(fog)).astype(int)
    t = renderer.render(flat_scene({**fog, "table": True})).astype(int)
    assert np.abs(a - t).max() <= 1


def test_height_fog_on_the_gpu_matches_the_closed_form(renderer):
    fog = {"mode": "height", "density": 0.4, "height_falloff": 0.7, "base_height": -0.5}
    img = renderer.render(flat_scene(fog)).astype(float)
    eye, p, _ = ground_points()
    on = np.isfinite(p[..., 0])
    f = gf.height_fog_factor(eye, np.nan_to_num(p), 0.4, 0.7, -0.5)
    assert np.abs(img - expected(f))[on].max() <= 1.0 + 1e-6


def test_background_is_fogged_or_not(renderer):
    s = flat_scene({"mode": "exp", "density": 0.1})
    img = renderer.render(s)
    want = np.round(encode(srgb_to_linear(np.array(FOG_COLOR))))
    assert np.abs(img[0, 0].astype(float) - want).max() <= 1  # the sky is fog coloured
    s.fog.background = False
    assert img[0, 0].tolist() != renderer.render(s)[0, 0].tolist()
    assert renderer.render(s)[0, 0].tolist() == [0, 0, 0]  # the scene's black background


def test_height_fog_sky_looking_up_is_the_closed_form(renderer):
    fog = {"mode": "height", "density": 0.5, "height_falloff": 0.6}
    s = flat_scene(fog)
    img = renderer.render(s).astype(float)
    eye, dirs, _ = pixel_rays(CAM, W, H)
    dy = dirs[0, W // 2, 1]
    assert dy > 0
    tau = 0.5 * math.exp(-0.6 * eye[1]) / (0.6 * dy)
    f = math.exp(-tau)
    fogc = srgb_to_linear(np.array(FOG_COLOR))
    want = encode((1 - f) * fogc)  # background black
    assert np.abs(img[0, W // 2] - want).max() <= 1.5


def test_objects_can_opt_out(renderer):
    s = flat_scene({"mode": "exp", "density": 0.3}, fog=False)
    img = renderer.render(s).astype(float)
    eye, p, _ = ground_points()
    on = np.linalg.norm(np.nan_to_num(p, nan=1e9) - eye, axis=-1) < 150  # on the 400 x 400 ground
    assert np.abs(img - expected(np.ones(p.shape[:2])))[on].max() <= 1.0


# --- volumetric -------------------------------------------------------------------------

SUN_DIR = np.array([0.3, -1.0, -0.4])
BLACK = {"diffuse": [0, 0, 0], "specular": [0, 0, 0]}


def dark_wall_scene(**fog):
    """The camera faces a black wall 8 units away through a homogeneous medium lit by
    an unoccluded directional light: each pixel shows the in-scattered light alone."""
    return scene(
        render={"width": W, "height": H, "samples": 1, "background": [0, 0, 0]},
        camera={"position": [0, 0, 0], "target": [0, 0, -1], "fov": 50},
        lights=[{"type": "directional", "direction": SUN_DIR.tolist(), "intensity": 3.0}],
        objects=[{"name": "wall", "mesh": "plane", "size": 100, "position": [0, 0, -8],
                  "rotation": [90, 0, 0], "material": BLACK}],
        fog={"mode": "volumetric", "density": 0.15, "albedo": 0.8, "anisotropy": 0.3, **fog},
    )  # fmt: skip


@pytest.mark.parametrize("resolution", [1.0, 0.25])
def test_volumetric_without_occluders_matches_the_closed_form(renderer, resolution):
    s = dark_wall_scene(resolution=resolution)
    img = renderer.render(s).astype(float)
    eye, dirs, _ = pixel_rays({"position": [0, 0, 0], "target": [0, 0, -1], "fov": 50}, W, H)
    dist = 8.0 / -dirs[..., 2]  # along each ray to the wall
    towards = -SUN_DIR / np.linalg.norm(SUN_DIR)
    cos_t = dirs @ towards
    L, _t = gf.homogeneous_inscatter(dist, 0.15, 0.8, 0.3, cos_t, (3.0, 3.0, 3.0))
    got = srgb_to_linear(img / 255.0)
    inner = (slice(4, H - 4), slice(4, W - 4))  # the border of a low-resolution upsample
    rel = np.abs(got[inner] - L[inner]) / L[inner]
    assert L[inner].min() > 0.05  # well above 8-bit noise
    assert np.median(rel) <= 0.01 and rel.max() <= 0.02 + 1.5 / 255 / L[inner].min(), rel.max()


def test_capture_fog_stand_in_matches_the_closed_form(renderer):
    """Inside an environment capture (a nested view, depth 1) volumetric fog is the
    unshadowed closed form: against the same reference as the march."""
    s = dark_wall_scene()
    renderer.prepared(s)
    img = renderer.render_frame(s, s.camera, W, H, 1, depth=1).astype(float)
    eye, dirs, _ = pixel_rays({"position": [0, 0, 0], "target": [0, 0, -1], "fov": 50}, W, H)
    dist = 8.0 / -dirs[..., 2]
    towards = -SUN_DIR / np.linalg.norm(SUN_DIR)
    L, _t = gf.homogeneous_inscatter(dist, 0.15, 0.8, 0.3, dirs @ towards, (3.0, 3.0, 3.0))
    got = srgb_to_linear(img / 255.0)
    rel = np.abs(got - L) / L
    assert rel.max() <= 0.005 + 1.0 / 255 / L.min(), rel.max()


def test_capture_fog_stand_in_of_a_point_light_matches_the_march(renderer):
    """A point light in the medium, nothing to shadow it: the capture's quadrature
    about the light (8 nodes) against the main view's 256-step march."""
    s = scene(
        render={"width": 64, "height": 48, "samples": 1, "background": [0, 0, 0]},
        camera={"position": [0, 0, 4], "target": [0, 0, 0], "fov": 60},
        lights=[{"type": "point", "position": [0.6, 0.3, 0], "intensity": 3.0}],
        objects=[{"name": "wall", "mesh": "plane", "size": 100, "position": [0, 0, -3],
                  "rotation": [90, 0, 0], "material": BLACK}],
        fog={"mode": "volumetric", "density": 0.2, "albedo": 0.9, "anisotropy": 0.4,
             "steps": 256, "resolution": 1.0},
    )  # fmt: skip
    march = srgb_to_linear(renderer.render(s).astype(float) / 255.0)[..., 0]
    renderer.prepared(s)
    img = renderer.render_frame(s, s.camera, 64, 48, 1, depth=1)
    stand_in = srgb_to_linear(img.astype(float) / 255.0)[..., 0]
    # an independent reference: 20 000 steps of the single-scattering integral per ray
    eye, dirs, _ = pixel_rays({"position": [0, 0, 4], "target": [0, 0, 0], "fov": 60}, 64, 48)
    length = 7.0 / -dirs[..., 2]
    t = (np.arange(20000) + 0.5) / 20000
    light = np.array([0.6, 0.3, 0.0])
    ref = np.zeros(dirs.shape[:2])
    for r in range(48):
        ts = t[None, :] * length[r, :, None]  # (64, n)
        p = eye + dirs[r, :, None, :] * ts[..., None]
        to = light - p
        d2 = (to * to).sum(-1)
        cos_t = (dirs[r, :, None, :] * to).sum(-1) / np.sqrt(d2)
        phase = gf.henyey_greenstein(cos_t, 0.4)
        f = 0.2 * 0.9 * np.exp(-0.2 * ts) * np.pi * phase * 3.0 / d2
        ref[r] = f.sum(-1) * length[r] / len(t)
    assert ref.max() > 0.2  # the glow around the light
    err_stand = np.abs(stand_in - ref)
    err_march = np.abs(march - ref)
    shown = ref < 0.9  # the glow's centre saturates the 8-bit image
    rel = (err_stand / np.maximum(ref, 1e-3))[shown]
    assert np.median(err_stand) <= 1.0 / 255 and rel.max() < 0.03, rel.max()
    assert err_stand.mean() <= err_march.mean() + 1.0 / 255, (err_stand.mean(), err_march.mean())


def test_volumetric_shaft_behind_an_occluder(renderer):
    """A spot light shines down through the fog past a floating box: seen from the
    side, the column under the box is darker than the cone beside it, and only
    because the box casts (not casting, the column is as bright as beside)."""

    def make(cast: bool):
        return scene(
            render={"width": W, "height": H, "samples": 1, "background": [0, 0, 0]},
            camera={"position": [0, 1.5, 9], "target": [0, 1.5, 0], "fov": 50},
            lights=[{"type": "spot", "position": [0, 7, 0], "target": [0, 0, 0], "inner": 25,
                     "outer": 32, "intensity": 60, "shadow": {"filter": "hard"}}],
            objects=[{"name": "box", "mesh": "cube", "size": 1.0, "position": [0, 3.6, 0],
                      "cast_shadows": cast}, {"name": "ground", "mesh": "plane", "size": 20}],
            fog={"mode": "volumetric", "density": 0.1, "albedo": 1.0},
        )  # fmt: skip

    lit = srgb_to_linear(renderer.render(make(True)) / 255.0).mean(axis=2)
    free = srgb_to_linear(renderer.render(make(False)) / 255.0).mean(axis=2)
    row = H // 2  # y = 1.5, below the box
    centre = lit[row, W // 2 - 2 : W // 2 + 3].mean()
    beside = lit[row, W // 2 + 22 : W // 2 + 27].mean()  # x ~ 1.6: in the cone, off the column
    assert centre < 0.85 * beside, (centre, beside)
    assert centre < 0.85 * free[row, W // 2 - 2 : W // 2 + 3].mean()
    free_beside = free[row, W // 2 + 22 : W // 2 + 27].mean()
    assert abs(beside - free_beside) <= 0.05 * free_beside  # the box shadows its column only


def test_volumetric_is_deterministic_and_seeded(renderer):
    s = dark_wall_scene(steps=8)
    s.lights.append(gloam.PointLight(position=(1, 1, -4), intensity=5))
    a, b = renderer.render(s), renderer.render(s)
    assert np.array_equal(a, b)
    s.fog.seed = 7
    assert not np.array_equal(a, renderer.render(s))


# --- volumetric at a quarter of the resolution, beside depth edges ----------------------------

VOLUMETRIC_EXAMPLE = REPO / "examples" / "fog" / "volumetric.toml"
EDGE_W, EDGE_H = 640, 360  # 160 pixels across at a quarter: the smallest quarter-res march
EDGE_STEPS = 256  # the march's jitter noise falls as 1 / steps: ~1 8-bit step here
EDGE_BAND = 12  # pixels each side of a ground/sky edge: 3 quarter-resolution texels


def horizon_band(renderer, s) -> np.ndarray:
    """Pixels within EDGE_BAND of the edge between the ground and the sky (from the
    id AOV, not from the distances the upsample compares), on either."""
    ids = renderer.render_aovs(s, ["id"], width=EDGE_W, height=EDGE_H)["id"].astype(int)
    ground = ids == 1 + [o.name for o in s.objects].index("ground")
    sky = ids == 0
    edge = np.zeros_like(ground)
    for a, b in ((ground, sky), (sky, ground)):
        edge[1:] |= a[1:] & b[:-1]
        edge[:-1] |= a[:-1] & b[1:]
        edge[:, 1:] |= a[:, 1:] & b[:, :-1]
        edge[:, :-1] |= a[:, :-1] & b[:, 1:]
    near = edge.copy()
    for _ in range(EDGE_BAND):
        grown = near.copy()
        grown[1:] |= near[:-1]
        grown[:-1] |= near[1:]
        grown[:, 1:] |= near[:, :-1]
        grown[:, :-1] |= near[:, 1:]
        near = grown
    assert edge.sum() > EDGE_W / 2  # the horizon crosses the image
    return near & (ground | sky)


def generated_horizon(seed: int) -> gloam.Scene:
    """The volumetric example's ground and fog from another camera height and angle,
    ground size and density, under a soft spot light (its light changes little
    over a texel: a cone's hard edge or an occluder's shaft narrower than a texel
    is a limit of the resolution, which no upsample recovers)."""
    rng = np.random.default_rng(seed)
    s = gloam.load_scene(VOLUMETRIC_EXAMPLE)
    h = rng.uniform(0.6, 3.5)
    s.camera = s.camera.model_copy(update={
        "position": (rng.uniform(-2, 2), h, rng.uniform(5, 12)),
        "target": (rng.uniform(-2, 2), h + rng.uniform(-0.6, 1.0), 0.0)})  # fmt: skip
    ground = next(o for o in s.objects if o.name == "ground")
    s.objects = [ground.model_copy(update={"size": float(rng.uniform(12, 50))})]
    s.fog.density = float(np.exp(rng.uniform(np.log(0.03), np.log(0.3))))
    spot = s.lights[1].model_copy(update={
        "position": (rng.uniform(-4, 4), rng.uniform(5, 9), rng.uniform(-6, 2)),
        "target": (rng.uniform(-2, 2), 0.0, rng.uniform(-4, 2)),
        "inner": float(rng.uniform(0, 10)), "outer": float(rng.uniform(45, 60))})  # fmt: skip
    s.lights = [s.lights[0], spot]
    return s


@pytest.mark.parametrize("case", ["example", 0, 1, 2, 3])
def test_quarter_resolution_fog_matches_the_full_march_beside_the_horizon(renderer, case):
    """Issue #30: the march at a quarter of the resolution, upsampled, against the
    march at every pixel (resolution 1), beside the ground's edges against the sky:
    the example (its shafts and all) and generated horizons. The upsample used to
    fall back to the nearest texel wherever the ground's distance changed by over
    10 % between texels (near its far edge, seen at a grazing angle), in 4 x 4
    blocks, and the blur pulled the sky's last rows towards the rows above (a dark
    line): 6 8-bit steps off in this band on the example (tolerance 3), 2, 3, 4
    and 3 on the generated ones (tolerance 2); now 2 and 1, 1, 1, 1.

    Tolerance, from what differs between two renders of the same fog: the march's
    jitter, measured as the march against itself with another seed, at either
    resolution (nq, nf: the largest difference in the band; the quarter's and the
    full march's noise combine as sqrt((nq^2 + nf^2) / 2)), and one 8-bit step
    (each image rounds by up to half a step)."""
    s = gloam.load_scene(VOLUMETRIC_EXAMPLE) if case == "example" else generated_horizon(case)
    s.fog.steps = EDGE_STEPS
    band = horizon_band(renderer, s)

    def march(resolution: float, seed: int) -> np.ndarray:
        s.fog.resolution, s.fog.seed = resolution, seed
        return renderer.render(s, width=EDGE_W, height=EDGE_H, samples=1).astype(float)

    quarter, quarter2 = march(0.25, 0), march(0.25, 1)
    full, full2 = march(1.0, 0), march(1.0, 1)

    def worst(d):
        return float(np.abs(d).max(axis=-1)[band].max())

    nq, nf = worst(quarter - quarter2), worst(full - full2)
    tol = 1.0 + math.sqrt((nq * nq + nf * nf) / 2)
    # the noise small enough for the blocks' 3 to 6 steps to show (measured: 1 or 2)
    assert max(nq, nf) <= 3, (nq, nf)
    err = worst(quarter - full)
    assert err <= tol, (err, tol, nq, nf)


def test_sky_transmittance():
    assert gf.sky_transmittance("exp2", 0.1) == 0.0
    assert gf.sky_transmittance("volumetric", 0.05, march=100) == pytest.approx(math.exp(-5))
    # height fog straight up from the eye: the integral of d exp(-b (y - h0)) over y
    y = np.linspace(2.0, 200.0, 400001)
    tau = np.trapezoid(0.3 * np.exp(-0.5 * (y - 1.0)), y)
    got = gf.sky_transmittance("height", 0.3, 2.0, falloff=0.5, base_height=1.0)
    assert got == pytest.approx(math.exp(-tau), rel=1e-6)


def skybox_scene(**fog) -> gloam.Scene:
    s = gloam.load_scene(REPO / "examples" / "envmap_cube.toml")
    s.fog = gloam.Fog(**fog)
    return s


@pytest.mark.parametrize("fog, warns", [
    ({"mode": "exp2"}, True),
    ({"mode": "linear"}, True),
    ({"mode": "volumetric"}, True),  # 0.05 per unit over the far plane's 100: e^-5
    ({"mode": "volumetric", "max_distance": 20}, False),  # e^-1 of the sky shows
    ({"mode": "height"}, False),  # thin above the camera: most of the sky shows
    ({"mode": "exp2", "background": False}, False),
])  # fmt: skip
def test_fog_hiding_a_skybox_warns_and_names_the_key(renderer, fog, warns):
    s = skybox_scene(**fog)
    with warnings.catch_warnings(record=True) as got:
        warnings.simplefilter("always")
        renderer.render(s, width=32, height=18, samples=1)
    said = [str(w.message) for w in got if issubclass(w.category, gloam.GloamWarning)]
    said = [m for m in said if "skybox" in m]
    assert len(said) == int(warns), said
    if warns:
        assert "fog.background = false" in said[0] and fog["mode"] in said[0]
    # without a skybox there is nothing to hide
    s.environment.background = False
    with warnings.catch_warnings(record=True) as got:
        warnings.simplefilter("always")
        renderer.render(s, width=32, height=18, samples=1)
    assert not [w for w in got if "skybox" in str(w.message)]


def test_fog_hiding_a_skybox_is_one_cli_warning_line(tmp_path):
    out = tmp_path / "o.png"
    p = subprocess.run(
        [sys.executable, "-m", "gloam.cli", "render", str(REPO / "examples" / "envmap_cube.toml"),
         "--fog", "exp2", "-o", str(out), "--width", "32", "--height", "18", "-q"],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert p.returncode == 0 and out.is_file(), p.stderr
    lines = p.stderr.strip().splitlines()
    assert lines == [lines[0]] and lines[0].startswith("gloam: warning: "), p.stderr
    assert "fog.background = false" in lines[0]


# --- errors -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "fog, message",
    [
        ({"density": -1}, "fog.density: expected a value >= 0"),
        ({"mode": "linear", "start": 10, "end": 5}, "end (5.0) must be greater than start (10.0)"),
        ({"mode": "volumetric", "steps": 0}, "fog.steps: expected a value >= 1"),
        ({"mode": "smoke"}, "fog.mode: expected 'linear', 'exp', 'exp2', 'height' or 'volumetric'"),
        ({"distance": "spherical"}, "fog.distance: expected 'radial' or 'planar'"),
        ({"mode": "height", "table": True}, "table applies to modes linear, exp and exp2"),
    ],
)
def test_bad_fog(fog, message):
    with pytest.raises(SceneError, match=message.replace("(", r"\(").replace(")", r"\)")):
        scene(fog=fog)
