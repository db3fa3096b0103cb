"""sRGB <-> linear conversions (IEC 61966-2-1), used for scene colours and outputs.

Scene-file colours are sRGB; lighting happens in linear RGB (docs/conventions.md)."""

from __future__ import annotations

import numpy as np


def srgb_to_linear(c):
    """sRGB-encoded values in [0, 1] -> linear light. Accepts scalars or arrays."""
    c = np.asarray(c, dtype=np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def linear_to_srgb(c):
    """Linear light -> sRGB-encoded values in [0, 1] (clamped)."""
    c = np.clip(np.asarray(c, dtype=np.float64), 0.0, 1.0)
    return np.where(c <= 0.0031308, c * 12.92, 1.055 * c ** (1.0 / 2.4) - 0.055)


def linear_to_srgb8(c) -> np.ndarray:
    """Linear light -> 8-bit sRGB codes (rounded to nearest)."""
    return np.round(linear_to_srgb(c) * 255.0).astype(np.uint8)
