"""Blinn-Phong lighting as a feature: the scene's lights as uniform arrays
(``lighting/lights.glsl``) and the ``shade`` plug (``lighting/blinn_phong.glsl``).

Every other feature that needs the lights (shadows, the fog's in-scattering)
reads the same arrays: ``NUM_LIGHTS`` and the uniforms are set here for every
pass that includes ``lighting/lights.glsl``."""

from __future__ import annotations

import math

import numpy as np

from ...colors import srgb_to_linear
from ...core.feature import Contribution, Feature
from ...core.frame import set_uniform
from ...lights import homogeneous_light
from ...shaderlib import Plug

#: the passes whose programs read the lights (the sky: fog's in-scattering in captures)
LIT_PASSES = ("forward", "visibility", "volumetric", "sky", "soft_vis")


def light_kinds(scene) -> dict[str, int]:
    """Bit masks over the non-ambient lights (bit i: light i in lights.glsl's
    arrays): ``LIGHTS_DIRECTIONAL`` and ``LIGHTS_SPOT``. Compile-time, so a
    shader's per-light code keeps only what each light needs (llvmpipe runs
    both sides of a branch)."""
    lit = [light for light in scene.lights if light.type != "ambient"]
    masks = {"LIGHTS_DIRECTIONAL": 0, "LIGHTS_SPOT": 0}
    for i, light in enumerate(lit):
        if light.type == "directional":
            masks["LIGHTS_DIRECTIONAL"] |= 1 << i
        elif light.type == "spot":
            masks["LIGHTS_SPOT"] |= 1 << i
    return masks


def light_uniforms(scene) -> tuple[dict[str, object], int]:
    """(uniforms of lighting/lights.glsl, number of non-ambient lights)."""
    ambient = np.zeros(3)
    pos, color, atten, spot, inner = [], [], [], [], []
    for light in scene.lights:
        rgb = srgb_to_linear(light.color) * light.intensity
        if light.type == "ambient":
            ambient += rgb
            continue
        pos.append(tuple(map(float, homogeneous_light(light))))  # w = 0: a direction
        atten.append((1.0, 0.0, 0.0) if light.type == "directional" else tuple(light.attenuation))
        if light.type == "spot":
            spot.append((*light.axis(), math.cos(math.radians(light.outer))))
            inner.append(math.cos(math.radians(light.inner)))
        else:
            spot.append((0.0, 0.0, 0.0, -2.0))
            inner.append(-1.0)
        color.append(tuple(rgb))
    u: dict[str, object] = {"u_ambient": tuple(map(float, ambient))}
    n = len(pos)
    if n:
        u["u_light_position"] = np.array(pos, "f4").tobytes()
        u["u_light_color"] = np.array(color, "f4").tobytes()
        u["u_light_atten"] = np.array(atten, "f4").tobytes()
        u["u_light_spot"] = np.array(spot, "f4").tobytes()
        u["u_light_spot_inner"] = np.array(inner, "f4").tobytes()
    return u, n


class LightingFeature(Feature):
    name = "lighting"
    order = 20

    def active(self, scene) -> bool:
        return True  # a scene without lights is lit by nothing: ambient 0

    def _lights(self, frame):
        got = frame.data.get(self.name)
        if got is None:
            u, n = light_uniforms(frame.scene)
            got = frame.data[self.name] = (u, n, {"NUM_LIGHTS": n, **light_kinds(frame.scene)})
        return got

    def contribute(self, frame, pass_name: str) -> Contribution | None:
        if pass_name not in LIT_PASSES:
            return None
        defines = self._lights(frame)[2]
        shaded = pass_name in ("forward", "visibility", "soft_vis")
        plugs = (Plug("shade", "lighting/blinn_phong.glsl"),) if shaded else ()
        return Contribution(defines, plugs)

    def bind(self, frame, program, pass_name: str) -> None:
        if pass_name in LIT_PASSES:
            for name, value in self._lights(frame)[0].items():
                set_uniform(program, name, value)
