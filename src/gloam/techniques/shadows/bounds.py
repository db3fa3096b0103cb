"""The depth-bounds pyramid of a shadow buffer: per mip level L the (min, max) of
the light depths over each texel's 3 x 3 neighbourhood of blocks of 2^(L+1) x
2^(L+1) buffer texels (level 0 is at half the buffer's resolution: a quarter of
the memory, and the lookups' fetches stay in cache), made once per buffer
render (``shadows/bounds.frag``).

One texel fetch then bounds the depths within 2^(L+1) buffer texels of any
point inside the texel. The soft filters (pcss, and the moment filters with a
light size) read it before their blocker search (``bounds_decide`` in
shadows/shadow_map.glsl): where no texel could be in P's cone to the light the
pixel is lit, where every one within reach is nearer than P it is in the
umbra, and neither runs its taps. On llvmpipe that saves the taps only where
every pixel of a block is decided (it runs a loop while any pixel needs it).

moderngl attaches only a texture's base level to a framebuffer, so each level
is rendered into a scratch target and copied into the pyramid's mip level
through a GPU buffer (no CPU round trip)."""

from __future__ import annotations

import time
from dataclasses import dataclass

from ...core.frame import set_uniform
from ...core.state import PassState
from ...core.units import PASS_UNITS


@dataclass
class DepthBounds:
    texture: object  # RG32F at half the buffer's size, mip levels 0 .. top: (min, max)
    top: int
    ms: float = 0.0  # build time (with a finish), for the benchmark

    def release(self) -> None:
        self.texture.release()


def _levels(w: int, h: int) -> list[tuple[int, int]]:
    sizes = [(w, h)]
    while sizes[-1] != (1, 1):
        pw, ph = sizes[-1]
        sizes.append((max(1, pw // 2), max(1, ph // 2)))
    return sizes


def build(renderer, depth_texture) -> DepthBounds:
    """The pyramid of a rendered depth buffer (see the module docstring)."""
    ctx = renderer.ctx
    t0 = time.perf_counter()
    dw, dh = depth_texture.size
    sizes = _levels(max(1, dw // 2), max(1, dh // 2))
    depth_texture.compare_func = ""
    reduce_from_depth = renderer.programs.get(
        "core/fullscreen.vert", "shadows/bounds.frag",
        {"BOUNDS_REDUCE": True, "BOUNDS_FROM_DEPTH": True},
    )  # fmt: skip
    reduce = renderer.programs.get(
        "core/fullscreen.vert", "shadows/bounds.frag", {"BOUNDS_REDUCE": True}
    )
    dilate = renderer.programs.get("core/fullscreen.vert", "shadows/bounds.frag")
    units = renderer.units
    previous = ctx.fbo  # bound again before the scratch targets go
    made = []
    source = depth_texture  # the plain level below the one being made
    tex = ctx.texture(sizes[0], 2, dtype="f4")
    buf = ctx.buffer(reserve=sizes[0][0] * sizes[0][1] * 8)
    try:
        tex.build_mipmaps(0, len(sizes) - 1)  # allocates every level
        tex.filter = (ctx.NEAREST_MIPMAP_NEAREST, ctx.NEAREST)
        tex.repeat_x = tex.repeat_y = False
        for level, (lw, lh) in enumerate(sizes):
            state = PassState((0, 0, lw, lh), depth_test=False)
            plain = ctx.texture((lw, lh), 2, dtype="f4")
            dil = ctx.texture((lw, lh), 2, dtype="f4")
            made += [plain, dil]
            for target, prog, src in (
                (plain, reduce_from_depth if level == 0 else reduce, source),
                (dil, dilate, plain),
            ):
                fbo = ctx.framebuffer([target])
                made.append(fbo)
                fbo.use()
                state.apply(ctx)
                set_uniform(prog, "u_source", units.bind(src, PASS_UNITS[0]))
                renderer.fullscreen(prog)
            fbo.read_into(buf, components=2, dtype="f4")
            tex.write(buf, level=level)
            source = plain
        ctx.finish()
    except BaseException:
        tex.release()
        raise
    finally:
        previous.use()
        for x in made:
            x.release()
        buf.release()
    renderer.stats["bounds_builds"] += 1
    return DepthBounds(tex, len(sizes) - 1, (time.perf_counter() - t0) * 1000)
