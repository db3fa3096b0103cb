"""Fog: the lecture's blend ``c = f c_surface + (1 - f) c_fog``, and its passes.

The numpy functions here are the reference the GPU path (``fog.glsl``,
``volumetric.frag``) is tested against:

- :func:`fog_factor`: the lecture's three models, f clamped to [0, 1] --
  linear ``(end - z) / (end - start)``, exp ``exp(-d z)``, exp2 ``exp(-(d z)^2)``;
- :func:`fog_distance`: z as ``"radial"`` (Euclidean distance to the eye) or
  ``"planar"`` (``|z_eye|``, the distance along the camera axis);
- :func:`fog_table`: f tabulated over distance (the lecture's "fog
  optimizations"), looked up with linear interpolation;
- :func:`height_fog_factor`: density ``d exp(-b (y - h0))`` integrated in closed
  form along the view ray (``f = exp(-optical depth)``);
- :func:`henyey_greenstein` and :func:`homogeneous_inscatter`: single scattering
  in a homogeneous medium lit by a directional light, the closed form the
  volumetric ray march must reproduce when nothing occludes the light.

Units of in-scattering: gloam's lights carry no 1/pi (a white surface facing a
light of intensity 1 is white, see docs/scene-format.md), so in-scattered
radiance carries the same factor pi: ``pi p(theta) sigma_s E`` per unit length.
An optically thick, isotropic, fully lit fog of albedo 1 is then a quarter as
bright as a white wall facing the same light, as it is physically.

The GPU side is :mod:`gloam.techniques.fog.feature` and ``shaders/fog/``.
"""

from __future__ import annotations

import math

import numpy as np

from ...constants import FogMode

MODES = {m.name.lower(): int(m) for m in FogMode}
TABLE_SIZE = 256
#: the table covers distances up to where f has fallen below this (exp, exp2)
TABLE_EPSILON = 1.0 / 1024.0


def fog_factor(distance, mode: str, start: float = 0.0, end: float = 50.0, density: float = 0.05):
    """The lecture's fog factor f in [0, 1] (1 = no fog) at ``distance`` (array-like)."""
    z = np.asarray(distance, dtype=np.float64)
    if mode == "linear":
        if end <= start:
            raise ValueError("linear fog needs end > start")
        f = (end - z) / (end - start)
    elif mode == "exp":
        f = np.exp(-density * z)
    elif mode == "exp2":
        f = np.exp(-((density * z) ** 2))
    else:
        raise ValueError(f"fog_factor: mode must be linear, exp or exp2, not {mode!r}")
    return np.clip(f, 0.0, 1.0)


def fog_distance(points, eye, forward, kind: str = "radial"):
    """z for fog: ``radial`` |P - eye| or ``planar`` (P - eye) . forward (= |z_eye|)."""
    d = np.asarray(points, dtype=np.float64) - np.asarray(eye, dtype=np.float64)
    if kind == "radial":
        return np.linalg.norm(d, axis=-1)
    if kind == "planar":
        fw = np.asarray(forward, dtype=np.float64)
        return np.abs(d @ (fw / np.linalg.norm(fw)))
    raise ValueError(f"fog_distance: kind must be radial or planar, not {kind!r}")


def table_range(mode: str, start: float, end: float, density: float) -> float:
    """The distance the table spans: f is constant beyond it (0 for linear, and
    below :data:`TABLE_EPSILON` for exp and exp2)."""
    if mode == "linear":
        return float(end)
    if density <= 0.0:
        return 1.0
    x = math.log(1.0 / TABLE_EPSILON)
    return float(x / density if mode == "exp" else math.sqrt(x) / density)


def fog_table(mode: str, start=0.0, end=50.0, density=0.05, size: int = TABLE_SIZE):
    """(values, range): f at ``size`` distances evenly spaced over [0, range]."""
    rng = table_range(mode, start, end, density)
    z = np.linspace(0.0, rng, size)
    return fog_factor(z, mode, start, end, density).astype(np.float32), rng


def table_lookup(table: np.ndarray, rng: float, distance):
    """What the GPU's linear-filtered table fetch returns (for tests)."""
    z = np.clip(np.asarray(distance, dtype=np.float64) / rng, 0.0, 1.0) * (len(table) - 1)
    i = np.minimum(np.floor(z).astype(int), len(table) - 2)
    t = z - i
    return table[i] * (1 - t) + table[i + 1] * t


def height_optical_depth(eye, points, density: float, falloff: float, base_height: float):
    """Optical depth from ``eye`` to ``points`` through ``density exp(-falloff (y - base))``."""
    e = np.asarray(eye, dtype=np.float64)
    d = np.asarray(points, dtype=np.float64) - e
    length = np.linalg.norm(d, axis=-1)
    x = falloff * d[..., 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        g = np.where(np.abs(x) < 1e-5, 1.0 - 0.5 * x, -np.expm1(-x) / x)
    return density * np.exp(-falloff * (e[1] - base_height)) * length * g


def height_fog_factor(eye, points, density: float, falloff: float, base_height: float = 0.0):
    """f = exp(-optical depth) for height fog (Filament's closed form)."""
    return np.exp(-height_optical_depth(eye, points, density, falloff, base_height))


def henyey_greenstein(cos_theta, g: float):
    """Henyey-Greenstein phase function (per steradian); cos_theta between the
    light's travel direction and the scattered ray's."""
    c = np.asarray(cos_theta, dtype=np.float64)
    return (1 - g * g) / (4 * math.pi * (1 + g * g - 2 * g * c) ** 1.5)


def homogeneous_inscatter(distance, density: float, albedo: float, g: float, cos_theta, radiance):
    """Single scattering of a directional light (``radiance``: linear RGB) along a
    view ray of length ``distance`` in a homogeneous medium of extinction
    ``density``, nothing occluding the light. Returns (in-scattered RGB,
    transmittance): ``pi p sigma_s E (1 - exp(-sigma_t d)) / sigma_t``, ``exp(-sigma_t d)``.
    ``cos_theta`` = dot(view direction, direction towards the light)."""
    d = np.asarray(distance, dtype=np.float64)
    t = np.exp(-density * d)
    p = henyey_greenstein(cos_theta, g)
    path = d if density == 0.0 else (1 - t) / density
    scatter = math.pi * albedo * density * p * path
    return np.asarray(scatter)[..., None] * np.asarray(radiance, dtype=np.float64), t


def sky_transmittance(mode: str, density: float, eye_height: float = 0.0,
                      falloff: float = 0.5, base_height: float = 0.0,
                      march: float = 100.0) -> float:  # fmt: skip
    """The largest fraction of the background that shows through the fog, over all
    view directions (what ``fog/fog_sky.glsl`` leaves of the sky): 0 for linear, exp
    and exp2 (f = 0 at infinite distance); height fog looking straight up from the
    eye (the thinnest way out); volumetric over the sky's march length ``march``
    (``max_distance``, else the camera's far plane), ``exp(-density march)``."""
    if mode in ("linear", "exp", "exp2"):
        return 0.0
    if mode == "height":
        return math.exp(-density * math.exp(-falloff * (eye_height - base_height)) / falloff)
    return math.exp(-density * march)
