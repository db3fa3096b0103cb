"""The renderer core: GL state per pass, the plug-in feature protocol, import
structure, shared constants, and prepared (instanced) draws."""

from __future__ import annotations

import numpy as np

import gloam

from .conftest import scene


def _cull_scene(cull: str) -> gloam.Scene:
    return scene(
        render={"width": 96, "height": 64, "samples": 1, "background": [0, 0, 0]},
        camera={"position": [0, 1.5, 4], "target": [0, 0.5, 0]},
        lights=[
            {"type": "ambient", "intensity": 0.2},
            {"type": "directional", "direction": [-0.3, -1, -0.2], "shadow": {"cull": cull}},
        ],
        objects=[
            {"mesh": "plane", "size": 6},
            {"mesh": "sphere", "radius": 0.5, "position": [0, 0.5, 0],
             "material": {"double_sided": False, "diffuse": [0.9, 0.2, 0.2]}},
        ],
    )  # fmt: skip


def test_a_shadow_pass_culling_front_faces_leaves_the_camera_pass_alone(renderer):
    """The shadow pass may cull front faces (shadow.cull); the camera's pass must
    still cull back faces of single-sided objects: the same frame before and
    after, and a front-culling shadow pass changes the shadow only."""
    before = renderer.render(_cull_scene("none")).astype(int)
    front = renderer.render(_cull_scene("front")).astype(int)
    after = renderer.render(_cull_scene("none")).astype(int)
    assert np.array_equal(before, after)
    sphere = (before[..., 0] > before[..., 1] + 30) | (front[..., 0] > front[..., 1] + 30)
    assert sphere.sum() > 200
    # the sphere's own pixels: the same surface (front faces), lit alike
    assert np.abs(front - before)[sphere].mean() < 3.0
