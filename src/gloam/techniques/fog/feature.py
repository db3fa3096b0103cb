"""Fog as a feature: the ``color`` hook of the camera pass (``fog/fog_color.glsl``)
and the ``sky`` hook (``fog/fog_sky.glsl``), the fog table texture, and the
volumetric passes.

Volumetric fog, per frame: (1) the distance along each camera ray to the
surface, at ``resolution`` x the image size (``core/distance.frag`` over the
prepared draws); (2) the march, ``steps`` jittered steps per ray through each
light's shadow buffer (``fog/volumetric.frag``, a screen pass), which keeps the
in-scattered light, the ray's length and the in-scattering at its end; (3) a
depth-aware 3 x 3 blur of the march; the camera pass upsamples it with depth
awareness, against the plane of each pixel's surface, at the pixel's own
distance (``fog/fog.glsl``, ``fog/volume_filter.glsl``)."""

from __future__ import annotations

import math

import numpy as np

from ...colors import srgb_to_linear
from ...constants import FogMode
from ...core.feature import Contribution, Feature
from ...core.frame import set_uniform
from ...core.state import PassState
from ...errors import warn
from ...shaderlib import Plug
from .reference import MODES, fog_table, sky_transmittance

#: modes whose sky is exactly the fog colour (f = 0 at infinite distance)
FLAT_SKY = ("linear", "exp", "exp2")
HOOK_ORDER = 90  # the last colour hook: fog is seen over everything else
#: the share of the sky below which fog "hides" a skybox (a warning names the key)
SKY_HIDDEN = 0.01


class FogFeature(Feature):
    name = "fog"
    order = 90

    def __init__(self, renderer) -> None:
        super().__init__(renderer)
        self._table: tuple[tuple, object, float] | None = None
        self._targets: dict[tuple[int, int, int], list] = {}
        self._sky_checked: tuple | None = None

    def release(self) -> None:
        if self._table is not None:
            self._table[1].release()
            self._table = None
        for res in self._targets.values():
            for x in res:
                x.release()
        self._targets.clear()

    def active(self, scene) -> bool:
        return scene.fog is not None

    # --- per frame -------------------------------------------------------------------

    def prepare(self, frame) -> None:
        if frame.purpose != "image":
            return
        fog = frame.scene.fog
        if fog.mode == "volumetric" and frame.depth > 0:
            self._capture_fog(frame)  # no march inside an environment capture
            return
        if frame.depth == 0:
            self._check_skybox(frame)
        defines: dict[str, object] = {"USE_FOG": True, "FOG_MODE": MODES[fog.mode]}
        if fog.distance == "planar":
            defines["FOG_PLANAR"] = True
        start, end, density = float(fog.start), float(fog.end), float(fog.density)
        color = tuple(map(float, srgb_to_linear(fog.color)))
        uniforms: dict[str, object] = {
            "u_fog_color": color,
            "u_fog_params": (start, end, density, 1.0),
            "u_fog_height": (float(fog.height_falloff), float(fog.base_height)),
        }
        textures: dict[str, object] = {}
        if fog.table:
            key = (fog.mode, start, end, density)
            if self._table is None or self._table[0] != key:
                if self._table is not None:
                    self._table[1].release()
                values, rng = fog_table(fog.mode, start, end, density)
                tex = self.renderer.ctx.texture((len(values), 1), 1, values.tobytes(), dtype="f4")
                tex.repeat_x = tex.repeat_y = False
                self._table = (key, tex, rng)
            textures["u_fog_table"] = (self._table[1], "fog_table")
            uniforms["u_fog_params"] = (start, end, density, self._table[2])
            defines["FOG_TABLE"] = True
        if fog.background and fog.mode in FLAT_SKY:
            frame.clear_color = color  # the sky is the fog colour: no sky pass needed
            frame.flat_sky = True
        if fog.mode == "volumetric":
            if frame.camera.type == "orthographic":
                defines["FOG_ORTHO"] = True  # fog/volume_filter.glsl's plane coordinate
            u, t = self._volumetric(frame)
            uniforms.update(u)
            textures.update(t)
        frame.data[self.name] = (defines, uniforms, textures)

    def contribute(self, frame, pass_name: str) -> Contribution | None:
        got = frame.data.get(self.name)
        if got is None:
            return None
        fog = frame.scene.fog
        if pass_name == "forward":
            return Contribution(
                got[0], (Plug("color", "fog/fog_color.glsl", "fog_color", HOOK_ORDER),)
            )
        if pass_name == "sky" and fog.background and fog.mode not in FLAT_SKY:
            return Contribution(got[0], (Plug("sky", "fog/fog_sky.glsl", "fog_sky", HOOK_ORDER),))
        return None

    def bind(self, frame, program, pass_name: str) -> None:
        got = frame.data.get(self.name)
        if got is None or pass_name not in ("forward", "sky"):
            return
        _d, uniforms, textures = got
        for name, value in uniforms.items():
            set_uniform(program, name, value)
        for name, (tex, unit_name) in textures.items():
            set_uniform(program, name, frame.units.bind(tex, unit_name))

    def _check_skybox(self, frame) -> None:
        """Warn (once per message) where fog hides an environment map drawn as the
        skybox: ``fog.background`` defaults to true, and linear, exp and exp2 fog
        turn the whole sky into the fog colour (height and volumetric fog where
        less than SKY_HIDDEN of it shows through anywhere)."""
        scene, fog, cam = frame.scene, frame.scene.fog, frame.camera
        env = scene.environment
        march = float(fog.max_distance or cam.far)
        key = (scene.source, env is not None and env.background, fog.background, fog.mode,
               float(fog.density), float(fog.height_falloff), float(fog.base_height),
               float(cam.position[1]), march)  # fmt: skip
        if key == self._sky_checked:
            return
        self._sky_checked = key
        if env is None or not env.background or not fog.background:
            return
        shown = sky_transmittance(fog.mode, key[4], key[7], key[5], key[6], march)
        if shown >= SKY_HIDDEN:
            return
        what = ("turns the skybox (environment.background = true) into the fog colour"
                if shown == 0.0 else f"lets at most {100 * shown:.2g} % of the skybox "
                "(environment.background = true) through")  # fmt: skip
        warn(f"{scene.source}: fog.mode = {fog.mode!r} {what}; set fog.background = false "
             "to draw the skybox unfogged")  # fmt: skip

    def _capture_fog(self, frame) -> None:
        """Volumetric fog in an environment capture, priced like a game engine's
        reflection probe: no distance pass, no march, no shadow lookups. The same
        medium's unshadowed single scattering in closed form per pixel
        (``fog_inscatter`` in fog/fog.glsl: the lights' glow and the sky's
        extinction stay; the shafts do not)."""
        fog = frame.scene.fog
        far = float(fog.max_distance or frame.camera.far)
        defines: dict[str, object] = {"USE_FOG": True, "FOG_MODE": MODES["exp"],
                                      "FOG_INSCATTER": True}  # fmt: skip
        uniforms = {
            "u_fog_color": (0.0, 0.0, 0.0),
            "u_fog_params": (0.0, far, float(fog.density), 1.0),
            "u_fog_height": (0.0, 0.0),
            "u_fog_medium": (float(fog.albedo), float(fog.anisotropy)),
            "u_fog_sky_distance": far,
        }
        frame.data[self.name] = (defines, uniforms, {})

    # --- volumetric ------------------------------------------------------------------

    def _volume_target(self, lw: int, lh: int, index: int = 0) -> list:
        """[fbo, RGBA32F textures]: index 0 the march, (the in-scattered light L,
        the march length D) and (|E|, path(D)); index 1 its blurred copy, (L, its
        gradient packed) (fog/volume_filter.glsl)."""
        t = self._targets.get((lw, lh, index))
        if t is None:
            ctx = self.renderer.ctx
            texs = [ctx.texture((lw, lh), 4, dtype="f4") for _ in range(2 - index)]
            for tex in texs:
                tex.repeat_x = tex.repeat_y = False
            t = self._targets[(lw, lh, index)] = [ctx.framebuffer(texs), *texs]
        return t

    def _volumetric(self, frame) -> tuple[dict, dict]:
        fog, r, ctx = frame.scene.fog, self.renderer, self.renderer.ctx
        w, h = frame.width, frame.height
        # at least 160 pixels across (a small image marched at a quarter would be blocky)
        res = max(float(fog.resolution), min(1.0, 160.0 / w))
        lw, lh = max(1, round(w * res)), max(1, round(h * res))
        far = float(fog.max_distance or frame.camera.far)
        # 1. distance to the surface along each ray (the sky: far)
        fbo, dist_tex = r.float_target(lw, lh, 1)
        fbo.use()
        fbo.clear(far, 0.0, 0.0, 0.0, depth=1.0)
        prog = frame.program("core/mesh.vert", "core/distance.frag", "distance")
        frame.draw_batches(prog, PassState((0, 0, lw, lh)), per_object_culling=True)
        # 2. the march, through the shadow buffers
        vfbo, vol, vol_end = self._volume_target(lw, lh)
        vfbo.use()
        march = PassState((0, 0, lw, lh), depth_test=False)
        march.apply(ctx)
        prog = frame.program(
            "core/fullscreen.vert", "fog/volumetric.frag", "volumetric", {"VIEW_RAY": True}
        )
        dist_tex.filter = (ctx.NEAREST, ctx.NEAREST)
        dist_tex.repeat_x = dist_tex.repeat_y = False
        set_uniform(prog, "u_vol_dist", frame.units.bind(dist_tex, "fog_dist"))
        set_uniform(
            prog,
            "u_vol_params",
            (float(fog.density), float(fog.albedo), float(fog.anisotropy), float(fog.steps)),
        )
        rng = np.random.default_rng(fog.seed)
        set_uniform(prog, "u_vol_seed", tuple(map(float, rng.uniform(0, 1024, 2))))
        frame.fullscreen(prog)
        # 3. a depth-aware 3 x 3 blur of the jittered march, into a second target
        bfbo, blurred = self._volume_target(lw, lh, 1)
        bfbo.use()
        march.apply(ctx)
        ortho = {"FOG_ORTHO": True} if frame.camera.type == "orthographic" else {}
        prog = r.programs.get("core/fullscreen.vert", "fog/volumetric_blur.frag", ortho)
        set_uniform(prog, "u_vol_raw", frame.units.bind(vol, "fog_volume"))
        set_uniform(prog, "u_vol_raw_end", frame.units.bind(vol_end, "fog_volume_end"))
        frame.fullscreen(prog)
        r.stats["volumetric_passes"] += 1
        sigma = float(fog.density)
        sky_t = math.exp(-sigma * far)
        sky_path = (1.0 - sky_t) / sigma if sigma * far > 1e-3 else far * (1.0 - 0.5 * sigma * far)
        uniforms = {"u_vol_scale": (lw / w, lh / h), "u_vol_max": far,
                    "u_vol_sky": (sky_t, sky_path)}  # fmt: skip
        textures = {"u_vol": (blurred, "fog_volume"), "u_vol_dist": (dist_tex, "fog_dist")}
        return uniforms, textures


assert FogMode.VOLUMETRIC == MODES["volumetric"]
