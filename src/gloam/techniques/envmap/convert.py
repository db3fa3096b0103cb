"""Conversions between environment-map layouts, and capture to files.

Each output texel's direction comes from :mod:`gloam.techniques.envmap.mapping`; the GPU's
sampler (``env_probe.frag``, the same code the materials use) reads the input
map there. Sphere maps are taken in their own frame (viewer looking along -Z).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...errors import GloamError
from ...images import check_output_path, write_hdr, write_image
from .gpu import GpuEnv
from .io import EnvImage, join_cross, to_srgb8
from .mapping import FACES, cube_face_directions, equirect_directions, sphere_directions

TARGETS = ("cube", "cross", "hcross", "vcross", "equirect", "sphere")  # cross = hcross
FACE_SUFFIX = {"+x": "px", "-x": "nx", "+y": "py", "-y": "ny", "+z": "pz", "-z": "nz"}
OUTPUT_FORMATS = {".png": "PNG", ".jpg": "JPEG", ".jpeg": "JPEG", ".hdr": "HDR"}


def default_size(env: EnvImage) -> int:
    """A cube-face size that keeps the input's resolution."""
    if env.kind == "cube":
        return env.size
    if env.kind == "equirect":
        return max(8, env.data.shape[1] // 4)
    return max(8, env.data.shape[0] // 2)


def convert(renderer, env: EnvImage, to: str, size: int | None = None) -> EnvImage:
    """``env`` resampled into layout ``to`` (cube and the crosses give a cube
    EnvImage; equirect 4n x 2n; sphere 2n x 2n; n = ``size``, the face size)."""
    if to not in TARGETS:
        raise GloamError(f"--to: expected one of {', '.join(TARGETS)}, got {to!r}")
    n = int(size or default_size(env))
    genv = GpuEnv(renderer.ctx, env)
    try:
        if to in ("cube", "cross", "hcross", "vcross"):
            faces = [
                renderer.feature("envmap").textures.probe(genv, cube_face_directions(f, n))
                for f in FACES
            ]
            return EnvImage("cube", np.stack(faces), env.hdr, env.source)
        if to == "equirect":
            return EnvImage(
                "equirect",
                renderer.feature("envmap").textures.probe(genv, equirect_directions(4 * n, 2 * n)),
                env.hdr,
            )
        return EnvImage(
            "sphere",
            renderer.feature("envmap").textures.probe(genv, sphere_directions(2 * n)),
            env.hdr,
        )
    finally:
        genv.release()


def output_paths(out: Path, to: str) -> list[Path]:
    if to == "cube":
        return [out.with_name(f"{out.stem}_{FACE_SUFFIX[f]}{out.suffix}") for f in FACES]
    return [out]


def check_output(out, to: str) -> Path:
    """The output path, checked before any work; for "cube" a name without a
    suffix means PNG faces (``OUT_px.png`` ...)."""
    p = Path(out)
    if to == "cube" and not p.suffix:
        p = p.with_suffix(".png")
    return check_output_path(p, OUTPUT_FORMATS)


def write_env(env: EnvImage, out: Path, to: str) -> list[Path]:
    """Write ``env`` (as :func:`convert` returns it) to ``out``: six files
    ``OUT_px.EXT`` ... for "cube", one image otherwise. .hdr keeps the linear
    values; other formats are sRGB 8-bit, clipped."""
    paths = output_paths(out, to)
    if to == "cube":
        images = list(env.data)
    elif to in ("cross", "hcross", "vcross"):
        images = [join_cross(env.data, "vcross" if to == "vcross" else "hcross")]
    else:
        images = [env.data]
    for path, img in zip(paths, images, strict=True):
        if path.suffix.lower() == ".hdr":
            write_hdr(path, img)
        else:
            write_image(path, to_srgb8(img))
    return paths
