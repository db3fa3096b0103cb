"""The lecture's techniques, one package each: its feature (how it plugs into
the renderer), its passes and its numpy reference functions; its GLSL is in
``gloam/shaders/<technique>/``.

- :mod:`.lighting`: Blinn-Phong lighting;
- :mod:`.shadows`: planar shadows, the shadow buffer, ray-traced shadows;
- :mod:`.fog`: linear, exp, exp2, height and volumetric fog;
- :mod:`.envmap`: cube, sphere and lat-long environment maps;
- :mod:`.normalmap`: normal mapping.
"""
