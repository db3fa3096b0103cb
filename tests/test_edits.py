"""A renderer that rendered a scene renders it, after any edit, as a fresh
renderer would (issue #30, item 0: stale frames after an edit).

The renderer keeps prepared draws, shadow buffers, environment captures and
ray-tracing BVHs across frames, keyed on the scene models' revisions
(:attr:`gloam.scene.Model.revision`). The invariant those caches rest on is
"content changed => revision changed", whatever idiom changed the content.
Two kinds of tests hold it:

- the schema-wide tests below, without GL: every field of every scene model,
  changed by assignment, by ``model_copy(update=...)`` put back, in place
  (lists, dicts, nested models), changes the revision of the scene it is in;
  copies of unchanged content keep it;
- the render tests: the demo scene, in three variants that between them use
  every technique (every shadow filter, planar and ray-traced shadows, every
  fog mode, a scene and a dynamic environment map, height and normal maps, a
  trimesh object), is edited with every idiom in turn on one long-lived
  renderer, and each frame is compared with the frame of a renderer that has
  never seen the edited scene's revisions (the scene rebuilt from its data:
  every model new), which itself starts fresh and is checked against a brand
  new Renderer. The frames must be identical: the same GL draws the same
  inputs to the same bits.
"""

from __future__ import annotations

import copy
import types
import typing
from pathlib import Path

import numpy as np
import pytest
import trimesh

import gloam
from gloam import scene as scene_module
from gloam.cli.render import demo_scene

from .conftest import ASSETS

# --- the schema-wide invariant, without GL ----------------------------------------------


def _model_classes() -> list[type]:
    out = []
    for value in vars(scene_module).values():
        if isinstance(value, type) and issubclass(value, scene_module.Model):
            if value is not scene_module.Model and not value.__name__.startswith("_"):
                out.append(value)
    return out


def _candidates(annotation, current):
    """Values of a field's type that differ from ``current`` (some may not validate)."""
    origin = typing.get_origin(annotation)
    if origin is typing.Annotated:
        yield from _candidates(typing.get_args(annotation)[0], current)
        return
    if origin is typing.Literal:
        yield from (v for v in typing.get_args(annotation) if v != current)
        return
    if origin in (typing.Union, types.UnionType):
        for a in typing.get_args(annotation):
            yield from _candidates(a, current)
        return
    if isinstance(annotation, type) and issubclass(annotation, scene_module.Model):
        for _base, name, value in _edited(annotation):
            yield _instance(annotation).model_copy(update={name: value})
            break
        yield _instance(annotation)
        return
    if origin is list:
        for value in _candidates(typing.get_args(annotation)[0], None):
            yield [value]
        return
    if origin is dict:
        for value in _candidates(typing.get_args(annotation)[1], None):
            yield {"name": value}
        return
    if annotation is Path:
        yield Path("/tmp/elsewhere")
    elif annotation is bool:
        yield not current
    elif annotation is int:
        base = current if isinstance(current, int) and not isinstance(current, bool) else 16
        yield from (base + 1, base * 2, max(1, base - 1))
    elif annotation is float:
        base = float(current) if isinstance(current, int | float) else 1.0
        yield from (base + 0.25, base * 0.5, base + 1.0, 0.5, 2.0)
    elif annotation is str:
        yield from ("every-frame" if current != "every-frame" else "once", "name2", "x.png")
    elif origin is tuple:
        args = typing.get_args(annotation)
        base = tuple(current) if isinstance(current, tuple) else tuple(0.5 for _ in args)
        yield tuple(float(v) * 0.5 + 0.1 for v in base)
        yield tuple(0.3 for _ in base)


def _edited(cls):
    """(instance, field name, a different valid value) for each field of ``cls``
    that has one."""
    base = _instance(cls)
    for name, info in cls.model_fields.items():
        current = getattr(base, name)
        for value in _candidates(info.annotation, current):
            try:
                trial = base.model_copy(update={name: value})
            except gloam.SceneError:
                continue
            if _content(trial) != _content(base):
                yield base, name, value
                break


def _content(m) -> tuple:
    """Everything a model holds, the fields model_dump leaves out included."""
    hidden = {n: getattr(m, n) for n, f in type(m).model_fields.items() if f.exclude}
    return (m.model_dump(), hidden)


def _instance(cls):
    required = {"SceneObject": {"mesh": "cube"}, "Environment": {"map": "sky.hdr"},
                "Keyframe": {"time": 0.0}}  # fmt: skip
    return cls(**required.get(cls.__name__, {}))


@pytest.mark.parametrize("cls", _model_classes(), ids=lambda c: c.__name__)
def test_every_field_change_changes_the_revision(cls):
    """Assignment and model_copy(update=...) of any field give another revision;
    a copy without an update and a deep copy keep it (same content)."""
    fields = list(_edited(cls))
    assert fields or cls.__name__ == "Model"
    for base, name, value in fields:
        before = base.revision
        copied = base.model_copy(update={name: value})
        assert copied.revision != before, (cls.__name__, name)
        assert base.revision == before  # the original is untouched
        assert base.model_copy().revision == before
        assert base.model_copy(deep=True).revision == before
        assert copy.deepcopy(base).revision == before
        fresh = base.model_copy()
        setattr(fresh, name, value)
        assert fresh.revision != before, (cls.__name__, name)
        validated = cls.model_validate({**base.model_dump(), name: value})
        assert validated.revision != before


def _scene():
    return gloam.Scene(
        lights=[gloam.PointLight(position=(1, 4, 1), shadow=gloam.Shadow(filter="msm"))],
        objects=[gloam.SceneObject(mesh="cube", name="a"), gloam.SceneObject(mesh="plane")],
        fog=gloam.Fog(mode="exp"),
        environment=gloam.Environment(map={"px": "a.png", "nx": "b.png"}),
    )


DEEP_EDITS = {
    "object attribute": lambda s: setattr(s.objects[0], "position", (1.0, 0.0, 0.0)),
    "object model_copy put back": lambda s: s.objects.__setitem__(
        0, s.objects[0].model_copy(update={"position": (1.0, 0.0, 0.0)})
    ),
    "new object list": lambda s: setattr(
        s, "objects", [o.model_copy(update={"rotation": (0.0, 10.0, 0.0)}) for o in s.objects]
    ),
    "material deep edit": lambda s: setattr(s.objects[0].material, "diffuse", (0.1, 0.2, 0.3)),
    "material model_copy": lambda s: setattr(
        s.objects[0], "material", s.objects[0].material.model_copy(update={"shininess": 7.0})
    ),
    "light model_copy put back": lambda s: s.lights.__setitem__(
        0, s.lights[0].model_copy(update={"position": (2.0, 4.0, 1.0)})
    ),
    "shadow deep edit": lambda s: setattr(s.lights[0].shadow, "blur", 5.0),
    "fog deep edit": lambda s: setattr(s.fog, "density", 0.2),
    "fog model_copy put back": lambda s: setattr(
        s, "fog", s.fog.model_copy(update={"density": 0.2})
    ),
    "environment dict in place": lambda s: s.environment.map.__setitem__("px", "c.png"),
    "light appended": lambda s: s.lights.append(gloam.AmbientLight()),
    "object removed": lambda s: s.objects.pop(),
    "camera model_copy": lambda s: setattr(
        s, "camera", s.camera.model_copy(update={"position": (1.0, 2.0, 3.0)})
    ),
}


@pytest.mark.parametrize("edit", list(DEEP_EDITS), ids=list(DEEP_EDITS))
def test_every_edit_idiom_changes_the_scene_revision(edit):
    s = _scene()
    before = s.revision
    DEEP_EDITS[edit](s)
    assert s.revision != before


def test_the_revision_follows_a_trimesh_edited_in_place():
    mesh = trimesh.creation.box()
    obj = gloam.SceneObject(mesh=mesh)
    before = obj.revision
    mesh.apply_translation((0.5, 0, 0))
    assert obj.revision != before


def test_model_copy_with_an_update_validates():
    light = gloam.PointLight()
    with pytest.raises(gloam.SceneError, match="intensity"):
        light.model_copy(update={"intensity": -1.0})
    with pytest.raises(gloam.SceneError, match="colour|color"):
        light.model_copy(update={"colour": (1, 1, 1)})  # an unknown key
    moved = light.model_copy(update={"position": [1, 2, 3]})
    assert moved.position == (1.0, 2.0, 3.0)  # validated: a tuple of floats
    assert moved.model_fields_set == {"position"}  # what was set, as pydantic keeps it


def test_a_list_edited_in_place_is_checked_before_it_renders(renderer):
    """Edits in place bypass the scene's validation: the renderer checks the
    references again (a one-line SceneError, not a traceback)."""
    s = _small(demo_scene())
    s.objects.pop([o.name for o in s.objects].index("pillar"))  # the cap's parent
    gone = r"objects\[\d\]\.parent: no object is named 'pillar'"
    with pytest.raises(gloam.SceneError, match=gone):
        renderer.render(s)
    s = _small(demo_scene())
    s.objects[1].name = "ground"
    with pytest.raises(gloam.SceneError, match="object names must be unique; repeated: ground"):
        renderer.render(s)


# --- the render invariant -------------------------------------------------------------------

SIZE = dict(width=96, height=54, samples=1)


def _small(s: gloam.Scene) -> gloam.Scene:
    s.render = s.render.model_copy(update=SIZE)
    for light in s.lights:
        if getattr(light, "shadow", None) is not None and light.shadow.technique == "map":
            light.shadow.size = 256
    if s.environment is not None:
        s.environment.dynamic_size = 32
    return s


def _variant(name: str) -> gloam.Scene:
    """The demo scene (msm and pcf shadow buffers, volumetric fog, a dynamic
    reflection, a height map) and two variants using the other techniques."""
    s = demo_scene()
    if name == "filters":
        key, rim, sun = s.lights[1], s.lights[2], s.lights[3]
        key.shadow = gloam.Shadow(filter="hard")
        rim.shadow = gloam.Shadow(filter="pcss")
        rim.radius = 0.3
        sun.shadow = gloam.Shadow(filter="evsm")
        sun.angle = 3.0
        s.fog = gloam.Fog(mode="exp2", density=0.04, table=True, background=False)
        s.environment = gloam.Environment(map=str(ASSETS / "cubemap" / "humus"))
        s.object("ball").material.env = "scene"
        s.object("ring").material.reflect = 0.4
    elif name == "others":
        key, rim, sun = s.lights[1], s.lights[2], s.lights[3]
        key.shadow = gloam.Shadow(filter="vsm")
        rim.shadow = gloam.Shadow(technique="planar", receiver="ground")
        sun.shadow = gloam.Shadow(technique="raytraced", samples=2)
        s.fog = gloam.Fog(mode="height", density=0.08)
        s.object("ball").material.reflect = 0.0
        s.object("box").material.normal_map = str(
            ASSETS / "textures" / "bricks102" / "Bricks102_1K-JPG_NormalGL.jpg"
        )
        s.objects.append(
            gloam.SceneObject(name="mesh", mesh=trimesh.creation.icosphere(1, 0.3),
                              position=(0.5, 0.3, 2.0))  # fmt: skip
        )
    return _small(s)


def _rebuilt(s: gloam.Scene) -> gloam.Scene:
    """The same content, every model new (no revision the renderer has seen).
    The keys set stay the ones set (``exclude_unset``): a material's explicit
    ``texture = None`` hides a mesh's own texture, a default one does not."""
    new = gloam.Scene.model_validate({**s.model_dump(), "base_dir": s.base_dir,
                                      "source": s.source})  # fmt: skip
    _same_fields_set(s, new)
    return new


def _same_fields_set(old, new) -> None:
    if isinstance(old, scene_module.Model):
        object.__setattr__(new, "__pydantic_fields_set__", set(old.model_fields_set))
        for name in type(old).model_fields:
            _same_fields_set(getattr(old, name), getattr(new, name))
    elif isinstance(old, list | tuple) and isinstance(new, list | tuple):
        for a, b in zip(old, new, strict=False):
            _same_fields_set(a, b)


def _move(o, dx=0.3):
    x, y, z = o.position
    return (x + dx, y, z - dx)


def _rebuild_object(s, name):
    i = [o.name for o in s.objects].index(name)
    data = {**s.objects[i].model_dump(), "position": _move(s.objects[i])}
    s.objects[i] = gloam.SceneObject.model_validate(data)


def _remove_and_readd(s, name, render):
    i = [o.name for o in s.objects].index(name)
    o = s.objects.pop(i)
    render(s)  # the frame without it
    s.objects.insert(i, o)


def _light_removed_and_readded(s, render):
    light = s.lights.pop(2)
    render(s)
    s.lights.insert(2, light)


def _whole_scene_validated(s):
    data = s.model_dump()
    data["objects"][1]["rotation"] = (0.0, 40.0, 0.0)
    return gloam.Scene.model_validate({**data, "base_dir": s.base_dir, "source": s.source})


def _copy_edited(s, render):
    """A deep copy edited and rendered; the original is what the step checks."""
    t = s.model_copy(deep=True)
    t.objects[1].position = _move(t.objects[1], 0.8)
    t.lights[1].intensity = 5.0
    render(t)


def _shadow_edit(s):
    sh = s.lights[1].shadow
    if sh.technique == "map" and sh.filter in ("vsm", "evsm", "msm"):
        sh.blur = 5.0
    else:
        sh.bias = 0.01


def _light_copy(s):
    light = s.lights[1]
    s.lights[1] = light.model_copy(update={"position": (-1.0, 4.0, 3.5)})


def _trimesh_in_place(s):
    for o in s.objects:
        if not isinstance(o.mesh, str):
            o.mesh.apply_translation((0.4, 0.0, 0.0))


#: (name, edit): an edit changes ``s`` in place (and may render it midway with
#: ``render``) or returns the scene to render next
EDITS = [
    ("attribute", lambda s, r: setattr(s.objects[1], "position", _move(s.objects[1]))),
    ("object model_copy put back", lambda s, r: s.objects.__setitem__(
        1, s.objects[1].model_copy(update={"position": _move(s.objects[1])}))),
    ("new object list", lambda s, r: setattr(s, "objects", [
        o.model_copy(update={"position": _move(o, 0.1)}) if o.parent is None else o
        for o in s.objects])),
    ("light model_copy put back", lambda s, r: _light_copy(s)),
    ("material model_copy put back", lambda s, r: setattr(
        s.objects[2], "material", s.objects[2].material.model_copy(
            update={"diffuse": (0.9, 0.4, 0.1)}))),
    ("material deep edit", lambda s, r: setattr(s.objects[1].material, "diffuse", (0.2, 0.8, 0.3))),
    ("shadow deep edit", lambda s, r: _shadow_edit(s)),
    ("light intensity", lambda s, r: setattr(s.lights[2], "intensity", 10.0)),
    ("camera replaced", lambda s, r: setattr(s, "camera", s.camera.model_copy(
        update={"position": (5.0, 3.0, 6.5)}))),
    ("fog deep edit", lambda s, r: setattr(s.fog, "density", s.fog.density * 1.5)),
    ("object model_validate", lambda s, r: _rebuild_object(s, "ring")),
    ("object removed and re-added", lambda s, r: _remove_and_readd(s, "ring", r)),
    ("light removed and re-added", lambda s, r: _light_removed_and_readded(s, r)),
    ("object hidden", lambda s, r: setattr(s.object("box"), "visible", False)),
    ("caster no longer casts", lambda s, r: setattr(s.object("ring"), "cast_shadows", False)),
    ("a deep copy edited", lambda s, r: _copy_edited(s, r)),
    ("trimesh moved in place", lambda s, r: _trimesh_in_place(s)),
    ("scene model_validate", lambda s, r: _whole_scene_validated(s)),
]


@pytest.fixture(scope="module")
def reference():
    with gloam.Renderer() as r:
        yield r


@pytest.mark.parametrize("variant", ["demo", "filters", "others"])
def test_an_edited_scene_renders_as_a_fresh_renderer_would(variant, renderer, reference):
    s = _variant(variant)
    # the reference: a renderer that never saw these revisions, checked against a
    # brand new Renderer on the first frame
    with gloam.Renderer() as new:
        first = new.render(_rebuilt(s))
    renderer._activate()
    got = renderer.render(s)
    reference._activate()
    want = reference.render(_rebuilt(s))
    assert np.array_equal(want, first), "the reference renderer is not fresh"
    assert np.array_equal(got, want)
    failures = []
    for name, edit in EDITS:
        renderer._activate()
        made = edit(s, renderer.render)
        if made is not None:
            s = made
        got = renderer.render(s)
        reference._activate()
        want = reference.render(_rebuilt(s))
        diff = int(np.abs(got.astype(int) - want).max())
        if diff:
            failures.append(f"{name}: {diff} levels")
    assert not failures, f"{variant}: stale after " + "; ".join(failures)


def _tiny():
    shared = gloam.Material(diffuse=(0.8, 0.2, 0.2))
    return gloam.Scene(
        camera=gloam.Camera(position=(0, 2, 6), target=(0, 0.5, 0)),
        lights=[gloam.PointLight(position=(1, 4, 2), intensity=15)],
        objects=[gloam.SceneObject(mesh="plane", size=8),
                 gloam.SceneObject(mesh="cube", position=(-1, 0.5, 0), material=shared),
                 gloam.SceneObject(mesh="sphere", position=(1, 0.5, 0), material=shared)],
    )  # fmt: skip


@pytest.mark.parametrize("edits", [1, 3, scene_module.CHANGE_LOG_SIZE + 10])
def test_the_change_log_and_its_overflow(renderer, reference, edits):
    """The table compares only the objects the generation's change log names;
    a log that no longer reaches back to the last frame means every object is
    compared. Both give the fresh frame, a material shared by two objects
    changing both."""
    s = _tiny()
    renderer._activate()
    renderer.render(s, width=48, height=27, samples=1)
    for k in range(edits):  # the last edit wins
        s.objects[2].material.diffuse = (0.1, 0.3 + 0.5 * (k == edits - 1), 0.9)
    s.objects[0].position = (0.0, -0.01 * edits, 0.0)
    got = renderer.render(s, width=48, height=27, samples=1)
    reference._activate()
    want = reference.render(_rebuilt(s), width=48, height=27, samples=1)
    assert np.array_equal(got, want)
    assert s.objects[1].material is s.objects[2].material  # both changed colour


def test_equal_content_rebuilt_each_frame_keeps_the_captures(renderer):
    """The viewer rebuilds the scene every frame (a deep copy, new Shadow and Fog
    models of equal content): the dynamic reflection's capture is kept; a light
    that really changed is captured again."""
    from gloam.scene_edits import apply_fog_override, with_map_filter

    base = _small(demo_scene())
    renderer._activate()

    def frame(edit=None):
        s = with_map_filter(apply_fog_override(base.model_copy(deep=True), "volumetric"), "msm")
        if edit:
            edit(s)
        before = renderer.stats["env_capture_faces"]
        renderer.render(s)
        return renderer.stats["env_capture_faces"] - before

    frame()
    assert frame() == 0 and frame() == 0
    assert frame(lambda s: setattr(s.lights[1], "intensity", 12.0)) == 6


def test_the_fields_the_scene_check_reads_are_the_ones_it_names():
    """The renderer skips Scene.check() after assignments to fields outside
    SCENE_CHECK_FIELDS: no value of any other field of an object or material,
    set in place, makes the check fail."""
    s = gloam.Scene(
        lights=[gloam.PointLight(shadow=gloam.Shadow(technique="planar", receiver="floor"))],
        objects=[gloam.SceneObject(mesh="plane", name="floor"),
                 gloam.SceneObject(mesh="cube", name="box", parent="floor")],
    )  # fmt: skip
    breaking = set()
    for target, cls in ((s.objects[0], gloam.SceneObject), (s.objects[0].material, gloam.Material)):
        for name, info in cls.model_fields.items():
            for value in _candidates(info.annotation, getattr(target, name)):
                t = s.model_copy(deep=True)
                holder = t.objects[0] if cls is gloam.SceneObject else t.objects[0].material
                try:
                    setattr(holder, name, value)
                except gloam.SceneError:
                    continue
                try:
                    t.check()
                except gloam.SceneError:
                    breaking.add(name)
    assert breaking, "the probe found nothing: it cannot fail"
    assert breaking <= scene_module.SCENE_CHECK_FIELDS, breaking - scene_module.SCENE_CHECK_FIELDS


def test_moving_objects_skips_the_scene_check_and_renaming_does_not(renderer, monkeypatch):
    s = _tiny()
    calls = []
    real = gloam.Scene.check
    monkeypatch.setattr(gloam.Scene, "check", lambda self: calls.append(1) or real(self))
    renderer._activate()
    renderer.render(s, width=16, height=9, samples=1)
    s.objects[1].position = (0.0, 1.0, 0.0)
    s.objects[1].material.diffuse = (0.1, 0.1, 0.1)
    renderer.render(s, width=16, height=9, samples=1)
    assert len(calls) == 1
    s.objects[1].name = "box"
    renderer.render(s, width=16, height=9, samples=1)
    assert len(calls) == 2


# --- what a review found (each failed before its fix) --------------------------------------


def _same_as_fresh(renderer, reference, s, **size):
    size = size or {"width": 48, "height": 27, "samples": 1}
    renderer._activate()
    got = renderer.render(s, **size)
    reference._activate()
    return np.array_equal(got, reference.render(_rebuilt(s), **size))


def test_a_failed_frame_leaves_nothing_stale(renderer, reference, tmp_path):
    """A frame that raised (a missing texture) must not mark the edits made
    before it as seen; the broken scene raises again rather than returning the
    old frame."""
    s = _tiny()
    assert _same_as_fresh(renderer, reference, s)
    s.objects[2].position = (1.0, 1.5, 0.0)  # seen by no frame yet
    s.objects[1].material = gloam.Material(texture=str(tmp_path / "missing.png"))
    for _ in range(2):
        with pytest.raises(gloam.GloamError, match="missing.png"):
            renderer.render(s, width=48, height=27, samples=1)
    s.objects[1].material = gloam.Material()
    assert _same_as_fresh(renderer, reference, s)


@pytest.mark.parametrize("edit", ["reparent", "swap", "rename"])
def test_the_hierarchy_follows_names_and_parents_edited_in_place(renderer, reference, edit):
    s = gloam.Scene(
        camera=gloam.Camera(position=(0, 3, 7), target=(0, 0.5, 0)),
        lights=[gloam.PointLight(position=(1, 4, 2), intensity=15)],
        objects=[gloam.SceneObject(mesh="plane", size=8),
                 gloam.SceneObject(mesh="cube", name="p", position=(-1.5, 0.5, 0), size=0.5),
                 gloam.SceneObject(mesh="cube", name="q", position=(1.5, 0.5, 0), size=0.5),
                 gloam.SceneObject(mesh="sphere", name="c", parent="p", position=(0, 0.7, 0),
                                   radius=0.2)],
    )  # fmt: skip
    assert _same_as_fresh(renderer, reference, s)
    if edit == "reparent":
        s.objects[3].parent = "q"
    elif edit == "swap":
        s.objects[1], s.objects[2] = s.objects[2], s.objects[1]
    else:
        s.objects[1].name, s.objects[2].name = "x", "p"
    assert _same_as_fresh(renderer, reference, s)
    s.object("p").position = (0.0, 1.5, -1.0)  # the child must follow its parent now
    assert _same_as_fresh(renderer, reference, s)


@pytest.mark.parametrize("light", ["directional", "point"])
def test_shadow_buffers_follow_their_receivers(renderer, reference, light):
    """A buffer is fitted to casters and receivers: a receiver that changes (not
    a caster) must re-render it."""
    sh = gloam.Shadow(size=256)
    lamp = (gloam.DirectionalLight(direction=(0.3, -1, 0.2), shadow=sh) if light == "directional"
            else gloam.PointLight(position=(1, 4, 1), intensity=20, shadow=sh))  # fmt: skip
    s = gloam.Scene(
        camera=gloam.Camera(position=(0, 4, 7), target=(0, 0, 0)),
        lights=[gloam.AmbientLight(intensity=0.2), lamp],
        objects=[gloam.SceneObject(mesh="plane", size=8, cast_shadows=False,
                                   receive_shadows=False),
                 gloam.SceneObject(mesh="cube", position=(0, 0.5, 0))],
    )  # fmt: skip
    assert _same_as_fresh(renderer, reference, s)
    s.objects[0].receive_shadows = True
    assert _same_as_fresh(renderer, reference, s)
    s.objects[0].scale = 0.5
    assert _same_as_fresh(renderer, reference, s)


def test_a_trimesh_texture_replaced_and_two_textures_on_one_shape(renderer, reference):
    from PIL import Image as PILImage

    def textured(colour):
        m = trimesh.creation.box()
        uv = np.tile([[0.5, 0.5]], (len(m.vertices), 1))
        m.visual = trimesh.visual.TextureVisuals(
            uv=uv, image=PILImage.new("RGB", (4, 4), colour))
        return m

    a, b = textured((255, 0, 0)), textured((0, 0, 255))
    s = gloam.Scene(
        camera=gloam.Camera(position=(0, 1, 5), target=(0, 0, 0)),
        lights=[gloam.AmbientLight(intensity=1.0)],
        objects=[gloam.SceneObject(mesh=a, position=(-1, 0, 0)),
                 gloam.SceneObject(mesh=b, position=(1, 0, 0))],
    )  # fmt: skip
    image = gloam.render(s, width=48, height=27, samples=1)
    assert image[13, 30, 2] > 150 and image[13, 30, 0] < 60  # the right box is blue
    assert image[13, 18, 0] > 150 and image[13, 18, 2] < 60  # the left one red
    assert _same_as_fresh(renderer, reference, s)
    a.visual.material.image = PILImage.new("RGB", (4, 4), (0, 255, 0))
    assert _same_as_fresh(renderer, reference, s)


def test_a_refused_assignment_keeps_the_old_value(renderer, reference):
    s = _tiny()
    assert _same_as_fresh(renderer, reference, s)
    with pytest.raises(gloam.SceneError, match="scale must be non-zero"):
        s.objects[1].scale = (2.0, 0.0, 2.0)
    assert s.objects[1].scale == 1.0
    assert _same_as_fresh(renderer, reference, s)


def test_an_unpickled_scene_gets_new_revisions(renderer, reference):
    """Revisions count per process: a scene pickled elsewhere may carry numbers
    that name other content here."""
    import pickle

    s = _tiny()
    data = pickle.dumps(s)
    t = pickle.loads(data)
    assert t.objects[1].revision != s.objects[1].revision
    assert _same_as_fresh(renderer, reference, t)
    t.objects[1].position = (0.0, 2.0, 0.0)
    assert _same_as_fresh(renderer, reference, t)
    assert _same_as_fresh(renderer, reference, s)
