"""Normal mapping: tangents, normal-map encoding and the height-to-normal tool.

Plain numpy, no GL (the shading is ``shaders/normalmap/``). Conventions:

- Tangent space is (T, B, N): T along increasing u, B along increasing v
  (v up, OpenGL), N the vertex normal; ``B = w * cross(N, T)`` with the
  handedness ``w = +-1`` stored as the tangent's fourth component (glTF's
  TANGENT). Mirrored UVs have ``w = -1``.
- A normal map stores ``(n + 1) / 2`` per channel, linear (not sRGB). Green is
  +Y (up in the image: OpenGL, glTF, Blender) by default; ``"-y"`` reads maps
  made for DirectX, whose green points down.

:func:`generate_tangents` follows MikkTSpace's construction (per-triangle
tangents from the UV derivatives, summed per vertex weighted by the corner
angle, orthogonalized against the normal), splitting a vertex shared by
triangles of opposite handedness so mirrored UVs keep their sign.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...errors import GloamError

# --- tangents ----------------------------------------------------------------------


def _corner_angles(p: np.ndarray) -> np.ndarray:
    """(M, 3) angle of each triangle at each of its corners."""
    out = np.empty(p.shape[:2])
    for k in range(3):
        a = p[:, (k + 1) % 3] - p[:, k]
        b = p[:, (k + 2) % 3] - p[:, k]
        la = np.linalg.norm(a, axis=1)
        lb = np.linalg.norm(b, axis=1)
        c = np.einsum("ij,ij->i", a, b) / np.maximum(la * lb, 1e-30)
        out[:, k] = np.arccos(np.clip(c, -1.0, 1.0))
    return out


def generate_tangents(positions, normals, uvs, indices):
    """Per-vertex tangents (N', 4) for a mesh with UVs, and the vertex map.

    Returns ``(tangents, indices, source)``: ``source[i]`` is the original vertex
    that new vertex ``i`` copies (vertices shared by triangles of opposite UV
    handedness are duplicated), ``indices`` the triangles re-indexed to them.
    Each tangent is unit, orthogonal to its normal, along dP/du; w = +-1."""
    pos = np.asarray(positions, dtype=np.float64)
    nrm = np.asarray(normals, dtype=np.float64)
    uv = np.asarray(uvs, dtype=np.float64)
    idx = np.asarray(indices, dtype=np.int64).reshape(-1, 3)
    p, t = pos[idx], uv[idx]
    e1, e2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    d1, d2 = t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]
    det = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
    ok = np.abs(det) > 1e-20
    r = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    tri_t = (e1 * d2[:, 1:2] - e2 * d1[:, 1:2]) * r[:, None]  # dP/du
    tri_b = (e2 * d1[:, 0:1] - e1 * d2[:, 0:1]) * r[:, None]  # dP/dv
    # handedness per triangle: orientation of (T, B) against the face normal
    fn = np.cross(e1, e2)
    tri_w = np.where(np.einsum("ij,ij->i", np.cross(tri_t, tri_b), fn) < 0.0, -1.0, 1.0)
    # split vertices used with both handednesses: key = (vertex, w)
    keys = idx * 2 + (tri_w[:, None] < 0)
    uniq, new_idx = np.unique(keys.ravel(), return_inverse=True)
    source = uniq // 2
    new_idx = new_idx.reshape(-1, 3)
    weights = _corner_angles(p)
    n_new = len(uniq)
    acc_t = np.zeros((n_new, 3))
    acc_b = np.zeros((n_new, 3))
    for k in range(3):
        # unit per-triangle tangents weighted by the corner angle (MikkTSpace)
        tt = tri_t / np.maximum(np.linalg.norm(tri_t, axis=1, keepdims=True), 1e-30)
        bb = tri_b / np.maximum(np.linalg.norm(tri_b, axis=1, keepdims=True), 1e-30)
        np.add.at(acc_t, new_idx[:, k], tt * weights[:, k : k + 1])
        np.add.at(acc_b, new_idx[:, k], bb * weights[:, k : k + 1])
    n = nrm[source]
    tan = acc_t - n * np.einsum("ij,ij->i", acc_t, n)[:, None]
    length = np.linalg.norm(tan, axis=1, keepdims=True)
    # degenerate UVs: any unit vector orthogonal to the normal
    fallback = np.cross(n, np.where(np.abs(n[:, :1]) < 0.9, [[1.0, 0, 0]], [[0, 1.0, 0]]))
    tan = np.where(length > 1e-12, tan / np.maximum(length, 1e-30), fallback)
    tan /= np.maximum(np.linalg.norm(tan, axis=1, keepdims=True), 1e-30)
    w = np.where(np.einsum("ij,ij->i", np.cross(n, tan), acc_b) < 0.0, -1.0, 1.0)
    tangents = np.concatenate([tan, w[:, None]], axis=1).astype(np.float32)
    return tangents, new_idx.astype(np.uint32), source


def with_tangents(part):
    """The MeshPart with tangents (from the file, else generated; vertices split
    where mirrored UVs need it). Parts without UVs are returned unchanged."""
    if part.tangents is not None or part.uvs is None:
        return part
    from dataclasses import replace

    tangents, idx, src = generate_tangents(part.positions, part.normals, part.uvs, part.indices)
    return replace(
        part,
        positions=np.ascontiguousarray(part.positions[src]),
        normals=np.ascontiguousarray(part.normals[src]),
        uvs=np.ascontiguousarray(part.uvs[src]),
        indices=idx,
        tangents=tangents,
        colors=None if part.colors is None else np.ascontiguousarray(part.colors[src]),
    )


# --- encoding ------------------------------------------------------------------------


def encode_normals(n: np.ndarray, green: str = "+y") -> np.ndarray:
    """Unit normals (H, W, 3) -> an 8-bit RGB normal map ((n + 1) / 2)."""
    n = np.array(n, dtype=np.float64)
    if green == "-y":
        n[..., 1] = -n[..., 1]
    return np.round((n * 0.5 + 0.5).clip(0, 1) * 255).astype(np.uint8)


def decode_normals(rgb: np.ndarray, green: str = "+y") -> np.ndarray:
    """An 8-bit normal map -> unit normals (the shader's reading, for tests)."""
    n = np.asarray(rgb, dtype=np.float64)[..., :3] / 255.0 * 2.0 - 1.0
    if green == "-y":
        n[..., 1] = -n[..., 1]
    return n / np.maximum(np.linalg.norm(n, axis=-1, keepdims=True), 1e-30)


# --- height to normal ------------------------------------------------------------------


def read_height(path, where: str = "") -> np.ndarray:
    """A height map as float64 in [0, 1], row 0 at the top: 8- or 16-bit grey,
    float (mode F), or the luminance of RGB(A). GloamError otherwise (``where``
    starts the message: the scene file and key)."""
    try:
        return _read_height(Path(path))
    except GloamError as exc:
        if where:
            raise GloamError(f"{where}: {exc}") from None
        raise


def _read_height(p: Path) -> np.ndarray:
    from PIL import Image, UnidentifiedImageError

    try:
        with Image.open(p) as im:
            mode = im.mode
            if mode in ("I;16", "I;16B", "I;16L"):
                return np.asarray(im, dtype=np.float64) / 65535.0
            if mode == "I":
                a = np.asarray(im, dtype=np.float64)
                return a / (65535.0 if a.max() > 255 else 255.0)
            if mode == "F":
                return np.asarray(im, dtype=np.float64)
            if mode in ("1", "L", "P", "RGB", "RGBA", "LA", "PA", "CMYK", "YCbCr"):
                rgba = np.asarray(im.convert("RGBA"), dtype=np.float64) / 255.0
                lum = np.asarray(im.convert("L"), dtype=np.float64) / 255.0
                if np.ptp(lum) == 0 and np.ptp(rgba[..., 3]) > 0:
                    raise GloamError(
                        f"{p}: the height is in the alpha channel only (mode {mode}); "
                        "expected it in the grey or colour channels"
                    )
                return lum
            raise GloamError(f"{p}: unsupported image mode {mode!r} for a height map")
    except FileNotFoundError:
        raise GloamError(f"{p}: image file not found") from None
    except IsADirectoryError:
        raise GloamError(f"{p}: is a folder, not an image file") from None
    except (UnidentifiedImageError, OSError, ValueError) as exc:
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise GloamError(f"{p}: not a readable image ({reason})") from None


def height_to_normal(
    height: np.ndarray, strength: float = 1.0, wrap: bool = False, method: str = "sobel"
) -> np.ndarray:
    """Unit tangent-space normals (H, W, 3) of the surface ``z = strength * h``,
    with ``h`` the height image (row 0 at the top) and x, y in texels, y up:
    ``n = normalize(-strength dh/dx, -strength dh/dy, 1)``.

    ``method``: ``"central"`` differences or ``"sobel"`` (central differences
    smoothed across, /8). ``wrap``: the image tiles (derivatives wrap around the
    edges); otherwise edges repeat their last texel."""
    if method not in ("sobel", "central"):
        raise GloamError(f"method: expected 'sobel' or 'central', got {method!r}")
    h = np.asarray(height, dtype=np.float64)
    if h.ndim != 2 or min(h.shape) < 2:
        raise GloamError(f"height map must be a 2-D image of at least 2 x 2, got {h.shape}")
    pad = np.pad(h, 1, mode="wrap" if wrap else "edge")

    def at(dy: int, dx: int) -> np.ndarray:  # h at (row + dy, col + dx)
        return pad[1 + dy : pad.shape[0] - 1 + dy, 1 + dx : pad.shape[1] - 1 + dx]

    if method == "central":
        gx = (at(0, 1) - at(0, -1)) / 2.0
        grow = (at(1, 0) - at(-1, 0)) / 2.0
    else:
        gx = ((at(-1, 1) - at(-1, -1)) + 2 * (at(0, 1) - at(0, -1)) + (at(1, 1) - at(1, -1))) / 8.0
        grow = (
            (at(1, -1) - at(-1, -1)) + 2 * (at(1, 0) - at(-1, 0)) + (at(1, 1) - at(-1, 1))
        ) / 8.0
    gy = -grow  # rows grow downwards; y (v) points up
    n = np.stack([-strength * gx, -strength * gy, np.ones_like(gx)], axis=-1)
    return n / np.linalg.norm(n, axis=-1, keepdims=True)


# --- glTF tangents -----------------------------------------------------------------------
