"""Render outputs: the colour image and the AOV files derived from its name."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .colors import linear_to_srgb8
from .images import check_output_path, write_image, write_npy


def aov_paths(out: Path, name: str) -> tuple[Path, Path]:
    """``out.png`` -> (``out.depth.npy``, ``out.depth.png``)."""
    stem = out.with_suffix("")
    return Path(f"{stem}.{name}.npy"), Path(f"{stem}.{name}.png")


def aov_preview(name: str, data: np.ndarray) -> np.ndarray:
    """A viewable 8-bit image of an AOV buffer."""
    if name == "depth":
        finite = np.isfinite(data)
        out = np.zeros(data.shape, np.uint8)
        if finite.any():
            lo, hi = float(data[finite].min()), float(data[finite].max())
            scaled = 1.0 - (data[finite] - lo) / max(hi - lo, 1e-12)  # near = bright
            out[finite] = np.round(40 + 215 * scaled).astype(np.uint8)
        return out
    if name == "normal":
        return np.round((np.nan_to_num(data) * 0.5 + 0.5).clip(0, 1) * 255).astype(np.uint8)
    if name == "id":  # a distinct colour per object (golden-ratio hues), black background
        ids = data.astype(np.int64)
        hue = (ids * 0.618033988749895) % 1.0
        rgb = np.stack([0.5 + 0.5 * np.cos(2 * np.pi * (hue + o)) for o in (0, 1 / 3, 2 / 3)], -1)
        rgb[ids == 0] = 0.0
        return np.round(rgb * 255).astype(np.uint8)
    if name.startswith("visibility"):
        return np.round(np.clip(data, 0, 1) * 255).astype(np.uint8)
    if name == "albedo":
        return linear_to_srgb8(np.nan_to_num(data))
    # position and anything else: min-max per channel
    d = np.nan_to_num(data)
    lo, hi = d.min(axis=(0, 1)), d.max(axis=(0, 1))
    return np.round((d - lo) / np.maximum(hi - lo, 1e-12) * 255).astype(np.uint8)


def check_outputs(out: str | Path, aovs=()) -> Path:
    p = check_output_path(out)
    for name in aovs:  # (visibility expands to visibilityN: checked by the same rule)
        for q in aov_paths(p, name):
            check_output_path(q, {q.suffix: q.suffix})
    return p


def write_outputs(out: str | Path, image: np.ndarray, aovs: dict[str, np.ndarray]) -> list[Path]:
    """Write, for each AOV, a float .npy and a preview .png, then the image: the
    colour image is written last, so a run stopped part-way (``kill -9``) never
    leaves a colour image beside a partial AOV set, and an image whose AOVs
    are older than it cannot come from an interrupted run. Returns the paths
    in the order written (the image last)."""
    out = Path(out)
    written = []
    for name, data in aovs.items():
        npy, png = aov_paths(out, name)
        written.append(write_npy(npy, data))
        written.append(write_image(png, aov_preview(name, data)))
    written.append(write_image(out, image))
    return written
