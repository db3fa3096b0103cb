"""Every technique in one frame: the programs they compose must build and work
together (shadow maps, planar and ray-traced shadows, volumetric fog, a cube-map
skybox with static and dynamic reflections, normal and diffuse maps)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import gloam

from .conftest import ASSETS, scene


@pytest.mark.parametrize("fog", ["volumetric", "height", "exp2"])
def test_all_techniques_in_one_frame(renderer, assets, fog):
    bricks = ASSETS / "textures" / "bricks102"
    s = scene(
        render={"width": 160, "height": 90, "samples": 2},
        camera={"position": [4, 3, 6], "target": [0, 0.5, 0]},
        environment={"map": str(ASSETS / "cubemap" / "humus"), "dynamic_size": 16},
        lights=[
            {"type": "ambient", "intensity": 0.2},
            {
                "type": "point",
                "position": [-3, 4, -2],
                "intensity": 20,
                "radius": 0.2,
                "shadow": {"filter": "pcss"},
            },
            {
                "type": "directional",
                "direction": [1, -2, 1],
                "intensity": 0.5,
                "shadow": {"technique": "planar", "receiver": "ground"},
            },
            {
                "type": "spot",
                "position": [3, 4, 2],
                "target": [0, 0, 0],
                "intensity": 20,
                "shadow": {"technique": "raytraced", "samples": 2},
            },
        ],
        objects=[
            {
                "name": "ground",
                "mesh": "plane",
                "size": 10,
                "material": {
                    "texture": str(bricks / "Bricks102_1K-JPG_Color.jpg"),
                    "normal_map": str(bricks / "Bricks102_1K-JPG_NormalGL.jpg"),
                },
            },
            {
                "name": "box",
                "mesh": "cube",
                "position": [0, 0.5, 0],
                "material": {"reflect": 0.5, "roughness": 0.3},
            },
            {
                "name": "ball",
                "mesh": "sphere",
                "radius": 0.5,
                "position": [1.5, 0.5, 0.5],
                "material": {"reflect": 0.8, "env": "dynamic", "fresnel": True},
            },
            {
                "name": "glass",
                "mesh": "sphere",
                "radius": 0.4,
                "position": [-1.5, 0.4, 1],
                "material": {"refract": 1.0, "ior": 1.4},
            },
        ],
        fog={"mode": fog, "density": 0.05},
    )
    # the skybox through the fog: exp2 turns it into the fog colour, volumetric fog
    # this dense lets under 1 % through (height fog thins with height): warned about
    hides = fog in ("exp2", "volumetric")
    with pytest.warns(gloam.GloamWarning, match="skybox") if hides else warnings.catch_warnings():
        if not hides:
            warnings.simplefilter("error", gloam.GloamWarning)
        img = renderer.render(s)
    assert renderer.ctx.error == "GL_NO_ERROR"
    assert img.std() > 10 and not (img == img[0, 0]).all()
    vis = renderer.render_aovs(s, ["visibility", "normal"])
    assert {"visibility1", "visibility2", "visibility3"} <= set(vis)
    assert np.isfinite(vis["normal"]).all()
