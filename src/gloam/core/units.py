"""Texture units, handed out by name: no technique hard-codes a unit number.

A frame asks ``units[name]`` for every sampler it binds ("shadow_cmp_0",
"diffuse_map", "env"...): the first request takes the next free unit, later
ones get the same unit, so a program's sampler uniforms are set once and a
per-draw texture is rebound to its unit only. Units are counted from 0 up to
the GL's limit, which is an error to pass (it never is: a frame uses a dozen)."""

from __future__ import annotations

from ..errors import GloamError


class TextureUnits:
    def __init__(self, limit: int) -> None:
        self.limit = int(limit)
        self._units: dict[str, int] = {}

    def __getitem__(self, name: str) -> int:
        unit = self._units.get(name)
        if unit is None:
            unit = len(self._units)
            if unit >= self.limit:
                raise GloamError(f"this frame needs more than the GL's {self.limit} texture units")
            self._units[name] = unit
        return unit

    def bind(self, texture, name: str) -> int:
        """Bind ``texture`` (a texture or sampler) at ``name``'s unit; the unit."""
        unit = self[name]
        texture.use(unit)
        return unit

    def names(self) -> dict[str, int]:
        return dict(self._units)
