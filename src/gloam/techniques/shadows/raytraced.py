"""Ray-traced shadow reference: the ground truth every shadow approximation is measured against.

CPU only (Embree, through ``embreex``), no GL. The visibility of a light from a
surface point is the fraction of the light's extent that the point sees
unoccluded -- occlusion only: no N.L, no attenuation, no spot cone.

Light models (the sizes are ``PointLight.radius`` / ``SpotLight.radius`` and
``DirectionalLight.angle``; zero means an ideal light and exactly one shadow ray
per pixel, an exact hard shadow):

- point and spot lights of radius ``r`` are **spheres of uniform radiance**. From
  each receiver a sphere looks like a uniformly bright disc, so its visibility is
  the unoccluded fraction of the solid angle the sphere subtends there. Shadow
  rays are drawn uniformly in that cone of directions, and each ends where it
  meets the sphere (the near side; the far side when the receiver is inside it).
- directional lights of angular diameter ``angle`` are a **uniformly bright disc
  in the sky** (the sun): shadow rays are drawn uniformly in solid angle within
  the cone of half-angle ``angle / 2`` around the direction towards the light,
  and never end.

Sampling: every pixel draws its own ``samples`` rays (no pattern is shared
between pixels, so there is noise but no banding), stratified per pixel: a
jittered m x m grid of the two sampling dimensions where ``samples`` is a square
m^2 (64, 256, 1024: an edge's error falls as n^-3/4), a Latin hypercube otherwise,
from ``numpy.random.default_rng(seed)``: the same seed gives identical output.

Self-intersection: a shadow ray starts at ``P + epsilon * N`` (``N`` the unit
normal from the AOV pass, which faces the viewer on double-sided surfaces) and
stops ``epsilon`` short of the light, with ``epsilon = 2^-16`` (1.5e-5) times
the largest coordinate of the shadow casters' bounding box (at least 1), about
128 float32 steps of the largest coordinate Embree works in
(:attr:`SceneBVH.epsilon`). It is that small because it is an error of its own:
lifting a receiver by ``epsilon`` moves every shadow edge on it by
``epsilon / tan(elevation)`` and misses contact shadows (``1e-4`` of a 30-unit
floor's diagonal moved the soft-shadow family's edges by 0.2 pixel). A
surface facing away from the light is therefore shadowed by itself, as a
physical surface is; it is not special-cased. Occluders closer than
``epsilon`` to the receiver are missed. ``N`` is the interpolated shading
normal, so on a coarse smooth-shaded mesh facets near the terminator can
shadow their neighbours: that is the true shadow of the faceted geometry.

Cost: ``samples`` is per pixel, so a 1280x720 image at 256 samples is 236
million rays (a few minutes); the tests use small images and 64 samples.
Rays go to Embree in chunks of :data:`RAYS_PER_CALL` to bound memory.
"""

from __future__ import annotations

import math

import numpy as np

from ...errors import GloamError
from ...meshes import MeshPart, fit_matrix, object_parts
from ...scene import Scene, world_matrices

#: rays per Embree call (and per chunk of pixels in :func:`visibility`)
RAYS_PER_CALL = 1 << 20
#: ray length for directional lights (float32-safe "infinity")
FAR = 1e30
#: epsilon relative to the largest coordinate (at least 1) of the scene's bounding box
RELATIVE_EPSILON = 2.0**-16


class SceneBVH:
    """Every shadow-casting triangle of a scene, in world space, in one Embree scene.

    Objects count when ``visible`` (and ``cast_shadows``, where the scene model has
    that flag). Meshes are built exactly as the renderer builds them (primitives
    by :func:`gloam.meshes.object_parts`), with ``world_matrices`` and the
    object's ``fit`` applied.

    ``epsilon``: the ray offset (see the module docstring); ``None`` picks
    ``RELATIVE_EPSILON x`` the bounding box's largest coordinate, at least 1.
    """

    def __init__(self, scene: Scene, epsilon: float | None = None) -> None:
        worlds = world_matrices(scene)
        verts: list[np.ndarray] = []
        tris: list[np.ndarray] = []
        base = 0
        for i, obj in enumerate(scene.objects):
            if not obj.visible or not getattr(obj, "cast_shadows", True):
                continue
            parts = _parts(scene, i, obj)
            m = np.asarray(worlds[i], dtype=np.float64) @ fit_matrix(parts, obj.fit)
            for part in parts:
                pos = part.positions.astype(np.float64) @ m[:3, :3].T + m[:3, 3]
                verts.append(pos)
                tris.append(part.indices.astype(np.int64) + base)
                base += len(pos)
        if verts:
            self.vertices = np.ascontiguousarray(np.concatenate(verts), dtype=np.float32)
            self.indices = np.ascontiguousarray(np.concatenate(tris), dtype=np.int32)
        else:
            self.vertices = np.zeros((0, 3), np.float32)
            self.indices = np.zeros((0, 3), np.int32)
        if len(self.indices):
            used = self.vertices[self.indices.ravel()].astype(np.float64)
            self.bounds = (used.min(axis=0), used.max(axis=0))
            extent = float(np.abs(np.concatenate(self.bounds)).max())
        else:
            self.bounds = (np.zeros(3), np.zeros(3))
            extent = 0.0
        if epsilon is None:
            epsilon = RELATIVE_EPSILON * max(extent, 1.0)
        #: ray-origin offset along the normal and shortening at the light, world units
        self.epsilon = float(epsilon)
        self._scene = None
        if len(self.indices):
            from embreex import rtcore_scene as rtcs
            from embreex.mesh_construction import TriangleMesh

            self._scene = rtcs.EmbreeScene()
            self._mesh = TriangleMesh(self._scene, self.vertices, self.indices)

    @property
    def triangle_count(self) -> int:
        return int(len(self.indices))

    def occluded(self, origins: np.ndarray, directions: np.ndarray, tmax: np.ndarray) -> np.ndarray:
        """(N,) bool: True where the ray ``origins + t * directions`` meets a triangle
        with ``0 < t < tmax``.

        ``t`` is in units of ``|directions|`` (pass unit directions for world
        distances); rays with ``tmax <= 0`` (or nan) are never occluded. Both
        faces of a triangle occlude. The caller offsets the origins (Embree's
        ``tnear`` is 0). Float32 for Embree, at most :data:`RAYS_PER_CALL` rays
        per call."""
        o = np.asarray(origins, dtype=np.float32).reshape(-1, 3)
        d = np.asarray(directions, dtype=np.float32).reshape(-1, 3)
        t = np.asarray(tmax, dtype=np.float64).reshape(-1)
        if not (len(o) == len(d) == len(t)):
            raise ValueError(
                f"origins, directions and tmax differ in length: {len(o)}, {len(d)}, {len(t)}"
            )
        out = np.zeros(len(o), dtype=bool)
        live = np.nonzero(t > 0)[0]  # also drops nan
        if self._scene is None or not len(live):
            return out
        t32 = np.minimum(t, FAR).astype(np.float32)
        for start in range(0, len(live), RAYS_PER_CALL):
            sel = live[start : start + RAYS_PER_CALL]
            hit = self._scene.run(
                np.ascontiguousarray(o[sel]),
                np.ascontiguousarray(d[sel]),
                dists=np.ascontiguousarray(t32[sel]),  # a fresh array: Embree writes it
                query="OCCLUDED",
            )
            out[sel] = hit != -1
        return out


def _parts(scene: Scene, index: int, obj) -> list[MeshPart]:
    return object_parts(scene, index, obj)


# --- sampling -----------------------------------------------------------------------


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _basis(w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors completing unit ``w`` (..., 3) to an orthonormal basis
    (Duff et al. 2017, branchless)."""
    x, y, z = w[..., 0], w[..., 1], w[..., 2]
    sign = np.where(z >= 0, 1.0, -1.0)
    a = -1.0 / (sign + z)
    b = x * y * a
    t1 = np.stack([1.0 + sign * x * x * a, sign * b, -sign * x], axis=-1)
    t2 = np.stack([b, sign + y * y * a, -y], axis=-1)
    return t1, t2


def _cone(axis: np.ndarray, one_minus_cos: np.ndarray, u1: np.ndarray, u2: np.ndarray):
    """Unit directions uniform in solid angle within the cone around unit ``axis``
    whose half-angle has ``1 - cos = one_minus_cos`` (2 = the whole sphere).
    ``u1``, ``u2`` in [0, 1) pick the sample; all arguments broadcast."""
    omc = u1 * one_minus_cos  # 1 - cos(theta), exact for tiny angles
    cos_t = 1.0 - omc
    sin_t = np.sqrt(np.maximum(omc * (2.0 - omc), 0.0))
    phi = 2.0 * math.pi * u2
    t1, t2 = _basis(axis)
    return (
        (sin_t * np.cos(phi))[..., None] * t1
        + (sin_t * np.sin(phi))[..., None] * t2
        + cos_t[..., None] * axis
    )


def _stratified(rng: np.random.Generator, pixels: int, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(pixels, n) pairs in [0, 1)^2, stratified per pixel in both dimensions at
    once where ``n`` is a square, m^2: a jittered m x m grid, one sample in each
    cell. Otherwise a Latin hypercube: each of the n strata of each dimension holds
    one sample, paired by independent permutations. The grid's error at a shadow
    edge falls as n^-3/4, against n^-1/2 for independent samples: a straight edge
    across the light crosses about m of its cells, and only those vary. (A Latin
    hypercube stratifies only along each axis, so an edge at an angle to both gets
    little from it: with 256 rays, the soft-shadow family's references were
    0.009-0.010 mean |V - V(4096 rays)| from a 4096-ray reference in the penumbra;
    on the grid, 0.006-0.007, part of it the 4096-ray reference's own noise.)"""
    m = math.isqrt(n)
    if m * m == n and m > 1:
        cell = np.arange(n, dtype=np.float64)
        u1 = (np.floor(cell / m) + rng.random((pixels, n))) / m
        u2 = (cell % m + rng.random((pixels, n))) / m
        return u1, u2
    strata = np.broadcast_to(np.arange(n, dtype=np.float64), (pixels, n))
    u1 = (rng.permuted(strata, axis=1) + rng.random((pixels, n))) / n
    u2 = (rng.permuted(strata, axis=1) + rng.random((pixels, n))) / n
    return u1, u2


def light_size(light) -> float:
    """A light's size: a directional light's angular diameter (degrees), a point
    or spot light's radius; 0 for an ideal light (one shadow ray is exact)."""
    if light.type == "directional":
        return float(getattr(light, "angle", 0.0) or 0.0)
    return float(getattr(light, "radius", 0.0) or 0.0)


def _check_light(light) -> None:
    if light.type not in ("directional", "point", "spot"):
        raise GloamError(f"{light.type} lights cast no shadows: no visibility to compute")


def _sphere_rays(centre, radius, origins, u1, u2):
    """Directions from ``origins`` (m, 3) towards a sphere light, uniform in the solid
    angle it subtends, and the distance along each to the sphere: (m, n, 3), (m, n)."""
    to = centre - origins
    dist = np.linalg.norm(to, axis=-1)
    w = np.where(dist[:, None] > 0, to / np.maximum(dist, 1e-300)[:, None], [0.0, 0.0, 1.0])
    inside = dist <= radius
    s2 = np.minimum((radius / np.maximum(dist, 1e-300)) ** 2, 1.0)
    omc = np.where(inside, 2.0, s2 / (1.0 + np.sqrt(1.0 - s2)))  # 1 - cos(half-angle)
    dirs = _cone(w[:, None, :], omc[:, None], u1, u2)
    cos_t = np.einsum("mnk,mk->mn", dirs, w)
    d = dist[:, None]
    root = np.sqrt(np.maximum(radius * radius - d * d * (1.0 - cos_t * cos_t), 0.0))
    t = d * cos_t + np.where(inside[:, None], root, -root)
    return dirs, t


def light_samples(light, n: int, rng: np.random.Generator, receiver=None) -> np.ndarray:
    """Samples of a light's extent, (k, 3) float64; ``k = n``, or 1 for a light of
    zero size (an exact hard shadow needs one ray).

    - directional (``angle`` degrees, angular diameter): unit **travel** directions,
      uniform in solid angle within the cone of half-angle ``angle / 2`` around
      ``light.direction``. A shadow ray goes along ``-sample``.
    - point / spot (``radius``): points of the light. With ``receiver`` (a point,
      (3,), or one per sample, (n, 3)) they are on the sphere's visible side,
      uniform in the solid angle it subtends from the receiver -- exactly what
      :func:`visibility` uses. Without one (no receiver to face), uniform within
      the ball of radius ``radius``.

    Ambient lights raise :class:`~gloam.errors.GloamError`."""
    _check_light(light)
    size = light_size(light)
    if light.type == "directional":
        travel = _unit(np.asarray(light.direction, dtype=np.float64))
        if size <= 0:
            return travel[None].copy()
        omc = 1.0 - math.cos(math.radians(size) / 2.0)
        return _cone(travel, np.float64(omc), rng.random(n), rng.random(n))
    centre = np.asarray(light.position, dtype=np.float64)
    if size <= 0:
        return centre[None].copy()
    if receiver is None:
        dirs = _cone(np.array([0.0, 0.0, 1.0]), np.float64(2.0), rng.random(n), rng.random(n))
        return centre + dirs * (size * np.cbrt(rng.random(n)))[:, None]
    rec = np.broadcast_to(np.asarray(receiver, dtype=np.float64), (n, 3))
    dirs, t = _sphere_rays(centre, size, rec, rng.random((n, 1)), rng.random((n, 1)))
    return rec + dirs[:, 0] * t


def visibility(
    scene: Scene,
    light_index: int,
    positions: np.ndarray,
    normals: np.ndarray,
    samples: int = 256,
    seed: int = 0,
    bvh: SceneBVH | None = None,
    progress=None,
) -> np.ndarray:
    """(H, W) float32 in [0, 1]: the fraction of ``scene.lights[light_index]`` that
    each pixel's surface point sees (1 = lit, 0 = umbra).

    ``positions``, ``normals``: (H, W, 3) world positions and unit normals, as
    :meth:`gloam.Renderer.render_aovs` gives them; a pixel whose position is not
    finite has no surface and gets 1.0. ``samples`` rays per pixel (1 when the
    light has zero size); ``seed`` seeds ``numpy.random.default_rng``. ``bvh``
    reuses a :class:`SceneBVH` of this scene (built when ``None``). Lights and
    the ray offset are described in the module docstring. Objects' ``cast_shadows``
    is honoured (by the BVH); ``receive_shadows`` cannot be (a position carries no
    object): mask those pixels in the caller."""
    try:
        light = scene.lights[light_index]
    except IndexError:
        raise GloamError(
            f"light_index {light_index}: the scene has {len(scene.lights)} lights"
        ) from None
    _check_light(light)
    if int(samples) < 1:
        raise GloamError(f"samples must be at least 1, got {samples}")
    pos = np.asarray(positions, dtype=np.float64)
    nrm = np.asarray(normals, dtype=np.float64)
    if pos.ndim != 3 or pos.shape[-1] != 3 or nrm.shape != pos.shape:
        raise GloamError(
            f"positions and normals must both be (H, W, 3); got {pos.shape} and {nrm.shape}"
        )
    h, w = pos.shape[:2]
    if bvh is None:
        bvh = SceneBVH(scene)
    eps = bvh.epsilon
    rng = np.random.default_rng(seed)
    size = light_size(light)
    n = int(samples) if size > 0 else 1

    p = pos.reshape(-1, 3)
    out = np.ones(len(p), dtype=np.float32)
    pixels = np.nonzero(np.isfinite(p).all(axis=1))[0]
    nn = nrm.reshape(-1, 3)[pixels]
    length = np.linalg.norm(nn, axis=1, keepdims=True)
    good = np.isfinite(length) & (length > 0)
    nn = np.where(good, nn / np.where(good, length, 1.0), 0.0)
    origins_all = p[pixels] + eps * nn

    if light.type == "directional":
        towards = -_unit(np.asarray(light.direction, dtype=np.float64))
        omc = 1.0 - math.cos(math.radians(size) / 2.0)
    else:
        centre = np.asarray(light.position, dtype=np.float64)

    step = max(1, RAYS_PER_CALL // n)
    for start in range(0, len(pixels), step):
        o = origins_all[start : start + step]
        m = len(o)
        if n > 1:
            u1, u2 = _stratified(rng, m, n)
        if light.type == "directional":
            if n == 1:
                dirs = np.broadcast_to(towards, (m, 1, 3))
            else:
                dirs = _cone(towards, np.float64(omc), u1, u2)
            tmax = np.full((m, n), FAR)
        elif n == 1:
            to = centre - o
            dist = np.linalg.norm(to, axis=1)
            dirs = (to / np.maximum(dist, 1e-300)[:, None])[:, None, :]
            tmax = (dist - eps)[:, None]
        else:
            dirs, tmax = _sphere_rays(centre, size, o, u1, u2)
            tmax = tmax - eps
        origins = np.broadcast_to(o[:, None, :], (m, n, 3))
        hit = bvh.occluded(origins.reshape(-1, 3), dirs.reshape(-1, 3), tmax.reshape(-1))
        out[pixels[start : start + m]] = 1.0 - hit.reshape(m, n).mean(axis=1)
        if progress is not None:  # callable(pixels done, pixels in all)
            progress(start + m, len(pixels))
    return out.reshape(h, w)


def visibility_from_renderer(
    renderer,
    scene: Scene,
    light_index: int,
    samples: int = 256,
    seed: int = 0,
    width: int | None = None,
    height: int | None = None,
    camera=None,
    bvh: SceneBVH | None = None,
    progress=None,
) -> np.ndarray:
    """:func:`visibility` of the pixels of a view: renders the ``position`` and
    ``normal`` AOVs with ``renderer`` (``camera``, ``width``, ``height`` default to
    the scene's) and traces them. (H, W) float32, row 0 at the top."""
    aov = renderer.render_aovs(scene, ["position", "normal"], camera, width=width, height=height)
    return visibility(
        scene,
        light_index,
        aov["position"],
        aov["normal"],
        samples=samples,
        seed=seed,
        bvh=bvh,
        progress=progress,
    )
