"""The depth-bounds pyramid (techniques/shadows/bounds.py) and the decisions the
soft filters take from it (bounds_decide in shadows/shadow_map.glsl)."""

from __future__ import annotations

import numpy as np
import pytest

import gloam.techniques.shadows.bounds as bounds_module

from .test_shadows import POINT, SPOT, SUN, ground_mask, reference


def shadow_map(renderer, light: int = 1):
    """The shadow buffer the last frame used for light `light` (the most recent)."""
    feature = next(f for f in renderer.features if f.name == "shadows")
    return list(feature.maps.maps[light].values())[-1]


def test_each_level_bounds_its_region_exactly(renderer):
    """Level L texel (x, y) holds the (min, max) of the buffer texels in blocks
    x - 1 .. x + 1 (and y's) of 2^(L+1) texels: computed here from the depth
    buffer read back. The read-back and the sampler convert the 24-bit depths to
    float apart by an ulp or two: 2^-20 (16 steps of 24 bits) is the tolerance."""
    s = reference({**POINT, "radius": 0.3, "shadow": {"filter": "pcss", "size": 64}})
    renderer.render(s)
    m = shadow_map(renderer)
    w, h = m.texture.size
    depth = np.frombuffer(m.texture.read(), "f4").reshape(h, w)
    assert (depth < 1.0).mean() > 0.01  # the casters are in it
    for level in range(m.bounds.top + 1):
        block = 2 ** (level + 1)
        lw, lh = max(1, (w // 2) >> level), max(1, (h // 2) >> level)
        got = np.frombuffer(m.bounds.texture.read(level=level), "f4").reshape(lh, lw, 2)
        for y in range(lh):
            for x in range(lw):
                y0, y1 = max(0, (y - 1) * block), min(h, (y + 2) * block)
                x0, x1 = max(0, (x - 1) * block), min(w, (x + 2) * block)
                region = depth[y0:y1, x0:x1]
                assert abs(got[y, x, 0] - region.min()) <= 2**-20, (level, x, y)
                assert abs(got[y, x, 1] - region.max()) <= 2**-20, (level, x, y)


@pytest.mark.parametrize("light", [POINT, SPOT, SUN], ids=["point", "spot", "directional"])
@pytest.mark.parametrize("filt", ["pcss", "msm"])
def test_decisions_leave_the_filter_unchanged(renderer, monkeypatch, light, filt):
    """Lit and umbra pixels decided from the bounds take no taps: the visibility is
    the filter's own, up to pcss's tap noise (the bounds narrow its blocker search
    elsewhere) and to what the filter adds where no texel could shadow P
    (msm's prefilter smooths a few texels of its own receiver)."""
    size = {"radius": 0.3} if light is not SUN else {"angle": 3.0}
    s = reference({**light, **size, "shadow": {"filter": filt, "denoise": False}})
    with_bounds = renderer.render_aovs(s, ["visibility"])["visibility1"]
    assert shadow_map(renderer).bounds is not None
    monkeypatch.setattr(bounds_module, "build", lambda *a, **k: None)
    s.lights[1].intensity *= 1.01  # a new buffer, made without bounds
    without = renderer.render_aovs(s, ["visibility"])["visibility1"]
    mask = ground_mask(renderer, s)
    assert 0.02 < (without[mask] < 0.5).mean() < 0.9  # a shadow, and light
    diff = np.abs(with_bounds - without)
    if filt == "pcss":  # where the bounds cannot decide they narrow the blocker
        # search (shadow_pcss), which moves its taps: the same visibility up to their noise
        assert diff.mean() < 0.001 and (diff > 0.2).mean() < 0.001, (diff.mean(), diff.max())
    else:
        assert diff.mean() < 0.002 and (diff > 0.05).mean() < 0.002, (diff.mean(), diff.max())


def _window(a: np.ndarray, r: int, op) -> np.ndarray:
    """op (np.min or np.max) over the (2r + 1) x (2r + 1) window around each
    element, edges repeated: separable, one axis at a time."""
    from numpy.lib.stride_tricks import sliding_window_view

    for axis in (0, 1):
        padded = np.pad(a, [(r, r) if k == axis else (0, 0) for k in range(2)], mode="edge")
        a = op(sliding_window_view(padded, 2 * r + 1, axis=axis), axis=-1)
    return a


@pytest.mark.parametrize(
    "light, size",
    [(POINT, 101), (SPOT, 101), (SUN, 333)],
    ids=["point-101", "spot-101", "directional-333"],
)
def test_the_texel_a_lookup_reads_covers_its_reach(renderer, light, size):
    """bounds_decide reads, for a point in buffer texel (x, y), level L's texel
    ((x // 2) >> L, (y // 2) >> L) (clamped to the level), and counts on it to
    bound every buffer texel within 2^(L+1): checked for each texel centre on odd
    buffer sizes, where level 0 is not exactly half the buffer."""
    extra = {"radius": 0.3} if light is not SUN else {"angle": 3.0}
    s = reference({**light, **extra, "shadow": {"filter": "pcss", "size": size}})
    renderer.render(s)
    m = shadow_map(renderer)
    w, h = m.texture.size
    depth = np.frombuffer(m.texture.read(), "f4").reshape(h, w)
    s0 = m.bounds.texture.size
    ys, xs = np.mgrid[0:h, 0:w]
    p0x, p0y = np.minimum(xs // 2, s0[0] - 1), np.minimum(ys // 2, s0[1] - 1)
    for level in range(min(m.bounds.top, 4) + 1):
        lw, lh = max(1, s0[0] >> level), max(1, s0[1] >> level)
        got = np.frombuffer(m.bounds.texture.read(level=level), "f4").reshape(lh, lw, 2)
        g = got[np.minimum(p0y >> level, lh - 1), np.minimum(p0x >> level, lw - 1)]
        reach = 2 ** (level + 1)
        assert (g[..., 0] <= _window(depth, reach, np.min) + 2**-20).all(), level
        assert (g[..., 1] >= _window(depth, reach, np.max) - 2**-20).all(), level
