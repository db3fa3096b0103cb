"""gloam: real-time rendering of the classic lighting techniques, headless on OpenGL.

>>> import gloam
>>> scene = gloam.load_scene("examples/reference.toml")
>>> image = gloam.render(scene)            # (H, W, 3) uint8, row 0 at the top
"""

from __future__ import annotations

from .errors import (
    GloamError,
    GloamWarning,
    GLStateError,
    GLUnavailableError,
    OutputError,
    SceneError,
    ShaderCompileError,
)
from .images import save_image
from .renderer import Renderer
from .scene import (
    AmbientLight,
    Animation,
    Camera,
    DirectionalLight,
    Environment,
    Fog,
    Keyframe,
    Material,
    PointLight,
    RenderSettings,
    Scene,
    SceneObject,
    Shadow,
    SpotLight,
)
from .scene_file import load_scene, save_scene, scene_from_dict

__version__ = "0.1.0"


def render(scene, camera=None, *, width=None, height=None, samples=None, backend=None,
           device=None, require_gpu=None):  # fmt: skip
    """Render a scene (a :class:`Scene` or a path to a scene file) once.

    Returns an (H, W, 3) uint8 sRGB array, row 0 at the top. For many frames,
    keep a :class:`Renderer` instead (it keeps its context and resources).
    ``device``, ``require_gpu``: as for :class:`Renderer`."""
    if not isinstance(scene, Scene):
        scene = load_scene(scene)
    with Renderer(backend, device=device, require_gpu=require_gpu) as r:
        return r.render(scene, camera, width=width, height=height, samples=samples)


__all__ = [
    "AmbientLight",
    "Animation",
    "Camera",
    "DirectionalLight",
    "Environment",
    "Fog",
    "GLUnavailableError",
    "GloamError",
    "GloamWarning",
    "Keyframe",
    "Material",
    "OutputError",
    "PointLight",
    "RenderSettings",
    "Renderer",
    "Scene",
    "SceneError",
    "SceneObject",
    "ShaderCompileError",
    "Shadow",
    "GLStateError",
    "SpotLight",
    "load_scene",
    "render",
    "save_image",
    "save_scene",
    "scene_from_dict",
]
