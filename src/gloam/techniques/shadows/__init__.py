"""Shadows: the lecture's three methods.

- ``planar``: projective shadows onto a plane (``planar.py``, matrices are public API),
- ``map``: the shadow buffer for directional, spot and point lights, with hard,
  PCF and PCSS filters (``maps.py``),
- ``raytraced``: the Embree reference every approximation is measured against
  (``raytraced.py``).
"""

from .planar import ground_shadow_matrix, planar_shadow_matrix

__all__ = ["ground_shadow_matrix", "planar_shadow_matrix"]
