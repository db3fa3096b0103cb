"""Real third-party files from examples/assets (see its SOURCES.md) load and render."""

from __future__ import annotations

import numpy as np

from .conftest import scene

CAM = {"position": [1.6, 1.2, 2.2], "target": [0, 0, 0], "fov": 45}


def render_mesh(renderer, path, **obj):
    s = scene(
        render={"width": 96, "height": 96, "samples": 1, "background": [0, 0, 0]},
        camera=CAM,
        lights=[
            {"type": "ambient", "intensity": 0.3},
            {"type": "directional", "direction": [-1, -1, -1]},
        ],
        objects=[{"mesh": str(path), **obj}],
    )
    return renderer.render(s)


def test_obj_with_texture_bound_in_the_scene(renderer, assets):
    d = assets / "meshes" / "spot"
    img = render_mesh(
        renderer, d / "spot_triangulated.obj", material={"texture": str(d / "spot_texture.png")}
    )
    covered = img.max(-1) > 10
    assert covered.mean() > 0.15
    # the cow's texture is not uniform: many distinct colours on the surface
    assert len(np.unique(img[covered].reshape(-1, 3) // 16, axis=0)) > 20


def test_gltf_binary_with_embedded_texture(renderer, assets):
    img = render_mesh(renderer, assets / "meshes" / "BoxTextured" / "BoxTextured.glb")
    covered = img.max(-1) > 10
    assert covered.mean() > 0.2
    assert len(np.unique(img[covered].reshape(-1, 3) // 16, axis=0)) > 5


def test_gltf_without_texture_and_obj_without_normals(renderer, assets):
    img = render_mesh(renderer, assets / "meshes" / "suzanne" / "suzanne.glb")
    assert (img.max(-1) > 10).mean() > 0.1
    # spot's OBJ has no vn lines: gloam computes the normals (no texture bound here)
    cow = render_mesh(renderer, assets / "meshes" / "spot" / "spot_triangulated.obj")
    assert (cow.max(-1) > 10).mean() > 0.05


def test_flat_and_smooth_normals_differ(renderer, assets):
    path = assets / "meshes" / "spot" / "spot_triangulated.obj"
    smooth = render_mesh(renderer, path).astype(int)
    flat = render_mesh(renderer, path, smooth=False).astype(int)
    assert np.abs(smooth - flat).max() > 20
