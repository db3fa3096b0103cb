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


#: OpenGL eye space (x right, y up, looking down -z) -> OpenCV camera space
#: (x right, y down, looking down +z)
GL_TO_CV = np.diag([1.0, -1.0, -1.0, 1.0])


def intrinsics(camera: Camera, width: int, height: int) -> dict[str, object]:
    """The camera in the terms vision tools use, for an image of width x height
    pixels (row 0 at the top, pixel centres at integer coordinates as in
    OpenCV: the image's centre is at ((W - 1) / 2, (H - 1) / 2)).

    ``K``: 3x3 intrinsics in pixels (square pixels; the fov is vertical), for a
    perspective camera: ``[u, v, 1] ~ K @ X_cv``. For an orthographic camera
    ``K`` is affine: ``[u, v] = K[:2, :2] @ X_cv[:2] + K[:2, 2]``.
    ``world_to_camera_opencv`` / ``world_to_camera_opengl``: 4x4 world -> camera
    matrices in each convention (OpenCV: x right, y down, z forward; OpenGL:
    x right, y up, z backward; the same rotation up to diag(1, -1, -1)).
    ``projection_opengl``: the 4x4 clip matrix the renderer uses."""
    view = view_matrix(camera)
    if camera.type == "orthographic":
        f = height / float(camera.ortho_height)
    else:
        f = (height / 2.0) / np.tan(np.radians(camera.fov) / 2.0)
    k = np.array([[f, 0.0, (width - 1) / 2.0], [0.0, f, (height - 1) / 2.0], [0.0, 0.0, 1.0]])
    return {
        "model": camera.type,
        "width": int(width),
        "height": int(height),
        "K": k.tolist(),
        "world_to_camera_opencv": (GL_TO_CV @ view).tolist(),
        "world_to_camera_opengl": view.tolist(),
        "projection_opengl": projection_matrix(camera, width / height).tolist(),
    }
