"""Scene edits several commands share: the scene with its fog mode replaced
(``--fog``, the viewer's G key), with one light's shadow technique replaced
(``gloam compare``, the viewer's T and Y keys), without its environment map
(the viewer's N key). Each returns a copy; the scene given is not changed."""

from __future__ import annotations

import numpy as np
from pydantic import ValidationError

from .constants import MAX_TAPS
from .errors import GloamError, SceneError
from .scene import Fog, Scene, Shadow


def apply_fog_override(scene, mode: str | None):
    """``--fog MODE``: the scene with its fog mode replaced (other fog keys kept)."""
    if mode is None:
        return scene
    s = scene.model_copy(deep=True)
    if mode == "none":
        s.fog = None
        return s
    keys = s.fog.model_dump(exclude_unset=True) if s.fog is not None else {}
    if mode in ("height", "volumetric"):
        keys.pop("table", None)  # a table serves linear, exp and exp2 only
    try:
        s.fog = Fog(**{**keys, "mode": mode})
    except ValidationError as exc:
        err = exc.errors()[0]
        raise GloamError(f"{scene.source}: --fog {mode}: {err['msg']}") from None
    except SceneError as exc:
        raise GloamError(
            f"{scene.source}: --fog {mode}: {str(exc).removeprefix('Fog: ')}"
        ) from None
    return s


def planar_receiver(scene: Scene, light_index: int) -> str | None:
    """The light's planar receiver, else the largest visible plane object."""
    sh = scene.lights[light_index].shadow
    if sh is not None and sh.receiver is not None:
        return sh.receiver
    planes = [
        o
        for o in scene.objects
        if isinstance(o.mesh, str) and o.mesh == "plane" and o.visible and o.name
    ]
    if not planes:
        return None
    return max(planes, key=lambda o: o.size * float(np.prod(o.scale))).name


def with_technique(scene: Scene, light_index: int, technique: str) -> Scene | None:
    """A copy of ``scene`` with the light's shadow set to ``technique`` (None: planar
    without a receiver)."""
    s = scene.model_copy(deep=True)
    light = s.lights[light_index]
    base = light.shadow.model_dump(exclude_unset=True) if light.shadow else {}
    for key in ("technique", "filter", "receiver", "darkness"):
        base.pop(key, None)
    if technique == "planar":
        receiver = planar_receiver(scene, light_index)
        if receiver is None:
            return None
        base.update(technique="planar", receiver=receiver)
    elif technique == "raytraced":
        base.update(technique="raytraced")
    else:
        base.update(technique="map", filter=technique)
    if technique in ("hard", "pcf", "pcss", "planar", "vsm", "evsm", "msm"):
        base["samples"] = min(base.get("samples", 16), MAX_TAPS)
    light.shadow = Shadow(**base)
    return s


def with_shadows(scene: Scene, technique: str, filter_: str | None = None) -> Scene:
    """A copy with every non-ambient light's shadow set: ``none``, ``map`` (with
    ``filter_``), ``planar`` (onto the largest named plane, if any) or
    ``raytraced`` (4 rays: interactive)."""
    s = scene.model_copy(deep=True)
    for i, light in enumerate(s.lights):
        if light.type == "ambient":
            continue
        if technique == "none":
            light.shadow = None
        elif technique == "planar":
            receiver = planar_receiver(s, i)
            light.shadow = Shadow(technique="planar", receiver=receiver) if receiver else None
        elif technique == "raytraced":
            light.shadow = Shadow(technique="raytraced", samples=4)
        else:
            light.shadow = Shadow(technique="map", filter=filter_ or "pcf")
    return s


def with_map_filter(scene: Scene, filter_: str) -> Scene:
    """A copy whose shadow-buffer lights use ``filter_``."""
    s = scene.model_copy(deep=True)
    for light in s.lights:
        sh = getattr(light, "shadow", None)
        if sh is not None and sh.technique == "map":
            update: dict[str, object] = {"filter": filter_}
            if filter_ in ("pcf", "pcss"):
                update["samples"] = min(sh.samples, MAX_TAPS)
            light.shadow = sh.model_copy(update=update)
    return s


def without_environment(scene: Scene) -> Scene:
    """A copy without its environment map (objects reflecting it turn matte)."""
    s = scene.model_copy(deep=True)
    if s.environment is not None:
        s.environment = None
        for o in s.objects:
            if o.material.env == "scene":
                o.material.reflect = o.material.refract = 0.0
    return s
