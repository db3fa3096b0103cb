"""Screen-space filtering of stochastic shadow visibility (``shadow.denoise``).

PCF and PCSS estimate a light's visibility with a few taps per pixel, turned
and jittered per pixel (``shadows/shadow_map.glsl``): the estimate is unbiased
but grainy, and the 2x2 quad average of ``shadows/shadows.glsl`` only halves
the grain. For the image the camera sees (not inside environment captures),
up to :data:`MAX_FILTERED` such lights are instead:

1. computed in a pre-pass over the scene (the forward program compiled with
   ``SOFT_VIS_OUTPUT``, pass ``"soft_vis"``) into three float targets: the raw
   visibility per channel, the radius of each light's filter kernel in pixels
   (over :data:`RADIUS_RANGE`), and the surface (view depth, view-space normal);
2. filtered by a separable cross-bilateral biweight (``shadows/soft_filter.frag``,
   along x then y) whose width follows each pixel's kernel radius and whose
   weights drop across depth and normal discontinuities;
3. read by the forward pass (and the visibility AOV) at its own pixel.

The filter costs a scene pass with the shadow taps (which the forward pass
then skips) and two screen passes of 9 taps; it is one sample per pixel, so
with MSAA the shadow is not anti-aliased at silhouettes.
"""

from __future__ import annotations

from dataclasses import dataclass

from ...core.frame import set_uniform
from ...core.state import PassState
from ...core.units import PASS_UNITS

#: lights filtered per frame (one channel of an RGBA target each)
MAX_FILTERED = 4
#: blur sigma per pixel of kernel radius, and its cap in pixels (the shader's
#: reach is 4 pixels: twice the cap)
SIGMA_SCALE = 0.3
SIGMA_MAX = 2.0
FORWARD = "core/forward.frag"
#: the targets are 8-bit (llvmpipe filters them at two thirds of the cost of
#: half floats; the image is 8-bit too); kernel radii are stored over this range
RADIUS_RANGE = 8.0


@dataclass
class _Targets:
    pre: object  # fbo: vis, radius, geometry + depth
    vis: object
    radius: object
    geom: object
    tmp: object  # fbo of the x pass
    tmp_tex: object
    out: object  # fbo of the y pass
    out_tex: object
    resources: list

    def release(self) -> None:
        for r in self.resources:
            r.release()


class SoftFilter:
    """The renderer's soft-visibility targets and the passes that fill them."""

    def __init__(self, renderer) -> None:
        self.r = renderer
        self._targets: dict[tuple[int, int], _Targets] = {}

    def release(self) -> None:
        for t in self._targets.values():
            t.release()
        self._targets.clear()

    def _target(self, w: int, h: int) -> _Targets:
        t = self._targets.pop((w, h), None)
        if t is None:
            ctx = self.r.ctx
            made: list = []

            def tex(dtype: str):
                t = ctx.texture((w, h), 4, dtype=dtype)
                t.filter = (ctx.NEAREST, ctx.NEAREST)
                made.append(t)
                return t

            def build() -> _Targets:
                vis, radius, geom = tex("f1"), tex("f1"), tex("f4")
                depth = ctx.depth_renderbuffer((w, h))
                made.append(depth)
                pre = ctx.framebuffer([vis, radius, geom], depth)
                made.append(pre)
                tmp_tex, out_tex = tex("f1"), tex("f1")
                tmp, out = ctx.framebuffer([tmp_tex]), ctx.framebuffer([out_tex])
                made.extend((tmp, out))
                return _Targets(pre, vis, radius, geom, tmp, tmp_tex, out, out_tex, made)

            try:
                t = self.r._allocated(build, f"{w}x{h} soft-shadow buffers")
            except Exception:
                for obj in made:
                    obj.release()
                raise
        self._targets[(w, h)] = t  # most recent last
        while len(self._targets) > 2:
            self._targets.pop(next(iter(self._targets))).release()
        return t

    def update(self, frame, lights: list[int]):
        """Filter the visibility of ``lights`` (indices into ``lights.glsl``'s
        arrays, i.e. the scene's non-ambient lights) for this frame; returns the
        texture whose channel m is lights[m]'s filtered visibility."""
        w, h = frame.width, frame.height
        t = self._target(w, h)
        ctx = self.r.ctx
        chosen = tuple(lights[:MAX_FILTERED]) + (-1,) * (MAX_FILTERED - len(lights))
        t.pre.use()
        t.pre.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)

        def program_for(b):
            prog = frame.mesh_program("soft_vis", b, FORWARD, {"SOFT_VIS_OUTPUT": True,
                                                                 "SOFT_RADIUS_RANGE": RADIUS_RANGE,
                                                                 "SOFT_SIGMA_SCALE": SIGMA_SCALE,
                                                                 "SOFT_SIGMA_MAX": SIGMA_MAX})
            set_uniform(prog, "u_soft_light", chosen)
            return prog

        frame.draw_batches(None, PassState((0, 0, w, h)), per_object_culling=True,
                           program_for=program_for)  # fmt: skip
        prog = self.r.programs.get("core/fullscreen.vert", "shadows/soft_filter.frag")
        proj = frame.proj
        units = frame.units
        set_uniform(prog, "u_ray", (float(1.0 / proj[0, 0]), float(1.0 / proj[1, 1])))
        set_uniform(prog, "u_ortho", frame.camera.type == "orthographic")
        set_uniform(prog, "u_size", (float(w), float(h)))
        set_uniform(prog, "u_sigma", (SIGMA_SCALE * RADIUS_RANGE, SIGMA_MAX))
        set_uniform(prog, "u_radius", units.bind(t.radius, PASS_UNITS[0]))
        set_uniform(prog, "u_geom", units.bind(t.geom, PASS_UNITS[1]))
        state = PassState((0, 0, w, h), depth_test=False, depth_write=False)
        for src, dst, axis in ((t.vis, t.tmp, (1, 0)), (t.tmp_tex, t.out, (0, 1))):
            dst.use()
            state.apply(ctx)
            set_uniform(prog, "u_vis", units.bind(src, PASS_UNITS[2]))
            set_uniform(prog, "u_axis", axis)
            self.r.fullscreen(prog)
        self.r.stats["soft_filter_passes"] += 1
        return t.out_tex
