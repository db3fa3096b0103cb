"""Screen-space visibility: per-pixel light visibility made outside the lit pass.

Two shadow techniques produce their visibility as an image of the camera's view
rather than as a buffer seen from the light:

- ``planar``: the projective shadow polygons (:mod:`gloam.shadows.planar`),
  rasterized on the GPU into one channel;
- ``raytraced``: Embree's per-pixel visibility (:mod:`gloam.shadows.raytraced`),
  traced on the CPU from the rasterized positions and uploaded into a channel.

Up to four such lights per frame share one RGBA8 texture the size of the
frame (visibility to 1/255); the lit pass reads channel m at its own pixel
(``screen_visibility.glsl``).
Planar channels are read by their receiver only, ray-traced ones by every
surface. The texture is one sample per pixel: with MSAA the shadow edges of
these two techniques are not anti-aliased.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np

from ..errors import GloamError
from .planar import homogeneous_light, planar_shadow_matrix, receiver_plane

log = logging.getLogger("gloam")

MAX_SCREEN_LIGHTS = 4
GL_CLIP_DISTANCE0 = 0x3000
GL_CLIP_DISTANCE1 = 0x3001


@dataclass
class ScreenChannel:
    """One light's channel: which light, its technique, and who reads it."""

    light_index: int
    channel: int
    technique: str
    receiver: str | None = None  # planar: the only object that reads the channel


@dataclass
class ScreenState:
    channels: list[ScreenChannel] = field(default_factory=list)

    def mask_for(self, obj) -> int:
        """u_screen_vis_mask for a draw of ``obj``: the channels it reads."""
        bits = 0
        for c in self.channels:
            if c.technique == "raytraced" or c.receiver == obj.name:
                bits |= 1 << c.channel
        return bits


def _on_lit_side(draw, plane) -> bool:
    """Whether any corner of the draw's world box is on the plane's front side."""
    from .maps import _corners, world_bounds

    return bool((_corners(*world_bounds(draw)) @ plane[:3] + plane[3] > 1e-9).any())


class ScreenVisibility:
    """The renderer's screen visibility texture(s) and the passes that fill them."""

    def __init__(self, renderer) -> None:
        self.r = renderer
        self._targets: dict[tuple[int, int], tuple[object, object]] = {}  # size -> (tex, fbo)
        self._warned: set[str] = set()
        self._bvh: tuple[str, object] | None = None  # (caster signature, SceneBVH)
        self.texture = None

    def release(self) -> None:
        for tex, fbo in self._targets.values():
            fbo.release()
            tex.release()
        self._targets.clear()
        self.texture = None

    def _target(self, w: int, h: int):
        t = self._targets.get((w, h))
        if t is None:
            tex = self.r.ctx.texture((w, h), 4)
            tex.filter = (self.r.ctx.NEAREST, self.r.ctx.NEAREST)
            t = self._targets[(w, h)] = (tex, self.r.ctx.framebuffer([tex]))
        return t

    def update(self, scene, draws, camera, w: int, h: int, view, proj, signature: str):
        """Fill the channels for this frame; the texture is left in ``self.texture``."""
        lights = [
            (i, light)
            for i, light in enumerate(scene.lights)
            if getattr(light, "shadow", None) is not None
            and light.shadow.technique in ("planar", "raytraced")
        ]
        state = ScreenState()
        if not lights:
            return state
        if len(lights) > MAX_SCREEN_LIGHTS:
            raise GloamError(
                f"{scene.source}: at most {MAX_SCREEN_LIGHTS} lights with technique 'planar' "
                f"or 'raytraced', got {len(lights)}"
            )
        tex, fbo = self._target(w, h)
        values = None
        for m, (i, light) in enumerate(lights):
            sh = light.shadow
            state.channels.append(
                ScreenChannel(i, m, sh.technique, sh.receiver if sh.technique == "planar" else None)
            )
            if sh.technique == "raytraced":
                if values is None:
                    values = np.ones((h, w, 4), np.float32)
                values[..., m] = self._raytraced(scene, i, camera, w, h, signature)
        if values is None:  # planar only: a clear, no upload
            fbo.use()
            fbo.clear(1.0, 1.0, 1.0, 1.0)
        else:  # the lit pass reads texelFetch(gl_FragCoord): GL rows are bottom-up
            tex.write(np.round(np.ascontiguousarray(values[::-1]) * 255).astype(np.uint8).tobytes())
        self.r.ctx.__enter__()
        for c in state.channels:
            if c.technique == "planar":
                self._planar(scene, draws, c, fbo, w, h, view, proj)
        self.texture = tex
        return state

    def _raytraced(self, scene, index, camera, w, h, signature) -> np.ndarray:
        from .raytraced import SceneBVH, visibility_from_renderer

        if self._bvh is None or self._bvh[0] != signature:
            self._bvh = (signature, SceneBVH(scene))
        sh = scene.lights[index].shadow
        vis = visibility_from_renderer(
            self.r,
            scene,
            index,
            sh.samples,
            sh.seed,
            w,
            h,
            camera,
            self._bvh[1],
            progress=getattr(self.r, "progress", None),
        )
        self.r.stats["raytraced_frames"] += 1
        return vis

    def _planar(self, scene, draws, c: ScreenChannel, fbo, w, h, view, proj) -> None:
        ctx = self.r.ctx
        light = scene.lights[c.light_index]
        receivers = [d for d in draws if d.obj.name == c.receiver]
        if not receivers:  # the receiver is hidden: nothing reads the channel
            return
        rec = receivers[0]
        plane = receiver_plane(rec.model)
        lv = homogeneous_light(light)
        if float(plane @ lv) <= 0.0 and rec.obj.material.double_sided:
            plane = -plane  # a double-sided receiver lit from its back: that side receives
        casters = [d for d in draws if d.obj.cast_shadows and d.obj.name != c.receiver]
        if float(plane @ lv) <= 0.0 or not any(_on_lit_side(d, plane) for d in casters):
            key = f"{c.light_index}:{c.receiver}:{plane.round(6)}:{lv.round(6)}"
            if key not in self._warned:
                self._warned.add(key)
                log.warning(
                    "%s: lights[%d] is behind the planar receiver %r (no caster between "
                    "them): it casts no planar shadow there",
                    scene.source,
                    c.light_index,
                    c.receiver,
                )
            return
        matrix = planar_shadow_matrix(plane, lv)
        prog = self.r.programs.get("planar_shadow.vert", "planar_shadow.frag")
        # the channel's mask first: moderngl applies a framebuffer's colour mask in use()
        fbo.color_mask = tuple(k == c.channel for k in range(4))
        fbo.use()
        ctx.viewport = (0, 0, w, h)
        ctx.enable_only(0)
        ctx.enable_direct(GL_CLIP_DISTANCE0)
        ctx.enable_direct(GL_CLIP_DISTANCE1)
        s = self.r.set_uniform
        s(prog, "u_view", view)
        s(prog, "u_proj", proj)
        s(prog, "u_planar_matrix", matrix)
        s(prog, "u_plane", tuple(map(float, plane)))
        s(prog, "u_shadow_value", float(1.0 - light.shadow.darkness))
        for d in casters:
            s(prog, "u_model", d.model)
            d.gpu.vao(ctx, prog).render()
        fbo.color_mask = (True, True, True, True)
        fbo.use()
        ctx.disable_direct(GL_CLIP_DISTANCE0)
        ctx.disable_direct(GL_CLIP_DISTANCE1)
        self.r.stats["planar_passes"] += 1
