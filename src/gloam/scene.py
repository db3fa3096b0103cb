"""The scene model: plain data (pydantic models), no GL.

The defaults declared here are the single source of truth for the scene file
(``docs/scene-format.md``), the Python API and the CLI flags. Colours are sRGB
as a person types them; the renderer converts them to linear light.
"""

from __future__ import annotations

import collections
import functools
import itertools
import math
import re
import types
from collections.abc import Mapping
from pathlib import Path
from typing import Annotated, Any, ClassVar, Literal, Union, get_args, get_origin

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    PlainSerializer,
    PlainValidator,
    PrivateAttr,
    ValidationError,
    field_validator,
    model_validator,
)

MAX_LIGHTS = 16

Vec3 = tuple[float, float, float]
#: sRGB colour, each component in [0, 1]
Color = tuple[
    Annotated[float, Field(ge=0.0, le=1.0)],
    Annotated[float, Field(ge=0.0, le=1.0)],
    Annotated[float, Field(ge=0.0, le=1.0)],
]

PRIMITIVES: dict[str, tuple[str, ...]] = {
    # primitive name -> the size keys it takes
    "plane": ("size",),
    "cube": ("size",),
    "sphere": ("radius", "segments", "rings"),
    "cylinder": ("radius", "height", "segments"),
    "torus": ("radius", "tube", "segments", "rings"),
}
SIZE_KEYS = ("size", "radius", "height", "tube", "segments", "rings")
#: the normal map's green-channel conventions, by every name they go by
NORMAL_GREEN_ALIASES = {"+y": "+y", "-y": "-y", "opengl": "+y", "directx": "-y"}


class _FriendlyErrors(type(BaseModel)):
    """Building a model from Python (``Light(...)``) raises SceneError with a
    one-line message instead of pydantic's ValidationError. (A metaclass call,
    not ``__init__``: pydantic would call a custom ``__init__`` for nested
    models too, and the error would lose its key path.)"""

    def __call__(cls, *args, **kwargs):
        try:
            return super().__call__(*args, **kwargs)
        except ValidationError as exc:
            raise _scene_error(exc, cls.__name__) from None


_revisions = itertools.count(1)
_MISSING = object()
#: bumped when any scene object or material is made or changed (not on plain copies)
_object_generation = [0]
#: (id, field) of the objects and materials the latest generations made (field
#: None) or assigned to, one a generation, the most recent last
CHANGE_LOG_SIZE = 4096
_change_log: collections.deque[tuple[int, str | None]] = collections.deque(
    maxlen=CHANGE_LOG_SIZE
)


def _next_revision() -> int:
    return next(_revisions)


def _changed(model, field: str | None = None) -> None:
    _object_generation[0] += 1
    _change_log.append((id(model), field))


def object_generation() -> int:
    """A number that changes whenever any SceneObject or Material is created or
    assigned to: unchanged, no object of any scene changed (the renderer's quick
    check before it compares revisions object by object)."""
    return _object_generation[0]


def changed_since(generation: int) -> set[int] | None:
    """The ids of the objects and materials made or assigned to since
    ``generation`` (an :func:`object_generation` value), or None when that is
    longer ago than the log holds. A table that knows which models its objects
    are compares only the objects whose models are in it."""
    changes = _changes_since(generation)
    return None if changes is None else {i for i, _field in changes}


def changed_fields_since(generation: int) -> set[str | None] | None:
    """The fields of objects and materials assigned to since ``generation``
    (None in the set: a model was made), or None when the log does not reach
    back that far."""
    changes = _changes_since(generation)
    return None if changes is None else {field for _i, field in changes}


def _changes_since(generation: int) -> list[tuple[int, str | None]] | None:
    n = _object_generation[0] - generation
    if n < 0 or n > len(_change_log):
        return None
    return list(itertools.islice(_change_log, len(_change_log) - n, None))


_IMMUTABLE = (str, int, float, bool, type(None), Path)


def _may_change_in_place(annotation) -> bool:
    """Whether a field of this type can hold a value whose content changes while
    the field still holds the same object (read from the schema, once per class)."""
    if annotation in _IMMUTABLE or isinstance(annotation, type) and issubclass(
        annotation, _IMMUTABLE
    ):
        return False
    origin = get_origin(annotation)
    if origin is Literal:
        return False
    if origin is Annotated:
        return _may_change_in_place(get_args(annotation)[0])
    if origin in (Union, types.UnionType):
        return any(_may_change_in_place(a) for a in get_args(annotation))
    if origin is tuple:
        return any(_may_change_in_place(a) for a in get_args(annotation) if a is not Ellipsis)
    return True  # models, lists, dicts, Any: walked


@functools.cache
def _deep_fields(cls: type) -> tuple[str, ...]:
    """A model class's fields whose values can change without an assignment to
    the field (nested models, mutable containers, arbitrary objects such as a
    trimesh)."""
    return tuple(n for n, f in cls.model_fields.items() if _may_change_in_place(f.annotation))


def _statically_tracked(annotation) -> bool:
    """Whether every value of this type is a model whose every change bumps the
    generation, or None / an immutable value."""
    if annotation in _IMMUTABLE:
        return True
    origin = get_origin(annotation)
    if origin is Annotated:
        return _statically_tracked(get_args(annotation)[0])
    if origin in (Union, types.UnionType):
        return all(_statically_tracked(a) for a in get_args(annotation))
    if isinstance(annotation, type) and issubclass(annotation, Model):
        return annotation._tracks_objects and not _untracked_fields(annotation)
    return not _may_change_in_place(annotation)


@functools.cache
def _untracked_fields(cls: type) -> tuple[str, ...]:
    """The in-place-changeable fields whose changes may not bump
    object_generation() (all but those holding only generation-tracked models)."""
    return tuple(
        n for n in _deep_fields(cls) if not _statically_tracked(cls.model_fields[n].annotation)
    )


def trimesh_content(m) -> tuple:
    """A trimesh object's content key: its geometry (and a scene's graph), the
    visuals (colours, UVs), which trimesh's own hash leaves out, and a textured
    visual's material (:func:`_material_state`)."""
    geoms = [m] if type(m).__name__ == "Trimesh" else list(m.geometry.values())
    return (
        hash(m),
        tuple((hash(g.visual), _material_state(getattr(g.visual, "material", None)))
              for g in geoms),
    )  # fmt: skip


class Same:
    """A value's identity as a key: equal only to a key of the same object, and
    holding it, so that while the key lives (in a cache, a revision) no other
    object can take its id."""

    __slots__ = ("value",)

    def __init__(self, value) -> None:
        self.value = value

    def __eq__(self, other) -> bool:
        return isinstance(other, Same) and other.value is self.value

    def __hash__(self) -> int:
        return id(self.value)

    def __repr__(self) -> str:
        return f"Same({type(self.value).__name__} at {id(self.value):#x})"


def _material_state(mat) -> tuple | None:
    """A trimesh material's state: its colours and factors by value, its images
    by identity, size and mode (hashing their pixels would cost milliseconds a
    frame; an image is changed by assigning another, not by drawing on it)."""
    if mat is None:
        return None
    data = getattr(mat, "_data", None)
    items = data if isinstance(data, dict) else vars(mat)
    out = []
    for k, v in sorted(items.items(), key=lambda kv: str(kv[0])):
        if hasattr(v, "getpixel") and hasattr(v, "size"):  # a PIL image
            out.append((k, "image", Same(v), v.size, v.mode))
        elif hasattr(v, "tobytes"):
            out.append((k, v.tobytes()))
        else:
            try:
                hash(v)
                out.append((k, v))
            except TypeError:
                out.append((k, repr(v)[:256]))
    return (type(mat).__name__, tuple(out))


def _state(value):
    """The part of a revision a field value contributes: a model's revision, a
    container's contents, a trimesh's content hash, an immutable value itself."""
    if isinstance(value, Model):
        return value.revision
    if isinstance(value, _IMMUTABLE):
        return value
    if isinstance(value, list | tuple):
        return tuple(_state(v) for v in value)
    if isinstance(value, dict):
        return tuple((k, _state(v)) for k, v in value.items())
    if is_trimesh(value):
        return trimesh_content(value)
    return Same(value)  # nothing the schema admits today


def generation_tracked(model: Model) -> bool:
    """Whether every change to ``model``'s content bumps :func:`object_generation`:
    its class tracks objects and its in-place-changeable fields hold only
    immutable values or such models (not so for a trimesh mesh)."""
    cls = type(model)
    if not cls._tracks_objects:
        return False
    d = model.__dict__
    for name in _untracked_fields(cls):
        v = d[name]
        if not (isinstance(v, _IMMUTABLE) or isinstance(v, Model) and generation_tracked(v)):
            return False
    return True


def tracked_ids(model: Model) -> list[int]:
    """The ids of ``model`` and of the generation-tracked models nested in it
    (an object's material): the ids :func:`changed_since` names when any of them
    changes."""
    out = [id(model)]
    d = model.__dict__
    for name in _deep_fields(type(model)):
        v = d[name]
        if isinstance(v, Model) and type(v)._tracks_objects:
            out.extend(tracked_ids(v))
    return out


class Model(BaseModel, metaclass=_FriendlyErrors):
    """Base: unknown keys are errors, assignments are validated. Built or changed
    from Python, a bad value raises :class:`gloam.SceneError` with a one-line
    message (the same as a scene file gets), not pydantic's ValidationError;
    ``model_copy(update=...)`` validates the copy as well.

    Every model carries a :attr:`revision`, a key that changes whenever its
    content does, however the content was changed: an assignment to a field, a
    copy with an update (``model_copy(update=...)`` makes a new model), a nested
    model edited in place (``obj.material.diffuse = ...``), a list or dict inside
    the model edited in place, a trimesh mesh changed. Equal revisions mean equal
    contents, which is how the renderer knows, cheaply, that an object, a light
    or the fog has not changed since the last frame (its prepared draws, shadow
    buffers and captures are kept). A copy without an update has its original's
    revision (its content is the same)."""

    model_config = ConfigDict(extra="forbid", validate_assignment=True, allow_inf_nan=False)
    _rev: int = PrivateAttr(default_factory=_next_revision)
    #: SceneObject and Material: creating or changing one bumps object_generation()
    _tracks_objects: ClassVar[bool] = False

    def model_post_init(self, context) -> None:
        if type(self)._tracks_objects:
            _changed(self)

    def __setattr__(self, name: str, value) -> None:
        old = self.__dict__.get(name, _MISSING)
        was_set = set(self.__pydantic_fields_set__)
        try:
            super().__setattr__(name, value)
        except ValidationError as exc:
            # pydantic has written the value before a model validator refused it
            # ("scale must be non-zero"): the model keeps its old value
            if old is not _MISSING:
                self.__dict__[name] = old
            object.__setattr__(self, "__pydantic_fields_set__", was_set)
            raise _scene_error(exc, type(self).__name__) from None
        if not name.startswith("_"):
            self.__pydantic_private__["_rev"] = _next_revision()
            if type(self)._tracks_objects:
                _changed(self, name)

    def __setstate__(self, state) -> None:
        """Unpickled (another process, a cache file): a new revision, since
        revisions count per process and the same number may name other content
        here."""
        super().__setstate__(state)
        self.__pydantic_private__["_rev"] = _next_revision()
        if type(self)._tracks_objects:
            _changed(self)

    def model_copy(self, *, update: Mapping[str, Any] | None = None, deep: bool = False):
        """A copy (``deep``: nested models and containers copied too). With
        ``update``, the copy is a new model validated like one built from Python
        (a bad value raises :class:`gloam.SceneError`), with a new revision; pydantic's
        own ``model_copy`` skips validation and would keep the revision of a model
        whose content it changed."""
        copied = super().model_copy(deep=deep)
        if not update:
            return copied
        cls = type(self)
        try:
            made = cls.model_validate({**copied.__dict__, **update})
        except ValidationError as exc:
            raise _scene_error(exc, cls.__name__) from None
        private = {**copied.__pydantic_private__, "_rev": made.__pydantic_private__["_rev"]}
        object.__setattr__(made, "__pydantic_private__", private)
        object.__setattr__(
            made, "__pydantic_fields_set__", copied.__pydantic_fields_set__ | set(update)
        )
        return made

    @model_validator(mode="before")
    @classmethod
    def _numbers_in_range(cls, data: Any) -> Any:
        """One rule for every number of every model: finite (``allow_inf_nan``
        above) and within +-MAX_MAGNITUDE, so that no product or square the
        renderer forms in float32 overflows."""
        where = _out_of_range(data)
        if where is not None:
            key, value = where
            shown = f"{value:g}" if isinstance(value, float) else str(value)
            if len(shown) > 24:
                shown = f"{shown[:8]}... ({len(shown)} digits)"
            raise ValueError(f"{key}: expected a number within +-{MAX_MAGNITUDE:g}, got {shown}")
        return data

    @property
    def revision(self):
        """A hashable key of this model's content, nested models' included: it
        changes whenever the content changes (see the class docstring). An int
        for models without nested models or containers, else a tuple."""
        rev = self.__pydantic_private__["_rev"]
        names = _deep_fields(type(self))
        if not names:
            return rev
        d = self.__dict__
        return (rev, *[_state(d[n]) for n in names])


#: the largest magnitude of any number in a scene (finite, and squares of
#: coordinates stay far below float32's 3.4e38)
MAX_MAGNITUDE = 1e12


def _out_of_range(value: Any, key: str = "") -> tuple[str, float | int] | None:
    """(key path, value) of the first number in raw data beyond MAX_MAGNITUDE.
    Nested models were checked when they were made."""
    if isinstance(value, bool):
        return None
    if isinstance(value, int | float):
        if isinstance(value, int):  # exact: a huge int does not convert to a float
            return None if abs(value) <= MAX_MAGNITUDE else (key, value)
        ok = not math.isfinite(value) or abs(value) <= MAX_MAGNITUDE  # nan/inf: allow_inf_nan
        return None if ok else (key, value)
    if isinstance(value, dict):
        for k, v in value.items():
            found = _out_of_range(v, f"{key}.{k}" if key else str(k))
            if found:
                return found
    elif isinstance(value, list | tuple):
        for i, v in enumerate(value):
            found = _out_of_range(v, f"{key}[{i}]")
            if found:
                return found
    return None


def _scene_error(exc: ValidationError, where: str):
    from .errors import SceneError
    from .validation import format_validation_error

    root = globals().get(where, Scene)  # the model class validated
    return SceneError(format_validation_error(exc, where, root))


def _nonzero(v: Vec3, what: str) -> Vec3:
    if math.hypot(*v) == 0.0:
        raise ValueError(f"{what} must be a non-zero vector")
    return v


class RenderSettings(Model):
    width: int = Field(1280, ge=1, le=16384, description="image width in pixels")
    height: int = Field(720, ge=1, le=16384, description="image height in pixels")
    samples: int = Field(
        4,
        ge=1,
        le=64,
        description="MSAA samples, a power of two (1, 2, 4, ... up to the GL's maximum); "
        "1 = one sample per pixel centre",
    )
    background: Color = Field((0.05, 0.05, 0.07), description="sRGB clear colour")
    aa: Literal["none", "fxaa"] = Field(
        "none",
        description='post-process anti-aliasing of the final image: "fxaa" (one cheap '
        "screen pass; works with any samples, the cheap alternative to MSAA on a CPU)",
    )
    anisotropy: float = Field(
        8.0, ge=1.0, le=16.0, description="texture anisotropic filtering (1 = trilinear only)"
    )

    def frame_size(self, width: int | None = None, height: int | None = None) -> tuple[int, int]:
        """The image size for a frame: the settings' own, or ``width`` and/or
        ``height`` given instead. Given one of them only, the other keeps the
        settings' aspect ratio (rounded, at least 1); given both, the frame has
        that size (a perspective camera's vertical field of view holds, the
        horizontal follows)."""
        if width is None and height is None:
            return int(self.width), int(self.height)
        if height is None:
            return int(width), max(1, round(int(width) * self.height / self.width))
        if width is None:
            return max(1, round(int(height) * self.width / self.height)), int(height)
        return int(width), int(height)

    @field_validator("samples")
    @classmethod
    def _power_of_two(cls, v: int) -> int:
        if v & (v - 1):
            raise ValueError(f"expected a power of two (1, 2, 4, 8, ...), got {v}")
        return v


class Camera(Model):
    type: Literal["perspective", "orthographic"] = "perspective"
    position: Vec3 = (4.0, 3.0, 6.0)
    target: Vec3 = (0.0, 0.5, 0.0)
    up: Vec3 = (0.0, 1.0, 0.0)
    fov: float = Field(45.0, gt=0.0, lt=180.0, description="vertical field of view, degrees")
    near: float = Field(0.1, gt=0.0)
    far: float = Field(100.0, gt=0.0)
    ortho_height: float = Field(
        5.0, gt=0.0, description="orthographic: height of the view volume, world units"
    )

    @model_validator(mode="after")
    def _check(self) -> Camera:
        if self.far <= self.near:
            raise ValueError(f"far ({self.far}) must be greater than near ({self.near})")
        d = [t - p for t, p in zip(self.target, self.position, strict=True)]
        if math.hypot(*d) == 0.0:
            raise ValueError("position and target must differ")
        cross = (
            d[1] * self.up[2] - d[2] * self.up[1],
            d[2] * self.up[0] - d[0] * self.up[2],
            d[0] * self.up[1] - d[1] * self.up[0],
        )
        if math.hypot(*cross) < 1e-9 * math.hypot(*d) * max(math.hypot(*self.up), 1e-300):
            raise ValueError("up must not be parallel to the view direction (target - position)")
        return self


SHADOW_TECHNIQUES = ("map", "planar", "raytraced")
SHADOW_FILTERS = ("hard", "pcf", "pcss", "vsm", "evsm", "msm")
#: filters that read prefiltered moments of the depth (gloam.techniques.shadows.moments)
MOMENT_FILTERS = ("vsm", "evsm", "msm")


class Shadow(Model):
    """How a light casts shadows (``shadow = { ... }`` in a light's table).

    Bias values are in world units scaled as documented in docs/scene-format.md."""

    technique: Literal["map", "planar", "raytraced"] = "map"
    filter: Literal["hard", "pcf", "pcss", "vsm", "evsm", "msm"] = Field(
        "pcf",
        description="hard, pcf (fixed radius), pcss (soft, contact hardening, from the "
        "light's size); vsm, evsm, msm: prefiltered moment shadow maps (soft with a light size)",
    )
    size: int = Field(2048, ge=16, description="shadow-buffer size in texels (per cube face)")
    bias: float = Field(
        0.0005, ge=0.0, le=1.0, description="constant depth bias (light depth 0..1)"
    )
    slope_bias: float | None = Field(
        None,
        ge=0.0,
        le=100.0,
        description="polygon-offset slope factor in the shadow pass (default: 0 for hard, pcf "
        "and pcss, whose normal offset (and for pcf and pcss the receiver plane) keeps acne "
        "off; 1.5 for vsm, evsm and msm, whose filtered moments hold a sloped receiver's own "
        "depths)",
    )
    normal_bias: float = Field(1.0, ge=0.0, le=100.0, description="normal offset, in texels")
    pcf_radius: float = Field(1.5, ge=0.0, le=64.0, description="PCF radius in texels")
    samples: int = Field(
        16, ge=1, le=4096, description="PCF/PCSS taps (<= 32) or ray-traced samples per pixel"
    )
    denoise: bool | None = Field(
        None,
        description="pcf, pcss: filter the visibility in screen space (depth- and "
        "normal-aware) so the taps' grain does not show (default: on for pcss, off for "
        "pcf, whose fixed kernel is a pixel or two wide)",
    )
    blur: float = Field(
        2.0,
        ge=0.0,
        le=64.0,
        description="vsm, evsm, msm: Gaussian prefilter radius in texels (the penumbra "
        "of a light without a size)",
    )
    bleeding: float | None = Field(
        None,
        ge=0.0,
        lt=1.0,
        description="vsm, evsm, msm: light-bleeding reduction, visibility below it cut to "
        "0 (default: with a light size 0.03 vsm and msm, 0.05 evsm; without, 0.1 vsm, "
        "0.05 evsm and msm)",
    )
    cull: Literal["none", "front", "back"] = Field("none", description="shadow-pass face culling")
    receiver: str | None = Field(None, description="planar: name of the receiving planar object")
    darkness: float = Field(
        1.0, ge=0.0, le=1.0, description="planar: share of the light a shadow removes (1: ambient)"
    )
    seed: int = Field(0, ge=0, description="raytraced: random seed")

    @model_validator(mode="after")
    def _check(self) -> Shadow:
        if self.technique == "map" and self.filter in ("pcf", "pcss") and self.samples > 32:
            raise ValueError(f"samples: at most 32 taps for filter '{self.filter}'")
        if self.technique == "planar" and self.receiver is None:
            raise ValueError("receiver: planar shadows need the name of their receiver object")
        if self.technique != "planar" and self.receiver is not None:
            raise ValueError("receiver applies to technique 'planar' only")
        if self.technique != "planar" and self.darkness != 1.0:
            raise ValueError("darkness applies to technique 'planar' only")
        return self


class _LightBase(Model):
    color: Color = (1.0, 1.0, 1.0)
    intensity: float = Field(1.0, ge=0.0)
    name: str | None = None
    shadow: Shadow | None = Field(None, description="shadow casting; none by default")


class AmbientLight(_LightBase):
    type: Literal["ambient"] = "ambient"

    @field_validator("shadow")
    @classmethod
    def _no_shadow(cls, v):
        if v is not None:
            raise ValueError("ambient lights cast no shadows")
        return v


class DirectionalLight(_LightBase):
    type: Literal["directional"] = "directional"
    direction: Vec3 = Field((0.0, -1.0, 0.0), description="the way the light travels")
    angle: float = Field(
        0.0, ge=0.0, le=30.0, description="angular diameter, degrees (soft shadows)"
    )

    @field_validator("direction")
    @classmethod
    def _dir(cls, v: Vec3) -> Vec3:
        return _nonzero(v, "direction")


class PointLight(_LightBase):
    type: Literal["point"] = "point"
    position: Vec3 = (0.0, 5.0, 0.0)
    radius: float = Field(0.0, ge=0.0, description="spherical light radius (soft shadows)")
    attenuation: tuple[
        Annotated[float, Field(ge=0.0)],
        Annotated[float, Field(ge=0.0)],
        Annotated[float, Field(ge=0.0)],
    ] = Field(
        (0.0, 0.0, 1.0),
        description="(constant, linear, quadratic): intensity / (c + l d + q d^2)",
    )

    @field_validator("attenuation")
    @classmethod
    def _att(cls, v):
        if sum(v) == 0.0:
            raise ValueError("attenuation must have at least one positive coefficient")
        return v


class SpotLight(PointLight):
    type: Literal["spot"] = "spot"  # type: ignore[assignment]
    target: Vec3 | None = None
    direction: Vec3 | None = None
    inner: float = Field(20.0, ge=0.0, lt=90.0, description="full-intensity half-angle, degrees")
    outer: float = Field(30.0, gt=0.0, lt=90.0, description="cut-off half-angle, degrees")

    @model_validator(mode="after")
    def _check(self) -> SpotLight:
        if self.inner > self.outer:
            raise ValueError(f"inner ({self.inner}) must not exceed outer ({self.outer})")
        if self.target is not None and self.direction is not None:
            raise ValueError("give either target or direction, not both")
        if self.direction is not None:
            _nonzero(self.direction, "direction")
        if self.target is not None:
            d = [t - p for t, p in zip(self.target, self.position, strict=True)]
            _nonzero(tuple(d), "target - position")
        return self

    def axis(self) -> Vec3:
        """Unit direction the spot points in (default: straight down)."""
        if self.direction is not None:
            d = self.direction
        elif self.target is not None:
            d = tuple(t - p for t, p in zip(self.target, self.position, strict=True))
        else:
            d = (0.0, -1.0, 0.0)
        n = math.hypot(*d)
        return (d[0] / n, d[1] / n, d[2] / n)


Light = Annotated[
    Union[AmbientLight, DirectionalLight, PointLight, SpotLight],  # noqa: UP007
    Field(discriminator="type"),
]


class Material(Model):
    """Blinn-Phong material. Colours are sRGB."""

    _tracks_objects: ClassVar[bool] = True

    ambient: Color | None = Field(None, description="ambient reflectance; default = diffuse")
    diffuse: Color = (0.8, 0.8, 0.8)
    texture: str | None = Field(None, description="sRGB diffuse texture, multiplies diffuse")
    specular: Color = (0.1, 0.1, 0.1)
    shininess: float = Field(32.0, gt=0.0, le=10000.0)
    double_sided: bool = Field(True, description="light back faces with the flipped normal")
    normal_map: str | None = Field(None, description="normal map image (linear RGB)")
    normal_scale: float = Field(
        1.0, ge=0.0, le=100.0, description="tangent space: scales the map's x and y (glTF scale)"
    )
    normal_space: Literal["tangent", "object"] = "tangent"
    normal_green: Literal["+y", "-y"] = Field(
        "+y",
        description="+y (or opengl): green up, as OpenGL and glTF; -y (or directx): green down",
    )
    height_map: str | None = Field(None, description="height image: a normal map derived at load")
    height_scale: float = Field(
        4.0, gt=0.0, le=1000.0, description="height_map: bump height in texels for h = 1"
    )
    reflect: float = Field(0.0, ge=0.0, le=1.0, description="mirror reflection of the environment")
    refract: float = Field(0.0, ge=0.0, le=1.0, description="refraction of the environment")
    ior: float = Field(1.5, ge=1.0, le=5.0, description="index of refraction (refract, fresnel)")
    fresnel: bool = Field(False, description="Schlick Fresnel: reflection grows at grazing angles")
    refraction: Literal["solid", "surface"] = Field(
        "solid",
        description="solid: in and out through the object (its bounding sphere); "
        "surface: one interface (a thin shell)",
    )
    roughness: float = Field(0.0, ge=0.0, le=1.0, description="glossy reflection by mip level")
    env: Literal["scene", "dynamic"] = Field(
        "scene", description="scene: the [environment] map; dynamic: captured every frame"
    )
    env_blend: Literal["mix", "multiply", "add"] = Field(
        "mix", description="how reflection/refraction combine with the Blinn-Phong colour"
    )
    env_update: str = Field(
        "every-frame",
        description='env = "dynamic": when the capture is redone. "every-frame": all six '
        "faces in every frame where something it sees changed (a camera-only move re-uses "
        'it); "faces-per-frame:N": N of the six faces per such frame, in turn (1 to 6); '
        '"once": captured in the first frame only. The first frame always captures all six.',
    )

    @field_validator("env_update")
    @classmethod
    def _env_update(cls, v: str) -> str:
        if v in ("every-frame", "once"):
            return v
        m = re.fullmatch(r"faces-per-frame:([1-6])", v)
        if m is None:
            raise ValueError(
                f'expected "every-frame", "once" or "faces-per-frame:N" (N from 1 to 6), got {v!r}'
            )
        return v

    @field_validator("normal_green", mode="before")
    @classmethod
    def _green_alias(cls, v):
        return NORMAL_GREEN_ALIASES.get(v.lower(), v) if isinstance(v, str) else v

    @model_validator(mode="after")
    def _check(self) -> Material:
        if self.normal_map is not None and self.height_map is not None:
            raise ValueError("give normal_map or height_map, not both")
        if self.height_map is not None and self.normal_space == "object":
            raise ValueError("a height_map gives a tangent-space normal map, not an object one")
        return self


def is_trimesh(value) -> bool:
    """A ``trimesh.Trimesh`` or ``trimesh.Scene`` (without importing trimesh)."""
    t = type(value)
    return t.__module__.split(".")[0] == "trimesh" and t.__name__ in ("Trimesh", "Scene")


def _mesh_value(v):
    if isinstance(v, str) or is_trimesh(v):
        return v
    raise ValueError(
        "expected a primitive name (plane, cube, sphere, cylinder, torus) or a mesh file path"
        f" (from Python also a trimesh.Trimesh or trimesh.Scene), got {type(v).__name__}"
    )


def _mesh_json(v) -> str:
    """A trimesh object in JSON (hashes, manifests): its type and content hash."""
    return v if isinstance(v, str) else f"<{type(v).__name__} {hash(v):x}>"


#: a primitive name, a file path, or (built in Python) a trimesh.Trimesh / trimesh.Scene
MeshSpec = Annotated[
    Any, PlainValidator(_mesh_value), PlainSerializer(_mesh_json, when_used="json")
]


class SceneObject(Model):
    _tracks_objects: ClassVar[bool] = True
    name: str | None = None
    mesh: MeshSpec = Field(
        description="primitive name (plane, cube, sphere, cylinder, torus) or a path; "
        "from Python also a trimesh.Trimesh or trimesh.Scene (with its visuals)"
    )
    fit: float | None = Field(
        None,
        gt=0.0,
        description="scale the mesh so its bounding box's largest side is this size, "
        "standing on y = 0 (before position, rotation and scale)",
    )
    parent: str | None = Field(None, description="name of the object whose transform applies first")
    position: Vec3 = (0.0, 0.0, 0.0)
    rotation: Vec3 = Field((0.0, 0.0, 0.0), description="Euler degrees, applied X, then Y, then Z")
    scale: float | Vec3 = 1.0
    # primitive sizes (each primitive takes the keys PRIMITIVES lists)
    size: float | None = Field(None, gt=0.0, description="plane: edge length; cube: edge length")
    radius: float | None = Field(None, gt=0.0)
    height: float | None = Field(None, gt=0.0)
    tube: float | None = Field(None, gt=0.0)
    segments: int | None = Field(None, ge=3, le=4096)
    rings: int | None = Field(None, ge=2, le=4096)
    smooth: bool = Field(True, description="normals computed when missing: smooth or flat")
    visible: bool = True
    cast_shadows: bool = True
    receive_shadows: bool = True
    fog: bool = Field(True, description="false: this object is drawn unfogged")
    material: Material = Field(default_factory=Material)

    @model_validator(mode="after")
    def _sizes(self) -> SceneObject:
        allowed = PRIMITIVES.get(self.mesh) if isinstance(self.mesh, str) else None
        for key in SIZE_KEYS:
            if getattr(self, key) is None:
                continue
            if allowed is None:
                raise ValueError(
                    f"'{key}' applies to primitives only, not to mesh file {self.mesh!r}"
                )
            if key not in allowed:
                raise ValueError(
                    f"'{key}' is not a parameter of the {self.mesh} primitive "
                    f"(it takes: {', '.join(allowed)})"
                )
        if isinstance(self.scale, tuple) and 0.0 in self.scale or self.scale == 0.0:
            raise ValueError("scale must be non-zero")
        return self


FOG_MODES = ("linear", "exp", "exp2", "height", "volumetric")


class Fog(Model):
    """Fog (``[fog]``): the lecture's blend ``c = f c_surface + (1 - f) c_fog``.

    ``mode``: linear (start, end), exp / exp2 (density), height (density falling
    off exponentially above base_height, integrated along the view ray) or
    volumetric (Beer's law plus single scattering of the shadowed lights,
    ray-marched). See docs/scene-format.md."""

    mode: Literal["linear", "exp", "exp2", "height", "volumetric"] = "exp2"
    color: Color = Field((0.6, 0.65, 0.7), description="sRGB fog colour")
    start: float = Field(0.0, ge=0.0, description="linear: distance where fog begins")
    end: float = Field(50.0, gt=0.0, description="linear: distance where fog is total")
    density: float = Field(0.05, ge=0.0, description="exp, exp2, height, volumetric: per unit")
    distance: Literal["radial", "planar"] = Field(
        "radial", description="radial: Euclidean distance to the eye; planar: |z_eye|"
    )
    table: bool = Field(False, description="linear/exp/exp2: look f up in a precomputed table")
    height_falloff: float = Field(0.5, gt=0.0, description="height: density e-folds per unit")
    base_height: float = Field(0.0, description="height: where density is `density`")
    albedo: float = Field(0.9, ge=0.0, le=1.0, description="volumetric: scattering/extinction")
    anisotropy: float = Field(0.0, gt=-1.0, lt=1.0, description="volumetric: Henyey-Greenstein g")
    steps: int = Field(64, ge=1, le=1024, description="volumetric: ray-march steps")
    resolution: float = Field(
        0.25, gt=0.0, le=1.0, description="volumetric: march resolution, fraction of the image"
    )
    seed: int = Field(0, ge=0, description="volumetric: jitter seed")
    max_distance: float | None = Field(
        None, gt=0.0, description="volumetric: march length for the sky (default: camera far)"
    )
    background: bool = Field(True, description="fog the background too")

    @model_validator(mode="after")
    def _check(self) -> Fog:
        if self.mode == "linear" and self.end <= self.start:
            raise ValueError(f"end ({self.end}) must be greater than start ({self.start})")
        if self.table and self.mode not in ("linear", "exp", "exp2"):
            raise ValueError(f"table applies to modes linear, exp and exp2, not {self.mode!r}")
        return self


class Environment(Model):
    """The environment map (``[environment]``): reflections, refraction, skybox."""

    map: str | dict[str, str] = Field(
        description="an image, a folder of six faces, or a table of six face files"
    )
    layout: Literal["auto", "faces", "hcross", "vcross", "equirect", "sphere"] = "auto"
    rotation: float = Field(0.0, description="degrees about +Y (the map turns with it)")
    intensity: float = Field(1.0, ge=0.0, description="multiplies the map's (linear) values")
    background: bool = Field(True, description="draw the map as the skybox")
    dynamic_size: int = Field(256, ge=8, le=4096, description="face size of dynamic captures")


class Keyframe(Model):
    """One key of an animation track: the values it sets at ``time`` (seconds).
    Camera keys take position / target; light keys position / target / intensity;
    object keys position / rotation / scale."""

    time: float = Field(ge=0.0)
    position: Vec3 | None = None
    target: Vec3 | None = None
    rotation: Vec3 | None = None
    scale: float | Vec3 | None = None
    intensity: float | None = Field(None, ge=0.0)


def _ordered(keys: list[Keyframe]) -> list[Keyframe]:
    if not keys:
        raise ValueError("a track needs at least one keyframe")
    for a, b in zip(keys, keys[1:], strict=False):
        if b.time <= a.time:
            raise ValueError(f"keyframe times must increase: {b.time} follows {a.time}")
    return keys


class Animation(Model):
    """``[animation]``: what moves over ``frames / fps`` seconds (gloam animate)."""

    frames: int = Field(48, ge=1, le=100000)
    fps: float = Field(24.0, gt=0.0, le=240.0)
    orbit: float | None = Field(
        None, description="degrees the camera circles its target about +Y over the animation"
    )
    camera: list[Keyframe] | None = None
    lights: dict[str, list[Keyframe]] = Field(default_factory=dict)
    objects: dict[str, list[Keyframe]] = Field(default_factory=dict)
    interpolation: Literal["linear", "smooth"] = "smooth"

    @model_validator(mode="after")
    def _check(self) -> Animation:
        if self.camera is not None:
            _ordered(self.camera)
            if self.orbit is not None:
                raise ValueError("give orbit or camera keyframes, not both")
        for tracks in (self.lights, self.objects):
            for name, keys in tracks.items():
                try:
                    _ordered(keys)
                except ValueError as exc:
                    raise ValueError(f"{name}: {exc}") from None
        return self


#: the TOML writer (gloam.scene_file registers it: the writer lives with the reader,
#: which imports this module, so this one does not import it)
SCENE_WRITER: list = [None]


#: the fields of objects and materials that Scene's own check reads (names,
#: parents, a receiver's mesh, what needs an environment; None: a model made):
#: an assignment to any other one cannot break the scene's references
SCENE_CHECK_FIELDS = frozenset({None, "name", "parent", "mesh", "material", "reflect",
                                "refract", "env"})  # fmt: skip


class Scene(Model):
    render: RenderSettings = Field(default_factory=RenderSettings)
    camera: Camera = Field(default_factory=Camera)
    environment: Environment | None = Field(None, description="environment map; none by default")
    fog: Fog | None = Field(None, description="fog; none by default")
    animation: Animation | None = Field(None, description="what gloam animate moves")
    lights: list[Light] = Field(default_factory=list)
    objects: list[SceneObject] = Field(default_factory=list)
    #: folder that relative paths (meshes, textures) are resolved against
    base_dir: Path = Field(default_factory=Path.cwd, exclude=True)
    #: file the scene was loaded from, for error messages
    source: str = Field("<scene>", exclude=True)

    @model_validator(mode="after")
    def _check(self) -> Scene:
        for i, o in enumerate(self.objects):
            m = o.material
            if (m.reflect > 0 or m.refract > 0) and m.env == "scene" and self.environment is None:
                key = "reflect" if m.reflect > 0 else "refract"
                raise ValueError(
                    f"objects[{i}].material.{key}: the scene has no [environment] to "
                    'reflect (add one, or set env = "dynamic")'
                )
        if self.animation is not None:
            light_names = {light.name for light in self.lights if light.name}
            object_names = {o.name for o in self.objects if o.name}
            for name in self.animation.lights:
                if name not in light_names:
                    raise ValueError(f"animation.lights: no light is named {name!r}")
            for name in self.animation.objects:
                if name not in object_names:
                    raise ValueError(f"animation.objects: no object is named {name!r}")
        lit = [light for light in self.lights if light.type != "ambient"]
        if len(lit) > MAX_LIGHTS:
            raise ValueError(f"at most {MAX_LIGHTS} non-ambient lights, got {len(lit)}")
        names = [o.name for o in self.objects if o.name is not None]
        dup = {n for n, k in collections.Counter(names).items() if k > 1}
        if dup:
            raise ValueError(f"object names must be unique; repeated: {', '.join(sorted(dup))}")
        known = set(names)
        for i, o in enumerate(self.objects):
            if o.parent is not None and o.parent not in known:
                raise ValueError(f"objects[{i}].parent: no object is named {o.parent!r}")
        for i, light in enumerate(self.lights):
            sh = getattr(light, "shadow", None)
            if sh is None:
                continue
            if sh.receiver is not None:
                if sh.receiver not in known:
                    raise ValueError(
                        f"lights[{i}].shadow.receiver: no object is named {sh.receiver!r}"
                    )
                rec = self.object(sh.receiver)
                if rec.mesh != "plane":
                    raise ValueError(
                        f"lights[{i}].shadow.receiver: {sh.receiver!r} is not planar "
                        f"(mesh {rec.mesh!r}; planar shadows need a 'plane' receiver)"
                    )
        return self

    def check(self) -> None:
        """Check what no single assignment does: the references between the
        scene's parts after its lists were edited in place (``scene.objects.pop(i)``
        leaving a child whose parent is gone, a repeated name, a planar receiver
        removed). Raises :class:`gloam.SceneError`; the renderer calls it before a
        frame whenever the lists changed."""
        from .errors import SceneError

        try:
            self._check()
        except ValueError as exc:
            raise SceneError(f"{self.source}: {exc}") from None

    def to_toml(self) -> str:
        """The scene as scene-file text: keys that differ from their defaults, file
        paths as written (see :func:`gloam.save_scene` to write a file)."""
        return SCENE_WRITER[0](self)

    def resolve(self, path: str) -> Path:
        """A path from the scene, made absolute against the scene's folder."""
        p = Path(path).expanduser()
        return p if p.is_absolute() else self.base_dir / p

    def object(self, name: str) -> SceneObject:
        for o in self.objects:
            if o.name == name:
                return o
        raise KeyError(name)


def world_matrices(scene: Scene) -> list:
    """World matrix of each object (parents applied), in ``scene.objects`` order."""
    from .errors import SceneError
    from .transforms import trs

    by_name = {o.name: o for o in scene.objects if o.name is not None}
    cache: dict[int, object] = {}

    def world(o: SceneObject, seen: tuple[int, ...]):
        if id(o) in cache:
            return cache[id(o)]
        if id(o) in seen:
            raise SceneError(f"{scene.source}: objects: parent cycle through {o.name!r}")
        m = trs(o.position, o.rotation, o.scale)
        if o.parent is not None:
            m = world(by_name[o.parent], (*seen, id(o))) @ m
        cache[id(o)] = m
        return m

    return [world(o, ()) for o in scene.objects]
