"""The feature protocol: how a technique plugs into the renderer.

The renderer runs a fixed list of generic passes over prepared draws and names
no technique. A :class:`Feature` (shadows, fog, environment mapping, normal
mapping, Blinn-Phong lighting itself) says whether it takes part in a frame,
runs and caches its own pre-passes, and contributes to the passes:

- ``prepare(frame)``: its pre-passes (shadow buffers, captures, the fog march),
  through the frame's API (:meth:`Frame.draw_batches`, :meth:`Frame.subview`,
  :meth:`Frame.aovs`); it keeps what it made in ``frame.data[self.name]``;
- ``contribute(frame, pass_name)``: the defines and GLSL plugs it adds to every
  program of a pass (``"forward"``, ``"visibility"``, ``"aov"``, ``"sky"``...);
- ``bind(frame, program, pass_name)``: its uniforms and textures, once per
  program and frame (textures at units from ``frame.units``);
- ``draw_contribution(scene, index, obj, part)``: what one draw needs from it,
  decided once when the draw is prepared (a normal map's texture and defines,
  a mesh with tangents); ``dynamic=True`` asks for ``draw_frame`` and
  ``bind_draw`` every frame (an environment captured per frame);
- ``release()``: its GL resources (the renderer calls it on close).

Every method has a no-op default, so a feature implements only what it uses.
``order`` sorts features: it is also the order of their ``color`` hooks.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..shaderlib import Plug


@dataclass
class Contribution:
    """Defines and plugs a feature adds to a pass's programs (or to one draw's)."""

    defines: dict[str, object] = field(default_factory=dict)
    plugs: tuple[Plug, ...] = ()


@dataclass
class DrawContribution(Contribution):
    """A feature's part in one prepared draw.

    ``textures``: uniform name -> texture, bound for this draw (at the unit the
    frame assigns to that name); ``mesh``: (key, function) turning the mesh part
    into the one to draw (e.g. with tangents), cached by key; ``key``: anything
    that must keep this draw out of other draws' instanced batches; ``dynamic``:
    call ``draw_frame``/``bind_draw`` every frame; ``passes``: where it applies."""

    textures: dict[str, object] = field(default_factory=dict)
    mesh: tuple[object, object] | None = None
    key: object = None
    dynamic: bool = False
    passes: frozenset[str] = frozenset({"forward", "visibility", "aov"})


class Feature:
    """A technique plugged into the renderer (see the module docstring)."""

    name = "feature"
    order = 50

    def __init__(self, renderer) -> None:
        self.renderer = renderer

    def active(self, scene) -> bool:
        """Whether this feature takes part in frames of ``scene``."""
        return False

    def prepare(self, frame) -> None:
        """Pre-passes of this frame (cached by the feature as it sees fit)."""

    def contribute(self, frame, pass_name: str) -> Contribution | None:
        """Defines and plugs for every program of ``pass_name`` in this frame."""
        return None

    def bind(self, frame, program, pass_name: str) -> None:
        """Uniforms and textures of a program, once per program and frame."""

    def draw_contribution(self, scene, index: int, obj, part) -> DrawContribution | None:
        """What the draw of ``part`` of ``scene.objects[index]`` needs from this
        feature; decided when the draw is prepared, kept until the object changes."""
        return None

    def draw_frame(self, frame, batch) -> Contribution | None:
        """For ``dynamic`` draws: this frame's defines and plugs of the batch."""
        return None

    def bind_draw(self, frame, program, batch) -> None:
        """For ``dynamic`` draws: the batch's uniforms and textures in this frame."""

    def release(self) -> None:
        """Release this feature's GL resources."""
