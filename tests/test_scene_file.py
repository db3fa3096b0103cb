"""Scene files: parsing, defaults and one-line errors naming file and key path (GL-free)."""

from __future__ import annotations

import pytest

import gloam
from gloam.scene_file import scene_from_dict

from .conftest import REPO


def err(data) -> str:
    with pytest.raises(gloam.SceneError) as e:
        scene_from_dict(data, source="s.toml")
    msg = str(e.value)
    assert "\n" not in msg
    assert msg.startswith("s.toml: ")
    return msg


def test_issue_example_parses_with_documented_defaults():
    s = gloam.load_scene(REPO / "examples" / "reference.toml")
    assert (s.render.width, s.render.height, s.render.samples) == (1280, 720, 4)
    assert s.camera.up == (0, 1, 0) and s.camera.fov == 45
    assert [light.type for light in s.lights] == ["ambient", "point"]
    assert s.lights[1].attenuation == (0, 0, 1)  # inverse square by default
    assert s.objects[0].size == 10 and s.objects[0].mesh == "plane"
    assert s.objects[1].material.shininess == 32


@pytest.mark.parametrize(
    "data, expected",
    [
        (
            {"objects": [{"mesh": "cube", "materal": {}}]},
            "objects[0].materal: unknown key (did you mean 'material'?)",
        ),
        (
            {"objects": [{"mesh": "cube", "material": {"difuse": [1, 1, 1]}}]},
            "objects[0].material.difuse: unknown key (did you mean 'diffuse'?)",
        ),
        (
            {"lights": [{"type": "point", "intensty": 3}]},
            "lights[0].intensty: unknown key (did you mean 'intensity'?)",
        ),
        ({"render": {"widht": 3}}, "render.widht: unknown key (did you mean 'width'?)"),
        ({"camra": {}}, "camra: unknown key (did you mean 'camera'?)"),
        ({"render": {"width": -3}}, "render.width: expected a value >= 1, got -3"),
        ({"render": {"width": 3.5}}, "render.width: expected an integer, got 3.5"),
        (
            {"objects": [{"mesh": "cube", "material": {"diffuse": [1, 1, 2]}}]},
            "objects[0].material.diffuse[2]: expected a value <= 1, got 2",
        ),
        (
            {"objects": [{"mesh": "cube", "material": {"diffuse": "red"}}]},
            "objects[0].material.diffuse: expected a list of 3 numbers, got 'red'",
        ),
        (
            {"objects": [{"mesh": "cube", "scale": "x"}]},
            "objects[0].scale: expected a number or a list of 3 numbers",
        ),
        (
            {"lights": [{"type": "pont"}]},
            "lights[0].type: expected one of ambient, directional, point, spot, got 'pont'",
        ),
        ({"lights": [{"intensity": 1}]}, "lights[0].type: required key is missing"),
        (
            {"lights": [{"type": "point", "intensity": -1}]},
            "lights[0].intensity: expected a value >= 0",
        ),
        (
            {"lights": [{"type": "spot", "inner": 40, "outer": 30}]},
            "lights[0]: inner (40.0) must not exceed outer (30.0)",
        ),
        ({"camera": {"near": 1, "far": 0.5}}, "camera: far (0.5) must be greater than near (1.0)"),
        ({"camera": {"fov": 180}}, "camera.fov: expected a value < 180"),
        (
            {"camera": {"type": "fisheye"}},
            "camera.type: expected 'perspective' or 'orthographic', got 'fisheye'",
        ),
        (
            {"objects": [{"mesh": "cube", "radius": 2}]},
            "objects[0]: 'radius' is not a parameter of the cube primitive (it takes: size)",
        ),
        (
            {"objects": [{"mesh": "cube", "parent": "x"}]},
            "objects[0].parent: no object is named 'x'",
        ),
        ({"objects": [{"size": 2}]}, "objects[0].mesh: required key is missing"),
        ({"objects": [{"mesh": "cuube"}]}, "objects[0].mesh: file not found"),
    ],
)
def test_errors_name_key_path_and_expectation(data, expected):
    assert expected in err(data)


def test_typo_of_a_primitive_is_suggested():
    assert "did you mean the primitive 'cube'" in err({"objects": [{"mesh": "cuube"}]})


def test_missing_texture_file_names_the_key(tmp_path):
    msg = err({"objects": [{"mesh": "plane", "material": {"texture": "nope.png"}}]})
    assert "objects[0].material.texture: file not found" in msg


def test_relative_paths_resolve_against_the_scene_file(tmp_path):
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "m.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    f = tmp_path / "scene.toml"
    f.write_text('[[objects]]\nmesh = "sub/m.obj"\n')
    s = gloam.load_scene(f)
    assert s.resolve(s.objects[0].mesh) == tmp_path / "sub" / "m.obj"


def test_invalid_toml_and_missing_file(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text("[render\nwidth = 3\n")
    with pytest.raises(gloam.SceneError, match=r"bad.toml: invalid TOML"):
        gloam.load_scene(f)
    with pytest.raises(gloam.SceneError, match="scene file not found"):
        gloam.load_scene(tmp_path / "missing.toml")


def test_api_assignment_is_validated():
    s = gloam.Scene()
    with pytest.raises(gloam.SceneError, match="RenderSettings: width: expected a value >= 1"):
        s.render.width = 0
    with pytest.raises(gloam.SceneError, match="SpotLight: outer: expected a value < 90"):
        gloam.SpotLight(outer=120)
    with pytest.raises(gloam.SceneError, match="SceneObject: siz: unknown key"):
        gloam.SceneObject(mesh="plane", siz=3)
    s.render.width = 64
    assert s.render.width == 64


def test_too_many_lights():
    lights = [{"type": "point"}] * 17
    assert "at most 16 non-ambient lights" in err({"lights": lights})


def test_docs_complete_example_parses_and_renders(renderer, assets):
    import re

    from .conftest import scene_from_dict_at

    text = (REPO / "docs" / "scene-format.md").read_text()
    block = re.search(r"## Complete example\s+```toml\n(.*?)```", text, re.S).group(1)
    s = scene_from_dict_at(block, REPO)
    assert [o.name for o in s.objects] == ["ground", "box", "cow"]
    img = renderer.render(s, width=64, height=36, samples=1)
    assert img.std() > 5


def test_readme_python_api_example_runs(tmp_path, monkeypatch):
    import re

    monkeypatch.chdir(tmp_path)  # the example writes balls.png and balls.toml

    text = (REPO / "README.md").read_text()
    code = re.search(r"## Python API\s+```python\n(.*?)```", text, re.S).group(1)
    code = code.replace('"examples/', '"' + str(REPO / "examples") + "/")
    code = code.replace("gloam.render(scene)", "gloam.render(scene, width=64, height=36)")
    code = code.replace("r.render_aovs(scene,", "r.render_aovs(scene, width=64, height=36, names=")
    ns: dict = {}
    exec(compile(code, "README.md", "exec"), ns)
    assert ns["image"].shape == (360, 640, 3)
    assert ns["aov"]["depth"].shape == (36, 64)


def test_a_dumped_scene_loads_back():
    """model_dump (every default written out) is valid scene data again."""
    import gloam
    from gloam.cli import demo_scene

    for s in (demo_scene(), gloam.load_scene(gloam_examples() / "turntable.toml"),
              gloam.load_scene(gloam_examples() / "fog" / "volumetric.toml")):  # fmt: skip
        data = s.model_dump(mode="json", exclude_none=True)
        back = gloam.scene_from_dict(data, base_dir=s.base_dir)
        assert back.model_dump() == s.model_dump()


def gloam_examples():
    from .conftest import REPO

    return REPO / "examples"
