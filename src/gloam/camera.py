"""View and projection matrices of a scene camera (plain numpy, no GL)."""

from __future__ import annotations

import numpy as np

from .scene import Camera
from .transforms import look_at, orthographic, perspective, unit


def view_matrix(camera: Camera) -> np.ndarray:
    return look_at(camera.position, camera.target, camera.up)


def projection_matrix(camera: Camera, aspect: float) -> np.ndarray:
    if camera.type == "orthographic":
        h = camera.ortho_height / 2.0
        return orthographic(-h * aspect, h * aspect, -h, h, camera.near, camera.far)
    return perspective(camera.fov, aspect, camera.near, camera.far)


def forward(camera: Camera) -> np.ndarray:
    d = np.asarray(camera.target, float) - np.asarray(camera.position, float)
    return unit(d)
