"""Environment mapping: cube maps, sphere maps and lat-long maps.

- :mod:`gloam.techniques.envmap.mapping`: direction <-> texture coordinates for each kind
  (numpy; the reference the GLSL samplers are tested against), including the
  lecture's cube-map convention and its worked example;
- :mod:`gloam.techniques.envmap.io`: reading (six faces, crosses, equirect, sphere maps,
  Radiance .hdr) and writing layouts;
- :mod:`gloam.techniques.envmap.gpu`: textures, the sampler probe and capture (GL);
- :mod:`gloam.techniques.envmap.convert`: conversions between layouts and capture to files.
"""

from .io import EnvImage, load_env, read_hdr
from .mapping import (
    FACES,
    cube_to_direction,
    direction_to_cube,
    direction_to_equirect,
    direction_to_sphere,
    equirect_to_direction,
    reflect,
    sphere_to_direction,
)

__all__ = [
    "FACES",
    "EnvImage",
    "cube_to_direction",
    "direction_to_cube",
    "direction_to_equirect",
    "direction_to_sphere",
    "equirect_to_direction",
    "load_env",
    "read_hdr",
    "reflect",
    "sphere_to_direction",
]
