"""Every integer Python and GLSL share, in one place.

The shaders do not spell these numbers: :func:`glsl_header` turns this module
into ``#define``s that every program starts with (``shaderlib.compose``), so a
value changed here changes in both languages at once. ``tests/test_core.py``
checks that no shader hard-codes a value a name exists for.
"""

from __future__ import annotations

from enum import IntEnum


class FogMode(IntEnum):
    """``[fog] mode`` -> the ``FOG_MODE`` define."""

    LINEAR = 0
    EXP = 1
    EXP2 = 2
    HEIGHT = 3
    VOLUMETRIC = 4


class ShadowFilter(IntEnum):
    """``shadow.filter`` of a shadow-buffer light -> ``SHADOW_FILTER_k``."""

    HARD = 0
    PCF = 1
    PCSS = 2
    VSM = 3
    EVSM = 4
    MSM = 5


class EnvKind(IntEnum):
    """The environment map's kind -> ``ENV_KIND``."""

    CUBE = 0
    SPHERE = 1
    EQUIRECT = 2


class EnvBlend(IntEnum):
    """``material.env_blend``: how reflection and refraction meet the lit colour."""

    MIX = 0
    MULTIPLY = 1
    ADD = 2


class EnvFlag(IntEnum):
    """Bits of ``u_env_flags`` (the blend sits at ENV_BLEND_SHIFT)."""

    FRESNEL = 1
    SOLID = 8


ENV_BLEND_SHIFT = 1

#: ``u_light_shadow_slot[i]``: >= 0 a shadow-buffer slot; SHADOW_SLOT_NONE no
#: shadow; <= SHADOW_SLOT_SCREEN channel SHADOW_SLOT_SCREEN - code of the screen
#: visibility texture (planar, ray-traced)
SHADOW_SLOT_NONE = -1
SHADOW_SLOT_SCREEN = -2

#: taps of the PCF / PCSS filters (the Poisson disk's size)
MAX_TAPS = 32
#: lights with a shadow buffer per frame (one slot each)
MAX_SHADOW_MAPS = 4
#: lights with screen visibility (planar, ray-traced) per frame: RGBA channels
MAX_SCREEN_LIGHTS = 4
#: non-ambient lights per scene
MAX_LIGHTS = 16
#: views of a point light's shadow buffer (a 3 x 2 atlas of cube faces)
CUBE_VIEWS = 6
#: exponential variance shadow maps: the positive and negative warps' exponents
#: (32-bit float moments: e^(2 * 40) stays below the float range)
EVSM_POSITIVE = 40
EVSM_NEGATIVE = 8

#: bits of an object's flags (the per-object record, core/object.glsl)
OBJECT_DOUBLE_SIDED = 1
OBJECT_RECEIVE_SHADOWS = 2
OBJECT_FOG = 4

ENUMS = (FogMode, ShadowFilter, EnvKind, EnvBlend, EnvFlag)
_PREFIX = {
    FogMode: "FOG",
    ShadowFilter: "FILTER",
    EnvKind: "ENV",
    EnvBlend: "ENV_BLEND",
    EnvFlag: "ENV_FLAG",
}
CONSTANTS = {
    "ENV_BLEND_SHIFT": ENV_BLEND_SHIFT,
    "SHADOW_SLOT_NONE": SHADOW_SLOT_NONE,
    "SHADOW_SLOT_SCREEN": SHADOW_SLOT_SCREEN,
    "MAX_TAPS": MAX_TAPS,
    "MAX_SHADOW_MAPS": MAX_SHADOW_MAPS,
    "MAX_SCREEN_LIGHTS": MAX_SCREEN_LIGHTS,
    "MAX_LIGHTS": MAX_LIGHTS,
    "CUBE_VIEWS": CUBE_VIEWS,
    "EVSM_POSITIVE": EVSM_POSITIVE,
    "EVSM_NEGATIVE": EVSM_NEGATIVE,
    "OBJECT_DOUBLE_SIDED": OBJECT_DOUBLE_SIDED,
    "OBJECT_RECEIVE_SHADOWS": OBJECT_RECEIVE_SHADOWS,
    "OBJECT_FOG": OBJECT_FOG,
}


def glsl_names() -> dict[str, int]:
    """Every shared name and its value, as the shaders see them."""
    out = {f"{_PREFIX[e]}_{m.name}": int(m) for e in ENUMS for m in e}
    out.update(CONSTANTS)
    return out


def glsl_header() -> str:
    """The ``#define`` lines every program gets (after ``#version``)."""
    return "\n".join(f"#define {k} {v}" for k, v in glsl_names().items())
