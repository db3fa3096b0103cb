"""Normal mapping as a feature: for each draw whose material has a normal map
(its file, one derived from its height map, or the mesh file's own), the
texture, the mesh with tangents (from the file, else generated), the
``normal`` plug (``normalmap/normal_map.glsl``) and its vertex hook."""

from __future__ import annotations

import numpy as np

from ...core.feature import DrawContribution, Feature
from ...errors import SceneError
from ...shaderlib import Plug
from .reference import encode_normals, height_to_normal, read_height, with_tangents


def _rgba(img: np.ndarray) -> np.ndarray:
    return np.concatenate([img, np.full(img.shape[:2] + (1,), 255, np.uint8)], 2)


class NormalMapFeature(Feature):
    name = "normalmap"
    order = 40

    def active(self, scene) -> bool:
        return False  # per draw only: nothing frame-wide

    def _texture(self, scene, i, obj, part):
        """The draw's normal map as a linear texture, or None."""
        r, mat = self.renderer, obj.material
        if mat.normal_map is not None:
            path = scene.resolve(mat.normal_map)
            where = f"{scene.source}: objects[{i}].material.normal_map"
            return r.texture(("normal", str(path)), path=path, srgb=False, where=where)
        if mat.height_map is not None:
            path = scene.resolve(mat.height_map)
            key = ("height", str(path), float(mat.height_scale))
            tex = r.cached_texture(key)
            if tex is None:
                where = f"{scene.source}: objects[{i}].material.height_map"
                n = height_to_normal(read_height(path, where), mat.height_scale, wrap=True)
                tex = r.texture(key, image=_rgba(encode_normals(n)), srgb=False)
            return tex
        if part.normal_texture is not None and mat.normal_space == "tangent":
            return r.texture(
                ("part-normal", id(part)), image=_rgba(part.normal_texture), srgb=False
            )
        return None

    def draw_contribution(self, scene, index, obj, part) -> DrawContribution | None:
        mat = obj.material
        tex = self._texture(scene, index, obj, part)
        if tex is None:
            return None
        if part.uvs is None:
            key = "normal_map" if mat.normal_map is not None else "height_map"
            name = repr(obj.mesh) if isinstance(obj.mesh, str) else f"(a {type(obj.mesh).__name__})"
            raise SceneError(
                f"{scene.source}: objects[{index}].material.{key}: mesh {name} has no UVs"
            )
        defines: dict[str, object] = {"HAS_NORMAL_MAP": True}
        mesh = None
        if mat.normal_space == "object":
            defines["NORMAL_MAP_OBJECT"] = True
        else:
            mesh = ("tangents", with_tangents)
        plugs = (
            Plug("normal", "normalmap/normal_map.glsl"),
            Plug("vertex", "normalmap/normal_map_vertex.glsl", "normal_map_vertex", self.order),
        )
        return DrawContribution(defines, plugs, textures={"u_normal_map": tex}, mesh=mesh)
