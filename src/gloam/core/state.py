"""GL state as one value per pass: :class:`PassState` is applied whole at the
start of every pass, so no pass inherits another's culling, depth or offset
(a shadow pass culling front faces cannot leak into the camera's pass)."""

from __future__ import annotations

from dataclasses import dataclass

GL_FRAMEBUFFER_SRGB = 0x8DB9
GL_CLIP_DISTANCE0 = 0x3000


@dataclass(frozen=True)
class PassState:
    """Everything a pass sets. ``cull``: "none", "back" or "front" (per draw, a
    single-sided material culls back faces in passes that allow it, see
    :meth:`Frame.draw_batches`); ``srgb``: encode linear output to an sRGB target;
    ``clip_distances``: how many of gl_ClipDistance[] are enabled."""

    viewport: tuple[int, int, int, int]
    depth_test: bool = True
    depth_write: bool = True
    depth_func: str = "<"
    cull: str = "none"
    front_face: str = "ccw"
    blend: bool = False
    srgb: bool = False
    polygon_offset: tuple[float, float] = (0.0, 0.0)
    scissor: tuple[int, int, int, int] | None = None
    clip_distances: int = 0

    def apply(self, ctx) -> None:
        flags = 0
        if self.depth_test:
            flags |= ctx.DEPTH_TEST
        if self.cull != "none":
            flags |= ctx.CULL_FACE
        if self.blend:
            flags |= ctx.BLEND
        ctx.enable_only(flags)
        if self.cull != "none":
            ctx.cull_face = self.cull
        ctx.front_face = self.front_face
        ctx.depth_func = self.depth_func
        ctx.depth_mask = self.depth_write
        ctx.viewport = self.viewport
        ctx.scissor = self.scissor
        ctx.polygon_offset = self.polygon_offset
        if self.srgb:
            ctx.enable_direct(GL_FRAMEBUFFER_SRGB)
        else:
            ctx.disable_direct(GL_FRAMEBUFFER_SRGB)
        for k in range(2):
            if k < self.clip_distances:
                ctx.enable_direct(GL_CLIP_DISTANCE0 + k)
            else:
                ctx.disable_direct(GL_CLIP_DISTANCE0 + k)
