"""Small facts about scene lights shared by techniques (plain numpy)."""

from __future__ import annotations

import numpy as np

from .transforms import unit


def homogeneous_light(light) -> np.ndarray:
    """A scene light as (x, y, z, w): position with w = 1, or the unit direction
    towards a directional light with w = 0."""
    if light.type == "directional":
        d = -np.asarray(light.direction, dtype=np.float64)
        return np.array([*unit(d), 0.0])
    return np.array([*map(float, light.position), 1.0])
