"""The screen-space filter of PCF/PCSS visibility (``shadow.denoise``,
gloam.techniques.shadows.filtered): judged against the ray-traced reference on
the seeded family, and on constructed scenes for what it must not do (blur
across a silhouette, run inside captures)."""

from __future__ import annotations

import numpy as np
import pytest

import gloam
from gloam.techniques.shadows.family import evaluate, soft_family


@pytest.fixture(scope="module")
def pcss_pairs(_session_renderer):
    """[(metrics denoised, metrics raw)] for PCSS over the family's first six scenes."""
    out = []
    for fam in soft_family(6, seed=0, width=192, height=144):
        on, _v, ref, mask = evaluate(_session_renderer, fam, "pcss")
        off, _v, _r, _m = evaluate(_session_renderer, fam, "pcss", ref, mask, {"denoise": False})
        out.append((on, off))
    return out


def test_denoise_removes_grain_against_the_reference(pcss_pairs):
    """Measured (192x144, six scenes): grain 0.03-0.06 raw -> 0.01-0.04 filtered,
    pen_mae 0.05-0.13 -> 0.03-0.09. On scenes whose penumbra spans many pixels
    the grain drops by at least a third, and the error never grows by more than
    0.01 anywhere."""
    for on, off in pcss_pairs:
        assert on["pen_mae"] <= off["pen_mae"] + 0.01, (on, off)
        assert on["bleed"] <= 0.01
        if on["penumbra_pixels"] > 1000:
            assert on["grain"] < 0.67 * off["grain"], (on, off)


def _silhouette_scene(denoise: bool) -> gloam.Scene:
    """A box resting on the ground, seen from above and in front, lit from behind
    the camera: beyond the top face's far edge the image shows the ground in
    the box's umbra, so the lit top (visibility 1) borders the umbra (0)."""
    return gloam.scene_from_dict({
        "render": {"width": 160, "height": 120, "samples": 1},
        "camera": {"position": [0, 5.0, 2.5], "target": [0, 0.5, -0.6], "fov": 45},
        "lights": [{"type": "directional", "direction": [0, -1, -1.2], "angle": 5,
                    "shadow": {"filter": "pcss", "denoise": denoise}}],
        "objects": [{"name": "ground", "mesh": "plane", "size": 20},
                    {"name": "box", "mesh": "cube", "size": 1.2, "position": [0, 0.6, 0]}],
    }, source="<silhouette>")  # fmt: skip


def test_denoise_does_not_cross_silhouettes(renderer):
    for denoise in (False, True):
        s = _silhouette_scene(denoise)
        aov = renderer.render_aovs(s, ["visibility", "normal", "position", "id"])
        vis, nrm, pos = aov["visibility0"], aov["normal"], aov["position"]
        top = (aov["id"] == 2) & (nrm[..., 1] > 0.99)  # the box's lit top face
        z = np.nan_to_num(pos[..., 2])
        umbra = (aov["id"] == 1) & (np.abs(np.nan_to_num(pos[..., 0])) < 0.45) & (
            z < -0.7) & (z > -1.9)  # fmt: skip
        # the two meet in the image: umbra pixels right above the top face's far edge
        rows = np.nonzero(top.any(1))[0]
        assert top.sum() > 200 and umbra.sum() > 50
        assert umbra[rows.min() - 3 : rows.min()].any(), "the umbra borders the top"
        assert vis[top].min() > 0.99, denoise  # nothing of the umbra leaks onto it
        assert vis[umbra].max() < 0.02, denoise  # nor the top's light into the umbra


def test_filtered_and_raw_images_agree_outside_penumbrae(renderer):
    """The filter changes the grain, not the picture: the two renders agree to a
    few 8-bit steps on average, and the filter ran once per filtered frame."""
    before = renderer.stats["soft_filter_passes"]
    a = renderer.render(_silhouette_scene(True)).astype(float)
    assert renderer.stats["soft_filter_passes"] == before + 1
    b = renderer.render(_silhouette_scene(False)).astype(float)
    assert renderer.stats["soft_filter_passes"] == before + 1  # denoise off: no filter
    assert np.abs(a - b).mean() < 2.0


def test_every_shadow_slot_filtered_with_msaa(renderer):
    """Four PCSS lights (every shadow-buffer slot): four channels, each light its
    own shadow, and an MSAA frame reads the one-sample filter once for all."""
    lights = [{"type": "point", "position": [2 * np.cos(k), 3, 2 * np.sin(k)], "radius": 0.2,
               "intensity": 3, "shadow": {"filter": "pcss", "size": 256}}
              for k in range(4)]  # fmt: skip
    s = gloam.scene_from_dict({
        "render": {"width": 96, "height": 64, "samples": 4},
        "camera": {"position": [0, 4, 5], "target": [0, 0, 0]},
        "lights": lights,
        "objects": [{"mesh": "plane", "size": 10}, {"mesh": "sphere", "position": [0, 0.6, 0]}],
    })  # fmt: skip
    vis = renderer.render_aovs(s, ["visibility"])
    raw_scene = s.model_copy(deep=True)
    for light in raw_scene.lights:
        light.shadow = light.shadow.model_copy(update={"denoise": False})
    raw = renderer.render_aovs(raw_scene, ["visibility"])
    assert len(vis) == 4
    for k in range(4):
        v = vis[f"visibility{k}"]
        assert v.min() < 0.2 and v.max() > 0.99, k  # each light shadows
        # its own light's shadow, not another channel's: close to the unfiltered one,
        # far from every other light's
        own = np.abs(v - raw[f"visibility{k}"]).mean()
        others = [np.abs(v - raw[f"visibility{j}"]).mean() for j in range(4) if j != k]
        assert own < 0.02 and own < 0.3 * min(others), (k, own, others)
    before = renderer.stats["soft_filter_passes"]
    assert renderer.render(s).shape == (64, 96, 3)
    assert renderer.stats["soft_filter_passes"] == before + 1  # one filter for all four


def test_denoise_must_be_a_boolean():
    with pytest.raises(gloam.SceneError, match="denoise"):
        gloam.scene_from_dict({"lights": [{"type": "point", "position": [0, 3, 0],
                                           "shadow": {"denoise": "yes please"}}]})  # fmt: skip
