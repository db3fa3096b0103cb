"""A seeded family of soft-shadow scenes, and the metrics soft shadows are judged by.

Each scene is a ground plane, one caster and one shadowed light with a size:
casters rest on the ground or float above it, or are a tall thin pole standing
on it (contact hardening: sharp at its foot, wider along it); point and spot
lights of radius 0.1-0.8, directional lights of 0.5-5 degrees, from many
directions; the camera looks down at the caster and its shadow. The reference
is the ray-traced visibility (:mod:`.raytraced`) with ``REFERENCE_SAMPLES`` rays.

Metrics (:func:`soft_metrics`), on interior ground pixels (the visible ground,
two pixels away from anything else, facing the light, inside a spot's cone):

- ``pen_mae``: mean ``|V - V_ref|`` inside the reference penumbra (0.02 < V_ref < 0.98);
- ``area``: the penumbra's area (0.02 < V < 0.98) over the reference's;
- ``grain``: mean ``|(V - box5(V)) - (V_ref - box5(V_ref))|`` inside the reference
  penumbra: the high-frequency error (noise, stipple, banding) the reference lacks;
- ``bleed``: the share of reference-umbra pixels (V_ref < 0.02) with V > 0.2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...scene import Scene

REFERENCE_SAMPLES = 256
PENUMBRA = (0.02, 0.98)


@dataclass
class FamilyScene:
    name: str
    scene: Scene
    light: int  # index of the shadowed light
    kind: str  # "point", "spot" or "directional"
    caster: str  # "resting", "floating" or "pole"


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64)
    return v / np.linalg.norm(v)


def soft_family(n: int = 20, seed: int = 0, width: int = 192, height: int = 144,
                shadow: dict | None = None) -> list[FamilyScene]:  # fmt: skip
    """``n`` scenes (light kinds and casters in turn, everything else drawn from
    ``seed``). ``shadow``: the light's shadow settings (technique "map")."""
    rng = np.random.default_rng(seed)
    kinds = ("point", "spot", "directional")
    casters = ("resting", "floating", "pole")
    out = []
    for k in range(n):
        kind = kinds[k % 3]
        caster = casters[(k // 3 + k) % 3]
        az = rng.uniform(0, 2 * math.pi)
        el = math.radians(rng.uniform(35, 72))
        towards = np.array([math.cos(el) * math.cos(az), math.sin(el), math.cos(el) * math.sin(az)])
        if caster == "pole":
            h = rng.uniform(1.5, 2.5)
            r = rng.uniform(0.04, 0.08)
            obj = {"name": "caster", "mesh": "cylinder", "radius": r, "height": h,
                   "segments": 24, "position": [0.0, h / 2, 0.0]}  # fmt: skip
            centre = np.array([0.0, h * 0.6, 0.0])
        else:
            mesh = ("sphere", "cube", "torus")[int(rng.integers(3))]
            size = rng.uniform(0.5, 1.0)
            lift = 0.0 if caster == "resting" else rng.uniform(0.4, 1.4)
            if mesh == "sphere":
                obj = {"mesh": "sphere", "radius": size / 2, "segments": 48, "rings": 24}
                half = size / 2
            elif mesh == "cube":
                obj = {
                    "mesh": "cube",
                    "size": size,
                    "rotation": [0.0, float(rng.uniform(0, 90)), 0.0],
                }
                half = size / 2
            else:
                tilt = float(rng.uniform(-30, 30))
                obj = {"mesh": "torus", "radius": size / 2, "tube": size / 6, "segments": 48,
                       "rings": 16, "rotation": [tilt, 0.0, 0.0]}  # fmt: skip
                half = size / 6 + abs(math.sin(math.radians(obj["rotation"][0]))) * size / 2
            obj.update(name="caster", position=[0.0, half + lift, 0.0])
            centre = np.array([0.0, half + lift, 0.0])
        light: dict = {"intensity": 1.0}
        sh = {"technique": "map", "size": 2048, **(shadow or {})}
        if kind == "directional":
            light.update(type="directional", direction=list(-towards),
                         angle=float(rng.uniform(0.5, 5.0)))  # fmt: skip
        else:
            dist = rng.uniform(3.5, 6.0)
            pos = centre + towards * dist
            light.update(type=kind, position=list(pos), radius=float(rng.uniform(0.1, 0.8)))
            if kind == "spot":
                light.update(target=list(centre * [1, 0, 1]), inner=50.0, outer=60.0)
        light["shadow"] = sh
        # the shadow's far end on the ground, along the light's rays through the top
        top = centre + np.array([0, centre[1] * 0.5, 0])
        tip = top - towards * (top[1] / towards[1])
        look = (tip * 0.6) * np.array([1, 0, 1])
        cam_az = az + math.pi + rng.uniform(-1.2, 1.2)
        cam_el = math.radians(rng.uniform(45, 70))
        reach = float(np.linalg.norm(tip)) + 2.0
        cam = look + reach * 1.3 * np.array(
            [
                math.cos(cam_el) * math.cos(cam_az),
                math.sin(cam_el),
                math.cos(cam_el) * math.sin(cam_az),
            ]
        )
        data = {
            "render": {"width": width, "height": height, "samples": 1},
            "camera": {"position": list(cam), "target": list(look), "fov": 45.0},
            "lights": [{"type": "ambient", "intensity": 0.2}, light],
            "objects": [{"name": "ground", "mesh": "plane", "size": 30.0}, obj],
        }
        from ...scene_file import scene_from_dict

        s = scene_from_dict(data, source=f"<soft family {seed}:{k}>")
        out.append(FamilyScene(f"{k:02d}-{kind}-{caster}", s, 1, kind, caster))
    return out


def slab_family(n: int = 12, seed: int = 0, width: int = 160, height: int = 120,
                shadow: dict | None = None) -> list[FamilyScene]:  # fmt: skip
    """``n`` scenes of a thick caster floating under a large, high light: a box of
    side 0.6-1.0 lifted 0.5-1.2 above the ground, turned about the vertical, a
    point or spot light (in turn) of radius 0.5-0.8 at 60-80 degrees of elevation,
    3-4.5 away. Where the light's centre is over the box and its rim beyond a
    side, that side's lower edge, which a depth buffer of the near faces does not
    hold, casts the inner edge of the penumbra: the case a single depth layer
    gets wrong (part of the umbra lit). The light's shadow is ``shadow`` (technique
    "map")."""
    from ...scene_file import scene_from_dict

    rng = np.random.default_rng(seed)
    out = []
    for k in range(n):
        size = rng.uniform(0.6, 1.0)
        lift = rng.uniform(0.5, 1.2)
        centre = np.array([0.0, lift + size / 2, 0.0])
        az = rng.uniform(0, 2 * math.pi)
        el = math.radians(rng.uniform(60, 80))
        towards = np.array([math.cos(el) * math.cos(az), math.sin(el), math.cos(el) * math.sin(az)])
        kind = ("point", "spot")[k % 2]
        light: dict = {"type": kind, "position": list(centre + towards * rng.uniform(3.0, 4.5)),
                       "radius": float(rng.uniform(0.5, 0.8)), "intensity": 1.0,
                       "shadow": {"technique": "map", "size": 2048, **(shadow or {})}}  # fmt: skip
        if kind == "spot":
            light.update(target=list(centre * [1, 0, 1]), inner=50.0, outer=60.0)
        look = -towards * np.array([1, 0, 1]) * lift
        cam_az = az + math.pi + rng.uniform(-0.8, 0.8)
        cam = look + 4.5 * np.array(
            [math.cos(0.9) * math.cos(cam_az), math.sin(0.9), math.cos(0.9) * math.sin(cam_az)]
        )
        data = {
            "render": {"width": width, "height": height, "samples": 1},
            "camera": {"position": list(cam), "target": list(look), "fov": 50.0},
            "lights": [{"type": "ambient", "intensity": 0.2}, light],
            "objects": [
                {"name": "ground", "mesh": "plane", "size": 30.0},
                {"name": "caster", "mesh": "cube", "size": float(size),
                 "rotation": [0.0, float(rng.uniform(0, 90)), 0.0], "position": list(centre)},
            ],
        }  # fmt: skip
        s = scene_from_dict(data, source=f"<slab family {seed}:{k}>")
        out.append(FamilyScene(f"slab{k:02d}-{kind}", s, 1, kind, "floating"))
    return out


def box5(a: np.ndarray) -> np.ndarray:
    """5 x 5 box filter (edges replicated)."""
    p = np.pad(np.asarray(a, dtype=np.float64), 2, mode="edge")
    c = p.cumsum(0).cumsum(1)
    c = np.pad(c, ((1, 0), (1, 0)))
    h, w = a.shape
    return (c[5 : 5 + h, 5 : 5 + w] - c[:h, 5 : 5 + w] - c[5 : 5 + h, :w] + c[:h, :w]) / 25.0


def erode(mask: np.ndarray, r: int = 2) -> np.ndarray:
    """Pixels whose (2r+1)^2 neighbourhood is all in ``mask``."""
    m = np.pad(mask, r, constant_values=False)
    out = np.ones_like(mask)
    h, w = mask.shape
    for dy in range(2 * r + 1):
        for dx in range(2 * r + 1):
            out &= m[dy : dy + h, dx : dx + w]
    return out


def interior_ground(renderer, fam: FamilyScene) -> np.ndarray:
    """The judged pixels: visible ground, two pixels from anything else, facing
    the light, inside a spot's cone (the reference ignores the cone)."""
    s = fam.scene
    aov = renderer.render_aovs(s, ["position", "normal"])
    pos, nrm = aov["position"], aov["normal"]
    ground = (np.abs(np.nan_to_num(pos[..., 1], nan=1.0)) < 1e-3) & (nrm[..., 1] > 0.99)
    m = erode(ground, 2)
    light = s.lights[fam.light]
    if light.type == "spot":
        d = np.nan_to_num(pos) - np.asarray(light.position)
        d /= np.linalg.norm(d, axis=-1, keepdims=True)
        m &= d @ np.asarray(light.axis()) > math.cos(math.radians(light.outer))
    return m


def soft_metrics(vis: np.ndarray, ref: np.ndarray, mask: np.ndarray) -> dict[str, float]:
    """pen_mae, area, grain, bleed (module docstring) of ``vis`` against ``ref``."""
    lo, hi = PENUMBRA
    v, r = np.asarray(vis, np.float64), np.asarray(ref, np.float64)
    pen_ref = mask & (r > lo) & (r < hi)
    pen = mask & (v > lo) & (v < hi)
    umbra = mask & (r < lo)
    n_ref = int(pen_ref.sum())
    hf = np.abs((v - box5(v)) - (r - box5(r)))
    return {
        "pen_mae": float(np.abs(v - r)[pen_ref].mean()) if n_ref else 0.0,
        "area": float(pen.sum() / n_ref) if n_ref else 1.0,
        "grain": float(hf[pen_ref].mean()) if n_ref else 0.0,
        "bleed": float((v[umbra] > 0.2).mean()) if umbra.any() else 0.0,
        "penumbra_pixels": n_ref,
        "umbra_pixels": int(umbra.sum()),
    }


def evaluate(renderer, fam: FamilyScene, filt: str, ref=None, mask=None, extra=None,
             rays: int = REFERENCE_SAMPLES):
    """(metrics, visibility, reference, mask) of one scene with the light's filter
    set to ``filt`` ("hard", "pcf", "pcss", "vsm", "evsm", "msm"); the reference,
    where not given, from ``rays`` rays per pixel."""
    from .raytraced import visibility_from_renderer

    s = fam.scene.model_copy(deep=True)
    light = s.lights[fam.light]
    light.shadow = light.shadow.model_copy(update={"filter": filt, **(extra or {})})
    if mask is None:
        mask = interior_ground(renderer, fam)
    if ref is None:
        ref = visibility_from_renderer(renderer, fam.scene, fam.light, rays, seed=1)
    vis = renderer.render_aovs(s, ["visibility"])[f"visibility{fam.light}"]
    return soft_metrics(vis, ref, mask), vis, ref, mask
