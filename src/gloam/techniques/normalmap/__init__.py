"""Normal mapping: the reference functions (:mod:`.reference`: tangents,
encoding, height maps, glTF tangents) and the feature (:mod:`.feature`)."""

from ...meshes import gltf_tangents
from .reference import (
    decode_normals,
    encode_normals,
    generate_tangents,
    height_to_normal,
    read_height,
    with_tangents,
)

__all__ = [
    "decode_normals",
    "encode_normals",
    "generate_tangents",
    "gltf_tangents",
    "height_to_normal",
    "read_height",
    "with_tangents",
]
