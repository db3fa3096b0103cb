"""Shadows as a feature: per frame, the shadow buffers (:mod:`.maps`) and the
screen visibility (:mod:`.screen`: planar and ray-traced) brought up to date,
then the ``visibility`` plug (``shadows/shadows.glsl``) and, with buffers, the
vertex hook that computes their coordinates (``shadows/shadow_map_vertex.glsl``).

Each non-ambient light gets a slot code (``u_light_shadow_slot``, see
:mod:`gloam.constants`): a buffer slot, a screen channel, or none.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ...constants import SHADOW_SLOT_NONE, SHADOW_SLOT_SCREEN
from ...core.feature import Contribution, Feature
from ...core.frame import set_uniform
from ...shaderlib import Plug
from .filtered import MAX_FILTERED, SoftFilter
from .maps import ShadowMaps
from .screen import ScreenState, ScreenVisibility

#: passes whose programs read the lights' visibility
SHADOWED_PASSES = ("forward", "visibility", "volumetric", "soft_vis")


@dataclass
class ShadowFrame:
    slots: list = field(default_factory=list)  # (light index, ShadowMap) per buffer slot
    screen: ScreenState = field(default_factory=ScreenState)
    codes: bytes = b""
    filtered: list = field(default_factory=list)  # light indices (lights.glsl) filtered
    #: per slot k: SHADOW_LIGHT_k (its light's index in lights.glsl), SHADOW_SOFT_k
    #: (its channel in the screen filter, or -1)
    slot_defines: dict = field(default_factory=dict)
    soft_texture: object = None  # their filtered visibility (filtered.SoftFilter)


def denoise(shadow) -> bool:
    """Whether a pcf/pcss light's visibility is filtered in screen space."""
    return shadow.filter == "pcss" if shadow.denoise is None else bool(shadow.denoise)


class ShadowsFeature(Feature):
    name = "shadows"
    order = 25

    def __init__(self, renderer) -> None:
        super().__init__(renderer)
        self.maps = ShadowMaps(renderer)
        self.screen = ScreenVisibility(renderer)
        self.filter = SoftFilter(renderer)

    def active(self, scene) -> bool:
        return any(getattr(light, "shadow", None) is not None for light in scene.lights)

    def release(self) -> None:
        self.maps.release()
        self.screen.release()
        self.filter.release()

    def prepare(self, frame) -> None:
        if frame.purpose == "aovs" and "visibility" not in frame.aov_names:
            return
        if self.name in frame.data:  # the visibility AOVs prepare once
            return
        slots = self.maps.update(frame)
        screen = self.screen.update(frame)
        code = {i: k for k, (i, _m) in enumerate(slots)}
        code.update({c.light_index: SHADOW_SLOT_SCREEN - c.channel for c in screen.channels})
        lit = [i for i, light in enumerate(frame.scene.lights) if light.type != "ambient"]
        codes = np.array([code.get(i, SHADOW_SLOT_NONE) for i in lit], "i4").tobytes()
        # the camera's view (in a capture pcf and pcss look up as hard: maps.defines):
        # up to MAX_FILTERED pcf/pcss lights filtered in screen space
        denoised = [] if frame.depth > 0 else [
            i for i, m in slots if m.shadow.filter in ("pcf", "pcss") and denoise(m.shadow)
        ][:MAX_FILTERED]  # fmt: skip
        filtered = [lit.index(i) for i in denoised]
        slot_defines = {}
        for k, (i, _m) in enumerate(slots):
            slot_defines[f"SHADOW_LIGHT_{k}"] = lit.index(i)
            slot_defines[f"SHADOW_SOFT_{k}"] = denoised.index(i) if i in denoised else -1
        st = ShadowFrame(slots, screen, codes, filtered, slot_defines)
        frame.data[self.name] = st
        if filtered:
            st.soft_texture = self.filter.update(frame, filtered)

    def contribute(self, frame, pass_name: str) -> Contribution | None:
        st = frame.data.get(self.name)
        if pass_name not in SHADOWED_PASSES or st is None:
            return None
        if not st.slots and not st.screen.channels:
            return None
        defines: dict[str, object] = {}
        plugs: list[Plug] = []
        if st.slots:
            defines.update(self.maps.defines(st.slots, capture=frame.depth > 0))
            defines.update(st.slot_defines)
            if pass_name != "volumetric":
                plugs.append(Plug("vertex", "shadows/shadow_map_vertex.glsl", "shadow_vertex"))
        if st.screen.channels and pass_name != "volumetric":
            defines["USE_SCREEN_VISIBILITY"] = True
        if st.filtered and pass_name in ("forward", "visibility"):
            defines["USE_SOFT_VIS"] = True
        if pass_name != "volumetric":
            plugs.append(Plug("visibility", "shadows/shadows.glsl"))
            plugs.append(Plug("surface", "shadows/shadows.glsl", "shadow_surface", self.order))
        return Contribution(defines, tuple(plugs))

    def bind(self, frame, program, pass_name: str) -> None:
        st = frame.data.get(self.name)
        if pass_name not in SHADOWED_PASSES or st is None:
            return
        set_uniform(program, "u_light_shadow_slot", st.codes)
        if st.slots:
            for name, value in self.maps.uniforms(st.slots, frame.units).items():
                set_uniform(program, name, value)
        if st.screen.channels and "u_screen_vis" in program:
            set_uniform(
                program, "u_screen_vis", frame.units.bind(self.screen.texture, "screen_vis")
            )
            set_uniform(program, "u_screen_receiver", st.screen.receivers())
        if st.soft_texture is not None and "u_soft_vis" in program:
            set_uniform(program, "u_soft_vis", frame.units.bind(st.soft_texture, "soft_vis"))
