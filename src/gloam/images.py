"""Image files in and out. Outputs are written to a temporary name in the
destination folder and renamed, so an interrupted write never leaves a
broken file."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

from .errors import GloamError, OutputError

IMAGE_FORMATS = {
    ".png": "PNG",
    ".jpg": "JPEG",
    ".jpeg": "JPEG",
    ".bmp": "BMP",
    ".tif": "TIFF",
    ".tiff": "TIFF",
}


def read_image_rgba8(path) -> np.ndarray:
    """An 8-bit RGBA array (row 0 = top) from an image file; GloamError if unreadable."""
    from PIL import Image, UnidentifiedImageError

    try:
        with Image.open(path) as im:
            return np.asarray(im.convert("RGBA"))
    except FileNotFoundError:
        raise GloamError(f"{path}: image file not found") from None
    except (UnidentifiedImageError, OSError) as exc:
        raise GloamError(f"{path}: not a readable image ({exc})") from None


def check_output_path(path: str | os.PathLike, formats=IMAGE_FORMATS) -> Path:
    """Fail early (before rendering) on an output path that cannot be written."""
    p = Path(path)
    if p.suffix.lower() not in formats:
        raise OutputError(
            f"{p}: unsupported output format {p.suffix or '(none)'!r} "
            f"(expected {', '.join(sorted(formats))})"
        )
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise OutputError(f"{p}: output folder {parent} does not exist")
    return p


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _atomic_write(path: Path, write) -> None:
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent or ".")
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; give the usual mode
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_image(path, image: np.ndarray) -> Path:
    """Write an (H, W, 3|4) or (H, W) uint8 array, row 0 at the top."""
    from PIL import Image

    p = check_output_path(path)
    fmt = IMAGE_FORMATS[p.suffix.lower()]
    _atomic_write(p, lambda tmp: Image.fromarray(np.ascontiguousarray(image)).save(tmp, fmt))
    return p


def write_npy(path, array: np.ndarray) -> Path:
    p = check_output_path(path, {".npy": "NPY"})

    def save(tmp: str) -> None:
        with open(tmp, "wb") as fh:
            np.save(fh, array)

    _atomic_write(p, save)
    return p


class RenderedImage(np.ndarray):
    """An (H, W, 3) uint8 image that Jupyter shows inline (``_repr_png_``); in
    every other respect a numpy array."""

    def _repr_png_(self) -> bytes:
        import io

        from PIL import Image

        a = np.asarray(self)
        if a.dtype != np.uint8:
            a = np.clip(a, 0, 255).astype(np.uint8)
        buf = io.BytesIO()
        Image.fromarray(np.ascontiguousarray(a)).save(buf, "PNG")
        return buf.getvalue()
