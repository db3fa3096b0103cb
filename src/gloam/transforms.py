"""4x4 matrices for column vectors (OpenGL convention), as float64 numpy arrays.

World: right-handed, +Y up. Eye space: camera at the origin looking down -Z.
Clip space: OpenGL NDC with z in [-1, 1]. Upload to GL with ``.T`` (GL is
column-major) -- the renderer does that in one place."""

from __future__ import annotations

import math

import numpy as np


def _normalize(v) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64)
    m = float(np.max(np.abs(v))) if v.size else 0.0
    if m == 0.0 or not math.isfinite(m):
        raise ValueError("cannot normalize a zero vector")
    v = v / m  # scaled first: [1e-300, 0, 0] and [1e308, 1e308, 0] normalize too
    return v / np.linalg.norm(v)


#: a unit vector, robust to tiny and huge components (raises ValueError on zero)
unit = _normalize


def translate(t) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = t
    return m


def scale(s) -> np.ndarray:
    s = np.broadcast_to(np.asarray(s, dtype=np.float64), (3,))
    return np.diag([s[0], s[1], s[2], 1.0])


def rotate_x(deg: float) -> np.ndarray:
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    m = np.eye(4)
    m[1:3, 1:3] = [[c, -s], [s, c]]
    return m


def rotate_y(deg: float) -> np.ndarray:
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    m = np.eye(4)
    m[0, 0], m[0, 2], m[2, 0], m[2, 2] = c, s, -s, c
    return m


def rotate_z(deg: float) -> np.ndarray:
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    m = np.eye(4)
    m[0:2, 0:2] = [[c, -s], [s, c]]
    return m


def rotate_euler(deg_xyz) -> np.ndarray:
    """Euler angles in degrees, applied about X first, then Y, then Z: Rz @ Ry @ Rx."""
    rx, ry, rz = deg_xyz
    return rotate_z(rz) @ rotate_y(ry) @ rotate_x(rx)


def trs(position, rotation, scale_) -> np.ndarray:
    """Model matrix: scale, then rotate (Euler XYZ degrees), then translate."""
    return translate(position) @ rotate_euler(rotation) @ scale(scale_)


def look_at(eye, target, up=(0.0, 1.0, 0.0)) -> np.ndarray:
    """World -> eye (view) matrix: camera at ``eye`` looking at ``target``."""
    eye = np.asarray(eye, dtype=np.float64)
    f = _normalize(np.asarray(target, dtype=np.float64) - eye)  # forward
    r = _normalize(np.cross(f, up))  # right
    u = np.cross(r, f)  # true up
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = r, u, -f
    m[:3, 3] = -m[:3, :3] @ eye
    return m


def perspective(fov_y_deg: float, aspect: float, near: float, far: float) -> np.ndarray:
    """OpenGL perspective projection (gluPerspective), vertical fov in degrees."""
    f = 1.0 / math.tan(math.radians(fov_y_deg) / 2.0)
    m = np.zeros((4, 4))
    m[0, 0] = f / aspect
    m[1, 1] = f
    m[2, 2] = (far + near) / (near - far)
    m[2, 3] = 2.0 * far * near / (near - far)
    m[3, 2] = -1.0
    return m


def off_axis_perspective(left, right, bottom, top, near, far) -> np.ndarray:
    """OpenGL perspective projection of an off-axis frustum (glFrustum), its sides
    given as tangents (x / -z, y / -z in the view) rather than at the near plane."""
    m = np.zeros((4, 4))
    m[0, 0] = 2.0 / (right - left)
    m[0, 2] = (right + left) / (right - left)
    m[1, 1] = 2.0 / (top - bottom)
    m[1, 2] = (top + bottom) / (top - bottom)
    m[2, 2] = (far + near) / (near - far)
    m[2, 3] = 2.0 * far * near / (near - far)
    m[3, 2] = -1.0
    return m


def orthographic(left, right, bottom, top, near, far) -> np.ndarray:
    """OpenGL orthographic projection (glOrtho)."""
    m = np.eye(4)
    m[0, 0] = 2.0 / (right - left)
    m[1, 1] = 2.0 / (top - bottom)
    m[2, 2] = -2.0 / (far - near)
    m[0, 3] = -(right + left) / (right - left)
    m[1, 3] = -(top + bottom) / (top - bottom)
    m[2, 3] = -(far + near) / (far - near)
    return m


def normal_matrix(model: np.ndarray) -> np.ndarray:
    """3x3 inverse-transpose of the model matrix's upper-left block."""
    return np.linalg.inv(model[:3, :3]).T


def trs_many(position, rotation, scale_) -> np.ndarray:
    """:func:`trs` for N objects at once: (N, 3) positions, Euler XYZ degrees and
    scales -> (N, 4, 4) model matrices (Rz Ry Rx, scale first)."""
    p = np.asarray(position, dtype=np.float64).reshape(-1, 3)
    r = np.radians(np.asarray(rotation, dtype=np.float64).reshape(-1, 3))
    s = np.asarray(scale_, dtype=np.float64).reshape(-1, 3)
    cx, cy, cz = np.cos(r).T
    sx, sy, sz = np.sin(r).T
    n = len(p)
    rot = np.empty((n, 3, 3))
    # Rz @ Ry @ Rx, written out
    rot[:, 0, 0] = cz * cy
    rot[:, 0, 1] = cz * sy * sx - sz * cx
    rot[:, 0, 2] = cz * sy * cx + sz * sx
    rot[:, 1, 0] = sz * cy
    rot[:, 1, 1] = sz * sy * sx + cz * cx
    rot[:, 1, 2] = sz * sy * cx - cz * sx
    rot[:, 2, 0] = -sy
    rot[:, 2, 1] = cy * sx
    rot[:, 2, 2] = cy * cx
    m = np.zeros((n, 4, 4))
    m[:, :3, :3] = rot * s[:, None, :]
    m[:, :3, 3] = p
    m[:, 3, 3] = 1.0
    return m
