"""The renderer core: GL state per pass, the plug-in feature protocol, import
structure, shared constants, and prepared (instanced) draws."""

from __future__ import annotations

import numpy as np
import pytest

import gloam

from .conftest import scene


def _cull_scene(cull: str) -> gloam.Scene:
    return scene(
        render={"width": 96, "height": 64, "samples": 1, "background": [0, 0, 0]},
        camera={"position": [0, 1.5, 4], "target": [0, 0.5, 0]},
        lights=[
            {"type": "ambient", "intensity": 0.2},
            {"type": "directional", "direction": [-0.3, -1, -0.2], "shadow": {"cull": cull}},
        ],
        objects=[
            {"mesh": "plane", "size": 6},
            {"mesh": "sphere", "radius": 0.5, "position": [0, 0.5, 0],
             "material": {"double_sided": False, "diffuse": [0.9, 0.2, 0.2]}},
        ],
    )  # fmt: skip


def test_a_shadow_pass_culling_front_faces_leaves_the_camera_pass_alone(renderer):
    """The shadow pass may cull front faces (shadow.cull); the camera's pass must
    still cull back faces of single-sided objects: the same frame before and
    after, and a front-culling shadow pass changes the shadow only."""
    before = renderer.render(_cull_scene("none")).astype(int)
    front = renderer.render(_cull_scene("front")).astype(int)
    after = renderer.render(_cull_scene("none")).astype(int)
    assert np.array_equal(before, after)
    sphere = (before[..., 0] > before[..., 1] + 30) | (front[..., 0] > front[..., 1] + 30)
    assert sphere.sum() > 200
    # the sphere's own pixels: the same surface (front faces), lit alike
    assert np.abs(front - before)[sphere].mean() < 3.0


# --- a feature plugged in from outside -----------------------------------------------


def test_a_dummy_feature_plugs_in_without_editing_the_renderer():
    """A tint: one colour hook and one uniform, added to a Renderer from outside
    the package; it runs after the built-in hooks (fog), in its order."""
    from gloam.core.feature import Contribution, Feature
    from gloam.core.frame import set_uniform
    from gloam.shaderlib import Plug, register_chunk

    register_chunk(
        "test/tint.glsl",
        "uniform vec3 u_tint;\n"
        "vec3 tint(vec3 c, Surface s, vec3 P, vec3 V) { return c * u_tint; }\n",
    )

    class Tint(Feature):
        name = "tint"
        order = 95

        def active(self, scene) -> bool:
            return True

        def contribute(self, frame, pass_name):
            if pass_name == "forward":
                return Contribution({}, (Plug("color", "test/tint.glsl", "tint", self.order),))
            return None

        def bind(self, frame, program, pass_name):
            set_uniform(program, "u_tint", (1.0, 0.0, 0.0))

    s = scene(
        render={"width": 32, "height": 32, "samples": 1, "background": [0, 0, 0]},
        camera={"position": [0, 0, 3], "target": [0, 0, 0]},
        lights=[{"type": "ambient"}],
        objects=[{"mesh": "cube", "size": 2, "material": {"diffuse": [0.8, 0.8, 0.8]}}],
    )
    with gloam.Renderer() as plain:
        before = plain.render(s).astype(int)
    with gloam.Renderer(features=[Tint]) as tinted:
        assert tinted.feature("tint").order == 95
        after = tinted.render(s).astype(int)
    centre = before[16, 16]
    assert centre[0] > 150 and abs(centre[0] - centre[1]) <= 1  # grey
    assert after[16, 16].tolist() == [centre[0], 0, 0]  # red only: c * (1, 0, 0)


# --- structure -----------------------------------------------------------------------


def _imports(path):
    """Modules a source file imports (absolute names, relative ones resolved)."""
    import ast

    tree = ast.parse(path.read_text())
    parts = list(path.relative_to(SRC).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
        package = parts
    else:
        package = parts[:-1]
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
                names = [mod] + [f"{mod}.{a.name}" for a in node.names]
            else:
                names = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
            out.update(n for n in names if n and n.startswith("gloam"))
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name.startswith("gloam"))
    return out


from pathlib import Path  # noqa: E402

SRC = Path(gloam.__file__).resolve().parents[1]


def _modules() -> dict[str, Path]:
    mods = {}
    for f in (SRC / "gloam").rglob("*.py"):
        parts = list(f.relative_to(SRC).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        mods[".".join(parts)] = f
    return mods


def test_no_import_cycles_inside_gloam():
    """Every import inside gloam, module-level or inside functions, resolved to a
    module: the graph has no cycle (a package importing its own modules is not
    one: ``gloam.techniques.fog`` -> ``gloam.techniques.fog.reference``)."""
    mods = _modules()
    graph = {}
    for name, path in mods.items():
        deps = set()
        for imp in _imports(path):
            while imp and imp not in mods:
                imp = imp.rpartition(".")[0]
            if imp and imp != name and not imp.startswith(name + "."):
                deps.add(imp)
        graph[name] = deps
    # a package's __init__ re-exporting its modules is not a cycle; any other is
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(n: str) -> None:
        state[n] = 1
        stack.append(n)
        for d in graph.get(n, ()):
            if n.startswith(d + ".") and mods[d].name == "__init__.py":
                continue  # a module importing its own package's __init__
            if state.get(d) == 1:
                cycle = stack[stack.index(d) :] + [d]
                raise AssertionError("import cycle: " + " -> ".join(cycle))
            if d not in state:
                visit(d)
        stack.pop()
        state[n] = 2

    for n in sorted(graph):
        if n not in state:
            visit(n)


def test_the_renderer_and_the_core_import_no_technique():
    mods = _modules()
    for name in ("gloam.renderer", *[m for m in mods if m.startswith("gloam.core")]):
        bad = sorted(i for i in _imports(mods[name]) if i.startswith("gloam.techniques"))
        assert not bad, (name, bad)


def test_shaders_spell_no_shared_constant():
    """The integers of gloam.constants appear in GLSL by name only: no chunk
    compares a mode, filter or kind against a literal number."""
    import re

    from gloam.constants import glsl_names

    shaders = SRC / "gloam" / "shaders"
    pattern = re.compile(
        r"(FOG_MODE|ENV_KIND|SHADOW_FILTER_\w+|kind|blend)\s*==\s*\d|u_env_flags\s*&\s*\d"
        r"|\[\s*6\s*\*|POISSON_TAPS|\b32\]"
    )
    for f in shaders.rglob("*"):
        if f.is_file():
            for no, line in enumerate(f.read_text().splitlines(), 1):
                assert not pattern.search(line), f"{f.relative_to(shaders)}:{no}: {line.strip()}"
    names = glsl_names()
    assert names["FOG_VOLUMETRIC"] == 4 and names["FILTER_PCSS"] == 2 and names["MAX_TAPS"] == 32


def test_every_technique_has_its_package_and_shader_folder():
    for t in ("lighting", "shadows", "fog", "envmap", "normalmap"):
        assert (SRC / "gloam" / "techniques" / t / "feature.py").is_file(), t
        assert (SRC / "gloam" / "shaders" / t).is_dir(), t


# --- prepared draws ------------------------------------------------------------------


def test_objects_sharing_a_mesh_are_one_draw_call(renderer):
    objs = [{"mesh": "cube", "size": 0.2, "position": [k % 10 - 5, 0, k // 10 - 5],
             "material": {"diffuse": [k / 100, 0.5, 0.5]}} for k in range(100)]  # fmt: skip
    s = scene(render={"width": 32, "height": 18, "samples": 1}, lights=[{"type": "ambient"}],
              objects=objs)  # fmt: skip
    renderer.render(s)
    before = renderer.stats["draws"]
    renderer.render(s)
    assert renderer.stats["draws"] - before == 1  # 100 instances, one call
    table = renderer.prepared(s)
    assert len(table.batches) == 1 and table.batches[0].count == 100


def test_a_moved_object_updates_its_record_only(renderer):
    s = scene(render={"width": 48, "height": 32, "samples": 1, "background": [0, 0, 0]},
              camera={"position": [0, 0, 6], "target": [0, 0, 0]},
              lights=[{"type": "ambient"}],
              objects=[{"mesh": "cube", "position": [-1.5, 0, 0]},
                       {"mesh": "cube", "position": [1.5, 0, 0]}])  # fmt: skip
    a = renderer.render(s).astype(int)
    table = renderer.prepared(s)
    batches = list(table.batches)
    s.objects[1].position = (1.5, 1.0, 0)
    b = renderer.render(s).astype(int)
    assert table.batches == batches  # the same batch, its record rewritten
    assert not np.array_equal(a, b)
    fresh = gloam.Renderer()
    try:
        assert np.array_equal(b, fresh.render(s).astype(int))  # as if built from scratch
    finally:
        fresh.close()
    # a structural change (a texture-free object turned single-sided) rebuilds
    s.objects[0].material.double_sided = False
    renderer.render(s)
    assert table.batches != batches


def test_every_feature_in_one_frame_fits_the_texture_units(renderer):
    """Four PCSS lights (five samplers each: both depth layers, the bounds),
    volumetric fog, a cube-map environment, a textured, normal-mapped wall and
    FXAA in one frame, after every other test of the session has bound its
    names on the same renderer: the units (never freed by name) suffice, since
    the passes that bind all they read right before drawing share PASS_UNITS."""
    import pathlib

    from gloam.core.units import PASS_UNITS

    ex = pathlib.Path(__file__).resolve().parents[1] / "examples"
    s = gloam.load_scene(ex / "envmap_cube.toml").model_dump()
    wall = gloam.load_scene(ex / "normal_wall.toml").model_dump()["objects"][0]
    wall.update(position=[0, 1, -2])
    s["objects"].append(wall)
    s["lights"] += [{"type": "point", "position": [2 * np.cos(k), 3, 2 * np.sin(k)],
                     "radius": 0.2, "shadow": {"filter": "pcss", "size": 128}}
                    for k in range(4)]  # fmt: skip
    s["fog"] = {"mode": "volumetric", "density": 0.05, "steps": 8}
    s["render"].update(width=64, height=48, samples=1, aa="fxaa")
    scene_ = gloam.scene_from_dict(s, source="<every feature>", base_dir=ex)
    with pytest.warns(gloam.GloamWarning, match="skybox"):  # fogged out: said so
        assert renderer.render(scene_).shape == (48, 64, 3)
    names = renderer.units.names()
    assert {f"shadow_braw_{k}" for k in range(4)} <= set(names)
    assert set(PASS_UNITS) <= set(names)
    assert not {"fxaa_color", "soft_src", "moments_source"} & set(names)


def test_texture_units_name_only_what_the_frame_binds(renderer):
    """Units are handed out per top-level frame: after a frame with four PCSS
    lights (five samplers each), a frame without shadows holds none of their
    names, so a long-lived renderer that renders many different scenes does not
    run out of the GL's units (a test session's renderer did, at 32). A unit that
    held a comparing sampler and now holds a texture reads the texture as it is
    (the examples' and the lecture pages' pictures check that)."""
    lights = [{"type": "point", "position": [2 * np.cos(k), 3, 2 * np.sin(k)], "radius": 0.2,
               "shadow": {"filter": "pcss", "size": 128}} for k in range(4)]  # fmt: skip
    objects = [{"mesh": "plane", "size": 6}, {"mesh": "sphere", "position": [0, 0.6, 0]}]
    view = {"render": {"width": 48, "height": 32, "samples": 1},
            "camera": {"position": [0, 4, 5], "target": [0, 0, 0]}}  # fmt: skip
    renderer.render(scene(**view, lights=lights, objects=objects))
    names = renderer.units.names()
    assert {"shadow_cmp_3", "shadow_bcmp_3", "shadow_braw_3", "shadow_bounds_3"} <= set(names)
    assert sorted(names.values()) == list(range(len(names)))
    plain = [{"type": "directional", "direction": [0, -1, 0]}]
    renderer.render(scene(**view, lights=plain, objects=objects))
    assert not any(n.startswith("shadow_") for n in renderer.units.names())
