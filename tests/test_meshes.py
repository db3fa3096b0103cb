"""Mesh data: primitive definitions and normals (GL-free)."""

from __future__ import annotations

import numpy as np
import pytest

from gloam import meshes


def face_normals(part):
    p = part.positions[part.indices].astype(float)
    n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    return n / np.linalg.norm(n, axis=1, keepdims=True)


def test_plane_is_y0_centred_with_up_normal():
    p = meshes.plane(4.0)
    assert np.allclose(p.positions[:, 1], 0)
    assert np.allclose(p.positions.min(0), [-2, 0, -2]) and np.allclose(
        p.positions.max(0), [2, 0, 2]
    )
    assert np.allclose(face_normals(p), [0, 1, 0])
    assert np.allclose(p.normals, [0, 1, 0])


@pytest.mark.parametrize("name", ["cube", "sphere", "cylinder", "torus"])
def test_primitives_wind_outward(name):
    part = meshes.primitive(name)
    fn = face_normals(part)
    centroids = part.positions[part.indices].mean(axis=1)
    if name == "torus":  # outward from the tube's centre ring
        ring = centroids * [1, 0, 1]
        ring = ring / np.linalg.norm(ring, axis=1, keepdims=True)
        outward = centroids - ring * 1.0
    else:
        outward = centroids
    assert ((fn * outward).sum(1) > 0).all()
    assert np.allclose(np.linalg.norm(part.normals, axis=1), 1, atol=1e-5)


def test_sphere_radius_and_counts():
    s = meshes.sphere(2.0, 16, 8)
    assert np.allclose(np.linalg.norm(s.positions, axis=1), 2.0, atol=1e-5)
    assert s.triangle_count == 16 * 8 * 2 - 2 * 16  # pole rows have one triangle per cell


def test_cylinder_and_torus_dimensions():
    c = meshes.cylinder(0.5, 2.0)
    assert np.allclose(c.positions.min(0), [-0.5, -1, -0.5], atol=1e-6)
    t = meshes.torus(1.0, 0.25)
    assert np.isclose(np.abs(t.positions[:, 1]).max(), 0.25)
    assert np.isclose(np.linalg.norm(t.positions[:, [0, 2]], axis=1).max(), 1.25)


def test_smooth_normals_ignore_uv_seams():
    # two triangles sharing an edge, with the shared vertices duplicated (a UV seam)
    pos = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 0, 0], [0, 1, 0], [1, 1, 1]], float)
    idx = np.array([[0, 1, 2], [3, 5, 4]])
    n = meshes.smooth_normals(pos, idx)
    assert np.allclose(n[1], n[3]) and np.allclose(n[2], n[4])
    flat = meshes.flatten(meshes.MeshPart(pos.astype("f4"), n, idx.astype("u4")))
    assert np.allclose(flat.normals[:3], [0, 0, 1])
