"""Direction <-> texture-coordinate mappings of the three environment-map kinds.

Every function takes one vector / coordinate pair or arrays of them ((N, 3)
directions, (N,) coordinates) and returns the same shape. These are the
reference the GLSL samplers (``envmap.glsl``) are tested against.

Cube maps (docs/conventions.md): the face is the major axis of the direction.
``convention="opengl"`` is the OpenGL specification's table (s, t from the
face's sc, tc); ``convention="lecture"`` is the lecture's simplified mapping,
``s = 1/2 + 1/2 a``, ``t = 1/2 + 1/2 b`` with (a, b) the two other components
in x, y, z order after dividing by the major one's magnitude (its worked
example: R = (-4, 3, -1) -> face "-x", s = 0.875, t = 0.375). In a face image,
``t = 0`` is row 0 (OpenGL uploads cube faces top row first).

Sphere maps: OpenGL's GL_SPHERE_MAP, in eye space (viewer looking along -Z):
``m = 2 sqrt(rx^2 + ry^2 + (rz + 1)^2)``, ``s = rx / m + 1/2``, ``t = ry / m + 1/2``,
t up. The disc's centre shows +Z (behind the viewer), its rim -Z.

Equirectangular (lat-long, Debevec's layout): longitude ``atan2(x, -z)``, so the
image centre faces -Z and u = 0.75 faces +X; ``u = 1/2 + atan2(x, -z) / (2 pi)``,
``v = 1/2 - asin(y) / pi`` with v = 0 the top row (+Y).
"""

from __future__ import annotations

import numpy as np

FACES = ("+x", "-x", "+y", "-y", "+z", "-z")  # OpenGL's face order
CONVENTIONS = ("opengl", "lecture")

# OpenGL: face -> (axis, sign, (sc axis, sc sign), (tc axis, tc sign))
_GL = {
    "+x": (0, 1, (2, -1), (1, -1)),
    "-x": (0, -1, (2, 1), (1, -1)),
    "+y": (1, 1, (0, 1), (2, 1)),
    "-y": (1, -1, (0, 1), (2, -1)),
    "+z": (2, 1, (0, 1), (1, -1)),
    "-z": (2, -1, (0, -1), (1, -1)),
}


def _dirs(d) -> tuple[np.ndarray, bool]:
    a = np.asarray(d, dtype=np.float64)
    single = a.ndim == 1
    a = np.atleast_2d(a)
    if a.shape[-1] != 3:
        raise ValueError(f"directions must have 3 components, got shape {np.shape(d)}")
    return a, single


def _check_convention(convention: str) -> None:
    if convention not in CONVENTIONS:
        raise ValueError(f"convention must be 'opengl' or 'lecture', not {convention!r}")


def direction_to_cube(d, convention: str = "opengl"):
    """(face, s, t) of direction(s) ``d``: face names "+x" ... "-z"."""
    _check_convention(convention)
    a, single = _dirs(d)
    absd = np.abs(a)
    axis = np.argmax(absd, axis=1)  # ties: x before y before z, as OpenGL's >= tests
    idx = np.arange(len(a))
    ma = a[idx, axis]
    if np.any(ma == 0):
        raise ValueError("direction_to_cube: zero direction")
    names = np.array(FACES)[axis * 2 + (ma < 0)]
    s = np.empty(len(a))
    t = np.empty(len(a))
    for f in FACES:
        m = names == f
        if not m.any():
            continue
        ax, _sign, (sa, ss), (ta, ts) = _GL[f]
        mag = np.abs(a[m, ax])
        if convention == "opengl":
            s[m] = (ss * a[m, sa] / mag + 1) / 2
            t[m] = (ts * a[m, ta] / mag + 1) / 2
        else:
            others = [k for k in range(3) if k != ax]
            s[m] = 0.5 + 0.5 * a[m, others[0]] / mag
            t[m] = 0.5 + 0.5 * a[m, others[1]] / mag
    if single:
        return str(names[0]), float(s[0]), float(t[0])
    return names, s, t


def cube_to_direction(face, s, t, convention: str = "opengl"):
    """Unit direction(s) of cube coordinates: the inverse of :func:`direction_to_cube`."""
    _check_convention(convention)
    single = np.ndim(s) == 0
    faces = np.broadcast_to(np.asarray(face), np.shape(np.atleast_1d(s)))
    s = np.atleast_1d(np.asarray(s, dtype=np.float64))
    t = np.atleast_1d(np.asarray(t, dtype=np.float64))
    out = np.zeros((len(s), 3))
    for f in FACES:
        m = faces == f
        if not m.any():
            continue
        ax, sign, (sa, ss), (ta, ts) = _GL[f]
        out[m, ax] = sign
        if convention == "opengl":
            out[m, sa] = ss * (2 * s[m] - 1)
            out[m, ta] = ts * (2 * t[m] - 1)
        else:
            others = [k for k in range(3) if k != ax]
            out[m, others[0]] = 2 * s[m] - 1
            out[m, others[1]] = 2 * t[m] - 1
    unknown = ~np.isin(faces, FACES)
    if unknown.any():
        raise ValueError(f"unknown cube face {faces[unknown][0]!r} (expected one of {FACES})")
    out /= np.linalg.norm(out, axis=1, keepdims=True)
    return out[0] if single else out


def direction_to_sphere(r):
    """(s, t) in a GL_SPHERE_MAP image of eye-space reflection direction(s) ``r``."""
    a, single = _dirs(r)
    n = a / np.linalg.norm(a, axis=1, keepdims=True)
    m = 2.0 * np.sqrt(n[:, 0] ** 2 + n[:, 1] ** 2 + (n[:, 2] + 1.0) ** 2)
    m = np.where(m == 0, np.inf, m)  # r = -Z: the rim (any point of it)
    s, t = n[:, 0] / m + 0.5, n[:, 1] / m + 0.5
    return (float(s[0]), float(t[0])) if single else (s, t)


def sphere_to_direction(s, t):
    """Eye-space direction(s) a sphere map shows at (s, t); NaN outside the disc."""
    single = np.ndim(s) == 0
    x = 2 * np.atleast_1d(np.asarray(s, dtype=np.float64)) - 1
    y = 2 * np.atleast_1d(np.asarray(t, dtype=np.float64)) - 1
    r2 = x * x + y * y
    with np.errstate(invalid="ignore"):
        nz = np.where(r2 <= 1.0, np.sqrt(np.maximum(1 - r2, 0)), np.nan)
    out = np.stack([2 * nz * x, 2 * nz * y, 2 * nz * nz - 1], axis=1)
    return out[0] if single else out


def direction_to_equirect(d):
    """(u, v) of direction(s) in a lat-long image: v = 0 at the top (+Y)."""
    a, single = _dirs(d)
    n = a / np.linalg.norm(a, axis=1, keepdims=True)
    u = 0.5 + np.arctan2(n[:, 0], -n[:, 2]) / (2 * np.pi)
    v = 0.5 - np.arcsin(np.clip(n[:, 1], -1, 1)) / np.pi
    return (float(u[0]), float(v[0])) if single else (u, v)


def equirect_to_direction(u, v):
    """Unit direction(s) at (u, v) of a lat-long image (v = 0 at the top)."""
    single = np.ndim(u) == 0
    phi = (np.atleast_1d(np.asarray(u, dtype=np.float64)) - 0.5) * 2 * np.pi
    lat = (0.5 - np.atleast_1d(np.asarray(v, dtype=np.float64))) * np.pi
    out = np.stack([np.cos(lat) * np.sin(phi), np.sin(lat), -np.cos(lat) * np.cos(phi)], axis=1)
    return out[0] if single else out


def reflect(v, n):
    """The lecture's R = 2 (N.V) N - V (V from the surface to the eye, N unit)."""
    v = np.asarray(v, dtype=np.float64)
    n = np.asarray(n, dtype=np.float64)
    return 2 * np.sum(n * v, axis=-1, keepdims=True) * n - v


# --- pixel grids of each layout (what a conversion or capture writes) ---------------


def cube_face_directions(face: str, size: int) -> np.ndarray:
    """(size, size, 3) directions of a face image's texel centres (row 0 = t = 0)."""
    c = (np.arange(size) + 0.5) / size
    t, s = np.meshgrid(c, c, indexing="ij")
    return cube_to_direction(np.full(s.size, face), s.ravel(), t.ravel()).reshape(size, size, 3)


def equirect_directions(width: int, height: int) -> np.ndarray:
    u = (np.arange(width) + 0.5) / width
    v = (np.arange(height) + 0.5) / height
    uu, vv = np.meshgrid(u, v)
    return equirect_to_direction(uu.ravel(), vv.ravel()).reshape(height, width, 3)


def sphere_directions(size: int) -> np.ndarray:
    """(size, size, 3) for a sphere-map image, row 0 at the top (t = 1); NaN off the disc."""
    c = (np.arange(size) + 0.5) / size
    s, t = np.meshgrid(c, c[::-1])
    return sphere_to_direction(s.ravel(), t.ravel()).reshape(size, size, 3)
