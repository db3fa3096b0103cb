"""Blinn-Phong lighting: the lecture's ambient + diffuse + specular, per light
(``shaders/lighting/``), as the ``shade`` plug of the camera pass."""
