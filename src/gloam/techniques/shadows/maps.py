"""The shadow buffer (shadow mapping) for directional, spot and point lights.

Per shadowed light, one depth texture rendered from the light (the lecture's
"position a camera at the light source"): an orthographic view for directional
lights, fitted to the shadow casters and receivers; a perspective view of the
cone for spot lights; six 90-degree views in a 3x2 atlas for point lights.
Buffers are cached: re-rendered only when the light or a shadow caster
changes, never when only the camera moves ("in animations, shadow buffer
loaded once"); ``Renderer.stats["shadow_passes"]`` counts the renders.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ...constants import CUBE_VIEWS, MAX_SHADOW_MAPS, MAX_TAPS, ShadowFilter
from ...core.frame import set_uniform
from ...core.state import PassState
from ...errors import GloamError
from ...scene import MOMENT_FILTERS
from ...transforms import look_at, off_axis_perspective, orthographic, perspective, unit

#: buffers kept per light: a frame and its environment captures (which leave the
#: reflective object out, so see other casters) each keep theirs
MAPS_PER_LIGHT = 2
FILTERS = {f.name.lower(): int(f) for f in ShadowFilter}


# cube faces: (direction, up) -- the face is chosen by the major axis of P - light
CUBE_FACES = (
    ((1, 0, 0), (0, -1, 0)),
    ((-1, 0, 0), (0, -1, 0)),
    ((0, 1, 0), (0, 0, 1)),
    ((0, -1, 0), (0, 0, -1)),
    ((0, 0, 1), (0, -1, 0)),
    ((0, 0, -1), (0, -1, 0)),
)


#: the shadow pass's polygon-offset slope factor where ``shadow.slope_bias`` is not
#: set. hard, pcf, pcss: none. Their normal offset and receiver-plane depth keep acne
#: off; a slope-scaled offset also pushes back a caster's silhouette texels (steep
#: in depth), which loses the blockers of contact shadows where a caster nearly
#: touches its receiver. On the soft family, pcss's worst grain went 0.022 -> 0.019
#: (the resting torus's 1-pixel penumbrae, whose outer toe read lit). A family of
#: grazing lights (3-45 degrees) kept the same false-dark share, 0.0004, at 0.
#: vsm, evsm, msm: 1.5. Their filtered moments hold a sloped receiver's own depths
#: over the kernel, and the offset keeps them behind it (evsm's worst grain rose
#: 0.020 -> 0.022 at 0).
SLOPE_BIAS = {"hard": 0.0, "pcf": 0.0, "pcss": 0.0, "vsm": 1.5, "evsm": 1.5, "msm": 1.5}


def slope_factor(shadow) -> float:
    """The polygon-offset slope factor of ``shadow``'s depth passes."""
    return SLOPE_BIAS[shadow.filter] if shadow.slope_bias is None else shadow.slope_bias


def _corners(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    return np.array(
        [[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    )


def world_bounds(part, model: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The world box of a mesh part under its world matrix."""
    lo, hi = part.bounds()
    c = _corners(lo.astype(float), hi.astype(float))
    w = c @ model[:3, :3].T + model[:3, 3]
    return w.min(0), w.max(0)


@dataclass
class Drawn:
    """A drawn mesh part as the shadow code sees it: its object, world matrix and box."""

    obj: object
    model: np.ndarray
    bounds: tuple[np.ndarray, np.ndarray]


#: the 8 corners of a box as fractions of its extent
_CORNER_BITS = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)


def drawn(frame) -> list[Drawn]:
    """Every mesh part this frame draws (the excluded objects left out), with its
    world box (computed for all parts at once)."""
    objs = frame.scene.objects
    items = [(i, gpu, model) for i, gpu, model in frame.table.entries() if i not in frame.exclude]
    if not items:
        return []
    lo = np.array([g.part.bounds()[0] for _, g, _ in items], float)
    hi = np.array([g.part.bounds()[1] for _, g, _ in items], float)
    models = np.array([m for _, _, m in items])
    corners = lo[:, None, :] + (hi - lo)[:, None, :] * _CORNER_BITS  # (N, 8, 3)
    world = np.einsum("nij,nkj->nki", models[:, :3, :3], corners) + models[:, None, :3, 3]
    wlo, whi = world.min(axis=1), world.max(axis=1)
    return [Drawn(objs[i], model, (wlo[k], whi[k])) for k, (i, _g, model) in enumerate(items)]


def _any_up(d: np.ndarray) -> np.ndarray:
    return (
        np.array([0.0, 0.0, 1.0])
        if abs(d[1]) > 0.99 * np.linalg.norm(d)
        else np.array([0.0, 1.0, 0.0])
    )


@dataclass
class ShadowView:
    view: np.ndarray
    proj: np.ndarray
    tile: tuple[float, float, float, float]  # atlas uv offset xy, scale zw
    viewport: tuple[int, int, int, int]


@dataclass
class LightFrustum:
    """Where a light's shadow buffer looks from: its views and depth range."""

    views: list[ShadowView]
    perspective: bool
    near: float
    far: float
    texel: float  # world size of a texel: per unit distance (perspective) or absolute
    light_size: float  # PCSS light size in the view's uv units (see shadow_map.glsl)
    atlas: tuple[int, int]  # texture size (w, h)
    light_vec: tuple[float, float, float]  # position, or direction towards the light
    #: the linear depths the casters span (the moment maps' depth starts at the
    #: first: moments.depth_map)
    caster_range: tuple[float, float] = (0.0, 1.0)


def fit_bounds(light, casters, bounds, floors: list | None = None):
    """The caster bounds a light's view is fitted to: without floors (their
    planes appended to ``floors`` when given).

    A flat caster (a ``plane``, or a box thin along an axis) that faces the light
    with every other caster on its lit side (a ground) can shadow nothing but what
    lies behind it, and itself never:
    leaving it out of the fit spends the buffer's texels on the objects instead of
    the whole ground. Ground points outside the fitted view are unshadowed
    (shadow_map.glsl), which is exact: no caster is above them."""
    if len(casters) < 2:
        return bounds
    from ...lights import homogeneous_light

    lh = homogeneous_light(light)
    lo = np.array([b[0] for b in bounds], float)
    hi = np.array([b[1] for b in bounds], float)
    ext = hi - lo
    thin = ext.min(axis=1) <= 1e-3 * ext.max(axis=1)
    planes = np.array(
        [isinstance(d.obj.mesh, str) and d.obj.mesh == "plane" for d in casters], bool
    )
    corners = lo[:, None, :] + ext[:, None, :] * _CORNER_BITS  # (N, 8, 3)
    keep = []
    for k, (d, b) in enumerate(zip(casters, bounds, strict=True)):
        p = _floor_plane(d, b, lh) if thin[k] or planes[k] else None
        if p is not None:
            # every other caster on its lit side; a box may sink into it by a tenth
            # of its height (an object resting on a floor: a tilted torus's box
            # reaches below it, the object hardly)
            h = corners @ p[:3] + p[3]  # (N, 8)
            side = h.min(axis=1) >= -1e-6 - 0.1 * np.maximum(h.max(axis=1), 0.0)
            side[k] = True
            if side.all():
                if floors is not None:
                    floors.append(p)
                continue  # a floor
        keep.append(b)
    return keep or bounds


def _floor_plane(draw, bounds, light_h):
    """The lit face's plane of a flat caster facing the light (a ``plane``
    primitive, or anything whose world box is thin along an axis), else None.
    ``light_h``: the light as (x, y, z, w) (:func:`gloam.lights.homogeneous_light`)."""
    if isinstance(draw.obj.mesh, str) and draw.obj.mesh == "plane":
        from .planar import receiver_plane

        p = receiver_plane(draw.model)
        return p if p @ light_h > 0 else None
    lo, hi = bounds
    ext = hi - lo
    a = int(np.argmin(ext))
    if ext[a] > 1e-3 * ext.max():
        return None
    top_side = light_h[a] - hi[a] * light_h[3]  # the light's side of the top face
    low_side = light_h[a] - lo[a] * light_h[3]
    if top_side > 1e-6 * max(1.0, abs(light_h[a])):
        n_a, top = 1.0, hi[a]
    elif low_side < -1e-6 * max(1.0, abs(light_h[a])):
        n_a, top = -1.0, lo[a]
    else:
        return None  # the light is edge-on, or inside the slab
    n = np.zeros(3)
    n[a] = n_a
    return np.array([*n, -n_a * top])


#: the widest one-view buffer a point light gets (degrees): casters seen within it
#: from the light take one perspective view fitted to them instead of the cube
POINT_SINGLE_VIEW_FOV = 90.0


def caster_cone(light, casters, size: int) -> tuple[np.ndarray, float] | None:
    """The cone from a point or spot light's centre that holds what its buffer must
    see: every caster box (already :func:`fit_bounds`), widened by the penumbra
    the light's disc throws past the casters' outline (a receiver behind a
    caster at distance d is shadowed up to radius / d off its silhouette, in
    tangent of the angle seen from the light) and by the filters' reach (16
    texels). (unit axis, half-angle in radians), or None where the casters
    surround the light (a box around it, or one within its radius)."""
    pos = np.asarray(light.position, float)
    pts = np.concatenate([_corners(lo, hi) for lo, hi in casters]) - pos
    dist = np.linalg.norm(pts, axis=1)
    to_box = min(
        float(np.linalg.norm(np.maximum(np.maximum(lo - pos, 0), pos - hi))) for lo, hi in casters
    )
    radius = float(light.radius)
    if to_box <= max(radius, 1e-6) or (dist <= 1e-9).any():
        return None
    u = pts / dist[:, None]
    axis = u.sum(axis=0)
    if np.linalg.norm(axis) < 1e-6:
        return None
    axis /= np.linalg.norm(axis)
    # the cone around the mean direction that holds every corner, its axis then
    # turned toward the farthest corner while that narrows it
    half = float(np.arccos(np.clip(u @ axis, -1, 1)).max())
    for _ in range(8):
        far = u[int(np.argmin(u @ axis))]
        trial = axis + far * 0.25 * half
        trial /= np.linalg.norm(trial)
        t_half = float(np.arccos(np.clip(u @ trial, -1, 1)).max())
        if t_half >= half:
            break
        axis, half = trial, t_half
    # widened by the penumbra (an angle: a big light close to a caster can add
    # tens of degrees) before the test, whose tangent would turn negative at 90
    half += math.atan(radius / to_box)
    if half >= math.radians(80.0):
        return None
    half = math.atan(math.tan(half) * (1.0 + 32.0 / size))
    return axis, max(half, math.radians(0.25))  # a caster of no size: still a view


#: over a floor, a point or spot light's view parallel to it (_parallel_view)
PARALLEL = True


def _one_view(view, proj, size: int, perspective: bool, extent: float, light_size: float,
              near: float, far: float, towards, caster_range) -> LightFrustum:
    """A light's one view of ``size`` texels square. ``extent``: its width (world
    units for an orthographic view, tangent units x / -z for a perspective one);
    ``light_size``: the light's size in the same units per unit depth (the sun's
    tan(angle / 2), a sphere's radius); ``towards``: the light's position, or the
    direction towards it."""
    return LightFrustum(
        [ShadowView(view, proj, (0, 0, 1, 1), (0, 0, size, size))],
        perspective,
        near,
        far,
        extent / size,
        light_size / extent,
        (size, size),
        tuple(towards),
        (float(caster_range[0]), float(caster_range[1])),
    )


def _parallel_view(light, size, casters, pos, far, caster_range, floor, fov):
    """A point or spot light's view whose image plane is parallel to the floor the
    casters stand on, off-axis to hold them (as caster_cone: widened by the
    light's penumbra and 32 texels): on the floor its depth is constant and its
    texels evenly spaced, so filters see no tilted receiver. None where a caster
    is not below the light or the view would be wider than the fitted cone's
    by half."""
    d = -np.asarray(floor[:3], float)  # towards the floor
    view = look_at(pos, pos + d, _any_up(d))
    pts = np.concatenate([_corners(lo, hi) for lo, hi in casters])
    e = pts @ view[:3, :3].T + view[:3, 3]
    z = -e[:, 2]
    if (z <= 1e-6 * max(1.0, float(np.abs(pts).max()))).any():
        return None
    tx, ty = e[:, 0] / z, e[:, 1] / z
    zmin = float(z.min())
    if zmin <= light.radius:
        return None
    margin = light.radius / zmin
    lo = np.array([tx.min(), ty.min()]) - margin
    hi = np.array([tx.max(), ty.max()]) + margin
    ext = float((hi - lo).max()) * (1.0 + 32.0 / size)
    if ext > 1.5 * 2 * math.tan(math.radians(fov) / 2):
        return None
    c = (lo + hi) / 2
    near1 = max(zmin * 0.95, far * 1e-3, 1e-3)
    lo, hi = c - ext / 2, c + ext / 2
    proj = off_axis_perspective(lo[0], hi[0], lo[1], hi[1], near1, far)
    return _one_view(view, proj, size, True, ext, light.radius, near1, far, pos,
                     (near1, caster_range[1]))


def light_frustum(light, size: int, casters, receivers, floor=None) -> LightFrustum:
    """The shadow views of a light, fitted to the casters' and receivers' bounds."""
    los = np.array([b[0] for b in casters + receivers])
    his = np.array([b[1] for b in casters + receivers])
    all_corners = _corners(los.min(0), his.max(0))
    if light.type == "directional":
        d = unit(light.direction)
        centre = (los.min(0) + his.max(0)) / 2
        radius = np.linalg.norm(his.max(0) - los.min(0)) / 2 + 1e-3
        view = look_at(centre - d * radius * 2, centre, _any_up(d))

        def extent(bounds):
            blo = np.array([b[0] for b in bounds], float)
            bhi = np.array([b[1] for b in bounds], float)
            pts = (blo[:, None, :] + (bhi - blo)[:, None, :] * _CORNER_BITS).reshape(-1, 3)
            e = pts @ view[:3, :3].T + view[:3, 3]
            return e.min(0), e.max(0)

        clo, chi = extent(casters)
        rlo, rhi = extent(receivers) if receivers else (clo, chi)
        lo = np.maximum(clo, rlo)[:2]
        hi = np.minimum(chi, rhi)[:2]
        if (hi <= lo).any():  # casters and receivers do not overlap: any small box
            lo, hi = clo[:2], chi[:2]
        alo, ahi = extent([(los.min(0), his.max(0))])
        # margin: 1 %, the filter kernel (up to 16 texels), and the penumbra of the
        # sun's disc across the scene's depth (soft edges reach past the casters)
        tan_half = math.tan(math.radians(light.angle) / 2)
        span = float((hi - lo).max())
        pad = span * (0.01 + 16.0 / size) + tan_half * float(ahi[2] - alo[2]) + 1e-4
        lo, hi = lo - pad, hi + pad
        near, far = max(-ahi[2] - radius * 0.01, 1e-4), -alo[2] + radius * 0.01
        proj = orthographic(lo[0], hi[0], lo[1], hi[1], near, far)
        width = float(max(hi[0] - lo[0], hi[1] - lo[1]))
        if hi[0] - lo[0] != hi[1] - lo[1]:  # square texels: grow the short side
            c = (lo + hi) / 2
            lo, hi = c - width / 2, c + width / 2
            proj = orthographic(lo[0], hi[0], lo[1], hi[1], near, far)
        c_near = max(-chi[2], near)
        c_far = min(-clo[2] + 0.05 * (clo[2] - chi[2]) + 1e-3, far)
        return _one_view(view, proj, size, False, width, tan_half, near, far, -d,
                         (c_near, max(c_far, c_near + 1e-3)))
    pos = np.asarray(light.position, float)
    dists = np.linalg.norm(all_corners - pos, axis=1)
    far = float(dists.max()) * 1.05 + 1e-3
    # near: the closest caster (distance from the light to its box), for depth
    # precision and the PCSS blocker search; never below far / 1000. The near
    # plane cuts the view axis: a point at distance r inside a frustum of
    # half-angle a can be as close as r cos(a) along it (a = 45 deg per cube face).
    to_box = [np.linalg.norm(np.maximum(np.maximum(lo - pos, 0), pos - hi)) for lo, hi in casters]
    half = (
        math.radians(min(light.outer + 1.0, 89.0))
        if light.type == "spot"
        else math.atan(math.sqrt(2.0))
    )  # a cube face's corner direction is 54.7 deg off its axis
    near = max(min(to_box) * math.cos(half) * 0.95, far * 1e-3, 1e-3)
    caster_far = max(
        float(np.linalg.norm(_corners(lo, hi) - pos, axis=1).max()) for lo, hi in casters
    )
    caster_range = (float(near), float(min(caster_far * 1.05 + 1e-3, far)))
    cone = caster_cone(light, casters, size)
    if light.type == "spot":
        fov = min(2 * light.outer + 2.0, 179.0)
        axis = np.asarray(light.axis(), float)
    else:
        fov = 180.0
    if cone is not None and math.degrees(2 * cone[1]) < fov and (
        light.type == "spot" or math.degrees(2 * cone[1]) <= POINT_SINGLE_VIEW_FOV
    ):
        # one view fitted to the casters: texels spent where shadows can fall
        # (receivers outside it are unshadowed: no caster lies in their direction)
        axis, fov = cone[0], math.degrees(2 * cone[1])
    if fov < 180.0 and floor is not None and PARALLEL:
        fr = _parallel_view(light, size, casters, pos, far, caster_range, floor, fov)
        if fr is not None:
            return fr
    if fov < 180.0:
        view = look_at(pos, pos + axis, _any_up(axis))
        # the near plane cuts the view axis: the closest caster can be as near as
        # its distance x cos(half-angle) along it
        near1 = max(min(to_box) * math.cos(math.radians(fov / 2)) * 0.95, far * 1e-3, 1e-3)
        proj = perspective(fov, 1.0, near1, far)
        extent = 2 * math.tan(math.radians(fov) / 2)
        return _one_view(view, proj, size, True, extent, light.radius, near1, far, pos,
                         (near1, caster_range[1]))
    proj = perspective(90.0, 1.0, near, far)
    views = []
    for k, (d, up) in enumerate(CUBE_FACES):
        tx, ty = k % 3, k // 3
        view = look_at(pos, pos + np.asarray(d, float), up)
        views.append(
            ShadowView(
                view, proj, (tx / 3, ty / 2, 1 / 3, 1 / 2), (tx * size, ty * size, size, size)
            )
        )
    return LightFrustum(
        views,
        True,
        near,
        far,
        2.0 / size,
        light.radius / 2.0,
        (3 * size, 2 * size),
        tuple(pos),
        caster_range,
    )


@dataclass
class ShadowMap:
    """One light's shadow buffer and its GL objects."""

    key: str
    frustum: LightFrustum
    texture: object
    fbo: object
    cmp: object  # sampler with depth comparison
    raw: object  # sampler returning depth
    shadow: object  # the light's Shadow settings
    extra: list = field(default_factory=list)
    moments: object = None  # a MomentMap for filters vsm, evsm, msm
    bounds: object = None  # a DepthBounds for the soft filters with a light size
    #: PCSS with a light size: the casters' back faces' depths, (texture, cmp, raw)
    back: tuple | None = None

    def release(self) -> None:
        for r in (self.cmp, self.raw, self.fbo, self.texture, *self.extra, *(self.back or ())):
            r.release()
        for x in (self.moments, self.bounds):
            if x is not None:
                x.release()


class ShadowMaps:
    """The renderer's shadow buffers, one per shadow-mapped light, cached."""

    def __init__(self, renderer) -> None:
        self.r = renderer
        #: light index -> {cache key: map}, the most recently used last
        self.maps: dict[int, dict[str, ShadowMap]] = {}

    def release(self) -> None:
        for cached in self.maps.values():
            for m in cached.values():
                m.release()
        self.maps.clear()

    def update(self, frame) -> list[tuple[int, ShadowMap]]:
        """Render the shadow buffers that are out of date; (light index, map) per slot.

        A buffer depends on its light, on the casters and on the receivers (it is
        fitted to both): it is kept while the prepared draws' casters and
        receivers are unchanged (the table's caster revision) and the frame
        leaves out the same objects, whatever the camera does."""
        scene = frame.scene
        lights = [
            (i, light)
            for i, light in enumerate(scene.lights)
            if getattr(light, "shadow", None) is not None and light.shadow.technique == "map"
        ]
        if len(lights) > MAX_SHADOW_MAPS:
            raise GloamError(
                f"{scene.source}: at most {MAX_SHADOW_MAPS} lights with technique 'map', "
                f"got {len(lights)}"
            )
        signature = f"{id(frame.table)}:{frame.table.caster_revision}:{sorted(frame.exclude)}"
        parts = None  # the world boxes: only when a buffer is re-rendered
        out = []
        for i, light in lights:
            sh = light.shadow
            limit = int(self.r.max_texture_size)
            atlas = sh.size * (3 if light.type == "point" else 1)
            if atlas > limit:
                what = "3 x size (point-light atlas)" if light.type == "point" else "size"
                raise GloamError(
                    f"{scene.source}: lights[{i}].shadow.size: {what} = {atlas} exceeds this "
                    f"GL's maximum texture size {limit}"
                )
            key = light.model_dump_json() + signature
            cached = self.maps.setdefault(i, {})
            m = cached.pop(key, None)
            if m is None:
                if parts is None:
                    parts = drawn(frame)
                casters = [d for d in parts if d.obj.cast_shadows]
                if not casters:
                    continue
                receivers = [d.bounds for d in parts if d.obj.receive_shadows]
                m = self._render(frame, light, key, casters, receivers)
            cached[key] = m  # most recent last
            while len(cached) > MAPS_PER_LIGHT:  # the least recently used goes
                cached.pop(next(iter(cached))).release()
            out.append((i, m))
        for i in [k for k in self.maps if k not in dict(lights)]:
            for m in self.maps.pop(i).values():
                m.release()
        return out

    def _render(self, frame, light, key, casters: list[Drawn], receivers) -> ShadowMap:
        sh = light.shadow
        caster_bounds = [d.bounds for d in casters]
        floors: list = []
        fit = fit_bounds(light, casters, caster_bounds, floors)
        floor = floors[0] if len(floors) == 1 and light.type != "directional" else None
        fr = light_frustum(light, sh.size, fit, receivers, floor)
        slope = slope_factor(sh)
        tex, cmp, raw, fbo = self._depth_pass(frame, fr, sh.cull, slope)
        self.r.stats["shadow_passes"] += 1
        m = ShadowMap(key, fr, tex, fbo, cmp, raw, sh)
        if fr.light_size > 0 and (sh.filter == "pcss" or sh.filter in MOMENT_FILTERS):
            # the casters' far sides: PCSS's second layer (shadow_map.glsl, shadow_pcss)
            btex, bcmp, braw, bfbo = self._depth_pass(frame, fr, "front", slope)
            fbo.use()
            bfbo.release()
            m.back = (btex, bcmp, braw)
        if sh.filter in MOMENT_FILTERS:
            from .moments import build

            m.moments = build(self.r, tex, fr, sh)
        if fr.light_size > 0 and (sh.filter == "pcss" or sh.filter in MOMENT_FILTERS):
            from . import bounds

            m.bounds = bounds.build(self.r, tex)
        return m

    def _depth_pass(self, frame, fr: LightFrustum, cull: str, slope_bias: float):
        """The casters' depths in every view of ``fr``, faces culled by ``cull``:
        (texture, comparing sampler, raw sampler, framebuffer)."""
        ctx = self.r.ctx
        tex = ctx.depth_texture(fr.atlas)
        fbo = ctx.framebuffer(depth_attachment=tex)
        cmp = ctx.sampler(texture=tex, compare_func="<=", repeat_x=False, repeat_y=False)
        raw = ctx.sampler(
            texture=tex,
            compare_func="",
            filter=(ctx.NEAREST, ctx.NEAREST),
            repeat_x=False,
            repeat_y=False,
        )
        if len(fr.views) == 1:  # outside a one-view buffer: depth 1, unshadowed
            cmp.border_color = raw.border_color = (1.0, 1.0, 1.0, 1.0)
        prog = self.r.programs.get("core/depth.vert", "core/depth.frag")
        fbo.use()
        fbo.clear(depth=1.0)  # the lecture: initialize each element to 1.0
        offset = (slope_bias, 1.0 if slope_bias > 0 else 0.0)
        for v in fr.views:
            state = PassState(v.viewport, cull=cull, polygon_offset=offset, scissor=v.viewport)
            set_uniform(prog, "u_view", v.view)
            set_uniform(prog, "u_proj", v.proj)
            frame.draw_batches(prog, state, casters_only=True)
        PassState(v.viewport).apply(ctx)  # offset and scissor off again
        return tex, cmp, raw, fbo

    def uniforms(self, slots: list[tuple[int, ShadowMap]], units) -> dict[str, object]:
        """Uniform values for shadows/shadow_map.glsl; each slot's two samplers bound
        at the units named shadow_cmp_k and shadow_raw_k.

        Slot k's views are at 6k .. 6k + 5 of the view arrays."""
        from .moments import depth_map

        faces, params, sizes, lightv, texel, moment, mrange = [], [], [], [], [], [], []
        mats = np.zeros((CUBE_VIEWS * len(slots), 4, 4), "f4")
        u: dict[str, object] = {}
        for k, (_i, m) in enumerate(slots):
            fr, sh = m.frustum, m.shadow
            faces.append(len(fr.views))
            taps = min(sh.samples, MAX_TAPS) if sh.filter in ("pcf", "pcss") else 1
            params.append((sh.bias, sh.normal_bias, FILTERS[sh.filter], taps))
            sizes.append((sh.pcf_radius, fr.light_size, fr.near, fr.far))
            lightv.append((*fr.light_vec, 1.0 if fr.perspective else 0.0))
            texel.append(fr.texel)
            for f, v in enumerate(fr.views):
                mats[CUBE_VIEWS * k + f] = (v.proj @ v.view).T
            u[f"u_shadow_cmp_{k}"] = units.bind(m.cmp, f"shadow_cmp_{k}")
            u[f"u_shadow_raw_{k}"] = units.bind(m.raw, f"shadow_raw_{k}")
            if m.back is not None:
                u[f"u_shadow_bcmp_{k}"] = units.bind(m.back[1], f"shadow_bcmp_{k}")
                u[f"u_shadow_braw_{k}"] = units.bind(m.back[2], f"shadow_braw_{k}")
            if m.bounds is not None:
                u[f"u_shadow_bounds_{k}"] = units.bind(m.bounds.texture, f"shadow_bounds_{k}")
            mm = m.moments
            if mm is not None and mm.cube is not None:
                u[f"u_shadow_mcube_{k}"] = units.bind(mm.cube, f"shadow_moments_{k}")
            elif mm is not None:
                u[f"u_shadow_moments_{k}"] = units.bind(mm.texture, f"shadow_moments_{k}")
            # w: the prefilter's reach in buffer texels (the Gaussian's 2.5 sigma and
            # a bilinear read of moment texels), the margin of the bounds test
            reach = 1.25 * float(sh.blur) + 2.0 * sh.size / mm.tile if mm else 0.0
            moment.append((mm.bleeding, mm.sigma, mm.top, reach) if mm else (0.0, 0.0, 0.0, 0.0))
            mrange.append(depth_map(fr))
        if slots:
            u["u_shadow_faces"] = np.array(faces, "i4").tobytes()
            u["u_shadow_params"] = np.array(params, "f4").tobytes()
            u["u_shadow_size"] = np.array(sizes, "f4").tobytes()
            u["u_shadow_light"] = np.array(lightv, "f4").tobytes()
            u["u_shadow_texel"] = np.array(texel, "f4").tobytes()
            u["u_shadow_matrix"] = mats.tobytes()
            u["u_shadow_moment"] = np.array(moment, "f4").tobytes()
            u["u_shadow_moment_range"] = np.array(mrange, "f4").tobytes()
        return u

    def defines(self, slots: list[tuple[int, ShadowMap]], capture: bool = False
                ) -> dict[str, object]:  # fmt: skip
        """Compile-time per slot: its filter and whether it is a point light's atlas.
        ``capture``: a view inside an environment capture, where the tap-loop
        filters (pcf, pcss) look up as ``hard`` (one depth test: a reflection
        a few hundred pixels wide does not show the difference; the moment
        filters keep their four fetches)."""
        d: dict[str, object] = {"USE_SHADOW_MAPS": True, "SHADOW_SLOTS": len(slots)}
        for k, (_i, m) in enumerate(slots):
            f = m.shadow.filter
            d[f"SHADOW_FILTER_{k}"] = FILTERS["hard" if capture and f in ("pcf", "pcss") else f]
            d[f"SHADOW_CUBE_{k}"] = int(len(m.frustum.views) == CUBE_VIEWS)
            d[f"SHADOW_BOUNDS_{k}"] = int(m.bounds is not None)
            d[f"SHADOW_BACK_{k}"] = int(m.back is not None and not capture)
        return d
