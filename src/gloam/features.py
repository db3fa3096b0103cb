"""The techniques a :class:`gloam.Renderer` runs by default, by name.

Loaded by import path so that the renderer core imports no technique: adding
a technique means adding a line here (and its package), not editing the
renderer. Order matters only as a tie-break: features sort by their ``order``."""

from __future__ import annotations

import importlib

DEFAULT_FEATURES = (
    "gloam.techniques.envmap.feature:EnvMapFeature",
    "gloam.techniques.lighting.feature:LightingFeature",
    "gloam.techniques.shadows.feature:ShadowsFeature",
    "gloam.techniques.normalmap.feature:NormalMapFeature",
    "gloam.techniques.fog.feature:FogFeature",
)


def load(path: str):
    module, _, name = path.partition(":")
    return getattr(importlib.import_module(module), name)


def default_feature_classes() -> list:
    return [load(p) for p in DEFAULT_FEATURES]
