"""Shadow buffers: caching, errors, and agreement with the ray-traced reference."""

from __future__ import annotations

import numpy as np
import pytest

import gloam

from .conftest import scene

W, H = 320, 180  # the reference view at quarter resolution (tests stay fast)


def reference(light: dict, **render) -> gloam.Scene:
    """The issue's reference scene with one shadowing light (samples = 1)."""
    return scene(
        render={"width": W, "height": H, "samples": 1, **render},
        camera={"position": [4, 3, 6], "target": [0, 0.5, 0], "fov": 45},
        lights=[{"type": "ambient", "color": [0.05, 0.05, 0.05]}, light],
        objects=[
            {"name": "ground", "mesh": "plane", "size": 10},
            {"name": "box", "mesh": "cube", "position": [0, 0.5, 0]},
            {"name": "ball", "mesh": "sphere", "radius": 0.5, "position": [1.5, 0.5, 0.5]},
        ],
    )


POINT = {"type": "point", "position": [-3, 4, -2], "intensity": 25}
SPOT = {
    "type": "spot",
    "position": [-3, 4, -2],
    "target": [0, 0, 0],
    "inner": 35,
    "outer": 40,
    "intensity": 25,
}
SUN = {"type": "directional", "direction": [1, -2, 1]}


def ground_mask(renderer, s):
    pos = renderer.render_aovs(s, ["position"])["position"]
    return np.abs(pos[..., 1]) < 1e-3  # the visible ground (y = 0)


@pytest.mark.parametrize("light", [POINT, SPOT, SUN], ids=["point", "spot", "directional"])
def test_hard_shadow_map_matches_ray_traced(renderer, light):
    from gloam.techniques.shadows.metrics import compare_visibility
    from gloam.techniques.shadows.raytraced import visibility_from_renderer

    # the acceptance resolution: edge pixels weigh more at lower ones
    s = reference({**light, "shadow": {"filter": "hard"}}, width=1280, height=720)
    vis = renderer.render_aovs(s, ["visibility"])["visibility1"]
    ref = visibility_from_renderer(renderer, s, 1, samples=1)
    m = compare_visibility(vis, ref, ground_mask(renderer, s))
    assert (ref[ground_mask(renderer, s)] < 0.5).mean() > 0.02  # there is a shadow to match
    assert m["iou"] >= 0.99, m
    assert m["false_shadow_rate"] <= 0.005, m  # no acne
    assert m["missed_shadow_rate"] <= 0.03, m  # no visible peter-panning


@pytest.mark.parametrize("light", [POINT, SUN], ids=["point", "directional"])
def test_hard_is_the_lectures_binary_test(renderer, light):
    """The lecture's shadow buffer: P is in shadow where the texel on its path is
    nearer than P (d[i][j] < D), lit otherwise, so a hard shadow's visibility is 0
    or 1 and nothing between (a bilinear compare, which blends four texels' tests,
    gave 0 < V < 1 along every edge)."""
    s = reference({**light, "shadow": {"filter": "hard", "size": 256}})
    vis = renderer.render_aovs(s, ["visibility"])["visibility1"]
    g = ground_mask(renderer, s)
    assert (vis[g] < 0.5).mean() > 0.02  # there is a shadow
    assert np.isin(vis[g], (0.0, 1.0)).all()


def test_soft_shadows_pcss_against_ray_traced_estimate(renderer):
    from gloam.techniques.shadows.raytraced import visibility_from_renderer

    s = reference({**POINT, "radius": 0.3, "shadow": {"filter": "pcss", "samples": 32}})
    vis = renderer.render_aovs(s, ["visibility"])["visibility1"]
    ref = visibility_from_renderer(renderer, s, 1, samples=64, seed=1)
    mask = ground_mask(renderer, s)
    mae = float(np.abs(vis - ref)[mask].mean())
    assert mae <= 0.05, mae
    penumbra = mask & (vis > 0.05) & (vis < 0.95)
    assert penumbra.sum() > 200  # soft edges exist


@pytest.mark.parametrize("filt", ["pcf", "msm"])
def test_no_lookup_where_the_light_cannot_reach(renderer, filt):
    """The lookups are skipped where the light cannot reach P (shadow_lookup): outside
    a spot's cone the visibility is 1, behind a surface's plane 0; inside, the
    lookup's value (the reference scene's shadow is there)."""
    spot = {**SPOT, "inner": 14, "outer": 18, "shadow": {"filter": filt}}
    s = reference(spot)
    a = renderer.render_aovs(s, ["visibility", "position", "normal"])
    vis, pos, nrm = a["visibility1"], a["position"], a["normal"]
    hit = np.isfinite(pos).all(axis=-1)
    to_light = np.asarray(SPOT["position"], float) - pos
    dist = np.linalg.norm(to_light, axis=-1)
    axis = -np.asarray(SPOT["position"], float)
    cos_a = (-to_light @ axis) / (dist * np.linalg.norm(axis))
    facing = np.einsum("hwc,hwc->hw", nrm, to_light) / dist
    outside = hit & (cos_a < np.cos(np.radians(18.5))) & (facing > 0.05)
    behind = hit & (facing < -0.05)
    inside = hit & (cos_a > np.cos(np.radians(14))) & (facing > 0.05)
    assert outside.sum() > 1000 and behind.sum() > 100 and inside.sum() > 1000
    assert np.all(vis[outside] == 1.0)
    assert np.all(vis[behind] == 0.0)
    assert (vis[inside] < 0.5).mean() > 0.02  # a shadow inside the cone


@pytest.mark.parametrize("filt", ["hard", "pcf"])
def test_a_double_sided_back_face_is_lit_from_its_side(renderer, filt):
    """A plane seen and lit from below (planes are double-sided): its underside is
    in front of the light, so the reach gate must not call it "behind the surface"
    (the gate reads the front's geometric normal, flipped on back faces)."""
    s = scene(
        render={"width": 160, "height": 90, "samples": 1},
        camera={"position": [0, -3, 4], "target": [0, 0, 0], "fov": 50},
        lights=[{"type": "ambient", "color": [0.05, 0.05, 0.05]},
                {**POINT, "position": [1, -2, 1], "shadow": {"filter": filt}}],
        objects=[{"name": "ground", "mesh": "plane", "size": 10},
                 {"name": "box", "mesh": "cube", "position": [0, -0.8, 0], "size": 0.5}],
    )  # fmt: skip
    a = renderer.render_aovs(s, ["visibility", "position"])
    under = np.isfinite(a["position"]).all(axis=-1) & (np.abs(a["position"][..., 1]) < 1e-3)
    vis = a["visibility1"][under]
    assert under.sum() > 5000
    assert vis.mean() > 0.9 and (vis < 0.5).mean() < 0.1  # lit, but for the box's shadow


def test_shadow_buffer_rendered_once_for_a_camera_only_animation(renderer):
    s = reference({**POINT, "shadow": {"filter": "pcf"}})
    s.lights.append(gloam.DirectionalLight(direction=(1, -2, 1), shadow={"filter": "hard"}))
    before = renderer.stats["shadow_passes"]
    for k in range(30):
        cam = s.camera.model_copy(update={"position": (4 - 0.1 * k, 3, 6)})
        renderer.render(s, cam)
    assert renderer.stats["shadow_passes"] - before == 2  # one per light
    s.lights[1].position = (-3, 4.5, -2)  # moving a light re-renders its buffer only
    renderer.render(s)
    assert renderer.stats["shadow_passes"] - before == 3
    s.objects[1].position = (0, 0.6, 0)  # moving a caster re-renders both
    renderer.render(s)
    assert renderer.stats["shadow_passes"] - before == 5


def test_shadows_darken_to_ambient_and_opt_out(renderer):
    s = reference({**SUN, "shadow": {"filter": "hard"}})
    lit = renderer.render(s).astype(int)
    for o in s.objects:
        o.receive_shadows = False
    unshadowed = renderer.render(s).astype(int)
    assert np.abs(lit - unshadowed).max() > 100
    for o in s.objects:
        o.receive_shadows = True
    s.objects[1].cast_shadows = s.objects[2].cast_shadows = False  # only the ground casts
    assert np.array_equal(renderer.render(s), unshadowed)


def test_pcf_radius_is_a_uniform_not_a_recompile(renderer):
    s = reference({**SUN, "shadow": {"filter": "pcf", "pcf_radius": 1}})
    a = renderer.render(s)
    n = len(renderer.programs._programs)
    s.lights[1].shadow.pcf_radius = 6
    b = renderer.render(s)
    assert len(renderer.programs._programs) == n
    assert not np.array_equal(a, b)


@pytest.mark.parametrize(
    "shadow, expected",
    [
        (
            {"technique": "stencil"},
            "lights[1].shadow.technique: expected 'map', 'planar' or 'raytraced'",
        ),
        (
            {"filter": "soft"},
            "lights[1].shadow.filter: expected 'hard', 'pcf', 'pcss', 'vsm', 'evsm' or 'msm'",
        ),
        ({"size": 0}, "lights[1].shadow.size: expected a value >= 16"),
        (
            {"technique": "planar", "receiver": "floor"},
            "lights[1].shadow.receiver: no object is named 'floor'",
        ),
        (
            {"technique": "planar", "receiver": "box"},
            "lights[1].shadow.receiver: 'box' is not planar",
        ),
        (
            {"technique": "planar"},
            "receiver: planar shadows need the name of their receiver object",
        ),
    ],
)
def test_bad_shadow_settings(shadow, expected):
    with pytest.raises(gloam.SceneError) as e:
        reference({**POINT, "shadow": shadow})
    assert expected in str(e.value)


def test_shadow_size_above_the_gl_limit(renderer):
    s = reference({**SPOT, "shadow": {"size": renderer.max_texture_size * 2}})
    with pytest.raises(gloam.GloamError, match="exceeds this GL's maximum texture size"):
        renderer.render(s)


@pytest.mark.parametrize(
    "light",
    [
        {"type": "directional", "direction": [1, -1, 0], "angle": 4},
        {"type": "point", "position": [-6, 6, 0], "intensity": 40, "radius": 0.4},
    ],
    ids=["directional", "point"],
)
def test_pcss_contact_hardening_like_the_reference(renderer, light):
    """A tall thin wall on the ground, seen from above: the side edge of its
    shadow is soft, and the penumbra widens with the distance from the wall as
    in the ray-traced reference (and unlike PCF's fixed width)."""
    from gloam.techniques.shadows.raytraced import visibility_from_renderer

    from .test_raytraced import GROUND, cube_scene

    wall = {"mesh": "cube", "size": 1, "position": [-1.5, 1.5, 0], "scale": [0.2, 3, 1]}
    s = cube_scene({**light, "shadow": {"filter": "pcss", "samples": 32}}, objects=[GROUND, wall])
    vis = renderer.render_aovs(s, ["visibility", "position"])
    v, p = vis["visibility1"], vis["position"]
    ref = visibility_from_renderer(renderer, s, 1, samples=64, seed=2)
    x = p[p.shape[0] // 2, :, 0]
    side = p[:, 0, 2] > 0  # rows past the wall's side edge (z = 0.5)

    def widths(img):
        out = []
        for d in (0.4, 1.4, 2.4):  # distance from the wall's face along the shadow
            col = int(np.argmin(np.abs(x - (-1.4 + d))))
            cols = (col - 1, col, col + 1)
            soft = [((img[side, c] > 0.05) & (img[side, c] < 0.95)).sum() for c in cols]
            out.append(np.mean(soft))
        return out

    got, want = widths(v), widths(ref)
    assert got[0] < got[1] < got[2], (got, want)
    assert got[2] >= got[0] + 3, (got, want)  # measurably wider far from the contact
    # and like the reference's at each distance: the mean |V - V_ref| across the
    # reference's penumbra there (a count of pixels between 0.05 and 0.95 would
    # turn on the faint tails; PCF's fixed width is off by 0.11-0.26 here, pcss
    # 0.02-0.07)
    for d in (0.4, 1.4, 2.4):
        col = int(np.argmin(np.abs(x - (-1.4 + d))))
        cols = [col - 1, col, col + 1]
        pen = side[:, None] & (ref[:, cols] > 0.02) & (ref[:, cols] < 0.98)
        err = float(np.abs(v[:, cols] - ref[:, cols])[pen].mean())
        assert err <= 0.1, (d, err, got, want)


def test_pcss_with_an_ideal_light_is_a_hard_shadow(renderer):
    """Zero size (the default radius): PCSS degrades to the hard shadow."""
    from gloam.techniques.shadows.metrics import compare_visibility
    from gloam.techniques.shadows.raytraced import visibility_from_renderer

    for light in (POINT, SUN):
        s = reference({**light, "shadow": {"filter": "pcss"}})
        vis = renderer.render_aovs(s, ["visibility"])["visibility1"]
        ref = visibility_from_renderer(renderer, s, 1, samples=1)
        m = compare_visibility(vis, ref, ground_mask(renderer, s))
        assert m["iou"] >= 0.95, (light["type"], m)


def test_directional_view_fits_the_objects_not_a_huge_ground(renderer):
    """A 200 x 200 ground under a unit cube: the ground (which can shadow nothing
    above it) is left out of the directional view's fit, so the buffer's texels go
    to the cube's shadow; ground outside the view is lit, as it is."""
    from gloam.techniques.shadows.metrics import compare_visibility
    from gloam.techniques.shadows.raytraced import visibility_from_renderer

    s = reference({**SUN, "shadow": {"filter": "hard", "size": 1024}})
    s.objects[0].size = 200.0
    vis = renderer.render_aovs(s, ["visibility"])["visibility1"]
    ref = visibility_from_renderer(renderer, s, 1, samples=1)
    m = compare_visibility(vis, ref, ground_mask(renderer, s))
    assert m["iou"] >= 0.97, m
    assert m["false_shadow_rate"] <= 0.005, m


def test_a_thin_slab_ground_is_left_out_of_the_fit_too(renderer):
    from gloam.techniques.shadows.metrics import compare_visibility
    from gloam.techniques.shadows.raytraced import visibility_from_renderer

    s = reference({**SUN, "shadow": {"filter": "hard", "size": 1024}})
    s.objects[0] = gloam.SceneObject(
        name="ground", mesh="cube", position=(0, -0.005, 0), scale=(200, 0.01, 200)
    )
    vis = renderer.render_aovs(s, ["visibility"])["visibility1"]
    ref = visibility_from_renderer(renderer, s, 1, samples=1)
    pos = renderer.render_aovs(s, ["position"])["position"]
    m = compare_visibility(vis, ref, np.abs(pos[..., 1]) < 1e-3)
    assert m["iou"] >= 0.97, m


def test_point_and_spot_views_fit_the_casters_and_their_penumbra():
    """A point or spot light's buffer is one perspective view fitted to the casters
    (the ground left out): every caster corner lies inside its cone with the
    penumbra's margin to spare, over seeded boxes and lights; a point light whose
    casters fill more than POINT_SINGLE_VIEW_FOV keeps the six-view cube."""
    import math

    from gloam.techniques.shadows.maps import (
        POINT_SINGLE_VIEW_FOV,
        _corners,
        caster_cone,
        light_frustum,
    )

    rng = np.random.default_rng(5)
    for _ in range(40):
        lo = rng.uniform(-1, 1, 3)
        box = (lo, lo + rng.uniform(0.05, 1.5, 3))
        pos = rng.normal(size=3)
        pos = pos / np.linalg.norm(pos) * rng.uniform(3, 8)
        radius = float(rng.uniform(0, 0.8))
        light = gloam.PointLight(position=tuple(pos), radius=radius)
        axis, half = caster_cone(light, [box], 2048)
        d = _corners(*box) - pos
        dist = np.linalg.norm(d, axis=1)
        ang = np.arccos(np.clip(d @ axis / dist, -1, 1))
        nearest = float(np.linalg.norm(np.maximum(np.maximum(box[0] - pos, 0), pos - box[1])))
        # a receiver behind the box is in its penumbra at most radius / nearest
        # (tangent) off the box's outline, as seen from the light's centre
        assert ang.max() + math.atan(radius / nearest) <= half + 1e-9
        fr = light_frustum(light, 2048, [box], [])
        assert len(fr.views) == (1 if math.degrees(2 * half) <= POINT_SINGLE_VIEW_FOV else 6)
    # a box around the light: no cone, the cube
    light = gloam.PointLight(position=(0.0, 0.0, 0.0), radius=0.1)
    box = (np.full(3, -2.0), np.full(3, 2.0))
    assert caster_cone(light, [box], 2048) is None
    assert len(light_frustum(light, 2048, [box], []).views) == 6


def test_caster_cone_holds_casters_close_to_a_big_light():
    """Casters spread below a big light, one of them close to it: the penumbra's
    margin (atan(radius / nearest)) can take the cone past 90 degrees. Its
    tangent then turned negative and the cone shrank to the 0.25-degree floor:
    one view that held no caster, and no shadow anywhere (a point light 2.7 m
    over four casters, radius 0.42: mean visibility 0.997 against 0.958 for the
    same light without a size). Now the cone holds every corner with the margin,
    or there is none (the cube)."""
    import math

    from gloam.techniques.shadows.maps import _corners, caster_cone

    rng = np.random.default_rng(11)
    wide = 0
    for _ in range(60):
        pos = np.array([0.0, rng.uniform(1.0, 3.0), 0.0])
        boxes = []
        for _j in range(int(rng.integers(1, 4))):
            lo = np.array([rng.uniform(-2.5, 2.5), rng.uniform(0.0, pos[1] - 0.3),
                           rng.uniform(-2.5, 2.5)])  # fmt: skip
            boxes.append((lo, lo + rng.uniform(0.1, 0.6, 3)))
        radius = float(rng.uniform(0.1, 0.8))
        light = gloam.PointLight(position=tuple(pos), radius=radius)
        cone = caster_cone(light, boxes, 2048)
        if cone is None:
            wide += 1
            continue
        axis, half = cone
        nearest = min(
            float(np.linalg.norm(np.maximum(np.maximum(lo - pos, 0), pos - hi)))
            for lo, hi in boxes
        )
        for lo, hi in boxes:
            d = _corners(lo, hi) - pos
            ang = np.arccos(np.clip(d @ axis / np.linalg.norm(d, axis=1), -1, 1))
            assert ang.max() + math.atan(radius / nearest) <= half + 1e-9
    assert 5 <= wide <= 55  # both cases met


@pytest.mark.parametrize("light", [POINT, SPOT], ids=["point", "spot"])
def test_fitted_perspective_view_matches_ray_traced(renderer, light):
    """With the view fitted to the casters, the hard shadow still matches the
    ray-traced one (nothing cut at the view's edge), and a soft light's penumbra
    is not cut off where the view ends."""
    from gloam.techniques.shadows.metrics import compare_visibility
    from gloam.techniques.shadows.raytraced import visibility_from_renderer

    s = reference({**light, "shadow": {"filter": "hard", "size": 1024}})
    vis = renderer.render_aovs(s, ["visibility"])["visibility1"]
    ref = visibility_from_renderer(renderer, s, 1, samples=1)
    mask = ground_mask(renderer, s)
    m = compare_visibility(vis, ref, mask)
    assert m["iou"] >= 0.95, m
    soft = reference({**light, "radius": 0.6, "shadow": {"filter": "pcss", "size": 1024}})
    vis = renderer.render_aovs(soft, ["visibility"])["visibility1"]
    ref = visibility_from_renderer(renderer, soft, 1, samples=64, seed=2)
    # the reference's penumbra, wherever it reaches: gloam shadows it too (0.996
    # measured; a view cut at the casters' outline leaves the outer half lit)
    pen = mask & (ref < 0.9)
    assert (vis[pen] < 0.97).mean() > 0.98


def test_a_view_parallel_to_the_floor_holds_the_casters():
    """Over a floor, a point or spot light's view has its image plane parallel to
    the floor (off-axis): the floor's buffer depth is the same everywhere (no
    tilted receiver for the filters), and every caster corner projects inside the
    view with the penumbra's margin; a caster beside the light, far off to the
    side, falls back to the view around the casters."""
    import math

    from gloam.techniques.shadows.maps import _corners, light_frustum

    floor = np.array([0.0, 1.0, 0.0, 0.0])  # y = 0, facing up
    rng = np.random.default_rng(9)
    used = 0
    for _ in range(30):
        lo = np.array([rng.uniform(-1, 1), 0.0, rng.uniform(-1, 1)])
        box = (lo, lo + rng.uniform(0.2, 1.0, 3))
        pos = np.array([rng.uniform(-1.5, 1.5), rng.uniform(3, 6), rng.uniform(-1.5, 1.5)])
        light = gloam.PointLight(position=tuple(pos), radius=float(rng.uniform(0, 0.5)))
        fr = light_frustum(light, 2048, [box], [], floor)
        v = fr.views[0]
        m = v.proj @ v.view
        if not np.allclose(v.view[2, :3], [0, 1, 0]):  # not the floor-parallel view
            continue
        used += 1
        pts = np.c_[rng.uniform(-5, 5, (20, 1)), np.zeros((20, 1)), rng.uniform(-5, 5, (20, 1))]
        c = np.c_[pts, np.ones(20)] @ m.T
        depth = c[:, 2] / c[:, 3]
        assert np.ptp(depth) < 1e-9  # the floor: one depth
        c = np.c_[_corners(*box), np.ones(8)] @ m.T
        ndc = c[:, :2] / c[:, 3:4]
        zmin = float(np.min(c[:, 3]))
        margin = 2 * light.radius / zmin / (fr.texel * 2048)  # the penumbra, in NDC
        assert np.abs(ndc).max() <= 1.0 - margin + 1e-9
    assert used >= 20
    # a low light far to the side of the caster: the floor-parallel view would be
    # wide; the view around the caster is used instead
    light = gloam.PointLight(position=(-8.0, 1.5, 0.0), radius=0.2)
    box = (np.array([0.0, 0.0, 0.0]), np.array([1.0, 1.0, 1.0]))
    fr = light_frustum(light, 2048, [box], [], floor)
    assert not np.allclose(fr.views[0].view[2, :3], [0, 1, 0])
    assert math.isfinite(fr.texel)
