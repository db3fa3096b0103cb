"""Projective (planar) shadows: casters flattened onto the receiver's plane.

The lecture's method: for the plane y = 0 and a point light at (xl, yl, zl),
``M = T(xl, yl, zl) P T(-xl, -yl, -zl)`` with ``P`` the identity except
``P[3][1] = -1/yl`` and ``P[3][3] = 0``; each caster vertex V goes to ``M V``
(then divide by w). The general form, for a plane ``p = (a, b, c, d)`` (points
x with ``a x + b y + c z + d = 0``) and a homogeneous light ``L = (lx, ly, lz, lw)``
(``lw = 1`` a point, ``lw = 0`` a direction towards the light), is
``M = (p.L) I - L p^T`` (the lecture's matrix up to a scale, which the divide by
w removes).

How gloam draws them (``planar_shadow.vert`` / ``planar_shadow.frag``,
:class:`gloam.techniques.shadows.screen.ScreenVisibility`): the shadow polygons are
rasterized from the camera into one channel of a screen-sized visibility
texture, cleared to 1, written with ``1 - darkness``:

- each pixel is darkened once however many projected faces overlap: the value
  is written, not accumulated (the stencil's role in the classic version);
- only the receiver reads the texture, at its own pixel, so nothing hangs off
  the plane's edge and nothing else is darkened; the texture needs no depth
  test, so there is nothing to z-fight with the receiver;
- caster parts behind the plane (``p.V < 0``) or beyond a point light
  (``w = (p.L) - (p.V) lw < 0``, they would cast "anti-shadows") are cut by
  two clip distances, exactly where the projected triangle crosses them.

A light on the back side of the receiver (``p.L <= 0``, ``p`` with the
receiver's normal) casts nothing there; gloam logs a warning once.
"""

from __future__ import annotations

import numpy as np

from ...transforms import normal_matrix, unit


def ground_shadow_matrix(light_position) -> np.ndarray:
    """The lecture's projective shadow matrix onto y = 0 for a point light.

    ``M = T(l) P T(-l)``, ``P`` = identity with ``P[3][1] = -1/yl``, ``P[3][3] = 0``
    (4x4, column vectors: project ``V`` as ``M @ (x, y, z, 1)``, then divide by w)."""
    xl, yl, zl = (float(c) for c in light_position)
    if yl == 0.0:
        raise ValueError("ground_shadow_matrix: the light is in the plane y = 0 (yl = 0)")
    t = np.eye(4)
    t[:3, 3] = (xl, yl, zl)
    t_inv = np.eye(4)
    t_inv[:3, 3] = (-xl, -yl, -zl)
    p = np.eye(4)
    p[3, 1] = -1.0 / yl
    p[3, 3] = 0.0
    return t @ p @ t_inv


def planar_shadow_matrix(plane, light) -> np.ndarray:
    """``M = (p.L) I - L p^T``: projection from a homogeneous light onto a plane.

    ``plane``: (a, b, c, d), the points x with a x + b y + c z + d = 0;
    ``light``: (x, y, z, w), w = 1 for a point light at (x, y, z), w = 0 for a
    directional light, (x, y, z) pointing towards the light. 4x4, column vectors."""
    p = np.asarray(plane, dtype=np.float64).reshape(4)
    lv = np.asarray(light, dtype=np.float64).reshape(4)
    return float(p @ lv) * np.eye(4) - np.outer(lv, p)


def receiver_plane(model: np.ndarray) -> np.ndarray:
    """The world plane (a, b, c, d) of a ``plane`` primitive (y = 0, normal +Y in
    object space) under its world matrix, (a, b, c) the unit front normal."""
    n = normal_matrix(model) @ np.array([0.0, 1.0, 0.0])
    n = unit(n)
    origin = model[:3, 3]
    return np.array([*n, -float(n @ origin)])
