"""Screen-space visibility: per-pixel light visibility made outside the lit pass.

Two shadow techniques produce their visibility as an image of the camera's view
rather than as a buffer seen from the light:

- ``planar``: the projective shadow polygons (:mod:`gloam.techniques.shadows.planar`),
  rasterized on the GPU into one channel;
- ``raytraced``: Embree's per-pixel visibility (:mod:`gloam.techniques.shadows.raytraced`),
  traced on the CPU from the rasterized positions and uploaded into a channel.

Up to four such lights per frame share one RGBA8 texture the size of the
frame (visibility to 1/255); the lit pass reads channel m at its own pixel
(``shadows/screen_visibility.glsl``).
Planar channels are read by their receiver only (``u_screen_receiver[m]``, the
receiver's object index), ray-traced ones by every surface (-1). The texture
is one sample per pixel: with MSAA the shadow edges of these two techniques are
not anti-aliased.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np

from ...constants import MAX_SCREEN_LIGHTS
from ...core.frame import set_uniform
from ...core.state import PassState
from ...errors import GloamError
from ...lights import homogeneous_light
from .planar import planar_shadow_matrix, receiver_plane

log = logging.getLogger("gloam")


@dataclass
class ScreenChannel:
    """One light's channel: which light, its technique, and who reads it."""

    light_index: int
    channel: int
    technique: str
    receiver: str | None = None  # planar: the only object that reads the channel
    receiver_index: int = -1  # its index in scene.objects (-1: every object reads)


@dataclass
class ScreenState:
    channels: list[ScreenChannel] = field(default_factory=list)

    def receivers(self) -> tuple[int, int, int, int]:
        """u_screen_receiver: per channel the object that reads it, -1 for all."""
        r = [-1, -1, -1, -1]
        for c in self.channels:
            r[c.channel] = c.receiver_index
        return tuple(r)


def _on_lit_side(d, plane) -> bool:
    """Whether any corner of a drawn part's world box is on the plane's front side."""
    from .maps import _corners

    return bool((_corners(*d.bounds) @ plane[:3] + plane[3] > 1e-9).any())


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

    def update(self, frame):
        """Fill the channels for this frame; the texture is left in ``self.texture``."""
        scene, w, h = frame.scene, frame.width, frame.height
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
        index = {o.name: k for k, o in enumerate(scene.objects) if o.name is not None}
        values = None
        for m, (i, light) in enumerate(lights):
            sh = light.shadow
            planar = sh.technique == "planar"
            state.channels.append(
                ScreenChannel(
                    i,
                    m,
                    sh.technique,
                    sh.receiver if planar else None,
                    index.get(sh.receiver, -2) if planar else -1,
                )  # fmt: skip
            )
            if sh.technique == "raytraced":
                if values is None:
                    values = np.ones((h, w, 4), np.float32)
                values[..., m] = self._raytraced(frame, i)
        if values is None:  # planar only: a clear, no upload
            fbo.use()
            fbo.clear(1.0, 1.0, 1.0, 1.0)
        else:  # the lit pass reads texelFetch(gl_FragCoord): GL rows are bottom-up
            tex.write(np.round(np.ascontiguousarray(values[::-1]) * 255).astype(np.uint8).tobytes())
        self.r.ctx.__enter__()
        parts = None
        for c in state.channels:
            if c.technique == "planar":
                if parts is None:
                    from .maps import drawn

                    parts = drawn(frame)
                self._planar(frame, parts, c, fbo)
        self.texture = tex
        return state

    def _raytraced(self, frame, index) -> np.ndarray:
        from .raytraced import SceneBVH, visibility_from_renderer

        scene = frame.scene
        signature = (id(frame.table), frame.table.caster_revision, scene.source)
        if self._bvh is None or self._bvh[0] != signature:
            self._bvh = (signature, SceneBVH(scene))
        sh = scene.lights[index].shadow
        vis = visibility_from_renderer(
            self.r,
            scene,
            index,
            sh.samples,
            sh.seed,
            frame.width,
            frame.height,
            frame.camera,
            self._bvh[1],
            progress=getattr(self.r, "progress", None),
        )
        self.r.stats["raytraced_frames"] += 1
        return vis

    def _planar(self, frame, parts, c: ScreenChannel, fbo) -> None:
        scene = frame.scene
        light = scene.lights[c.light_index]
        receivers = [d for d in parts if d.obj.name == c.receiver]
        if not receivers:  # the receiver is hidden: nothing reads the channel
            return
        rec = receivers[0]
        plane = receiver_plane(rec.model)
        lv = homogeneous_light(light)
        if float(plane @ lv) <= 0.0 and rec.obj.material.double_sided:
            plane = -plane  # a double-sided receiver lit from its back: that side receives
        casters = [d for d in parts if d.obj.cast_shadows and d.obj.name != c.receiver]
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
        prog = self.r.programs.get("shadows/planar_shadow.vert", "shadows/planar_shadow.frag")
        # the channel's mask first: moderngl applies a framebuffer's colour mask in use()
        fbo.color_mask = tuple(k == c.channel for k in range(4))
        fbo.use()
        s = set_uniform
        s(prog, "u_view", frame.view)
        s(prog, "u_proj", frame.proj)
        s(prog, "u_planar_matrix", matrix)
        s(prog, "u_plane", tuple(map(float, plane)))
        s(prog, "u_shadow_value", float(1.0 - light.shadow.darkness))
        s(prog, "u_receiver", c.receiver_index)
        state = PassState((0, 0, frame.width, frame.height), depth_test=False, clip_distances=2)
        frame.draw_batches(prog, state, casters_only=True)
        fbo.color_mask = (True, True, True, True)
        fbo.use()
        PassState((0, 0, frame.width, frame.height)).apply(self.r.ctx)
        self.r.stats["planar_passes"] += 1
