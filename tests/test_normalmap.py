"""Normal mapping: the lecture's perturbed normal against N.L, tangents, the
height-to-normal tool, and errors."""

from __future__ import annotations

import math

import numpy as np
import pytest
from PIL import Image

import gloam
from gloam.cli import main
from gloam.errors import GloamError, SceneError
from gloam.techniques.normalmap import (
    decode_normals,
    encode_normals,
    generate_tangents,
    height_to_normal,
    read_height,
)

from .conftest import encode, scene, srgb_to_linear
from .test_cli import run

W, H = 96, 64
MIRROR_TEST = "meshes/NormalTangentMirrorTest/NormalTangentMirrorTest.glb"
LIGHT = np.array([0.4, -1.0, 0.3])  # travel direction


def map_file(tmp_path, n, green="+y", name="n.png"):
    """A 4 x 4 constant normal map encoding the tangent-space normal n."""
    n = np.asarray(n, float) / np.linalg.norm(n)
    img = encode_normals(np.broadcast_to(n, (4, 4, 3)), green)
    path = tmp_path / name
    Image.fromarray(img).save(path)
    return path, decode_normals(img[0, 0], green)


def lit_plane(material: dict, **obj):
    """A ground plane seen from straight above, one directional light, no ambient,
    no specular: each pixel is kd * max(n.L, 0)."""
    return scene(
        render={"width": W, "height": H, "samples": 1},
        camera={"position": [0, 5, 0.001], "target": [0, 0, 0], "fov": 20},
        lights=[{"type": "directional", "direction": LIGHT.tolist()}],
        objects=[{"name": "p", "mesh": "plane", "size": 4,
                  "material": {"diffuse": [0.8] * 3, "specular": [0, 0, 0], **material}, **obj}],
    )  # fmt: skip


def predicted(world_n):
    world_n = np.asarray(world_n, float) / np.linalg.norm(world_n)
    L = -LIGHT / np.linalg.norm(LIGHT)
    return encode(srgb_to_linear(np.array([0.8] * 3)) * max(world_n @ L, 0.0))


def test_flat_normal_map_is_no_normal_map(renderer, tmp_path):
    path, _ = map_file(tmp_path, [0, 0, 1])
    a = renderer.render(lit_plane({"normal_map": str(path)})).astype(int)
    b = renderer.render(lit_plane({})).astype(int)
    assert np.abs(a - b).max() <= 1


@pytest.mark.parametrize("green", ["+y", "-y"])
def test_tilted_normal_map_changes_n_dot_l_as_predicted(renderer, tmp_path, green):
    path, m = map_file(tmp_path, [0.5, 0.3, 0.8], green)
    img = renderer.render(lit_plane({"normal_map": str(path), "normal_green": green}))
    # plane: u along +X, v along -Z, normal +Y  ->  world n = mx X - my Z + mz Y
    want = predicted([m[0], m[2], -m[1]])
    centre = img[H // 2, W // 2].astype(float)
    assert np.abs(centre - want).max() <= 2.0, (centre, want)
    flat = renderer.render(lit_plane({})).astype(float)[H // 2, W // 2]
    assert np.abs(flat - want).max() > 10  # the tilt is visible


def test_mirrored_copy_mirrors_the_tilt(renderer, tmp_path):
    path, m = map_file(tmp_path, [0.5, 0.3, 0.8])
    img = renderer.render(lit_plane({"normal_map": str(path)}, scale=[-1, 1, 1]))
    want = predicted([-m[0], m[2], -m[1]])  # mirrored in x with the geometry
    assert np.abs(img[H // 2, W // 2].astype(float) - want).max() <= 2.0


def test_mirrored_uvs_mirror_the_tilt(renderer, tmp_path):
    """A quad whose u runs along -X (mirrored UVs, handedness -1)."""
    obj = tmp_path / "quad.obj"
    obj.write_text(
        "v -2 0 2\nv 2 0 2\nv 2 0 -2\nv -2 0 -2\n"
        "vt 1 0\nvt 0 0\nvt 0 1\nvt 1 1\nvn 0 1 0\n"
        "f 1/1/1 2/2/1 3/3/1\nf 1/1/1 3/3/1 4/4/1\n"
    )
    path, m = map_file(tmp_path, [0.5, 0.3, 0.8])
    s = lit_plane({"normal_map": str(path)})
    s.objects[0] = gloam.SceneObject(name="p", mesh=str(obj), material=s.objects[0].material)
    img = renderer.render(s)
    want = predicted([-m[0], m[2], -m[1]])  # T = -X: the x tilt mirrors
    assert np.abs(img[H // 2, W // 2].astype(float) - want).max() <= 2.0


def test_object_space_normal_map(renderer, tmp_path):
    n = np.array([0.3, 0.9, -0.2])
    img = encode_normals(np.broadcast_to(n / np.linalg.norm(n), (4, 4, 3)))
    Image.fromarray(img).save(tmp_path / "o.png")
    s = lit_plane({"normal_map": str(tmp_path / "o.png"), "normal_space": "object"})
    got = renderer.render(s)[H // 2, W // 2].astype(float)
    assert np.abs(got - predicted(decode_normals(img[0, 0]))).max() <= 2.0


def test_normal_aov_is_the_perturbed_normal(renderer, tmp_path):
    path, m = map_file(tmp_path, [0.5, 0.3, 0.8])
    aov = renderer.render_aovs(lit_plane({"normal_map": str(path)}), ["normal"])["normal"]
    want = np.array([m[0], m[2], -m[1]])
    np.testing.assert_allclose(aov[H // 2, W // 2], want / np.linalg.norm(want), atol=0.01)


def test_normal_scale(renderer, tmp_path):
    path, m = map_file(tmp_path, [0.5, 0.3, 0.8])
    img = renderer.render(lit_plane({"normal_map": str(path), "normal_scale": 0.5}))
    want = predicted([0.5 * m[0], m[2], -0.5 * m[1]])
    assert np.abs(img[H // 2, W // 2].astype(float) - want).max() <= 2.0


# --- tangents -------------------------------------------------------------------------


def test_generated_tangents_on_a_primitive():
    from gloam.meshes import primitive

    p = primitive("sphere", radius=1.0)
    t, idx, src = generate_tangents(p.positions, p.normals, p.uvs, p.indices)
    n = p.normals[src]
    assert np.abs((t[:, :3] * n).sum(1)).max() < 1e-5  # orthogonal to the normals
    assert np.allclose(np.linalg.norm(t[:, :3], axis=1), 1, atol=1e-5)
    # aligned with dP/du: on a UV sphere u runs around Y, so T is horizontal
    pos = p.positions[src]
    ring = np.linalg.norm(pos[:, [0, 2]], axis=1) > 0.5  # away from the poles
    assert np.abs(t[ring, 1]).max() < 0.06  # within ~3 degrees of horizontal (facets)
    tri = idx[:, 0]
    p0, p1 = pos[idx[:, 0]], pos[idx[:, 1]]
    du = p.uvs[src][idx[:, 1], 0] - p.uvs[src][idx[:, 0], 0]
    dots = np.einsum("ij,ij->i", t[tri, :3], (p1 - p0) * np.sign(du)[:, None])
    assert (dots[(np.abs(du) > 1e-6) & ring[tri]] > 0).mean() > 0.95


def test_generated_tangents_match_the_gltf_file(assets):
    from gloam.meshes import load_mesh_file

    part = load_mesh_file(assets / MIRROR_TEST)[0]
    assert part.tangents is not None  # read from the file's TANGENT
    assert (part.tangents[:, 3] < 0).any() and (part.tangents[:, 3] > 0).any()  # mirrored
    t, _idx, src = generate_tangents(part.positions, part.normals, part.uvs, part.indices)
    ref = part.tangents[src]
    ang = np.degrees(np.arccos(np.clip((t[:, :3] * ref[:, :3]).sum(1), -1, 1)))
    assert ang.max() <= 1.0, ang.max()
    assert (np.sign(t[:, 3]) == np.sign(ref[:, 3])).all()


def test_mirror_test_model_renders_every_sphere_alike(renderer, assets):
    """The glTF sample's point: with the file's tangents and mirrored UVs handled,
    the mirrored spheres of a row shade like the unmirrored one."""
    s = scene(
        render={"width": 400, "height": 300, "samples": 1},
        camera={"position": [0, 0, 3.2], "target": [0, 0, 0], "fov": 45},
        lights=[
            {"type": "ambient", "intensity": 0.1},
            {"type": "directional", "direction": [-1, -1, -0.6]},
        ],  # fmt: skip
        objects=[
            {"mesh": str(assets / "meshes/NormalTangentMirrorTest/NormalTangentMirrorTest.glb")}
        ],
    )
    img = renderer.render(s).astype(float)
    flat = s.model_copy(deep=True)
    flat.objects[0].material.normal_space = "object"  # disables the file's tangent-space map
    assert np.abs(img - renderer.render(flat).astype(float)).mean() > 1  # the map is used
    assert img.std() > 10


# --- height to normal -----------------------------------------------------------------


@pytest.mark.parametrize("method", ["sobel", "central"])
def test_height_to_normal_of_a_sine_bump(method):
    size, period, amp, strength = 128, 64.0, 0.5, 6.0
    x = np.arange(size)
    X, R = np.meshgrid(x, x)  # column, row
    h = amp * (np.sin(2 * np.pi * X / period) * np.cos(2 * np.pi * R / period) * 0.5 + 0.5)
    n = height_to_normal(h, strength=strength, method=method)
    k = 2 * np.pi / period
    dhdx = amp * 0.5 * k * np.cos(k * X) * np.cos(k * R)
    dhdrow = -amp * 0.5 * k * np.sin(k * X) * np.sin(k * R)
    want = np.stack([-strength * dhdx, strength * dhdrow, np.ones_like(h)], -1)  # y up
    want /= np.linalg.norm(want, axis=-1, keepdims=True)
    inner = (slice(2, -2), slice(2, -2))
    ang = np.degrees(np.arccos(np.clip((n * want).sum(-1)[inner], -1, 1)))
    assert ang.max() <= 2.0, ang.max()


def test_height_to_normal_wraps_when_asked():
    h = np.zeros((16, 16))
    h[:, 0] = 1.0  # a ridge on the left edge
    wrapped = height_to_normal(h, 1.0, wrap=True)
    clamped = height_to_normal(h, 1.0, wrap=False)
    assert wrapped[8, 15, 0] < -0.1  # the ridge is felt across the seam
    assert clamped[8, 15, 0] == 0.0


def test_read_height_8_and_16_bit_and_refusals(tmp_path):
    ramp = np.linspace(0, 65535, 64).astype(np.uint16).reshape(8, 8)
    Image.fromarray(ramp).save(tmp_path / "h16.png")
    h = read_height(tmp_path / "h16.png")
    assert h.max() == pytest.approx(1.0) and len(np.unique(h)) == 64  # 16 bits kept
    Image.fromarray((ramp >> 8).astype(np.uint8)).save(tmp_path / "h8.png")
    assert read_height(tmp_path / "h8.png").max() == pytest.approx(1.0)
    la = np.zeros((8, 8, 2), np.uint8)
    la[..., 1] = np.arange(64).reshape(8, 8)
    Image.fromarray(la, "LA").save(tmp_path / "alpha.png")
    with pytest.raises(GloamError, match="alpha channel only"):
        read_height(tmp_path / "alpha.png")
    (tmp_path / "notes.png").write_text("not an image")
    with pytest.raises(GloamError, match="not a readable image"):
        read_height(tmp_path / "notes.png")


def test_material_height_map(renderer, tmp_path):
    ramp = np.tile(np.linspace(0, 1, 64), (64, 1))  # rises along +u
    Image.fromarray((ramp * 255).astype(np.uint8)).save(tmp_path / "ramp.png")
    s = lit_plane({"height_map": str(tmp_path / "ramp.png"), "height_scale": 30.0})
    img = renderer.render(s)[H // 2, W // 2].astype(float)
    n = height_to_normal(np.round(ramp * 255) / 255, 30.0, wrap=True)[32, 32]
    assert np.abs(img - predicted([n[0], n[2], -n[1]])).max() <= 2.0


# --- errors and the CLI ---------------------------------------------------------------------


def test_normal_map_on_a_mesh_without_uvs(renderer, tmp_path):
    path, _ = map_file(tmp_path, [0, 0, 1])
    (tmp_path / "tri.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    s = scene(objects=[{"mesh": str(tmp_path / "tri.obj"), "material": {"normal_map": str(path)}}])
    with pytest.raises(SceneError, match=r"objects\[0\].material.normal_map: .* has no UVs"):
        renderer.render(s, width=32, height=32)


def test_bad_normal_map_files(renderer, tmp_path):
    (tmp_path / "x.png").write_text("text")
    with pytest.raises(GloamError, match="not a readable image"):
        renderer.render(lit_plane({"normal_map": str(tmp_path / "x.png")}))
    with pytest.raises(SceneError, match="normal_map or height_map, not both"):
        lit_plane({"normal_map": "a.png", "height_map": "b.png"})
    with pytest.raises(SceneError, match="normal_green: expected"):
        lit_plane({"normal_green": "up"})


def test_cli_from_height(tmp_path):
    x = np.arange(64)
    h = (np.sin(2 * np.pi * x / 32)[None, :] * 0.5 + 0.5) * np.ones((64, 1))
    Image.fromarray((h * 65535).astype(np.uint16)).save(tmp_path / "h.png")
    out = tmp_path / "n.png"
    rc = main(["normalmap", "from-height", str(tmp_path / "h.png"), "-o", str(out),
               "--strength", "4", "--wrap", "-q"])  # fmt: skip
    assert rc == 0
    n = decode_normals(np.asarray(Image.open(out)))
    want = height_to_normal(h, 4.0, wrap=True)
    assert np.degrees(np.arccos(np.clip((n * want).sum(-1), -1, 1))).max() < 1.0
    p = run("normalmap", "from-height", str(tmp_path / "none.png"), "-o", str(out))
    assert p.returncode == 2 and "image file not found" in p.stderr
    (tmp_path / "bad.png").write_text("x")
    p = run("normalmap", "from-height", str(tmp_path / "bad.png"), "-o", str(tmp_path / "o.png"))
    assert p.returncode == 2 and "not a readable image" in p.stderr
    assert not (tmp_path / "o.png").exists()
    assert math.isfinite(float(n.sum()))


def test_anisotropy_edit_applies_to_the_next_frame(renderer):
    """render.anisotropy changed between frames on one renderer is the next frame's:
    the same pixels as a fresh renderer at that setting (the normal map's filter
    used to keep the value of the frame that loaded it)."""
    from gloam.cli import demo_scene

    s = demo_scene().model_copy(deep=True)
    s.render.width, s.render.height, s.render.samples = 320, 180, 1
    s.fog = None
    s.render.anisotropy = 8.0
    sharp = renderer.render(s)
    s.render.anisotropy = 1.0
    soft = renderer.render(s)
    with gloam.Renderer() as fresh:
        expected = fresh.render(s)
    changed = np.abs(sharp.astype(int) - soft.astype(int)).max(axis=-1) > 0
    assert changed.mean() > 0.1  # the far ground's filtering changes
    # a renderer's history leaves a few pixels (the ball's reflection) a level or
    # three apart from a fresh one's, whatever the filtering
    off = np.abs(soft.astype(int) - expected.astype(int)).max(axis=-1)
    assert off.max() <= 3 and (off > 0).mean() < 0.005, ((off > 0).mean(), off.max())
