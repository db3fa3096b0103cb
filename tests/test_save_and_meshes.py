"""What a new user reaches for next: saving scenes and images, meshes made with
trimesh in Python, and imported models of any scale (``fit``)."""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest
import trimesh

import gloam
from gloam.cli import demo_scene
from gloam.colors import linear_to_srgb8
from gloam.scene_file import scene_to_dict, tomllib

from .conftest import ASSETS, scene, scene_examples

EXAMPLES = scene_examples()


def _files(s: gloam.Scene) -> dict:
    """The scene's data with every file path resolved (comparable across folders)."""
    data = s.model_dump(mode="json")
    for i, o in enumerate(s.objects):
        if isinstance(o.mesh, str) and o.mesh not in gloam.scene.PRIMITIVES:
            data["objects"][i]["mesh"] = str(s.resolve(o.mesh).resolve())
        for key in ("texture", "normal_map", "height_map"):
            f = getattr(o.material, key)
            if f is not None:
                data["objects"][i]["material"][key] = str(s.resolve(f).resolve())
    if s.environment is not None:
        m = s.environment.map
        data["environment"]["map"] = (
            {k: str(s.resolve(v).resolve()) for k, v in m.items()}
            if isinstance(m, dict)
            else str(s.resolve(m).resolve())
        )
    return data


def _examples_and_demo():
    return [*EXAMPLES, "demo"]


@pytest.mark.parametrize(
    "source", _examples_and_demo(), ids=lambda p: p if p == "demo" else Path(p).stem
)
def test_every_example_and_the_demo_round_trip_through_toml(source, tmp_path):
    s = demo_scene() if source == "demo" else gloam.load_scene(source)
    text = s.to_toml()
    assert "None" not in text and "null" not in text
    back = gloam.scene_from_dict(tomllib.loads(text), source="<back>", base_dir=s.base_dir)
    assert back.model_dump(mode="json") == s.model_dump(mode="json")
    # saved elsewhere: the paths are rewritten so the same files load
    (tmp_path / "sub").mkdir()
    out = gloam.save_scene(s, tmp_path / "sub" / "x.toml")
    assert _files(gloam.load_scene(out)) == _files(s)
    assert not list((tmp_path / "sub").glob("*.tmp"))


def test_defaults_are_omitted_and_light_kinds_kept():
    s = gloam.Scene(
        lights=[gloam.PointLight(), gloam.AmbientLight(), gloam.SpotLight(target=(0, 0, 0))],
        objects=[gloam.SceneObject(mesh="cube")],
    )
    data = scene_to_dict(s)
    assert data == {
        "lights": [{"type": "point"}, {"type": "ambient"}, {"type": "spot", "target": [0, 0, 0]}],
        "objects": [{"mesh": "cube"}],
    }
    assert gloam.Scene().to_toml() == ""


def test_scenes_built_in_python_round_trip(tmp_path):
    rng = np.random.default_rng(3)
    for k in range(12):
        lights = [
            gloam.AmbientLight(intensity=float(rng.uniform(0, 1))),
            gloam.DirectionalLight(direction=tuple(rng.normal(size=3)), angle=1.5, name="sun"),
            gloam.PointLight(
                position=tuple(rng.uniform(-3, 3, 3)),
                radius=0.2,
                shadow={"filter": "pcss", "samples": 24},
            ),  # fmt: skip
            gloam.SpotLight(position=(0, 4, 0), direction=(0.1, -1, 0), inner=10.0, outer=25),
        ]
        objects = [
            gloam.SceneObject(name="ground", mesh="plane", size=float(rng.uniform(2, 20))),
            gloam.SceneObject(
                name=f"o{k}",
                mesh=["cube", "sphere", "torus", "cylinder"][k % 4],
                position=tuple(rng.uniform(-1, 1, 3)),
                rotation=tuple(rng.uniform(0, 90, 3)),
                scale=float(rng.uniform(0.5, 2)) if k % 2 else tuple(rng.uniform(0.5, 2, 3)),
                material={
                    "diffuse": tuple(rng.uniform(0, 1, 3)),
                    "double_sided": bool(k % 2),
                    "shininess": 7.5,
                    "reflect": 0.5,
                    "env": "dynamic",
                },  # fmt: skip
                cast_shadows=bool(k % 3),
                fit=1.5 if k % 5 == 0 else None,
            ),
        ]
        s = gloam.Scene(
            render={"width": 320 + k, "samples": 2 ** (k % 3)},
            camera={"type": ["perspective", "orthographic"][k % 2], "position": (3, 2, 5)},
            fog={"mode": ["linear", "exp", "exp2", "height", "volumetric"][k % 5], "end": 80},
            lights=lights,
            objects=objects,
            animation={"frames": 10, "orbit": 90} if k % 2 else {
                "objects": {f"o{k}": [{"time": 0, "position": (0, 0, 0)},
                                      {"time": 1, "rotation": (0, 90, 0), "scale": 2}]},
                "lights": {"sun": [{"time": 0.5, "intensity": 0.5}]},
            },
        )  # fmt: skip
        path = gloam.save_scene(s, tmp_path / f"s{k}.toml")
        back = gloam.load_scene(path)
        assert back.model_dump(mode="json") == s.model_dump(mode="json"), k


def test_a_trimesh_object_cannot_be_saved():
    s = gloam.Scene(objects=[gloam.SceneObject(mesh=trimesh.creation.box())])
    with pytest.raises(gloam.SceneError, match=r"objects\[0\]\.mesh: a Trimesh .* export"):
        s.to_toml()


def test_save_scene_errors(tmp_path):
    with pytest.raises(gloam.OutputError, match="unsupported output format"):
        gloam.save_scene(gloam.Scene(), tmp_path / "x.json")
    with pytest.raises(gloam.OutputError, match="does not exist"):
        gloam.save_scene(gloam.Scene(), tmp_path / "no" / "x.toml")


# --- save_image -------------------------------------------------------------------------------


def test_save_image_formats(tmp_path):
    from PIL import Image

    rng = np.random.default_rng(0)
    img = rng.integers(0, 256, (12, 20, 3), dtype=np.uint8)
    p = gloam.save_image(img, tmp_path / "a.png")
    assert (np.asarray(Image.open(p)) == img).all()
    rgba = rng.integers(0, 256, (12, 20, 4), dtype=np.uint8)
    assert (np.asarray(Image.open(gloam.save_image(rgba, tmp_path / "b.png"))) == rgba).all()
    jpg = np.asarray(Image.open(gloam.save_image(img, tmp_path / "c.jpg"))).astype(int)
    assert jpg.shape == img.shape
    depth = rng.uniform(0, 50, (12, 20)).astype("f4")
    depth[0, 0] = np.inf
    assert (np.load(gloam.save_image(depth, tmp_path / "d.npy")) == depth).all()
    import OpenEXR

    f = OpenEXR.File(str(gloam.save_image(depth, tmp_path / "d.exr")))
    assert (f.channels()["Y"].pixels == depth).all()
    hdr = rng.uniform(0, 40, (12, 20, 3)).astype("f4")
    f = OpenEXR.File(str(gloam.save_image(hdr, tmp_path / "h.exr")))
    assert (f.channels()["RGB"].pixels == hdr).all()
    from gloam.techniques.envmap.io import read_hdr

    back = read_hdr(gloam.save_image(hdr, tmp_path / "h.hdr"))
    assert np.abs(back - hdr).max() <= hdr.max(axis=-1, keepdims=True).max() / 128  # RGBE step
    with pytest.raises(gloam.OutputError, match="8-bit"):
        gloam.save_image(hdr, tmp_path / "x.png")
    with pytest.raises(gloam.OutputError, match="unsupported image format"):
        gloam.save_image(img, tmp_path / "x.webp")
    with pytest.raises(gloam.OutputError, match="expected an"):
        gloam.save_image(np.zeros((2, 2, 2), np.uint8), tmp_path / "x.png")
    assert not list(tmp_path.glob(".*.tmp"))


# --- meshes from Python -----------------------------------------------------------------------

AMBIENT_ONLY = {"lights": [{"type": "ambient"}], "render": {"background": [0, 0, 0]}}
CAM = gloam.Camera(position=(0, 0, 4), target=(0, 0, 0))


def _flat_render(renderer, obj, **kw) -> np.ndarray:
    """Under a white ambient light of intensity 1 the pixel is the surface's sRGB colour."""
    s = gloam.Scene(
        lights=[gloam.AmbientLight()], render={"background": (0, 0, 0)}, objects=[obj], camera=CAM
    )
    return np.asarray(renderer.render(s, width=40, height=40, samples=1, **kw)).astype(int)


def test_trimesh_with_vertex_and_face_colours(renderer):
    box = trimesh.creation.box(extents=(2, 2, 2))
    box.visual.vertex_colors = np.tile([200, 40, 90, 255], (len(box.vertices), 1))
    img = _flat_render(renderer, gloam.SceneObject(mesh=box))
    assert np.abs(img[20, 20] - [200, 40, 90]).max() <= 1  # the colour, in sRGB, exactly
    # the material still multiplies (diffuse given explicitly)
    img = _flat_render(renderer, gloam.SceneObject(mesh=box, material={"diffuse": (0.5, 1, 1)}))
    want = linear_to_srgb8(gloam.colors.srgb_to_linear(np.array([200, 40, 90]) / 255) * [
        float(gloam.colors.srgb_to_linear(0.5)), 1, 1])  # fmt: skip
    assert np.abs(img[20, 20] - want).max() <= 1
    faces = trimesh.creation.box(extents=(2, 2, 2))
    faces.visual.face_colors = np.tile([10, 220, 30, 255], (len(faces.faces), 1))
    img = _flat_render(renderer, gloam.SceneObject(mesh=faces))
    assert np.abs(img[20, 20] - [10, 220, 30]).max() <= 1


def test_trimesh_texture_and_scene_transforms(renderer):
    from PIL import Image

    plane = trimesh.Trimesh(
        vertices=[[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]],
        faces=[[0, 1, 2], [0, 2, 3]],
        process=False,
    )
    tex = np.zeros((8, 8, 3), np.uint8)
    tex[:4] = [255, 0, 0]  # top half red
    tex[4:] = [0, 0, 255]  # bottom half blue
    plane.visual = trimesh.visual.TextureVisuals(
        uv=[[0, 0], [1, 0], [1, 1], [0, 1]], image=Image.fromarray(tex)
    )
    img = _flat_render(renderer, gloam.SceneObject(mesh=plane))
    assert img[12, 20, 0] > 200 and img[12, 20, 2] < 60  # upper half red
    assert img[28, 20, 2] > 200 and img[28, 20, 0] < 60  # lower half blue
    # a trimesh.Scene: its node transforms apply (the plane moved right)
    sc = trimesh.Scene()
    sc.add_geometry(plane, transform=trimesh.transformations.translation_matrix([1.2, 0, 0]))
    img = _flat_render(renderer, gloam.SceneObject(mesh=sc))
    assert img[20, 5].max() < 10 and img[20, 35].max() > 100


def test_trimesh_meshes_are_cached_by_content(renderer):
    box = trimesh.creation.box()
    box.visual.vertex_colors = np.tile([255, 0, 0, 255], (len(box.vertices), 1))
    s = gloam.Scene(lights=[gloam.AmbientLight()], camera=CAM,
                    objects=[gloam.SceneObject(mesh=box), gloam.SceneObject(mesh=box)])  # fmt: skip
    before = len(renderer.meshes)
    renderer.render(s, width=16, height=16, samples=1)
    assert len(renderer.meshes) == before + 1  # one upload for both objects
    a = np.asarray(renderer.render(s, width=16, height=16, samples=1))
    box.visual.vertex_colors = np.tile([0, 255, 0, 255], (len(box.vertices), 1))
    b = np.asarray(renderer.render(s, width=16, height=16, samples=1))
    assert a[8, 8, 0] > 200 and b[8, 8, 1] > 200  # the change is seen


def test_toml_refuses_what_only_python_can_give(tmp_path):
    bad = tmp_path / "s.toml"
    bad.write_text("[[objects]]\nmesh = 3\n")
    with pytest.raises(gloam.SceneError, match=r"objects\[0\]\.mesh: expected a primitive"):
        gloam.load_scene(bad)


# --- fit ------------------------------------------------------------------------------------


def _world_box(renderer, s, i=0):
    table = renderer.prepared(s)
    pts = []
    for k, gpu, model in table.entries():
        if k != i:
            continue
        p = gpu.part.positions.astype(np.float64)
        pts.append(p @ model[:3, :3].T + model[:3, 3])
    p = np.concatenate(pts)
    return p.min(axis=0), p.max(axis=0)


@pytest.mark.parametrize("seed", range(5))
def test_fit_scales_to_the_size_and_stands_on_the_ground(renderer, seed):
    rng = np.random.default_rng(seed)
    extents = rng.uniform(1, 300, 3)
    mesh = trimesh.creation.box(extents=extents)
    mesh.apply_translation(rng.uniform(-500, 500, 3))
    fit = float(rng.uniform(0.5, 4))
    at = tuple(rng.uniform(-2, 2, 3))
    s = gloam.Scene(objects=[gloam.SceneObject(mesh=mesh, fit=fit, position=at)])
    lo, hi = _world_box(renderer, s)
    assert (hi - lo).max() == pytest.approx(fit, rel=1e-5)
    assert (hi - lo) == pytest.approx(extents * fit / extents.max(), rel=1e-5)
    assert lo[1] == pytest.approx(at[1], abs=1e-5 * fit)  # on the object's ground
    assert (lo[[0, 2]] + hi[[0, 2]]) / 2 == pytest.approx(np.array(at)[[0, 2]], abs=1e-5 * fit)
    # the ray-traced shadows see the same geometry
    from gloam.techniques.shadows.raytraced import SceneBVH

    bvh = SceneBVH(s)
    assert bvh.bounds[0] == pytest.approx(lo, abs=1e-4) and bvh.bounds[1] == pytest.approx(
        hi, abs=1e-4
    )


def test_fit_in_a_scene_file_and_the_camera_inside_warning(renderer, tmp_path):
    cow = (ASSETS / "meshes" / "spot" / "spot_triangulated.obj").as_posix()
    big = tmp_path / "big.toml"
    big.write_text(
        f'[camera]\nposition = [0.2, 0.3, 0.1]\ntarget = [0, 0, -1]\n[[lights]]\ntype = "ambient"\n'
        f'[[objects]]\nmesh = "{cow}"\nscale = 100\n'
    )
    with pytest.warns(gloam.GloamWarning, match=r"objects\[0\]: the camera is inside .*fit = SIZE"):
        renderer.render(gloam.load_scene(big), width=16, height=16, samples=1)
    fitted = tmp_path / "fit.toml"
    fitted.write_text(big.read_text().replace("scale = 100", "fit = 0.2"))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        s = gloam.load_scene(fitted)
        renderer.render(s, width=16, height=16, samples=1)
    lo, hi = _world_box(renderer, s)
    assert math.isclose(float((hi - lo).max()), 0.2, rel_tol=1e-5) and abs(lo[1]) < 1e-6
    with pytest.raises(gloam.SceneError, match="fit: expected a value > 0"):
        scene(objects=[{"mesh": "cube", "fit": 0}])
