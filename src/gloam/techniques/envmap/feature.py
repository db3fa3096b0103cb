"""Environment mapping as a feature: the scene's map (or a per-frame capture for
``env = "dynamic"`` materials) on reflective and refractive draws (the ``color``
hook ``envmap/env_material.glsl``) and as the skybox (the ``sky`` hook
``envmap/env_sky.glsl``)."""

from __future__ import annotations

import numpy as np

from ...constants import ENV_BLEND_SHIFT, EnvBlend, EnvFlag
from ...core.feature import Contribution, DrawContribution, Feature
from ...core.frame import set_uniform
from ...shaderlib import Plug
from .gpu import KINDS, EnvTextures

HOOK_ORDER = 30  # after lighting, before fog


class EnvMapFeature(Feature):
    name = "envmap"
    order = 10  # first: its captures render the scene before this frame's other passes

    def __init__(self, renderer) -> None:
        super().__init__(renderer)
        self.textures = EnvTextures(renderer)

    def release(self) -> None:
        self.textures.release()

    def active(self, scene) -> bool:
        # the scene's map, or reflective draws (the prepared table knows them)
        return scene.environment is not None or self.name in self.renderer.table.dynamic_features

    def draw_contribution(self, scene, index, obj, part) -> DrawContribution | None:
        m = obj.material
        if m.reflect <= 0 and m.refract <= 0:
            return None
        # per frame (a capture, the view's rotation), and a batch of its own
        return DrawContribution(key=("env", index), dynamic=True, passes=frozenset({"forward"}))

    def prepare(self, frame) -> None:
        if frame.purpose != "image":
            return
        scene = frame.scene
        genv = self.textures.scene_env(scene)
        state: dict[object, tuple] = {}
        view = frame.view
        for b in frame.table.batches:
            if self not in b.dynamic or not frame.exclude.isdisjoint(b.objects):
                continue
            i = b.objects[0]
            m = scene.objects[i].material
            if m.env == "dynamic" and frame.depth > 0:
                continue  # no captures inside captures: drawn matte
            model = frame.table.model_for(b)
            c_obj, r_obj = b.mesh.part.bounding_sphere
            centre = model[:3, :3] @ c_obj + model[:3, 3]
            radius = r_obj * float(np.linalg.norm(model[:3, :3], ord=2))  # largest scale
            if m.env == "dynamic":
                size = scene.environment.dynamic_size if scene.environment else 256
                obj = scene.objects[i]
                g = self.textures.dynamic((i, id(b.mesh)), frame, centre, size, exclude=i,
                                          update=m.env_update,
                                          identity=obj.revision)  # fmt: skip
                u = {
                    "u_env_rotation": np.eye(3),
                    "u_env_view": np.ascontiguousarray(view[:3, :3]),
                    "u_env_intensity": 1.0,
                    "u_env_max_lod": g.max_lod,
                }
            elif genv is not None:
                g, u = genv, self.textures.uniforms(scene, view, genv)
            else:
                continue  # no map to reflect (the scene forbids it: a stale table)
            flags = (EnvFlag.FRESNEL if m.fresnel else 0) | (
                int(EnvBlend[m.env_blend.upper()]) << ENV_BLEND_SHIFT
            )
            if m.refraction == "solid":
                flags |= EnvFlag.SOLID
            u.update(
                u_env_solid=(*map(float, centre), radius),
                u_env_material=(
                    float(m.reflect),
                    float(m.refract),
                    float(m.ior),
                    float(m.roughness),
                ),  # fmt: skip
                u_env_flags=int(flags),
            )
            state[b.key] = (g, u)
        frame.data[self.name] = (genv, state)

    def draw_frame(self, frame, batch) -> Contribution | None:
        got = frame.data.get(self.name)
        entry = got[1].get(batch.key) if got is not None else None
        if entry is None:
            return None
        plug = Plug("color", "envmap/env_material.glsl", "env_color", HOOK_ORDER)
        return Contribution({"ENV_KIND": KINDS[entry[0].kind]}, (plug,))

    def bind_draw(self, frame, program, batch) -> None:
        got = frame.data.get(self.name)
        entry = got[1].get(batch.key) if got is not None else None
        if entry is None:
            return
        genv, uniforms = entry
        set_uniform(program, genv.sampler_name, frame.units.bind(genv.texture, "env"))
        for name, value in uniforms.items():
            set_uniform(program, name, value)

    # --- the skybox ------------------------------------------------------------------

    def _sky(self, frame):
        env = frame.scene.environment
        got = frame.data.get(self.name)
        if env is None or not env.background or got is None or got[0] is None:
            return None
        return got[0]

    def contribute(self, frame, pass_name: str) -> Contribution | None:
        if pass_name != "sky":
            return None
        genv = self._sky(frame)
        if genv is None:
            return None
        plug = Plug("sky", "envmap/env_sky.glsl", "env_sky", HOOK_ORDER)
        return Contribution({"ENV_KIND": KINDS[genv.kind]}, (plug,))

    def bind(self, frame, program, pass_name: str) -> None:
        if pass_name != "sky":
            return
        genv = self._sky(frame)
        if genv is None:
            return
        set_uniform(program, genv.sampler_name, frame.units.bind(genv.texture, "env"))
        for name, value in self.textures.uniforms(frame.scene, frame.view, genv).items():
            set_uniform(program, name, value)
