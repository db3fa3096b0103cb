"""Reading and writing environment maps (plain numpy; no GL).

An :class:`EnvImage` is linear RGB float32: a cube (6, N, N, 3) in OpenGL face
order +x, -x, +y, -y, +z, -z, each face with row 0 at t = 0 (how OpenGL takes
cube faces, and how face files are stored: uploaded with no flip), or a 2-D
image (H, W, 3) with row 0 at the top (sphere or equirectangular).

Layouts read: six face files (px/nx/py/ny/pz/nz, posx/negx/..., +x/-x/...,
or right/left/top/bottom/front/back, in a folder or named one by one), a
horizontal cross (4 x 3 faces), a vertical cross (3 x 4), an equirectangular
image (2:1) and a sphere map (square). LDR images (PNG, JPEG, ...) are sRGB;
Radiance .hdr (RGBE, run-length encoded or flat) is linear.

Cross layout (faces as stored, i.e. OpenGL-oriented, so every shared edge
meets its neighbour)::

    horizontal (4 x 3)        vertical (3 x 4)
        .  +y  .   .              .  +y  .
       -x  +z  +x  -z            -x  +z  +x
        .  -y  .   .              .  -y  .
                                  .  -z* .      * rotated 180 degrees
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ...colors import linear_to_srgb, srgb_to_linear
from ...errors import GloamError
from ...images import MAX_IMAGE_SIDE, decode
from .mapping import FACES

LAYOUTS = ("auto", "faces", "hcross", "vcross", "equirect", "sphere")
FACE_NAMES = {
    "+x": ("px", "posx", "+x", "right", "positive_x"),
    "-x": ("nx", "negx", "-x", "left", "negative_x"),
    "+y": ("py", "posy", "+y", "top", "up", "positive_y"),
    "-y": ("ny", "negy", "-y", "bottom", "down", "negative_y"),
    "+z": ("pz", "posz", "+z", "front", "positive_z"),
    "-z": ("nz", "negz", "-z", "back", "negative_z"),
}
IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".hdr", ".bmp", ".tif", ".tiff")
# cross cells (column, row) per face
HCROSS = {"+y": (1, 0), "-x": (0, 1), "+z": (1, 1), "+x": (2, 1), "-z": (3, 1), "-y": (1, 2)}
VCROSS = {"+y": (1, 0), "-x": (0, 1), "+z": (1, 1), "+x": (2, 1), "-y": (1, 2), "-z": (1, 3)}


@dataclass
class EnvImage:
    kind: str  # "cube", "sphere" or "equirect"
    data: np.ndarray  # linear float32, see the module docstring
    hdr: bool = False
    source: str = ""

    @property
    def size(self) -> int:
        return int(self.data.shape[1])


# --- image files ---------------------------------------------------------------------


def read_hdr(path, max_side: int = MAX_IMAGE_SIDE) -> np.ndarray:
    """A Radiance .hdr (RGBE) file as linear float32 (H, W, 3), row 0 at the top.
    The header and the data length are checked before anything is allocated:
    sizes from 1 to ``max_side``, enough bytes for every scanline."""
    import re

    p = Path(path)
    try:
        raw = p.read_bytes()
    except FileNotFoundError:
        raise GloamError(f"{p}: image file not found") from None
    except OSError as exc:
        raise GloamError(f"{p}: cannot read ({exc.strerror or type(exc).__name__})") from None
    if not (raw.startswith(b"#?RADIANCE") or raw.startswith(b"#?RGBE")):
        raise GloamError(f"{p}: not a Radiance .hdr file")
    pos = 0
    while True:  # header lines until an empty one
        end = raw.find(b"\n", pos)
        if end < 0:
            raise GloamError(f"{p}: truncated .hdr header")
        line = raw[pos:end].strip()
        pos = end + 1
        if not line:
            break
        if line.startswith(b"FORMAT=") and b"32-bit_rle_rgbe" not in line:
            raise GloamError(f"{p}: unsupported .hdr format {line[:60].decode(errors='replace')}")
    end = raw.find(b"\n", pos)
    if end < 0:
        raise GloamError(f"{p}: truncated .hdr header (no resolution line)")
    res = raw[pos:end].strip()
    pos = end + 1
    m = re.fullmatch(rb"-Y\s+(\d{1,9})\s+\+X\s+(\d{1,9})", res)
    if m is None:
        shown = res[:60].decode(errors="replace")
        raise GloamError(
            f"{p}: unsupported .hdr resolution line {shown!r} (expected '-Y height +X width')"
        )
    h, w = int(m.group(1)), int(m.group(2))
    if not (1 <= h <= max_side and 1 <= w <= max_side):
        raise GloamError(
            f"{p}: the image is {w}x{h}; sizes from 1 to {max_side} pixels a side are read "
            "(GL_MAX_TEXTURE_SIZE)"
        )
    data = np.frombuffer(raw, np.uint8, offset=pos)
    rle_min = 4 + 8 * -(-w // 128)  # the shortest run-length scanline
    if data.size < h * min(4 * w, rle_min):
        raise GloamError(f"{p}: truncated .hdr data ({data.size} bytes for {w}x{h} pixels)")
    try:
        out = _decode_rgbe(data, h, w)
    except (IndexError, ValueError):
        raise GloamError(f"{p}: truncated or corrupt .hdr data") from None
    e = out[..., 3].astype(np.int32)
    scale = np.where(e > 0, np.ldexp(1.0, e - 136), 0.0)
    return (out[..., :3] * scale[..., None]).astype(np.float32)


def _decode_rgbe(data: np.ndarray, h: int, w: int) -> np.ndarray:
    """(H, W, 4) RGBE bytes from flat or new-style run-length scanlines; a run
    that is empty or overruns its scanline is corrupt data (ValueError)."""
    out = np.empty((h, w, 4), np.uint8)
    i = 0
    for y in range(h):
        if 8 <= w < 32768 and data[i] == 2 and data[i + 1] == 2 and data[i + 2] < 128:
            if (int(data[i + 2]) << 8 | int(data[i + 3])) != w:
                raise ValueError("scanline width")
            i += 4  # new RLE: each channel of the scanline in turn
            for c in range(4):
                x = 0
                row = out[y, :, c]
                while x < w:
                    n = int(data[i])
                    if n > 128:
                        n -= 128
                        if x + n > w:
                            raise ValueError("run overruns the scanline")
                        row[x : x + n] = data[i + 1]
                        i += 2
                    else:
                        if n == 0 or x + n > w or i + 1 + n > data.size:
                            raise ValueError("bad run")
                        row[x : x + n] = data[i + 1 : i + 1 + n]
                        i += 1 + n
                    x += n
        else:  # flat RGBE
            if i + 4 * w > data.size:
                raise ValueError("truncated")
            out[y] = data[i : i + 4 * w].reshape(w, 4)
            i += 4 * w
    return out


def read_linear(path) -> tuple[np.ndarray, bool]:
    """(linear float32 (H, W, 3), is_hdr) of an image file."""
    p = Path(path)
    if p.suffix.lower() == ".hdr":
        return read_hdr(p), True
    rgb = np.asarray(decode(p, "RGB"), dtype=np.float32) / np.float32(255.0)
    return srgb_to_linear(rgb).astype(np.float32), False


def to_srgb8(linear: np.ndarray) -> np.ndarray:
    """Linear float -> 8-bit sRGB (clipped to [0, 1]; NaN -> black)."""
    x = np.nan_to_num(np.asarray(linear, dtype=np.float64), nan=0.0).clip(0, 1)
    return np.round(linear_to_srgb(x) * 255).astype(np.uint8)


# --- layouts ---------------------------------------------------------------------------


def _face_files(folder: Path) -> dict[str, Path]:
    found: dict[str, Path] = {}
    files = {f.stem.lower(): f for f in folder.iterdir() if f.suffix.lower() in IMAGE_SUFFIXES}
    for face, names in FACE_NAMES.items():
        for n in names:
            if n in files:
                found[face] = files[n]
                break
    return found


def load_faces(paths: dict[str, Path], where: str) -> EnvImage:
    """Six face images (keys "+x" ... "-z") -> a cube EnvImage."""
    missing = [f for f in FACES if f not in paths]
    if missing:
        raise GloamError(f"{where}: cube map face {missing[0]} is missing")
    faces, hdr, size = [], False, None
    for f in FACES:
        if not Path(paths[f]).exists():
            raise GloamError(f"{where}: cube map face {f}: {paths[f]}: file not found")
        img, is_hdr = read_linear(paths[f])
        hdr |= is_hdr
        if img.shape[0] != img.shape[1]:
            raise GloamError(
                f"{where}: cube map face {f} ({paths[f]}) is {img.shape[1]}x{img.shape[0]}; "
                "faces must be square"
            )
        if size is not None and img.shape[0] != size:
            raise GloamError(
                f"{where}: cube map face {f} is {img.shape[0]} pixels wide, "
                f"face +x is {size}: every face must have the same size"
            )
        size = img.shape[0]
        faces.append(img)
    return EnvImage("cube", np.stack(faces), hdr, where)


def split_cross(img: np.ndarray, layout: str, where: str) -> np.ndarray:
    h, w = img.shape[:2]
    cols, rows = (4, 3) if layout == "hcross" else (3, 4)
    if w * rows != h * cols or w % cols:
        raise GloamError(
            f"{where}: a {'horizontal' if layout == 'hcross' else 'vertical'} cross must be "
            f"{cols}:{rows} with square faces; the image is {w}x{h}"
        )
    n = w // cols
    cells = HCROSS if layout == "hcross" else VCROSS
    faces = []
    for f in FACES:
        c, r = cells[f]
        face = img[r * n : (r + 1) * n, c * n : (c + 1) * n]
        if layout == "vcross" and f == "-z":
            face = face[::-1, ::-1]
        faces.append(face)
    return np.stack(faces)


def join_cross(faces: np.ndarray, layout: str = "hcross") -> np.ndarray:
    """Six faces -> a cross image (unused cells black)."""
    n = faces.shape[1]
    cols, rows = (4, 3) if layout == "hcross" else (3, 4)
    out = np.zeros((rows * n, cols * n) + faces.shape[3:], faces.dtype)
    cells = HCROSS if layout == "hcross" else VCROSS
    for k, f in enumerate(FACES):
        c, r = cells[f]
        face = faces[k][::-1, ::-1] if layout == "vcross" and f == "-z" else faces[k]
        out[r * n : (r + 1) * n, c * n : (c + 1) * n] = face
    return out


def detect_layout(shape: tuple[int, int]) -> str:
    h, w = shape
    if w == 2 * h:
        return "equirect"
    if 3 * w == 4 * h:
        return "hcross"
    if 4 * w == 3 * h:
        return "vcross"
    if w == h:
        return "sphere"
    return ""


def load_env(spec, layout: str = "auto", base_dir: Path | None = None, where: str = "") -> EnvImage:
    """An environment map from a path (an image, or a folder of six faces) or a dict
    of six face paths; ``layout`` as :data:`LAYOUTS` ("auto": from the folder or
    the image's aspect ratio)."""
    if layout not in LAYOUTS:
        raise GloamError(f"{where}: layout: expected one of {', '.join(LAYOUTS)}, got {layout!r}")
    base = base_dir or Path.cwd()
    if isinstance(spec, dict):
        paths = {}
        for key, value in spec.items():
            face = next((f for f, names in FACE_NAMES.items() if key.lower() in names), None)
            if face is None:
                raise GloamError(f"{where}: unknown cube face key {key!r} (use px, nx, py, ...)")
            paths[face] = base / value
        return load_faces(paths, where or "environment")
    p = base / spec
    loc = f"{where}: {p}" if where else str(p)  # the key (when there is one) and the file
    if p.is_dir():
        if layout not in ("auto", "faces"):
            raise GloamError(f"{loc} is a folder: layout must be 'faces' or 'auto'")
        return load_faces(_face_files(p), loc)
    if not p.exists():
        raise GloamError(f"{loc}: file not found")
    try:
        img, hdr = read_linear(p)
    except GloamError as exc:
        if where:
            raise GloamError(f"{where}: {exc}") from None
        raise
    kind = layout
    if kind in ("auto", "faces"):
        kind = detect_layout(img.shape[:2])
        if not kind:
            raise GloamError(
                f"{loc} is {img.shape[1]}x{img.shape[0]}: not a cross (4:3 or 3:4), "
                "an equirectangular (2:1) or a sphere map (1:1); give layout"
            )
    if kind in ("hcross", "vcross"):
        return EnvImage("cube", split_cross(img, kind, loc), hdr, str(p))
    if kind == "sphere" and img.shape[0] != img.shape[1]:
        raise GloamError(f"{loc} is {img.shape[1]}x{img.shape[0]}: a sphere map must be square")
    if kind == "equirect" and img.shape[1] != 2 * img.shape[0]:
        raise GloamError(
            f"{loc} is {img.shape[1]}x{img.shape[0]}: an equirectangular map must be 2:1"
        )
    return EnvImage(kind, img, hdr, str(p))
