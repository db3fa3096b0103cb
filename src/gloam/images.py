"""Image files in and out. Outputs are written to a temporary name in the
destination folder and renamed, so an interrupted write never leaves a
broken file."""

from __future__ import annotations

import os
import tempfile
import threading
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


#: the largest image side gloam reads when no GL limit is given: the
#: GL_MAX_TEXTURE_SIZE of llvmpipe and of most GPUs (the renderer passes its own)
MAX_IMAGE_SIDE = 16384
_PIL_LOCK = threading.Lock()


def open_image(path, where: str = "", max_side: int | None = None):
    """A lazily decoded PIL image whose size has been checked against
    ``max_side`` (a texture larger than GL_MAX_TEXTURE_SIZE cannot be made: it
    would render black). Replaces Pillow's decompression-bomb limit, which is
    not about what the GL can take (a 16384x16384 texture is legal, 268 M
    pixels, over Pillow's 179 M), by that limit; the header is all that is read
    before the check. GloamError if unreadable or too large."""
    from PIL import Image, UnidentifiedImageError

    max_side = MAX_IMAGE_SIDE if max_side is None else int(max_side)
    prefix = f"{where}: " if where else ""
    with _PIL_LOCK:  # Pillow's limit is a module global
        saved = Image.MAX_IMAGE_PIXELS
        Image.MAX_IMAGE_PIXELS = None
        try:
            im = Image.open(path)
        except FileNotFoundError:
            raise GloamError(f"{prefix}{path}: image file not found") from None
        except IsADirectoryError:
            raise GloamError(f"{prefix}{path}: is a folder, not an image file") from None
        except (UnidentifiedImageError, OSError, ValueError, SyntaxError) as exc:
            reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise GloamError(f"{prefix}{path}: not a readable image ({reason})") from None
        finally:
            Image.MAX_IMAGE_PIXELS = saved
    w, h = im.size
    if w > max_side or h > max_side or w < 1 or h < 1:
        im.close()
        raise GloamError(
            f"{prefix}{path}: the image is {w}x{h}; this GL's textures are at most "
            f"{max_side} pixels a side (GL_MAX_TEXTURE_SIZE): downscale it"
        )
    return im


def read_image_rgba8(path, where: str = "", max_side: int | None = None) -> np.ndarray:
    """An 8-bit RGBA array (row 0 = top) from an image file; GloamError if unreadable
    or larger than ``max_side`` (default :data:`MAX_IMAGE_SIDE`) on a side.
    ``where`` ("scene.toml: objects[2].material.texture") starts the message."""
    return np.asarray(decode(path, "RGBA", where, max_side))


def decode(path, mode: str, where: str = "", max_side: int | None = None):
    """The image converted to ``mode`` ("RGB", "RGBA"), checked by :func:`open_image`."""
    from PIL import UnidentifiedImageError

    prefix = f"{where}: " if where else ""
    try:  # open_image reports missing files and folders; this is the decoding
        with open_image(path, where, max_side) as im:
            return im.convert(mode)
    except (UnidentifiedImageError, OSError, ValueError) as exc:
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise GloamError(f"{prefix}{path}: not a readable image ({reason})") from None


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
    if p.is_dir():
        raise OutputError(f"{p}: is a folder, not a file name")
    check_writable(p)
    return p


def check_writable(path: Path) -> None:
    """Fail before rendering when no file can be made next to ``path`` (a
    read-only folder, /proc, a full disk): try the temporary file a write uses."""
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name[:64]}.", suffix=".tmp", dir=path.parent)
    except OSError as exc:
        raise OutputError(f"{path}: cannot write there ({exc.strerror or exc})") from None
    os.close(fd)
    os.unlink(tmp)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _atomic_write(path: Path, write) -> None:
    """``write(tmp)`` to a temporary name in the destination folder, then rename:
    readers never see a partial file. An OS error is an :class:`OutputError`."""
    path = Path(path)
    prefix = _tmp_prefix(path)
    remove_stale_temporaries(path)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f"{prefix}{os.getpid()}.", suffix=".tmp",
                                   dir=path.parent or ".")  # fmt: skip
    except OSError as exc:
        raise OutputError(f"{path}: cannot write there ({exc.strerror or exc})") from None
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; give the usual mode
        os.replace(tmp, path)
    except OSError as exc:
        _unlink_quietly(tmp)
        raise OutputError(f"{path}: cannot write ({exc.strerror or exc})") from None
    except BaseException:
        _unlink_quietly(tmp)
        raise


def _tmp_prefix(path: Path) -> str:
    return f".{path.name[:64]}."


def remove_stale_temporaries(path: Path) -> list[Path]:
    """Delete the temporaries ``.NAME.PID.xxxx.tmp`` that an earlier write of
    ``path`` left behind when its process died (``kill -9``, a power cut): those
    whose PID is not a live process on this machine. A temporary of a live
    writer is left alone. Returns the files removed."""
    prefix = _tmp_prefix(Path(path))
    folder = Path(path).parent if str(Path(path).parent) else Path(".")
    removed = []
    try:
        names = [n for n in os.listdir(folder) if n.startswith(prefix) and n.endswith(".tmp")]
    except OSError:
        return removed
    for name in names:
        pid_text = name[len(prefix) :].split(".", 1)[0]
        if pid_text.isdigit() and _alive(int(pid_text)):
            continue
        try:
            if (folder / name).is_dir():  # a GIF's spooled frames
                import shutil

                shutil.rmtree(folder / name)
            else:
                os.unlink(folder / name)
            removed.append(folder / name)
        except OSError:
            pass
    return removed


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError, OSError):
        return True  # someone else's live process (or not ours to judge)
    return True


def _unlink_quietly(path: str) -> None:
    try:
        os.unlink(path)
    except OSError:
        pass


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
    """The (H, W, 3|4) uint8 image a render returns: a numpy array that Jupyter
    shows inline (``_repr_png_``). Only that image displays: arithmetic,
    reductions, indexing and conversions give plain ``numpy.ndarray`` results
    (``img.mean()``, ``img / 255.0`` and ``img[10:20]`` are numbers and arrays,
    not pictures)."""

    _rendered = False  # set by :meth:`of` only: views made any other way do not display

    @classmethod
    def of(cls, image: np.ndarray) -> RenderedImage:
        """``image`` (a render's result) as a displayable RenderedImage."""
        out = np.ascontiguousarray(image).view(cls)
        out._rendered = True
        return out

    def __array_wrap__(self, array, context=None, return_scalar=False):
        out = np.asarray(array).view(np.ndarray)
        return out[()] if return_scalar else out

    def __array_ufunc__(self, ufunc, method, *inputs, **kwargs):
        plain = tuple(np.asarray(x) if isinstance(x, RenderedImage) else x for x in inputs)
        if "out" in kwargs:
            kwargs["out"] = tuple(
                np.asarray(x) if isinstance(x, RenderedImage) else x for x in kwargs["out"]
            )
        return getattr(ufunc, method)(*plain, **kwargs)

    def __array_function__(self, func, types, args, kwargs):
        def plain(x):
            if isinstance(x, RenderedImage):
                return x.view(np.ndarray)
            if isinstance(x, (list, tuple)):
                return type(x)(plain(v) for v in x)
            return x

        return func(*plain(args), **{k: plain(v) for k, v in kwargs.items()})

    def __getitem__(self, key):
        return self.view(np.ndarray)[key]

    def astype(self, *args, **kwargs):
        return self.view(np.ndarray).astype(*args, **kwargs)

    def copy(self, *args, **kwargs):
        return self.view(np.ndarray).copy(*args, **kwargs)

    def reshape(self, *args, **kwargs):
        return self.view(np.ndarray).reshape(*args, **kwargs)

    def transpose(self, *axes):
        return self.view(np.ndarray).transpose(*axes)

    @property
    def T(self) -> np.ndarray:  # noqa: N802 - numpy's name
        return self.view(np.ndarray).T

    def ravel(self, *args, **kwargs):
        return self.view(np.ndarray).ravel(*args, **kwargs)

    def squeeze(self, *args, **kwargs):
        return self.view(np.ndarray).squeeze(*args, **kwargs)

    def flatten(self, *args, **kwargs):
        return self.view(np.ndarray).flatten(*args, **kwargs)

    def _repr_png_(self) -> bytes | None:
        import io

        from PIL import Image

        a = np.asarray(self).view(np.ndarray)
        if not self._rendered or a.dtype != np.uint8 or a.ndim != 3 or a.shape[2] not in (3, 4):
            return None  # not an image (a view made some other way): shown as an array
        buf = io.BytesIO()
        Image.fromarray(np.ascontiguousarray(a)).save(buf, "PNG")
        return buf.getvalue()


#: float image formats of :func:`save_image` (the AOVs, HDR renders)
FLOAT_FORMATS = {".exr": "OpenEXR", ".hdr": "Radiance RGBE", ".npy": "numpy"}


def save_image(image, path) -> Path:
    """Write an image, atomically (a temporary name, then a rename).

    - uint8 arrays (H, W), (H, W, 3) or (H, W, 4), row 0 at the top (what
      :func:`gloam.render` returns): ``.png``, ``.jpg``/``.jpeg``, ``.bmp``,
      ``.tif``/``.tiff``;
    - float arrays (an AOV such as depth, normals, visibility, or linear HDR
      colour), (H, W) or (H, W, 3|4): ``.exr`` (32-bit float, lossless; needs the
      ``OpenEXR`` package: ``pip install 'gloam[exr]'``), ``.hdr`` (Radiance RGBE,
      linear RGB, negative values clipped) or ``.npy`` (exact).

    Returns the path written. Raises :class:`gloam.OutputError` for an unknown
    format, a folder that does not exist, or an array the format cannot hold."""
    a = np.asarray(image)
    p = Path(path)
    suffix = p.suffix.lower()
    if a.ndim not in (2, 3) or (a.ndim == 3 and a.shape[2] not in (1, 3, 4)) or a.size == 0:
        raise OutputError(f"{p}: expected an (H, W), (H, W, 3) or (H, W, 4) array, got {a.shape}")
    if suffix in FLOAT_FORMATS:
        return _save_float(np.asarray(a, dtype=np.float32), p, suffix)
    if suffix in IMAGE_FORMATS:
        if a.dtype != np.uint8:
            raise OutputError(
                f"{p}: {suffix} holds 8-bit images; got {a.dtype} (convert with "
                "gloam.colors.linear_to_srgb8, or save floats as .exr, .hdr or .npy)"
            )
        return write_image(p, a[..., 0] if a.ndim == 3 and a.shape[2] == 1 else a)
    known = sorted([*IMAGE_FORMATS, *FLOAT_FORMATS])
    raise OutputError(
        f"{p}: unsupported image format {suffix or '(none)'!r} (expected {', '.join(known)})"
    )


def _save_float(a: np.ndarray, p: Path, suffix: str) -> Path:
    check_output_path(p, FLOAT_FORMATS)
    if suffix == ".npy":
        return write_npy(p, a)
    if suffix == ".hdr":
        if a.ndim != 3 or a.shape[2] < 3:
            a = np.repeat(a.reshape(a.shape[0], a.shape[1], 1), 3, axis=2)
        return write_hdr(p, a[..., :3])
    try:
        import OpenEXR
    except ImportError:
        raise OutputError(
            f"{p}: writing .exr needs the OpenEXR package: pip install 'gloam[exr]' "
            "(or save as .hdr or .npy)"
        ) from None
    if a.ndim == 2 or a.shape[2] == 1:
        channels = {"Y": np.ascontiguousarray(a.reshape(a.shape[0], a.shape[1]))}
    else:
        channels = {"RGBA" if a.shape[2] == 4 else "RGB": np.ascontiguousarray(a)}
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    _atomic_write(p, lambda tmp: OpenEXR.File(header, channels).write(tmp))
    return p


def write_hdr(path: Path, linear: np.ndarray) -> Path:
    """A flat (uncompressed) Radiance RGBE file, written atomically."""
    rgb = np.nan_to_num(np.asarray(linear, dtype=np.float64), nan=0.0).clip(0, None)
    m = rgb.max(axis=-1)
    mant, exp = np.frexp(m)
    scale = np.where(m > 1e-32, mant * 256.0 / np.maximum(m, 1e-38), 0.0)
    rgbe = np.zeros(rgb.shape[:2] + (4,), np.uint8)
    rgbe[..., :3] = np.clip(rgb * scale[..., None], 0, 255).astype(np.uint8)
    rgbe[..., 3] = np.where(m > 1e-32, exp + 128, 0).astype(np.uint8)
    h, w = rgb.shape[:2]
    header = f"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y {h} +X {w}\n".encode()

    def save(tmp: str) -> None:
        with open(tmp, "wb") as fh:
            fh.write(header + rgbe.tobytes())

    _atomic_write(Path(path), save)
    return Path(path)
