"""Texture units, handed out by name: no technique hard-codes a unit number.

A frame asks ``units[name]`` for every sampler it binds ("shadow_cmp_0",
"diffuse_map", "env"...): the first request takes the next free unit, later
ones get the same unit, so a program's sampler uniforms are set once and a
per-draw texture is rebound to its unit only. Units are counted from 0 up to
the GL's limit, which is an error to pass. The renderer starts every top-level
frame (a render, an AOV render) afresh (:meth:`TextureUnits.reset`), so the
names are the ones that frame uses, not every name a long-lived renderer has
bound (a test session's renderer ran out of 32 units that no frame needed)."""

from __future__ import annotations

import moderngl

from ..errors import GloamError

#: names for the textures of a pass that binds every texture it reads right before
#: its draw and reads nothing bound earlier (FXAA, the screen-space shadow filter,
#: a shadow buffer's prefilter and bounds): such passes share these units instead
#: of each taking its own, so that one frame's names fit the GL's units beside the
#: camera pass's samplers (four shadow slots of up to five each, environment, fog,
#: materials). Textures only: a sampler object bound to a unit (moderngl's
#: Sampler.use) stays bound there and overrides the filtering and comparison of
#: any texture bound to it later, so a name holds either samplers or textures
PASS_UNITS = ("pass_0", "pass_1", "pass_2")


class TextureUnits:
    def __init__(self, limit: int, ctx=None) -> None:
        self.limit = int(limit)
        self.ctx = ctx
        self._units: dict[str, int] = {}
        #: units a sampler object is bound to (Sampler.use): it stays bound, and
        #: would override a texture bound there later, until cleared
        self._sampler_units: set[int] = set()

    def __getitem__(self, name: str) -> int:
        unit = self._units.get(name)
        if unit is None:
            unit = len(self._units)
            if unit >= self.limit:
                raise GloamError(f"this frame needs more than the GL's {self.limit} texture units")
            self._units[name] = unit
        return unit

    def reset(self) -> None:
        """Forget every name, between top-level frames: the next frame's names take
        the units from 0 again, so the names are those one frame uses, not every
        name a long-lived renderer has bound."""
        self._units.clear()

    def bind(self, texture, name: str) -> int:
        """Bind ``texture`` (a texture or sampler) at ``name``'s unit; the unit."""
        unit = self[name]
        if isinstance(texture, moderngl.Sampler):
            self._sampler_units.add(unit)
        elif unit in self._sampler_units and self.ctx is not None:
            self.ctx.clear_samplers(unit, unit + 1)
            self._sampler_units.discard(unit)
        texture.use(unit)
        return unit

    def names(self) -> dict[str, int]:
        return dict(self._units)
