"""Real renders against independent truth: analytic N.L, depth, highlights, orientation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from .conftest import encode, hit_plane_y0, pixel_rays, scene, srgb_to_linear

W, H = 160, 120
CAM = {"position": [0.5, 4.0, 5.0], "target": [0.0, 0.0, 0.0], "fov": 50, "near": 0.1, "far": 100}
GROUND = {
    "name": "ground",
    "mesh": "plane",
    "size": 200,
    "material": {"diffuse": [0.5, 0.5, 0.5], "specular": [0, 0, 0]},
}


def ground_scene(lights, **extra):
    return scene(
        render={"width": W, "height": H, "samples": 1, "background": [0, 0, 0]},
        camera=CAM,
        lights=lights,
        objects=[GROUND],
        **extra,
    )


def ground_points():
    eye, dirs, _ = pixel_rays(CAM, W, H)
    return eye, hit_plane_y0(eye, dirs)


def assert_close(img, expected, mask, tol=2.0):
    got = img[..., 0].astype(float)[mask]
    diff = np.abs(got - expected[mask])
    assert mask.sum() > 1000
    assert diff.max() <= tol, f"max |diff| = {diff.max():.2f} (8-bit steps)"


def test_directional_light_diffuse_is_n_dot_l(renderer):
    d = np.array([1.0, -2.0, 0.5])
    img = renderer.render(ground_scene([{"type": "directional", "direction": d.tolist()}]))
    ndl = -d[1] / np.linalg.norm(d)
    expected = encode(srgb_to_linear(0.5) * ndl)
    _, p = ground_points()
    assert_close(img, np.full((H, W), expected), ~np.isnan(p[..., 0]))


def test_point_light_n_dot_l_over_distance_squared(renderer):
    lp = np.array([1.0, 3.0, -1.0])
    img = renderer.render(
        ground_scene([{"type": "point", "position": lp.tolist(), "intensity": 6}])
    )
    _, p = ground_points()
    to_l = lp - p
    d2 = (to_l**2).sum(-1)
    ndl = to_l[..., 1] / np.sqrt(d2)
    expected = encode(srgb_to_linear(0.5) * 6 * ndl / d2)
    assert_close(img, expected, ~np.isnan(p[..., 0]))


def test_point_light_custom_attenuation(renderer):
    lp = np.array([0.0, 2.0, 0.0])
    light = {"type": "point", "position": lp.tolist(), "intensity": 2, "attenuation": [1, 0.5, 0]}
    img = renderer.render(ground_scene([light]))
    _, p = ground_points()
    to_l = lp - p
    d = np.sqrt((to_l**2).sum(-1))
    expected = encode(srgb_to_linear(0.5) * 2 * (to_l[..., 1] / d) / (1 + 0.5 * d))
    assert_close(img, expected, ~np.isnan(p[..., 0]))


def test_spot_light_cone_smooth_falloff(renderer):
    lp = np.array([0.0, 3.0, 0.0])
    light = {
        "type": "spot",
        "position": lp.tolist(),
        "target": [0.5, 0, 0],
        "inner": 15,
        "outer": 30,
        "intensity": 9,
    }
    img = renderer.render(ground_scene([light]))
    _, p = ground_points()
    to_l = lp - p
    d2 = (to_l**2).sum(-1)
    L = to_l / np.sqrt(d2)[..., None]
    axis = np.array([0.5, -3.0, 0.0]) / np.linalg.norm([0.5, -3.0, 0.0])
    cos_a = -(L @ axis)
    co, ci = math.cos(math.radians(30)), math.cos(math.radians(15))
    t = np.clip((cos_a - co) / (ci - co), 0, 1)
    expected = encode(srgb_to_linear(0.5) * 9 * L[..., 1] / d2 * t * t * (3 - 2 * t))
    mask = ~np.isnan(p[..., 0])
    assert_close(img, expected, mask)
    assert (img[..., 0][mask] == 0).sum() > 100  # outside the cone: dark


def test_ambient_and_eight_lights_add_up(renderer):
    dirs = [
        [math.cos(a), -2.0, math.sin(a)] for a in np.linspace(0, 2 * math.pi, 8, endpoint=False)
    ]
    lights = [{"type": "ambient", "color": [0.2, 0.2, 0.2]}]
    lights += [{"type": "directional", "direction": d, "intensity": 0.08} for d in dirs]
    img = renderer.render(ground_scene(lights))
    total = srgb_to_linear(0.2) + sum(0.08 * 2 / np.linalg.norm(d) for d in dirs)
    expected = encode(srgb_to_linear(0.5) * total)
    _, p = ground_points()
    assert_close(img, np.full((H, W), expected), ~np.isnan(p[..., 0]))


def test_depth_aov_is_linear_view_depth(renderer):
    s = ground_scene([{"type": "ambient"}])
    aov = renderer.render_aovs(s, ["depth", "position", "normal"])
    eye, p = ground_points()
    _, _, f = pixel_rays(CAM, W, H)
    expected = (p - eye) @ f
    mask = ~np.isnan(expected)
    rel = np.abs(aov["depth"][mask] - expected[mask]) / expected[mask]
    assert rel.max() < 1e-4
    assert np.isinf(aov["depth"][~mask]).all()  # sky: no surface
    assert np.allclose(aov["position"][mask], p[mask], atol=1e-3 * np.nanmax(expected))
    assert np.allclose(aov["normal"][mask], [0, 1, 0], atol=1e-5)


def test_highlight_lands_where_the_half_vector_predicts(renderer):
    cam = {"position": [0.0, 0.0, 6.0], "target": [0, 0, 0], "fov": 30}
    L = np.array([1.0, 1.0, 0.6]) / np.linalg.norm([1.0, 1.0, 0.6])
    shin = 400.0
    s = scene(
        render={"width": W, "height": H, "samples": 1, "background": [0, 0, 0]},
        camera=cam,
        lights=[{"type": "directional", "direction": (-L).tolist()}],
        objects=[
            {
                "mesh": "sphere",
                "radius": 1,
                "segments": 256,
                "rings": 128,
                "material": {"diffuse": [0, 0, 0], "specular": [1, 1, 1], "shininess": shin},
            }
        ],
    )
    img = renderer.render(s).astype(float)[..., 0]
    eye, dirs, _ = pixel_rays(cam, W, H)
    b = dirs @ eye
    disc = b**2 - (eye @ eye - 1.0)
    t = -b - np.sqrt(np.where(disc > 0, disc, np.nan))
    n = eye + t[..., None] * dirs
    v = -dirs
    h = (L + v) / np.linalg.norm(L + v, axis=-1, keepdims=True)
    spec = np.nan_to_num(np.clip((n * h).sum(-1), 0, 1) ** shin)
    predicted = np.unravel_index(np.argmax(spec), spec.shape)
    got = np.unravel_index(np.argmax(img), img.shape)
    assert np.hypot(predicted[0] - got[0], predicted[1] - got[1]) <= 1.5, (predicted, got)
    assert predicted[1] > W / 2 and predicted[0] < H / 2  # upper right, towards the light
    assert img.max() >= 250


def test_image_orientation_row_zero_is_top(renderer):
    cam = {"position": [0, 0, 8], "target": [0, 0, 0], "fov": 40}
    red = {"diffuse": [1, 0, 0], "specular": [0, 0, 0]}
    green = {"diffuse": [0, 1, 0], "specular": [0, 0, 0]}
    s = scene(
        render={"width": W, "height": H, "samples": 1, "background": [0, 0, 0]},
        camera=cam,
        lights=[{"type": "ambient"}],
        objects=[
            {"mesh": "cube", "size": 0.6, "position": [0, 1.8, 0], "material": red},
            {"mesh": "cube", "size": 0.6, "position": [2.4, 0, 0], "material": green},
        ],
    )
    img = renderer.render(s)
    rows = np.nonzero(img[..., 0] > 200)[0]
    cols = np.nonzero(img[..., 1] > 200)[1]
    assert rows.size and rows.max() < H * 0.35  # red marker above: top rows
    assert cols.size and cols.min() > W * 0.65  # green marker on +X: right columns


def test_msaa_keeps_interiors_and_smooths_edges(renderer):
    s = ground_scene([{"type": "directional", "direction": [0, -1, 0]}])
    s.objects.append(
        s.objects[0].model_copy(
            update={"name": "box", "mesh": "cube", "size": None, "position": (0, 0.5, 0)}
        )
    )
    one = renderer.render(s, samples=1).astype(int)
    four = renderer.render(s, samples=4).astype(int)
    diff = np.abs(one - four).max(-1)
    assert np.percentile(diff, 90) <= 1  # interiors agree
    edge_values = np.unique(four[..., 0][diff > 2])
    assert len(edge_values) >= 3  # intermediate coverage values on the silhouette


def test_orthographic_camera_sees_parallel(renderer):
    cam = {
        "type": "orthographic",
        "position": [0, 5, 0],
        "target": [0, 0, 0],
        "up": [0, 0, -1],
        "ortho_height": 4,
    }
    s = scene(
        render={"width": 100, "height": 100, "samples": 1, "background": [0, 0, 0]},
        camera=cam,
        lights=[{"type": "ambient"}],
        objects=[{"mesh": "cube", "size": 2, "material": {"diffuse": [1, 1, 1]}}],
    )
    img = renderer.render(s)
    cols = np.nonzero(img[50, :, 0] > 128)[0]
    assert cols.min() == 25 and cols.max() == 74  # half the view width, exactly


def test_texture_orientation_and_srgb_roundtrip(renderer, tmp_path):
    from PIL import Image

    quads = np.array([[(200, 30, 30), (30, 200, 30)], [(30, 30, 200), (90, 90, 90)]], np.uint8)
    tex = quads.repeat(8, axis=0).repeat(8, axis=1)  # 16x16, four 8x8 quadrants
    Image.fromarray(tex).save(tmp_path / "t.png")
    cam = {
        "type": "orthographic",
        "position": [0, 5, 0],
        "target": [0, 0, 0],
        "up": [0, 0, -1],
        "ortho_height": 2,
    }
    s = scene(
        render={"width": 64, "height": 64, "samples": 1},
        camera=cam,
        lights=[{"type": "ambient"}],
        objects=[
            {
                "mesh": "plane",
                "size": 2,
                "material": {"texture": str(tmp_path / "t.png"), "specular": [0, 0, 0]},
            }
        ],
    )
    img = renderer.render(s).astype(int)
    # the image's top-left texel shows at the top-left (-X, -Z) seen from above
    for (r, c), want in {
        (16, 16): quads[0, 0],
        (16, 48): quads[0, 1],
        (48, 16): quads[1, 0],
    }.items():
        assert np.abs(img[r, c] - want).max() <= 2, (r, c, img[r, c], want)


def test_renderer_reuse_is_deterministic_and_counts_frames(renderer):
    s = ground_scene([{"type": "point", "position": [0, 2, 0]}])
    before = renderer.stats["frames"]
    a = renderer.render(s)
    b = renderer.render(s)
    assert np.array_equal(a, b)
    assert renderer.stats["frames"] == before + 2


@pytest.mark.parametrize("name", ["plane", "cube", "sphere", "cylinder", "torus"])
def test_every_primitive_renders_lit(renderer, name):
    s = scene(
        render={"width": 64, "height": 64, "samples": 1, "background": [0, 0, 0]},
        camera={"position": [2.5, 2.5, 2.5], "target": [0, 0, 0], "fov": 45},
        lights=[{"type": "directional", "direction": [-1, -2, -1.5]}],
        objects=[{"mesh": name, "material": {"diffuse": [1, 1, 1]}}],
    )
    img = renderer.render(s)
    assert (img[..., 0] > 30).sum() > 100


def test_light_kind_masks_name_each_light():
    """The compile-time kind masks (lighting/lights.glsl) count lights like its arrays:
    ambient lights are left out, bit i is light i."""
    from gloam.techniques.lighting.feature import light_kinds

    s = scene(
        lights=[
            {"type": "ambient"},
            {"type": "point", "position": [0, 3, 0]},
            {"type": "directional", "direction": [0, -1, 0]},
            {"type": "spot", "position": [0, 3, 0], "target": [0, 0, 0]},
            {"type": "directional", "direction": [1, -1, 0]},
        ]
    )
    assert light_kinds(s) == {"LIGHTS_DIRECTIONAL": 0b1010, "LIGHTS_SPOT": 0b0100}
