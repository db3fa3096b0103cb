"""Projective (planar) shadows: the lecture's matrices, and the rendered shadow
against the ray-traced reference; the screen-visibility path they share with
``technique = "raytraced"``."""

from __future__ import annotations

import logging

import numpy as np
import pytest

import gloam
from gloam.scene import world_matrices
from gloam.techniques.shadows import ground_shadow_matrix, planar_shadow_matrix
from gloam.techniques.shadows.metrics import compare_visibility
from gloam.techniques.shadows.planar import receiver_plane
from gloam.techniques.shadows.raytraced import visibility_from_renderer

from .test_shadows import POINT, SPOT, SUN, ground_mask, reference

PLANAR = {"technique": "planar", "receiver": "ground"}


def test_ground_matrix_is_the_lecture_matrix():
    xl, yl, zl = -3.0, 4.0, -2.0
    # T(l) P T(-l), P = I with P[3][1] = -1/yl, P[3][3] = 0, multiplied out by hand
    expected = np.array(
        [
            [1, -xl / yl, 0, 0],
            [0, 0, 0, 0],
            [0, -zl / yl, 1, 0],
            [0, -1 / yl, 0, 1],
        ]
    )
    np.testing.assert_array_equal(ground_shadow_matrix((xl, yl, zl)), expected)
    # the general form for p = (0, 1, 0, 0) and a point light is the same up to scale
    general = planar_shadow_matrix((0, 1, 0, 0), (xl, yl, zl, 1))
    np.testing.assert_allclose(general / general[3, 3], expected, atol=1e-12)


@pytest.mark.parametrize("w", [1.0, 0.0], ids=["point", "directional"])
def test_projected_points_lie_on_the_plane_and_the_light_ray(w):
    rng = np.random.default_rng(3)
    for _ in range(20):
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        plane = np.array([*n, rng.normal()])
        light = np.array([*rng.normal(size=3) * 5, w])
        if plane @ light < 0:  # the same plane, facing the light
            plane = -plane
        m = planar_shadow_matrix(plane, light)
        for v in rng.normal(size=(10, 3)) * 3:
            h = m @ np.array([*v, 1.0])
            x = h[:3] / h[3]
            assert abs(plane[:3] @ x + plane[3]) < 1e-8  # on the plane
            d = light[:3] - v if w else light[:3]  # from V towards the light
            assert np.linalg.norm(np.cross(x - v, d)) < 1e-8 * max(1, np.linalg.norm(x - v))


def test_ground_matrix_needs_a_light_off_the_plane():
    with pytest.raises(ValueError, match="yl = 0"):
        ground_shadow_matrix((1, 0, 1))


@pytest.mark.parametrize("light", [POINT, SPOT, SUN], ids=["point", "spot", "directional"])
def test_planar_matches_ray_traced_on_the_ground(renderer, light):
    s = reference({**light, "shadow": PLANAR}, width=1280, height=720)
    vis = renderer.render_aovs(s, ["visibility"])["visibility1"]
    ref = visibility_from_renderer(renderer, s, 1, samples=1)
    mask = ground_mask(renderer, s)
    assert (ref[mask] < 0.5).mean() > 0.02
    m = compare_visibility(vis, ref, mask)
    assert m["iou"] >= 0.99, m
    assert m["false_shadow_rate"] <= 0.005, m


def test_overlapping_faces_darken_each_pixel_once(renderer):
    """The cube's faces project on top of each other and the ball's shadow
    overlaps the cube's: with darkness 0.5 every shadowed pixel is exactly 0.5."""
    s = reference({**POINT, "shadow": {**PLANAR, "darkness": 0.5}})
    vis = renderer.render_aovs(s, ["visibility"])["visibility1"]
    g = vis[ground_mask(renderer, s)]
    assert (g < 0.75).mean() > 0.02
    # one value in shadow (0.5 to 8 bits), never 0.25 where faces overlap
    assert np.all((np.abs(g - 0.5) <= 1 / 255) | (g == 1.0))


def test_planar_shadow_only_on_the_receiver(renderer):
    """A small receiver: the shadow stops at its edge and darkens nothing else."""
    s = reference({**SUN, "shadow": PLANAR})
    s.objects[0].size = 2.0  # the ball's and box's shadows run off this plane
    lit = reference({**SUN})
    lit.objects[0].size = 2.0
    a, b = renderer.render(s).astype(int), renderer.render(lit).astype(int)
    on_ground = ground_mask(renderer, s)
    changed = np.abs(a - b).max(axis=2) > 0
    assert changed.any()
    assert not (changed & ~on_ground).any()  # background, box and ball untouched


def test_no_z_fighting_with_the_receiver(renderer):
    """The shadow is read by the receiver at its own pixel, not drawn over it:
    the lit part of the ground is identical to the unshadowed render."""
    s = reference({**POINT, "shadow": PLANAR})
    none = reference(POINT)
    vis = renderer.render_aovs(s, ["visibility"])["visibility1"]
    a, b = renderer.render(s), renderer.render(none)
    lit = ground_mask(renderer, s) & (vis == 1.0)
    assert np.array_equal(a[lit], b[lit])


def test_light_below_the_receiver_casts_nothing_and_warns(renderer, caplog):
    s = reference({**POINT, "position": [-3, -4, -2], "shadow": PLANAR})
    none = reference({**POINT, "position": [-3, -4, -2]})
    with caplog.at_level(logging.WARNING, logger="gloam"):
        img = renderer.render(s)
    assert "behind the planar receiver 'ground'" in caplog.text
    assert np.array_equal(img, renderer.render(none))


def test_tilted_receiver_and_a_sunken_caster(renderer):
    """The general plane: a tilted receiver, a ball half below it and a box wholly
    below it (what is behind the plane casts nothing) and a post rising past the
    light (its top must not cast an "anti-shadow"), against the ray-traced reference."""
    s = reference({**POINT, "position": [-2, 5, -1], "shadow": PLANAR}, width=640, height=360)
    s.objects[0].rotation = (12.0, 0.0, -8.0)
    s.objects[0].position = (0.0, 0.1, 0.0)
    s.objects[2].position = (1.5, 0.0, 0.5)
    s.objects.append(gloam.SceneObject(name="buried", mesh="cube", position=(1.5, -1.5, 2.5)))
    s.objects.append(  # a post past the light's height, beside it
        gloam.SceneObject(name="post", mesh="cube", position=(-1.2, 5, -1), scale=(0.2, 4, 0.2))
    )
    vis = renderer.render_aovs(s, ["visibility"])["visibility1"]
    ref = visibility_from_renderer(renderer, s, 1, samples=1)
    pos = renderer.render_aovs(s, ["position"])["position"]
    p = receiver_plane(world_matrices(s)[0])
    mask = np.abs(pos @ p[:3] + p[3]) < 1e-3  # pixels on the receiver (nan: False)
    assert (ref[mask] < 0.5).mean() > 0.02
    m = compare_visibility(vis, ref, mask)
    assert m["iou"] >= 0.98, m


def test_raytraced_technique_renders_the_reference(renderer):
    s = reference({**POINT, "radius": 0.2, "shadow": {"technique": "raytraced", "samples": 8}})
    before = renderer.stats["raytraced_frames"]
    vis = renderer.render_aovs(s, ["visibility"])["visibility1"]
    ref = visibility_from_renderer(renderer, s, 1, samples=8, seed=0)
    assert renderer.stats["raytraced_frames"] > before
    mask = ground_mask(renderer, s)
    assert ((ref < 0.95) & mask).sum() > 100
    # the lit pass read back through the visibility AOV: the CPU values, to 8 bits
    np.testing.assert_allclose(vis, ref, atol=0.5 / 255 + 1e-6)
    img = renderer.render(s).astype(int)
    shadowed = mask & (ref == 0.0)
    lit = mask & (ref == 1.0)
    assert img[shadowed].mean() < img[lit].mean() - 60


def test_planar_and_raytraced_together_with_a_map(renderer):
    s = reference({**POINT, "shadow": PLANAR})
    s.lights.append(gloam.DirectionalLight(direction=(1, -2, 1), shadow={"technique": "raytraced"}))
    s.lights.append(gloam.SpotLight(position=(3, 4, 2), target=(0, 0, 0), shadow={"filter": "pcf"}))
    out = renderer.render_aovs(s, ["visibility"])
    mask = ground_mask(renderer, s)
    for key in ("visibility1", "visibility2", "visibility3"):
        assert (out[key][mask] < 0.5).mean() > 0.01, key


def test_each_screen_light_keeps_its_own_shadow(renderer):
    """Two planar lights and a ray-traced one share the screen texture: each
    light's visibility must be what it is alone (a colour-mask slip once wrote a
    planar shadow into every channel)."""
    lights = [
        {"type": "directional", "direction": [1, -2, 1], "shadow": PLANAR},
        {"type": "directional", "direction": [-1, -2, 1], "shadow": PLANAR},
        {**POINT, "position": [0, 3, 3], "shadow": {"technique": "raytraced"}},
    ]
    both = reference(lights[0])
    both.lights = [both.lights[0]] + [
        gloam.scene_from_dict(
            {"lights": [x], "objects": [{"name": "ground", "mesh": "plane"}]}
        ).lights[0]
        for x in lights
    ]
    together = renderer.render_aovs(both, ["visibility"])
    for k in range(3):
        alone = both.model_copy(deep=True)
        for j in range(3):
            if j != k:
                alone.lights[1 + j].shadow = None
        single = renderer.render_aovs(alone, ["visibility"])[f"visibility{k + 1}"]
        assert np.array_equal(together[f"visibility{k + 1}"], single), k


def test_a_flipped_double_sided_receiver_still_receives(renderer):
    s = reference({**SUN, "shadow": PLANAR})
    s.objects[0].rotation = (180.0, 0.0, 0.0)  # its front now faces down
    vis = renderer.render_aovs(s, ["visibility"])["visibility1"]
    ref = visibility_from_renderer(renderer, s, 1, samples=1)
    m = compare_visibility(vis, ref, ground_mask(renderer, s))
    assert m["iou"] >= 0.97, m
