"""Override keys: dotted paths into a scene file's own keys, set in its data
before it is validated (``gloam batch``'s job overrides, ``--set`` on the
command line, :func:`gloam.load_scene`'s ``overrides``).

``camera.position``, ``lights[1].shadow.filter``, ``objects[2].material.reflect``
or ``objects.NAME.position`` (an object by its ``name``), ``render.width``. Two
keys exist only here: ``camera.orbit`` (degrees about the camera target, around
+Y, from the file's camera position) and ``camera.elevation`` (degrees above the
target's horizontal plane, keeping the distance and the azimuth).
"""

from __future__ import annotations

import copy
import math
import re

import numpy as np

from .errors import GloamError
from .validation import clip

#: keys that move the camera rather than set a scene key
SWEEP_ONLY = ("camera.orbit", "camera.elevation")
_PART = re.compile(r"([A-Za-z_][A-Za-z0-9_-]*)((?:\[\d+\])*)")


def copy_data(value):
    """A deep copy of TOML data (dicts, lists, scalars), several times faster
    than copy.deepcopy; anything else goes through copy.deepcopy."""
    if isinstance(value, dict):
        return {k: copy_data(v) for k, v in value.items()}
    if isinstance(value, list):
        return [copy_data(v) for v in value]
    if value is None or isinstance(value, str | int | float | bool):
        return value
    return copy.deepcopy(value)


def split_key(path: str, where: str, error: type[GloamError] = GloamError) -> list:
    """``lights[1].shadow.filter`` -> ["lights", 1, "shadow", "filter"]."""
    out: list = []
    for part in path.split("."):
        m = _PART.fullmatch(part)
        if m is None:
            raise error(f"{where}: override key {clip(path)!r}: not a key path")
        out.append(m.group(1))
        out += [int(i) for i in re.findall(r"\[(\d+)\]", m.group(2))]
    return out


def set_key(data: dict, path: str, value, where: str,
            error: type[GloamError] = GloamError) -> None:  # fmt: skip
    """Set ``path`` in scene data; ``objects.NAME`` picks an object by name."""
    parts = split_key(path, where, error)
    node = data
    for k in range(len(parts) - 1):  # parts[k + 1] may become an index (objects.NAME)
        part, nxt = parts[k], parts[k + 1]
        if isinstance(part, int):
            if not isinstance(node, list) or part >= len(node):
                n = len(node) if isinstance(node, list) else 0
                raise error(f"{where}: override {clip(path)!r}: index {part} is beyond "
                            f"the {n} item(s) there")  # fmt: skip
            node = node[part]
            continue
        if not isinstance(node, dict):
            raise error(f"{where}: override {clip(path)!r}: {part!r} is not a table")
        if part == "objects" and isinstance(nxt, str) and k == 0:
            objs = node.get("objects", [])
            named = [o for o in objs if isinstance(o, dict) and o.get("name") == nxt]
            if not named:
                names = ", ".join(str(o.get("name")) for o in objs if o.get("name")) or "none"
                raise error(f"{where}: override {clip(path)!r}: no object named {nxt!r} "
                            f"(named objects: {names})")  # fmt: skip
            parts[k + 1] = objs.index(named[0])
            node = objs
            continue
        if part not in node:
            node[part] = [] if isinstance(nxt, int) else {}
        node = node[part]
    last = parts[-1]
    if isinstance(last, int):
        if not isinstance(node, list) or last >= len(node):
            raise error(f"{where}: override {clip(path)!r}: index {last} is out of range")
        node[last] = value
    elif isinstance(node, dict):
        node[last] = value
    else:
        raise error(f"{where}: override {clip(path)!r}: not a table")


def _camera_moves(data: dict, orbit, elevation, where: str, error) -> None:
    cam = data.setdefault("camera", {})
    from .scene import Camera

    defaults = Camera()
    pos = np.asarray(cam.get("position", defaults.position), float)
    tgt = np.asarray(cam.get("target", defaults.target), float)
    d = pos - tgt
    dist = float(np.linalg.norm(d))
    if dist == 0:
        raise error(f"{where}: camera.orbit/elevation: the camera is at its target")
    azimuth = math.atan2(d[0], d[2])
    elev = math.asin(max(-1.0, min(1.0, d[1] / dist)))
    if orbit is not None:
        azimuth += math.radians(_number(orbit, "camera.orbit", where, error))
    if elevation is not None:
        elev = math.radians(_number(elevation, "camera.elevation", where, error))
        if abs(elev) >= math.pi / 2:
            raise error(f"{where}: camera.elevation: expected a value in (-90, 90)")
    ce = math.cos(elev)
    new = tgt + dist * np.array([ce * math.sin(azimuth), math.sin(elev), ce * math.cos(azimuth)])
    cam["position"] = [round(float(v), 12) for v in new]


def _number(value, key: str, where: str, error) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise error(f"{where}: {key}: expected a number, got {clip(repr(value))}")
    return float(value)


def apply_overrides(data: dict, overrides: dict, where: str,
                    error: type[GloamError] = GloamError) -> dict:  # fmt: skip
    """A copy of scene data with the overrides set (camera.orbit and
    camera.elevation applied last, to the overridden camera)."""
    out = copy_data(data)
    if not isinstance(overrides, dict):
        raise error(f"{where}: overrides: expected a table of key = value")
    for key, value in overrides.items():
        if key not in SWEEP_ONLY:
            set_key(out, str(key), copy_data(value), where, error)
    if any(k in overrides for k in SWEEP_ONLY):
        _camera_moves(out, overrides.get("camera.orbit"), overrides.get("camera.elevation"), where,
                      error)  # fmt: skip
    return out
