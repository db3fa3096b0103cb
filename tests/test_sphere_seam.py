"""A glass sphere through a sphere map (examples/envmap_sphere.toml): no seam and
no moire where its refracted directions pass the map's singular point.

Solid refraction through the glass turns the view ray at the sphere's centre
straight ahead, to -Z in eye space: the sphere map's rim, the whole rim circle.
Near it (s, t) runs all around the rim for a tiny change of direction, so a
fixed mip level read unrelated rim texels from pixel to pixel (a zig-zag
moire), and the vertical centre line, where the rim is tangent to the texel
grid and nothing outside the disc was blended in, stood out as a seam.
envmap.glsl now filters over each pixel's footprint, taken from the
direction's derivatives through the mapping's Jacobian.

The statistic is the horizontal second difference of the 8-bit luminance,
|2 L(x) - L(x - 1) - L(x + 1)|, on the glass sphere (the scene is the example's
glass sphere, camera and map), measured against the image's own variation in
the ring 0.35 r .. 0.65 r around the sphere's centre (r its radius in pixels),
away from the singular point and holding real detail (the horizon, the grass).
The seam: its maximum on the columns within a pixel of the centre line, 0.1 r
.. 0.5 r above and below the centre, must not exceed the ring's 99th percentile.
The moire: its 95th percentile elsewhere within 0.1 r .. 0.35 r of the centre
must not exceed twice the ring's. The singular point itself (within 0.1 r) is
left out: every direction around -Z meets there, as the rays of a star.

One sample per pixel, before the change: at 320 x 180 (the centre line between
two columns) a seam maximum of 30.3 against the ring's 99th percentile of 22.1,
near the centre a 95th percentile of 41.4 against the ring's 9.0; at 321 x 181
(the line on a column) 109.7 against 34.3, and 35.0 against 9.3. After: 4.0
against 9.0 and 4.9 against 3.7; 4.3 against 10.0 and 5.6 against 3.4.
"""

from __future__ import annotations

import numpy as np
import pytest

from .conftest import scene

WIDTH, HEIGHT = 320, 180
CAMERA = {"position": [0, 1.4, 5.5], "target": [0, 0.8, 0], "fov": 45}  # the example's
GLASS = {
    "mesh": "sphere",
    "radius": 0.8,
    "segments": 96,
    "rings": 48,
    "position": [0, 0.8, 0],
    "material": {
        "diffuse": [0, 0, 0],
        "specular": [1, 1, 1],
        "shininess": 400,
        "reflect": 1.0,
        "refract": 1.0,
        "ior": 1.5,
        "fresnel": True,
    },
}


def second_difference(img: np.ndarray) -> np.ndarray:
    """|2 L(x) - L(x - 1) - L(x + 1)| of the mean of R, G, B (0 in the edge columns)."""
    lum = img.astype(float).mean(axis=2)
    d2 = np.zeros_like(lum)
    d2[:, 1:-1] = np.abs(2 * lum[:, 1:-1] - lum[:, :-2] - lum[:, 2:])
    return d2


def sphere_on_screen(renderer, s, centre, radius):
    """(cx, cy, r) in pixels of the sphere at ``centre``: its pixels' bounding box."""
    pos = renderer.render_aovs(s, ["position"])["position"]
    on = np.linalg.norm(pos - np.asarray(centre, float), axis=-1) < radius * 1.01
    ys, xs = np.nonzero(on)  # nan positions compare False
    assert len(xs) > 100
    return (xs.min() + xs.max()) / 2, (ys.min() + ys.max()) / 2, (xs.max() - xs.min() + 1) / 2


# an even width puts the centre line between two pixel columns, an odd one on one
@pytest.mark.parametrize("width, height", [(WIDTH, HEIGHT), (WIDTH + 1, HEIGHT + 1)])
def test_glass_sphere_through_a_sphere_map_has_no_seam(renderer, assets, width, height):
    s = scene(
        render={"width": width, "height": height, "samples": 1},
        camera=CAMERA,
        lights=[
            {"type": "ambient", "intensity": 0.25},
            {"type": "directional", "direction": [-0.5, -1, -0.4], "intensity": 0.9},
        ],
        environment={
            "map": str(assets / "env" / "rooitou_park_spheremap.png"),
            "layout": "sphere",
            "background": False,
        },
        objects=[GLASS],
    )
    d2 = second_difference(renderer.render(s))
    cx, cy, r = sphere_on_screen(renderer, s, GLASS["position"], GLASS["radius"])
    yy, xx = np.mgrid[:height, :width]
    dist = np.hypot(xx - cx, yy - cy) / r
    centre_line = (np.abs(xx - cx) <= 1) & (np.abs(yy - cy) > 0.1 * r) & (np.abs(yy - cy) < 0.5 * r)
    near = (dist > 0.1) & (dist < 0.35) & ~centre_line
    ring = (dist > 0.35) & (dist < 0.65)
    assert centre_line.sum() >= 20 and near.sum() >= 200 and ring.sum() >= 500
    seam, ring_p99 = d2[centre_line].max(), np.percentile(d2[ring], 99)
    assert seam <= ring_p99, f"seam: {seam:.1f} > the ring's 99th percentile {ring_p99:.1f}"
    moire, ring_p95 = np.percentile(d2[near], 95), np.percentile(d2[ring], 95)
    assert moire <= 2 * ring_p95, f"moire: {moire:.1f} > 2 x the ring's p95 {ring_p95:.1f}"


def test_mirror_sphere_shows_the_lat_long_seam_smoothly(renderer, assets):
    """The same statistic for a lat-long map's seam: a mirror's centre reflects +Z,
    where u wraps from 1 to 0 (the filter's footprint is taken from the direction,
    so the jump of u never reads as a huge derivative)."""
    mirror = {**GLASS, "material": {"diffuse": [0, 0, 0], "specular": [0, 0, 0], "reflect": 1.0}}
    s = scene(
        render={"width": WIDTH, "height": HEIGHT, "samples": 1},
        camera={"position": [0, 0.8, 5.5], "target": [0, 0.8, 0], "fov": 30},
        lights=[],
        environment={"map": str(assets / "env" / "rooitou_park_1k.hdr"), "background": False},
        objects=[mirror],
    )
    d2 = second_difference(renderer.render(s))
    cx, cy, r = sphere_on_screen(renderer, s, mirror["position"], mirror["radius"])
    yy, xx = np.mgrid[:HEIGHT, :WIDTH]
    dist = np.hypot(xx - cx, yy - cy) / r
    centre_line = (np.abs(xx - cx) <= 1) & (np.abs(yy - cy) < 0.5 * r)
    rest = (dist < 0.65) & (np.abs(xx - cx) > 3)
    seam, rest_p99 = d2[centre_line].max(), np.percentile(d2[rest], 99)
    assert seam <= rest_p99, f"seam: {seam:.1f} > the rest's 99th percentile {rest_p99:.1f}"
