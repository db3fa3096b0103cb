"""Soft shadows against the ray-traced reference on a seeded family of scenes
(gloam.techniques.shadows.family; the full family and the targets are in
benchmarks/soft_shadows.py, this is its first six scenes at the same 256x192,
against 256 rays instead of 1024), and the moment filters' own behaviour."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import gloam
from gloam.techniques.shadows.family import (
    box5,
    erode,
    evaluate,
    slab_family,
    soft_family,
    soft_metrics,
)

FILTERS = ("pcss", "vsm", "evsm", "msm")


@pytest.fixture(scope="module")
def family_results(_session_renderer):
    """{filter: [metrics per scene]} over the first six scenes (two of each light),
    at the benchmark's size: at 192x144 a sun over a pole has a one-pixel penumbra
    (pcss grain 0.029 there), which no filter can make smooth."""
    renderer = _session_renderer
    out = {f: [] for f in FILTERS}
    for fam in soft_family(6, seed=0, width=256, height=192):
        ref = mask = None
        for f in FILTERS:
            m, _v, ref, mask = evaluate(renderer, fam, f, ref, mask)
            out[f].append(m)
    return out


def test_the_family_has_penumbrae_to_judge(family_results):
    assert all(m["penumbra_pixels"] >= 40 for m in family_results["pcss"])


def test_pcss_finds_its_blockers(family_results):
    """The defect this replaced: blocker searches that miss (no shadow where the
    reference has an umbra, stippled rims), and a tilted floor shadowing itself
    under the kernel (a third too dark), penumbrae widened by the blurs after the
    taps. Measured here, worst of six scenes: bleed 0, pen_mae 0.035, area
    0.94-1.12, grain 0.019 (a sun over a pole). The issue's targets, asserted:
    pen_mae 0.06, area 0.75-1.33, grain 0.02, bleed 0.01."""
    rows = family_results["pcss"]
    assert max(m["bleed"] for m in rows) <= 0.01
    assert max(m["pen_mae"] for m in rows) <= 0.06
    assert max(m["grain"] for m in rows) <= 0.02
    assert min(m["area"] for m in rows) >= 0.75 and max(m["area"] for m in rows) <= 1.33


@pytest.mark.parametrize("filt,bleed", [("pcss", 0.01), ("vsm", 0.02), ("evsm", 0.02),
                                         ("msm", 0.02)])
def test_a_thick_floating_caster_keeps_its_umbra(_session_renderer, filt, bleed):
    """Six floating boxes under large, high lights (family.slab_family): where the
    light's rim reaches past a side, the side's lower edge casts the umbra's edge,
    and the near faces' depth buffer (and moments) hold only the top. With one
    layer, part of the umbra was lit: pcss bleed 0.020 and 0.052 in two of these
    six (0.119 in the twelfth), the moment filters 0.038-0.065 here (0.14-0.18
    over twelve). With the back faces' buffer (pcss: shadow_pcss step 4; the
    moment filters: shadow_moments' second visibility) pcss 0.002 at most and
    pen_mae 0.023-0.034 (0.025-0.036 without), the moment filters within 0.016
    (0.015 / 0.012 / 0.010 with the blended blocker search and seven ring reads)."""
    rows = [evaluate(_session_renderer, fam, filt, rays=128)[0]
            for fam in slab_family(6, seed=0, width=160, height=120)]  # fmt: skip
    assert all(m["penumbra_pixels"] >= 500 for m in rows)
    assert max(m["bleed"] for m in rows) <= bleed
    assert max(m["pen_mae"] for m in rows) <= 0.045


def test_contact_shadows_keep_their_outer_edge(_session_renderer):
    """Resting casters whose penumbrae thin to a pixel or two at the contact (the
    full family's scenes 07, 16, 18: a spot over a torus, a spot over a resting
    caster, a point light over a torus), at the benchmark's size. A slope-scaled
    polygon offset in the shadow pass pushed the casters' silhouette texels (steep
    in depth) behind the floor just beside the contact, so the outer edge of those
    penumbrae read lit: grain 0.0226 / 0.0201 / 0.0227 against this 256-ray
    reference with slope_bias 1.5, 0.0193 / 0.0183 / 0.0208 with pcss's default
    of 0 (maps.SLOPE_BIAS; 0.0185 / 0.0173 / 0.0194 against 1024 rays). The
    reference's own noise adds about 0.001 at 256 rays; the bound, 0.022, lies
    between the two."""
    fam = soft_family(20, seed=0, width=256, height=192)
    for k in (7, 16, 18):
        m = evaluate(_session_renderer, fam[k], "pcss", rays=256)[0]
        assert m["penumbra_pixels"] >= 100, fam[k].name
        assert m["grain"] <= 0.022, (fam[k].name, m)
        assert m["pen_mae"] <= 0.03, (fam[k].name, m)


def test_slope_bias_defaults_per_filter_and_can_be_set():
    from gloam.techniques.shadows.maps import slope_factor

    for f in ("hard", "pcf", "pcss"):
        assert slope_factor(gloam.scene.Shadow(filter=f)) == 0.0
    for f in ("vsm", "evsm", "msm"):
        assert slope_factor(gloam.scene.Shadow(filter=f)) == 1.5
    assert slope_factor(gloam.scene.Shadow(filter="pcss", slope_bias=2.0)) == 2.0


@pytest.fixture(scope="module")
def example_far_floor(_session_renderer):
    """examples/shadows.toml at 320x180: its floor's far side, beyond the pole's
    shadow, which the point light sees at a grazing angle; the 64-ray reference."""
    from gloam.techniques.shadows.raytraced import visibility_from_renderer

    s = gloam.load_scene(Path(__file__).resolve().parents[1] / "examples" / "shadows.toml")
    s.render.width, s.render.height, s.render.samples = 320, 180, 1
    ref = visibility_from_renderer(_session_renderer, s, 1, 64, seed=1)
    pos = _session_renderer.render_aovs(s, ["position"])["position"]
    far = (np.abs(np.nan_to_num(pos[..., 1], nan=1.0)) < 1e-3) & (np.nan_to_num(pos[..., 2]) > 2.5)
    return s, ref, far


@pytest.mark.parametrize("filt", ["vsm", "evsm", "msm"])
def test_a_grazing_floor_does_not_shadow_itself(_session_renderer, example_far_floor, filt):
    """Under the wide kernel of the pole's far penumbra, the floor's own texels
    on the light's side of P are nearer the light than P, and the moments
    counted them as blockers: the floor read too dark, in blocks along the mip
    levels' edges (share of these pixels more than 0.15 darker than the
    reference: vsm 0.0030, evsm 0.044, msm 0.0012). Each read now compares
    against the floor's tangent plane at its own offset: 0.0001 / 0.0002 / 0;
    0 each with the moments' unclamped depth (the example at its own size:
    tests/test_moment_far_floor.py)."""
    s, ref, far = example_far_floor
    s = s.model_copy(deep=True)
    s.lights[1].shadow = s.lights[1].shadow.model_copy(update={"filter": filt})
    vis = _session_renderer.render_aovs(s, ["visibility"])["visibility1"]
    assert far.sum() > 5000
    assert ((ref - vis) > 0.15)[far].mean() <= 0.001


def test_msm_is_right_and_smooth(family_results):
    """Worst of six scenes, measured: pen_mae 0.036, area 0.95-1.18, grain 0.019,
    bleed 0 (with the blended blocker search, the unclamped moment depth and
    seven ring reads: 0.034, 0.97-1.18, 0.0163, 0; at 192x144: 0.037, 0.94-1.10,
    0.020, 0.010-0.015 where penumbrae span several pixels; with the
    visibility's four reads on the axes there: 0.043, 0.92-1.03, 0.023). The
    issue's targets, asserted: pen_mae 0.10, area 0.6-1.6, bleed 0.02, grain
    0.02. With the visibility read once at its mip level (a block not centred
    on P) grain was 0.048 and pen_mae 0.050."""
    rows = family_results["msm"]
    assert max(m["pen_mae"] for m in rows) <= 0.10
    assert 0.6 <= min(m["area"] for m in rows) and max(m["area"] for m in rows) <= 1.6
    assert max(m["bleed"] for m in rows) <= 0.02
    assert max(m["grain"] for m in rows) <= 0.02
    for ms in rows:  # smooth where the penumbra spans several pixels
        if ms["penumbra_pixels"] > 1000:
            assert ms["grain"] < 0.025


def test_every_moment_filter_meets_the_targets(family_results):
    """vsm, evsm and msm within the issue's targets for the moment filters.
    Measured, worst of six scenes: pen_mae 0.036 / 0.037 / 0.036, area 0.95-1.19,
    bleed 0, grain 0.019 each (now 0.034 / 0.035 / 0.034, 0.97-1.18, 0, 0.0167 /
    0.0164 / 0.0163; at 192x144 0.020 each: the penumbra one or two
    pixels wide of a sun over a pole; the visibility's four reads on the axes
    gave 0.023 / 0.026 / 0.023 there, evsm with both warps' bounds cut alike,
    EVSM_POSITIVE_CUT 1, 0.022). evsm's blocker estimate was its negative warp's mean taken as a
    depth, a soft minimum biased towards the light by log(blocker share) / c-:
    penumbrae half as wide (pen_mae 0.119, area 0.49-0.94 here)."""
    for f in ("vsm", "evsm", "msm"):
        rows = family_results[f]
        assert max(m["pen_mae"] for m in rows) <= 0.10, f
        assert 0.6 <= min(m["area"] for m in rows), f
        assert max(m["area"] for m in rows) <= 1.6, f
        assert max(m["bleed"] for m in rows) <= 0.02, f
        assert max(m["grain"] for m in rows) <= 0.02, f


@pytest.fixture(scope="module")
def eighth_scene(_session_renderer):
    """(scene, reference, mask) of the family's eighth scene at 192 x 144."""
    fam = soft_family(8, seed=0, width=192, height=144)[7]
    _m, _v, ref, mask = evaluate(_session_renderer, fam, "hard")
    return fam, ref, mask


@pytest.mark.parametrize("filt", ["vsm", "evsm", "msm"])
def test_moment_filters_find_the_outer_penumbra(_session_renderer, eighth_scene, filt):
    """The family's eighth scene (a spot light over a resting torus) has an outer
    penumbra whose blockers were too few for one of the blocker search's regions
    and outside the light's cone for the next (three regions 3 octaves apart): it
    came out lit, the penumbra cut short (pen_mae 0.059 vsm and msm, 0.109 evsm,
    measured). Five regions 1.5 octaves apart: 0.032 (0.020 with the visibility's
    four reads, 0.013 with its five on a ring)."""
    fam, ref, mask = eighth_scene
    m, _v, _ref, _mask = evaluate(_session_renderer, fam, filt, ref, mask)
    assert m["penumbra_pixels"] >= 40
    assert m["pen_mae"] <= 0.045, m


def _grazing_floor(filt: str) -> gloam.Scene:
    """A spot light 1.24 m over a floor, a torus at its height beyond: the floor,
    seen at a grazing angle, lies within the casters' depths."""
    light = {"type": "spot", "position": [2.6, 1.24, -1.0], "target": [0.77, 0.0, -1.29],
             "radius": 0.22, "inner": 30, "outer": 53, "intensity": 10,
             "shadow": {"filter": filt}}  # fmt: skip
    return gloam.scene_from_dict(
        {
            "render": {"width": 128, "height": 96, "samples": 1},
            "camera": {"position": [-5.9, 4.3, -0.95], "target": [0, 0, 0], "fov": 50},
            "lights": [{"type": "ambient", "intensity": 0.2}, light],
            "objects": [
                {"name": "ground", "mesh": "plane", "size": 20},
                {"name": "torus", "mesh": "torus", "position": [-1.15, 1.25, -1.75]},
            ],
        }
    )


def test_msm_does_not_shadow_a_tilted_receiver_with_itself(renderer):
    """MSM's reconstruction counts the nearer half of a receiver's own depths under
    a wide read as blockers (Chebyshev's bound is 1 there): a grey band across a
    lit floor at a grazing angle, 248 of its 10180 lit pixels below 0.9 (measured
    with the query depth at P). With the query depth moved towards the light by
    the receiver's spread under the whole kernel, 1; now each read compares
    against the receiver's tangent plane at its own offset (plane_moment_depth):
    1 (vsm and evsm 1 too)."""
    from gloam.techniques.shadows.raytraced import visibility_from_renderer

    s = _grazing_floor("msm")
    ref = visibility_from_renderer(renderer, s, 1, 64, seed=3)
    pos = renderer.render_aovs(s, ["position"])["position"]
    lit = np.isfinite(pos[..., 0]) & (ref > 0.99)
    assert lit.sum() > 5000
    vis = renderer.render_aovs(s, ["visibility"])["visibility1"]
    assert (vis[lit] < 0.9).sum() <= 10, (vis[lit] < 0.9).sum()


def _cube_light_scene(filt: str):
    """A point light 2.2 m over a floor, casters on every side of it (so its buffer
    is the six-face atlas), a pole whose long shadow crosses the faces' edges."""
    return gloam.scene_from_dict(
        {
            "render": {"width": 320, "height": 200, "samples": 1},
            "camera": {"position": [0, 6, 7], "target": [0, 0, 0], "fov": 60},
            "lights": [
                {"type": "ambient", "intensity": 0.2},
                {"type": "point", "position": [0, 2.2, 0], "intensity": 10, "radius": 0.2,
                 "shadow": {"filter": filt}},  # fmt: skip
            ],
            "objects": [
                {"name": "ground", "mesh": "plane", "size": 20},
                {"name": "ball", "mesh": "sphere", "radius": 0.4, "position": [1.5, 0.6, 0.5]},
                {"name": "pole", "mesh": "cylinder", "radius": 0.08, "height": 2.0,
                 "position": [-1.2, 1.0, 1.0]},  # fmt: skip
                {"name": "box", "mesh": "cube", "size": 0.6, "position": [0.3, 0.3, -1.6]},
                {"name": "box2", "mesh": "cube", "size": 0.5, "position": [-1.5, 0.25, -1.2]},
            ],
        }
    )


@pytest.fixture(scope="module")
def cube_light_reference(_session_renderer):
    """(reference visibility, floor penumbra near a cube face's edge, elsewhere)."""
    from gloam.techniques.shadows.raytraced import visibility_from_renderer

    s = _cube_light_scene("msm")
    ref = visibility_from_renderer(_session_renderer, s, 1, 64, seed=1)
    pos = _session_renderer.render_aovs(s, ["position"])["position"]
    floor = np.isfinite(pos).all(axis=-1) & (np.abs(pos[..., 1]) < 1e-3)
    d = np.abs(pos - np.array(s.lights[1].position))
    ax, ay, az = d[..., 0], d[..., 1], d[..., 2]
    # metres (on the floor) to the nearest line where two faces meet: |x| = |y| or
    # |z| = |y| beside the face below the light, |x| = |z| between the side faces
    side = np.maximum(ax, az) > ay
    edge = np.minimum(np.abs(ax - ay), np.abs(az - ay))
    edge = np.where(side, np.minimum(edge, np.abs(ax - az)), edge)
    pen = floor & (ref > 0.05) & (ref < 0.95)
    return ref, pen & (edge < 0.12), pen & (edge > 0.3)


@pytest.mark.parametrize("filt", ["vsm", "evsm", "msm"])
def test_moment_filters_read_across_a_point_lights_cube_faces(
    _session_renderer, cube_light_reference, filt
):
    """A point light's moments are a cube map read with seamless filtering, in
    distance from the light (moments.py): read per tile of the atlas, a coarse
    region near a face's edge saw only its own face, and the pole's penumbra
    changed width along the edges, in blocks. Mean |V - V_ref| in the penumbra
    within 0.12 m of an edge / farther than 0.3 m, measured: 0.097-0.107 / 0.090
    in the atlas (the edges 8-19 % worse); 0.073 / 0.088-0.092 in the cube map
    (pcss: 0.053 / 0.054); with the moments' depth unclamped and the receiver's
    plane at the faces' edges (shadow_map.glsl's face_plane) vsm / evsm / msm
    0.061 / 0.061, 0.057 / 0.069, 0.065 / 0.069 (pcss 0.050 / 0.049). Every
    filter, pcss too, is about 0.04 too bright beside the edges; without the plane
    there, the edges' quads compared their reads against P's depth, which darkened
    them (0.056 / 0.059 / 0.057 near) and, on a lit floor, drew lines along the
    edges."""
    ref, near, far = cube_light_reference
    assert near.sum() > 300 and far.sum() > 1000
    vis = _session_renderer.render_aovs(_cube_light_scene(filt), ["visibility"])["visibility1"]
    err = np.abs(vis - ref)
    assert err[near].mean() < 0.085, (err[near].mean(), err[far].mean())
    assert err[near].mean() < 1.05 * err[far].mean(), (err[near].mean(), err[far].mean())


def test_msm_sizes_penumbrae_from_its_four_moments(_session_renderer):
    """Two scenes of benchmarks/soft_random.py (a spot light low beside a pole and
    a torus; a low spot and three casters), where a search region holds blockers
    at several depths beside the receiver: msm's blocker depth from its four
    moments (msm_blockers), not two moments' two-depth estimate. Mean |V - V_ref|
    where either is in penumbra, measured: scenes 3 / 17 0.128 / 0.134; from two
    moments 0.162 / 0.172."""
    import importlib.util

    from gloam.techniques.shadows.raytraced import visibility_from_renderer

    path = Path(__file__).resolve().parents[1] / "benchmarks" / "soft_random.py"
    spec = importlib.util.spec_from_file_location("soft_random", path)
    soft_random = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(soft_random)
    rng = np.random.default_rng(1)
    scenes = [soft_random.random_scene(rng, k) for k in range(18)]
    errors = []
    for k in (3, 17):
        s = scenes[k]
        ref = visibility_from_renderer(_session_renderer, s, 1, 64, seed=3)
        judged = soft_random.judged(_session_renderer, s)
        t = s.model_copy(deep=True)
        t.lights[1].shadow = t.lights[1].shadow.model_copy(update={"filter": "msm"})
        vis = _session_renderer.render_aovs(t, ["visibility"])["visibility1"]
        pen = judged & (((ref > 0.02) & (ref < 0.98)) | ((vis > 0.02) & (vis < 0.98)))
        errors.append(float(np.abs(vis - ref)[pen].mean()))
    assert np.mean(errors) < 0.148, errors


# --- a straight edge under the sun, against the formula ---------------------------------

PLATE_HEIGHT = 2.0
SUN_ANGLE = 4.0


def _plate_scene(filt: str, turn: float) -> gloam.Scene:
    """A 2 m square plate 2 m over a floor, turned by `turn` degrees about y, the
    sun straight above (4 degrees across); the camera looks at the floor under
    the plate's +x edge, turned with it."""
    a = math.radians(turn)
    ex = np.array([math.cos(a), 0.0, -math.sin(a)])  # the edge's outward normal
    return gloam.scene_from_dict({
        "render": {"width": 160, "height": 120, "samples": 1},
        "camera": {"position": (ex * 2.0 + [0, 1.5, 0]).tolist(), "target": ex.tolist(), "fov": 30},
        "lights": [{"type": "ambient", "intensity": 0.2},
                   {"type": "directional", "direction": [0, -1, 0], "angle": SUN_ANGLE,
                    "shadow": {"filter": filt}}],
        "objects": [{"name": "ground", "mesh": "plane", "size": 10},
                    {"name": "plate", "mesh": "cube", "size": 1.0, "scale": [2.0, 0.01, 2.0],
                     "rotation": [0.0, turn, 0.0], "position": [0.0, PLATE_HEIGHT, 0.0]}],
    }, source="<plate>")  # fmt: skip


def _disc_share(x: np.ndarray, r: float) -> np.ndarray:
    """A disc of radius r's share on the near side of the line at x (a straight
    edge's profile under a light disc)."""
    u = np.clip(x / r, -1, 1)
    return (np.arccos(-u) + u * np.sqrt(1 - u * u)) / np.pi


def _edge_visibility(renderer, turn: float) -> tuple[np.ndarray, np.ndarray]:
    """(the sun's visible share from the formula, the floor's pixels within 0.4 m of
    the edge and away from the corners). From a floor point x metres outside the
    edge, the edge (the plate's underside) is at angle atan(x / h) from the zenith,
    and the sun a disc of angular radius r: the visible share is the disc's part
    on the far side of a chord u = angle / r from its centre,
    (acos(-u) + u sqrt(1 - u^2)) / pi (small angles: a flat disc)."""
    a = math.radians(turn)
    pos = np.nan_to_num(renderer.render_aovs(_plate_scene("hard", turn), ["position"])["position"])
    x = pos @ [math.cos(a), 0.0, -math.sin(a)] - 1.0
    v = _disc_share(np.arctan2(x, PLATE_HEIGHT - 0.005), math.radians(SUN_ANGLE / 2))
    along = np.abs(pos @ [math.sin(a), 0.0, math.cos(a)])
    floor = (np.abs(pos[..., 1]) < 1e-3) & (along < 0.7) & (np.abs(x) < 0.4)
    return v, floor


def test_the_edge_formula_is_the_ray_traced_sun(_session_renderer):
    """The formula the next test measures against, checked by ray tracing (256 rays:
    0.006 measured, 0.0024 with 1024)."""
    from gloam.techniques.shadows.raytraced import visibility_from_renderer

    v, floor = _edge_visibility(_session_renderer, 30.0)
    pen = floor & (v > 0.02) & (v < 0.98)
    assert pen.sum() > 1000
    rt = visibility_from_renderer(_session_renderer, _plate_scene("hard", 30.0), 1, 256, seed=1)
    assert np.abs(rt - v)[pen].mean() < 0.009


@pytest.mark.parametrize("filt,bound", [("pcss", 0.0095), ("vsm", 0.026), ("msm", 0.026),
                                        ("evsm", 0.033)])  # fmt: skip
def test_a_straight_edge_has_the_suns_profile(_session_renderer, filt, bound):
    """Mean |V - V_formula| in the penumbra of a straight edge, the worse of the
    edge along the buffer's axes and turned by 30 degrees. Measured: pcss 0.008
    (0.011 with its disc narrowed to the blurs' variance, not shaped for them);
    vsm and msm 0.022 / 0.017 (the rest is mostly the bleeding cut of 0.03,
    which darkens the inner penumbra); evsm 0.029 / 0.026. The moment filters'
    visibility was four reads on the axes at half the penumbra's radius, whose
    profile is steeper in the middle than the disc's and piecewise linear along
    the mip grid: 0.032 / 0.020, evsm 0.039 / 0.028."""
    errors = []
    for turn in (0.0, 30.0):
        v, floor = _edge_visibility(_session_renderer, turn)
        pen = floor & (v > 0.02) & (v < 0.98)
        vis = _session_renderer.render_aovs(_plate_scene(filt, turn), ["visibility"])["visibility1"]
        errors.append(float(np.abs(vis - v)[pen].mean()))
    assert max(errors) < bound, errors


def test_pcss_kernel_has_the_disc_profile_under_its_blurs():
    """pcss_kernel's table (shadow_map.glsl): taps filling a disc of radius a R, a
    share of them on its rim, blurred by a Gaussian of sigma t R, have the
    straight-edge profile of the disc of radius R: within 0.011 (mean |dV| over
    the penumbra), and where the blur is 0.2-0.45 R, less than half the
    error of the disc narrowed to R's variance, sqrt(R^2 - 4 sigma^2) (measured:
    0.0013 / 0.010 at t = 0.2, 0.0031 / 0.016 at 0.3, 0.0097 / 0.023 at 0.45)."""
    import re

    from gloam.shaderlib import read_chunk

    src = read_chunk("shadows/shadow_map.glsl")

    def table(name):
        body = re.search(name + r"\[11\] = float\[11\]\(([^)]*)\)", src).group(1)
        return [float(v) for v in body.split(",")]

    radius, solid = table("PCSS_RADIUS"), table("PCSS_SOLID")
    x = np.linspace(-1.8, 1.8, 721)
    dx = x[1] - x[0]
    ideal = _disc_share(x, 1.0)
    pen = (ideal > 0.02) & (ideal < 0.98)
    for i in range(1, 11):
        t = 0.05 * i
        g = np.exp(-0.5 * (np.arange(-200, 201) * dx / t) ** 2)
        g /= g.sum()

        def blurred(v, g=g):
            return np.convolve(np.pad(v, 200, mode="edge"), g, mode="valid")

        a, w = radius[i], solid[i]
        rim = 0.5 + np.arcsin(np.clip(x / a, -1, 1)) / np.pi  # a ring's share
        shaped = np.abs(blurred(w * _disc_share(x, a) + (1 - w) * rim) - ideal)[pen].mean()
        matched = np.abs(blurred(_disc_share(x, math.sqrt(max(1 - 4 * t * t, 0.25)))) - ideal)
        assert shaped < 0.011, (t, shaped)
        if 0.2 <= t <= 0.45:
            assert shaped < 0.5 * matched[pen].mean(), (t, shaped, matched[pen].mean())


# --- the metrics themselves -------------------------------------------------------------


def test_soft_metrics_on_constructed_images():
    x = np.linspace(-1, 1, 64)
    ref = np.clip(0.5 + x[None, :] * 2.0, 0, 1).repeat(32, 0)  # a ramp penumbra
    mask = np.ones_like(ref, bool)
    same = soft_metrics(ref, ref, mask)
    assert same["pen_mae"] == 0 and same["area"] == 1 and same["grain"] == 0 and same["bleed"] == 0
    noisy = np.clip(ref + np.random.default_rng(0).normal(0, 0.05, ref.shape), 0, 1)
    assert soft_metrics(noisy, ref, mask)["grain"] > 0.02  # noise is grain
    wide = np.clip(0.5 + x[None, :] * 1.0, 0, 1).repeat(32, 0)
    assert soft_metrics(wide, ref, mask)["area"] > 1.8  # twice the penumbra
    lit = np.ones_like(ref)
    assert soft_metrics(lit, ref, mask)["bleed"] == 1.0  # the umbra lit
    assert erode(np.pad(np.ones((5, 5), bool), 2), 2).sum() == 1
    assert np.allclose(box5(np.ones((7, 7))), 1.0)


# --- the moment filters ------------------------------------------------------------------


def _pole_scene(filt: str, radius: float = 0.4) -> gloam.Scene:
    return gloam.scene_from_dict({
        "render": {"width": 160, "height": 120, "samples": 1},
        "camera": {"position": [0, 6, 0.01], "target": [0, 0, 0], "fov": 50},
        "lights": [{"type": "point", "position": [-2.5, 2.6, 0], "radius": radius,
                    "shadow": {"filter": filt}}],
        "objects": [{"name": "ground", "mesh": "plane", "size": 20},
                    {"mesh": "cylinder", "radius": 0.05, "height": 2.0, "position": [0, 1, 0]}],
    }, source="<pole>")  # fmt: skip


@pytest.mark.parametrize("filt", ["pcss", "msm", "vsm", "evsm"])
def test_contact_hardening_along_a_pole(renderer, filt):
    """Looking down on a pole: its shadow on the ground runs along +x from its
    foot; the penumbra (visibility between 0.1 and 0.9 across the shadow) is
    narrow near the foot and wide at the far end."""
    vis = renderer.render_aovs(_pole_scene(filt), ["visibility"])["visibility0"]
    h, w = vis.shape
    cols = [int(w * 0.55), int(w * 0.85)]  # near the foot (image centre), far along

    def width(c: int) -> int:
        v = vis[:, c]
        return int(((v > 0.1) & (v < 0.9)).sum())

    near, far = width(cols[0]), width(cols[1])
    assert vis[:, cols[0]].min() < 0.35  # a shadow near the foot (a thin pole, a big light)
    assert far >= near + 3, (near, far)


def test_moment_prefilter_runs_once_per_buffer_render(renderer):
    s = _pole_scene("msm")
    before = renderer.stats["moment_prefilters"]
    for k in range(3):
        cam = s.camera.model_copy(update={"position": (0.2 * k, 6, 0.01)})
        renderer.render(s, cam)  # only the camera moves
    assert renderer.stats["moment_prefilters"] - before == 1
    s.lights[0].position = (-2.4, 2.6, 0)  # the light moves: once more
    renderer.render(s)
    assert renderer.stats["moment_prefilters"] - before == 2


def test_moment_filters_in_every_light_type(renderer):
    for light in ({"type": "directional", "direction": [0.5, -1, 0.2], "angle": 3},
                  {"type": "spot", "position": [-2, 3, 0], "target": [0, 0, 0], "radius": 0.3,
                   "outer": 50, "inner": 40}):  # fmt: skip
        for filt in ("vsm", "evsm", "msm"):
            s = _pole_scene(filt)
            s.lights[0] = gloam.scene_from_dict({"lights": [{**light, "shadow": {
                "filter": filt}}]}).lights[0]  # fmt: skip
            vis = renderer.render_aovs(s, ["visibility"])["visibility0"]
            assert vis.min() < 0.3 and vis.max() > 0.95, (light["type"], filt)


def test_bad_moment_settings_are_errors():
    with pytest.raises(gloam.SceneError, match="bleeding"):
        gloam.scene_from_dict({"lights": [{"type": "point", "shadow": {"bleeding": 1.5}}]})
    with pytest.raises(gloam.SceneError, match="blur"):
        gloam.scene_from_dict({"lights": [{"type": "point", "shadow": {"blur": -1}}]})
