"""Fog: the lecture's linear, exp and exp2 models (radial or planar distance, a
table), height fog and volumetric fog. :mod:`.reference` has the formulas in
numpy (the truth the GPU is tested against); :mod:`.feature` the passes."""

from .reference import (
    MODES,
    fog_distance,
    fog_factor,
    fog_table,
    height_fog_factor,
    height_optical_depth,
    henyey_greenstein,
    homogeneous_inscatter,
    sky_transmittance,
    table_lookup,
    table_range,
)

__all__ = [
    "MODES",
    "fog_distance",
    "fog_factor",
    "fog_table",
    "height_fog_factor",
    "height_optical_depth",
    "henyey_greenstein",
    "homogeneous_inscatter",
    "sky_transmittance",
    "table_lookup",
    "table_range",
]
