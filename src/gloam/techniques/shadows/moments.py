"""Filterable shadow maps (``filter = "vsm" | "evsm" | "msm"``): the moment map of
a shadow buffer, made once per buffer render.

From the depth buffer (:mod:`.maps`): the moments of the moment depth (below)
per texel (``shadows/moments.frag``; at most :data:`MAX_MOMENT_SIZE` texels per
tile, :data:`MAX_POINT_MOMENT_SIZE` for a point light's six, a power of two so
that the mip levels of the tiles never mix), a separable Gaussian blur of
``shadow.blur`` texels kept inside each tile (``shadows/moments_blur.frag``),
then mipmaps. A frame only reads it (``shadows/moments.glsl``): a camera-only
animation pays nothing for it.
A point light's six tiles are then copied into the faces of a cube map (on the
GPU, through a pixel buffer) whose mipmaps are read with seamless filtering: a
region read near a face's edge takes in the neighbouring face, as the light's
directions do. Read in the atlas, each tile's coarse levels saw only their own
face there, and penumbrae changed width along the faces' edges, in blocks.
RGBA32F: EVSM's exponents and MSM's fourth moment need the precision.

The depth the moments hold (:func:`depth_map`): z = a - b / (x - x0) of the
linear depth x (a point light's: its distance), 0 at the nearest caster and 1
at the far plane, which lies beyond every receiver. For a perspective view x0
= 0: z is the buffer's own depth, affine in 1 / x and so in the buffer's uv
over any plane, and the receiver-plane reads (``shadows/moments.glsl``) compare
each read against the exact mean depth a flat receiver has under it. An
orthographic view's depth is affine in uv already: x0 lies one caster depth
range in front of the nearest caster, which keeps half of [0, 1] or more for
the casters and compresses the receivers beyond them smoothly. The depth was
the casters' range mapped linearly to [0, 1] and clamped beyond it: a floor
that crossed the farthest caster's depth had its texels' moments clamped on one
side of that line, and every read whose footprint straddled it saw the floor
nearer than the plane it compared against (a concave map: the mean of the
clamped depths is in front of the clamp of their mean). On
``examples/shadows.toml`` the floor under the far end of the pole's shadow,
beyond that depth, read too dark in straight bands along the line (evsm up to
0.16), and the blocker search (shadows/moments.glsl) stepped across it: at 1280x720,
vsm / evsm / msm, 101 / 967 / 954 of its 28 536 pixels there 0.1 or more off
the ray-traced visibility, 0 each now (``tests/test_moment_far_floor.py``; at
640x360 on the floor beyond z = 2.5, 0.1 or more too dark against 128 rays:
78 / 670 / 31, now 6 / 4 / 4; both with the blocker search's blend). The
soft-shadow family (1024 rays) is about unchanged by the map alone: worst
pen_mae and grain within 0.0002, worst bleed 0.001 -> 0.002.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ...constants import ShadowFilter
from ...core.frame import set_uniform
from ...core.state import PassState
from ...core.units import PASS_UNITS

#: moment texels per tile side at most: 2048 (64 MB RGBA32F), 1024 for a point
#: light's six tiles (96 MB)
MAX_MOMENT_SIZE = 2048
MAX_POINT_MOMENT_SIZE = 1024
#: light-bleeding reduction when the scene gives none, for a light without a size
#: (a fixed blur: no depth bounds). vsm: the smallest amount that kept the
#: soft-shadow family's umbrae dark before the bounds (worst bleed 0.105 at 0,
#: 0.053 at 0.05, 0.002 at 0.1); Lauritzen's usual 0.3 cut its penumbrae to half
#: their area. evsm, msm: 0.05
DEFAULT_BLEEDING = {"vsm": 0.1, "evsm": 0.05, "msm": 0.05}
#: ... and with a light size: there the depth bounds decide the umbrae whose whole
#: region is nearer than P (the overlapping shadows where a moment filter bleeds),
#: and a cut only darkens the inner penumbra. The least that keeps the
#: soft-shadow family's worst bleed within 0.02 with a margin: worst pen_mae /
#: bleed at 0.02, 0.03 and 0.05: msm 0.044 / 0.018, 0.044 / 0.015, 0.044 / 0.010
#: (grain 0.023, 0.023, 0.028); vsm 0.044 / 0.019, 0.044 / 0.017; evsm 0.050 /
#: 0.023, 0.047 / 0.019, 0.044 / 0.015. The random family
#: (benchmarks/soft_random.py) does not tell them apart.
SOFT_BLEEDING = {"vsm": 0.03, "evsm": 0.05, "msm": 0.03}


def depth_map(frustum) -> tuple[float, float, float]:
    """(a, b, x0): the moment depth z = a - b / (x - x0) of linear depth x (module
    docstring), 0 at the nearest caster, 1 at the far plane."""
    c0, c1 = (float(v) for v in frustum.caster_range)
    if frustum.perspective:
        n, x0 = float(frustum.near), 0.0
    else:
        n, x0 = c0, c0 - max(c1 - c0, 1e-6)
    inv_n, inv_f = 1.0 / (n - x0), 1.0 / (float(frustum.far) - x0)
    b = 1.0 / (inv_n - inv_f)
    return (inv_n * b, b, x0)


@dataclass
class MomentMap:
    texture: object  # a one-view light's moments (None for a point light's: `cube`)
    tile: int  # moment texels per tile side
    top: float  # the coarsest mip level
    bleeding: float
    sigma: float  # the prefilter's Gaussian, in moment texels
    ms: float = 0.0  # the prefilter's GPU time (with a finish), for the benchmark
    cube: object = None  # a point light's: the tiles as a mipmapped cube map

    def release(self) -> None:
        for r in (self.texture, self.cube):
            if r is not None:
                r.release()


def tile_size(size: int, tiles: int = 1) -> int:
    """Moment texels per tile: the largest power of two <= min(size, the maximum)."""
    limit = MAX_MOMENT_SIZE if tiles == 1 else MAX_POINT_MOMENT_SIZE
    return 1 << int(math.floor(math.log2(max(1, min(size, limit)))))


def build(renderer, depth_texture, frustum, shadow) -> MomentMap:
    """The moment map of a rendered shadow buffer (see the module docstring)."""
    import time

    ctx = renderer.ctx
    t0 = time.perf_counter()
    previous = ctx.fbo  # bound again before this pass's framebuffers go
    size = shadow.size
    tiles = (3, 2) if len(frustum.views) == 6 else (1, 1)
    m = tile_size(size, tiles[0] * tiles[1])
    dims = (tiles[0] * m, tiles[1] * m)
    tex = ctx.texture(dims, 4, dtype="f4")
    scratch = ctx.texture(dims, 4, dtype="f4")
    for t in (tex, scratch):
        t.repeat_x = t.repeat_y = False
    fbo, sfbo = ctx.framebuffer([tex]), ctx.framebuffer([scratch])
    kind = int(ShadowFilter[shadow.filter.upper()])
    units = renderer.units
    # 1. moments of each texel's depths
    prog = renderer.programs.get(
        "core/fullscreen.vert", "shadows/moments.frag", {"MOMENT_KIND": kind}
    )
    state = PassState((0, 0, *dims), depth_test=False)
    fbo.use()
    state.apply(ctx)
    depth_texture.compare_func = ""
    set_uniform(prog, "u_depth", units.bind(depth_texture, PASS_UNITS[0]))
    set_uniform(prog, "u_tiles", tuple(map(float, tiles)))
    set_uniform(prog, "u_ratio", float(size) / m)
    set_uniform(prog, "u_range", (float(frustum.near), float(frustum.far),
                                  1.0 if frustum.perspective else 0.0))  # fmt: skip
    set_uniform(prog, "u_moment_range", depth_map(frustum))
    renderer.fullscreen(prog)
    # 2. the Gaussian prefilter, both directions, inside each tile
    sigma = max(float(shadow.blur) * m / size, 0.0) / 2.0
    sigma = sigma if sigma > 0.05 else 0.0  # below: no blur pass
    if sigma > 0.0:
        blur = renderer.programs.get("core/fullscreen.vert", "shadows/moments_blur.frag")
        set_uniform(blur, "u_sigma", sigma)
        set_uniform(blur, "u_tiles", tuple(map(float, tiles)))
        for src, dst, direction in ((tex, sfbo, (1.0, 0.0)), (scratch, fbo, (0.0, 1.0))):
            dst.use()
            state.apply(ctx)
            set_uniform(blur, "u_source", units.bind(src, PASS_UNITS[0]))
            set_uniform(blur, "u_direction", direction)
            renderer.fullscreen(blur)
    # 3. mipmaps: the box-filtered levels the soft lookups read; a point light's
    # in a cube map, its faces in the atlas's order (+x, -x, +y, -y, +z, -z, the
    # tiles' st as OpenGL's cube faces take it: shadow_map.glsl's cube_ndc), read
    # with seamless filtering (enabled with the context: gloam.context)
    cube = None
    if tiles == (3, 2):
        cube = ctx.texture_cube((m, m), 4, dtype="f4")
        staging = ctx.buffer(reserve=m * m * 16)
        for face in range(6):
            fbo.read_into(staging, viewport=((face % 3) * m, (face // 3) * m, m, m),
                          components=4, dtype="f4")  # fmt: skip
            cube.write(face, staging)
        staging.release()
        cube.build_mipmaps()
        cube.filter = (ctx.LINEAR_MIPMAP_LINEAR, ctx.LINEAR)
    else:
        tex.build_mipmaps()
        tex.filter = (ctx.LINEAR_MIPMAP_LINEAR, ctx.LINEAR)
    # the blur's scratch and the framebuffers are done with (and a point light's
    # atlas, now in the cube)
    previous.use()
    for r in (fbo, sfbo, scratch, *((tex,) if cube is not None else ())):
        r.release()
    bleeding = shadow.bleeding
    if bleeding is None:
        table = SOFT_BLEEDING if frustum.light_size > 0 else DEFAULT_BLEEDING
        bleeding = table[shadow.filter]
    ctx.finish()
    renderer.stats["moment_prefilters"] += 1
    return MomentMap(None if cube is not None else tex, m, float(math.log2(m)),
                     float(bleeding), sigma, (time.perf_counter() - t0) * 1000, cube)  # fmt: skip
