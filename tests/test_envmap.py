"""Environment mapping: the mapping functions (the lecture's worked example), the
GPU samplers against them, round trips, reflection and refraction, the skybox,
capture, conversions and errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import gloam
from gloam.errors import GloamError
from gloam.techniques.envmap import (
    FACES,
    cube_to_direction,
    direction_to_cube,
    direction_to_equirect,
    direction_to_sphere,
    equirect_to_direction,
    load_env,
    sphere_to_direction,
)
from gloam.techniques.envmap.convert import convert
from gloam.techniques.envmap.gpu import CAPTURE_VIEWS, GpuEnv
from gloam.techniques.envmap.io import EnvImage, join_cross

from .conftest import scene
from .test_cli import run

FACE_COLOURS = {  # sRGB, one per face
    "+x": (0.9, 0.1, 0.1),
    "-x": (0.1, 0.9, 0.9),
    "+y": (0.1, 0.9, 0.1),
    "-y": (0.9, 0.1, 0.9),
    "+z": (0.1, 0.1, 0.9),
    "-z": (0.9, 0.9, 0.1),
}


def random_dirs(n=12000, seed=0):
    d = np.random.default_rng(seed).normal(size=(n, 3))
    return d / np.linalg.norm(d, axis=1, keepdims=True)


# --- mapping functions -------------------------------------------------------------------


def test_lecture_worked_example():
    assert direction_to_cube((-4, 3, -1), convention="lecture") == ("-x", 0.875, 0.375)
    assert direction_to_cube((-4, 3, -1)) == ("-x", 0.375, 0.125)  # OpenGL's table
    d = cube_to_direction("-x", 0.875, 0.375, convention="lecture")
    np.testing.assert_allclose(d, np.array([-4, 3, -1]) / np.sqrt(26), atol=1e-12)


@pytest.mark.parametrize("convention", ["opengl", "lecture"])
def test_cube_round_trip(convention):
    d = random_dirs(5000)
    f, s, t = direction_to_cube(d, convention)
    np.testing.assert_allclose(cube_to_direction(f, s, t, convention), d, atol=1e-12)
    assert set(f) == set(FACES)


def test_opengl_table_on_the_axes():
    axes = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]
    for face, d in zip(FACES, axes, strict=True):
        assert direction_to_cube(d) == (face, 0.5, 0.5)
    assert direction_to_cube((1, 0.5, 0.25)) == ("+x", (1 - 0.25) / 2, (1 - 0.5) / 2)


def test_sphere_and_equirect_round_trips_and_conventions():
    d = random_dirs(5000)
    s, t = direction_to_sphere(d)
    ok = d[:, 2] > -0.999
    np.testing.assert_allclose(sphere_to_direction(s, t)[ok], d[ok], atol=1e-9)
    assert direction_to_sphere((0, 0, 1)) == (0.5, 0.5)  # +Z at the disc's centre
    u, v = direction_to_equirect(d)
    np.testing.assert_allclose(equirect_to_direction(u, v), d, atol=1e-9)
    assert direction_to_equirect((0, 0, -1)) == (0.5, 0.5)  # -Z at the image centre
    assert direction_to_equirect((1, 0, 0))[0] == pytest.approx(0.75)
    assert direction_to_equirect((0, 1, 0))[1] == pytest.approx(0.0)  # +Y: top row


def test_capture_cameras_match_the_face_table():
    """A capture camera's pixel, after the vertical flip, looks where the face's
    (s, t) points: the faces of a capture are OpenGL faces."""
    n = 8
    c = (np.arange(n) + 0.5) / n * 2 - 1
    for face, (fwd, up) in CAPTURE_VIEWS.items():
        f, u = np.asarray(fwd, float), np.asarray(up, float)
        r = np.cross(f, u)
        rows, cols = np.meshgrid(c, c, indexing="ij")
        d = f + cols[..., None] * r - rows[..., None] * u  # rendered image, row 0 at top
        d = d[::-1]  # the flip
        from gloam.techniques.envmap.mapping import cube_face_directions

        want = cube_face_directions(face, n)
        np.testing.assert_allclose(d / np.linalg.norm(d, axis=-1, keepdims=True), want, atol=1e-9)


# --- the GPU samplers against the functions --------------------------------------------------


def coded_cube(n=64) -> EnvImage:
    """Each texel holds its own (s, t) at its centre and its face index / 5."""
    c = (np.arange(n) + 0.5) / n
    t, s = np.meshgrid(c, c, indexing="ij")
    faces = [np.stack([s, t, np.full_like(s, k / 5)], -1) for k in range(6)]
    return EnvImage("cube", np.stack(faces).astype(np.float32))


def nearest(genv, renderer):
    genv.texture.filter = (renderer.ctx.NEAREST, renderer.ctx.NEAREST)
    return genv


def test_gpu_cube_sampling_agrees_with_numpy(renderer):
    n = 64
    genv = nearest(GpuEnv(renderer.ctx, coded_cube(n)), renderer)
    d = random_dirs(12000)
    got = renderer.feature("envmap").textures.probe(genv, d.reshape(120, 100, 3)).reshape(-1, 3)
    genv.release()
    f, s, t = direction_to_cube(d)
    face = np.array(FACES)[np.round(got[:, 2] * 5).astype(int)]
    assert (face == f).mean() == 1.0
    assert np.abs(got[:, 0] - s).max() <= 0.5 / n + 1e-3
    assert np.abs(got[:, 1] - t).max() <= 0.5 / n + 1e-3


@pytest.mark.parametrize("kind", ["sphere", "equirect"])
def test_gpu_2d_sampling_agrees_with_numpy(renderer, kind):
    h, w = (128, 128) if kind == "sphere" else (64, 128)
    # image row 0 is the top: its texel centres' (s, t) with t up, or (u, v) with v down
    x = (np.arange(w) + 0.5) / w
    y = (np.arange(h) + 0.5) / h
    xx, yy = np.meshgrid(x, y)
    second = 1 - yy if kind == "sphere" else yy
    genv = nearest(
        GpuEnv(
            renderer.ctx,
            EnvImage(kind, np.stack([xx, second, np.zeros_like(xx)], -1).astype(np.float32)),
        ),
        renderer,
    )
    d = random_dirs(12000, seed=1)
    if kind == "sphere":
        d = d[d[:, 2] > -0.9][:10000]  # off the rim's singular point
    got = renderer.feature("envmap").textures.probe(genv, d.reshape(100, -1, 3)).reshape(-1, 3)
    genv.release()
    a, b = direction_to_sphere(d) if kind == "sphere" else direction_to_equirect(d)
    du = np.abs(got[:, 0] - a)
    if kind == "equirect":
        du = np.minimum(du, 1 - du)  # u wraps
    assert du.max() <= 0.5 / w + 1e-3
    assert np.abs(got[:, 1] - b).max() <= 0.5 / h + 1e-3


def test_round_trips_through_equirect_and_sphere(renderer, assets):
    cube = load_env(str(assets / "cubemap" / "humus"))
    back_eq = convert(renderer, convert(renderer, cube, "equirect", 128), "cube", 128)
    back_sp = convert(renderer, convert(renderer, cube, "sphere", 128), "cube", 128)
    ref = convert(renderer, cube, "cube", 128).data
    mae_eq = np.abs(back_eq.data - ref).mean()
    mae_sp = np.abs(back_sp.data - ref).mean()
    assert mae_eq < 0.02, mae_eq
    assert mae_sp < 0.04, mae_sp
    # the sphere map's resolution is poorest at its rim, which shows -Z
    err = np.abs(back_sp.data - ref).mean(axis=(1, 2, 3))
    assert err[FACES.index("-z")] > err[FACES.index("+z")]


# --- materials, skybox, capture -----------------------------------------------------------------


def face_cube(tmp_path, n=16):
    for f, c in FACE_COLOURS.items():
        name = {"+": "pos", "-": "neg"}[f[0]] + f[1]
        Image.fromarray(np.full((n, n, 3), np.round(np.array(c) * 255), np.uint8)).save(
            tmp_path / f"{name}.png"
        )
    return str(tmp_path)


def srgb8(c):
    return np.round(np.array(c) * 255)


def env_scene(env: dict, objects, **render):
    return scene(
        render={"width": 81, "height": 81, "samples": 1, **render},
        camera={"position": [0, 0, 5], "target": [0, 0, 0], "fov": 30},
        environment=env,
        lights=[],
        objects=objects,
    )


MIRROR = {
    "mesh": "sphere",
    "radius": 1,
    "segments": 128,
    "rings": 64,
    "material": {"reflect": 1.0, "diffuse": [0, 0, 0], "specular": [0, 0, 0]},
}


def test_mirror_sphere_shows_behind_the_camera_at_its_centre(renderer, tmp_path):
    s = env_scene({"map": face_cube(tmp_path)}, [MIRROR])
    img = renderer.render(s).astype(float)
    assert np.abs(img[40, 40] - srgb8(FACE_COLOURS["+z"])).max() <= 2
    # at the rim the view grazes the sphere: the reflection looks past it, to -Z
    on = np.isfinite(renderer.render_aovs(s, ["position"])["position"][40, :, 0])
    rim = int(np.nonzero(on)[0].max())
    assert np.abs(img[40, rim] - srgb8(FACE_COLOURS["-z"])).max() <= 2, img[40, rim]
    assert np.abs(img[40, rim - 12] - srgb8(FACE_COLOURS["+x"])).max() <= 2  # the side: +X
    # the skybox around it: the camera looks along -Z
    assert np.abs(img[2, 40] - srgb8(FACE_COLOURS["-z"])).max() <= 2


def test_refraction_through_a_glass_sphere_inverts(renderer, tmp_path):
    top_red = np.zeros((64, 128, 3), np.uint8)
    top_red[:32] = (230, 20, 20)
    top_red[32:] = (20, 20, 230)
    Image.fromarray(top_red).save(tmp_path / "sky.png")
    glass = {
        **MIRROR,
        "material": {"refract": 1.0, "ior": 1.5, "diffuse": [0, 0, 0], "specular": [0, 0, 0]},
    }
    img = renderer.render(env_scene({"map": str(tmp_path / "sky.png")}, [glass])).astype(int)
    upper, lower = img[25, 40], img[55, 40]  # on the sphere, above and below its centre
    assert upper[2] > 150 and upper[0] < 80  # the lower half of the world (blue) on top
    assert lower[0] > 150 and lower[2] < 80
    sky_top = img[1, 40]
    assert sky_top[0] > 150  # the skybox itself is upright


def test_skybox_rotation_matches_the_reflections(renderer, tmp_path):
    env = {"map": face_cube(tmp_path), "rotation": 90}
    img = renderer.render(env_scene(env, [MIRROR])).astype(float)
    # rotated +90 degrees about +Y: +X turns to -Z, -Z to -X, -X to +Z, +Z to +X
    assert np.abs(img[2, 40] - srgb8(FACE_COLOURS["+x"])).max() <= 2  # sky ahead (-Z)
    assert np.abs(img[40, 40] - srgb8(FACE_COLOURS["-x"])).max() <= 2  # reflects +Z


def test_fresnel_and_roughness(renderer, tmp_path):
    base = {"map": face_cube(tmp_path)}
    fres = {
        **MIRROR,
        "material": {
            "reflect": 1.0,
            "fresnel": True,
            "ior": 1.5,
            "diffuse": [0, 0, 0],
            "specular": [0, 0, 0],
        },
    }
    img = renderer.render(env_scene(base, [fres])).astype(float)
    centre, edge = img[40, 40].max(), img[40, 70].max()
    assert centre < 80 < edge  # F0 = 0.04 head-on, towards 1 at grazing angles
    rough = {**MIRROR, "material": {**MIRROR["material"], "roughness": 1.0}}
    blurred = renderer.render(env_scene(base, [rough])).astype(float)
    sharp = renderer.render(env_scene(base, [MIRROR])).astype(float)
    assert blurred[20:60, 20:60].std() < sharp[20:60, 20:60].std()


def test_capture_puts_each_wall_on_its_face(renderer):
    walls = []
    for f, c in FACE_COLOURS.items():
        axis = "xyz".index(f[1])
        pos = [0.0, 0.0, 0.0]
        pos[axis] = 3.0 if f[0] == "+" else -3.0
        walls.append(
            {
                "mesh": "cube",
                "size": 1,
                "position": pos,
                "scale": [0.1 if k == axis else 12 for k in range(3)],
                "material": {"diffuse": list(c)},
            }
        )
    s = scene(render={"samples": 1}, lights=[{"type": "ambient"}], objects=walls)
    cube = renderer.feature("envmap").textures.capture(s, (0, 0, 0), 32)
    from gloam.colors import srgb_to_linear

    for k, f in enumerate(FACES):
        np.testing.assert_allclose(
            cube.data[k].mean(axis=(0, 1)), srgb_to_linear(np.array(FACE_COLOURS[f])), atol=0.01
        )


def test_dynamic_reflection_sees_its_neighbours(renderer, tmp_path):
    objs = [
        {**MIRROR, "material": {**MIRROR["material"], "env": "dynamic"}},
        {"mesh": "cube", "size": 1, "position": [2.5, 0, 0], "material": {"diffuse": [1, 1, 1]}},
    ]
    s = env_scene({"map": face_cube(tmp_path), "dynamic_size": 32}, objs, width=121, height=81)
    s.lights = [gloam.AmbientLight()]
    before = renderer.stats["env_captures"]
    img = renderer.render(s).astype(int)
    renderer.render(s)
    assert renderer.stats["env_captures"] - before == 1  # nothing it sees changed: re-used
    # the mirror's right side (facing +X, towards the cube) reflects the white cube
    on = np.isfinite(renderer.render_aovs(s, ["position"])["position"][..., 0])
    mirror = on.copy()
    mirror[:, 85:] = False  # the cube itself, to the right of the sphere
    white = (img.min(axis=2) > 240) & mirror
    assert white.sum() >= 5
    s.objects[0].material.env = "scene"  # the static map does not know the cube
    static = renderer.render(s).astype(int)
    assert ((static.min(axis=2) > 240) & mirror).sum() == 0


# --- files, conversions, errors ----------------------------------------------------------------


def test_cross_layouts_round_trip(tmp_path):
    cube = coded_cube(8).data
    for layout, aspect in (("hcross", (24, 32)), ("vcross", (32, 24))):
        img = join_cross(cube, layout)
        assert img.shape[:2] == aspect
        Image.fromarray(np.round(img * 255).astype(np.uint8)).save(tmp_path / f"{layout}.png")
        back = load_env(str(tmp_path / f"{layout}.png"))
        assert back.kind == "cube"
        from gloam.colors import srgb_to_linear

        want = srgb_to_linear(np.round(cube * 255) / 255)
        np.testing.assert_allclose(back.data, want, atol=1e-5)


def test_hdr_round_trip(tmp_path, renderer):
    from gloam.techniques.envmap.convert import write_hdr
    from gloam.techniques.envmap.io import read_hdr

    img = np.random.default_rng(0).uniform(0, 50, (16, 32, 3)).astype(np.float32)
    write_hdr(tmp_path / "x.hdr", img)
    back = read_hdr(tmp_path / "x.hdr")
    # RGBE: an 8-bit mantissa per channel on the pixel's largest channel's exponent
    assert (np.abs(back - img) <= img.max(axis=-1, keepdims=True) / 128).all()


def test_reads_the_vendored_hdr(assets):
    env = load_env(str(assets / "env" / "rooitou_park_1k.hdr"))
    assert env.kind == "equirect" and env.hdr and env.data.max() > 1000


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda d: Image.new("RGB", (16, 12)).save(d / "negz.png"), "faces must be square"),
        (lambda d: Image.new("RGB", (8, 8)).save(d / "negz.png"), "every face must have the same"),
        (lambda d: (d / "negz.png").unlink(), "face -z is missing"),
    ],
    ids=["non-square", "mismatched", "missing"],
)
def test_bad_cube_faces(tmp_path, make, message):
    face_cube(tmp_path)
    make(tmp_path)
    with pytest.raises(GloamError, match=message):
        load_env(str(tmp_path))


def test_bad_layouts(tmp_path):
    Image.new("RGB", (40, 24)).save(tmp_path / "odd.png")
    with pytest.raises(GloamError, match="not a cross"):
        load_env(str(tmp_path / "odd.png"))
    with pytest.raises(GloamError, match="horizontal cross must be 4:3"):
        load_env(str(tmp_path / "odd.png"), "hcross")
    Image.new("RGB", (64, 32)).save(tmp_path / "wide.png")
    with pytest.raises(GloamError, match="a sphere map must be square"):
        load_env(str(tmp_path / "wide.png"), "sphere")


def test_scene_errors_for_environment(tmp_path):
    with pytest.raises(gloam.SceneError, match="has no \\[environment\\]"):
        scene(objects=[{"mesh": "sphere", "material": {"reflect": 0.5}}])


def test_cli_convert_and_capture(tmp_path, assets):
    out = tmp_path / "sky.png"
    p = run(
        "envmap",
        "convert",
        str(assets / "cubemap" / "humus"),
        "-o",
        str(out),
        "--to",
        "equirect",
        "--size",
        "32",
    )
    assert p.returncode == 0, p.stderr
    assert Image.open(out).size == (128, 64)
    p = run("envmap", "convert", str(out), "-o", str(tmp_path / "c.png"), "--to", "cube")
    assert p.returncode == 0, p.stderr
    assert sorted(x.name for x in tmp_path.glob("c_*.png")) == [
        "c_nx.png",
        "c_ny.png",
        "c_nz.png",
        "c_px.png",
        "c_py.png",
        "c_pz.png",
    ]
    scene_file = str(__import__("pathlib").Path(__file__).parents[1] / "examples" / "shadows.toml")
    p = run(
        "envmap",
        "capture",
        scene_file,
        "--at",
        "0,2,0",
        "-o",
        str(tmp_path / "cap.png"),
        "--to",
        "cross",
        "--size",
        "16",
    )
    assert p.returncode == 0, p.stderr
    assert Image.open(tmp_path / "cap.png").size == (64, 48)
    Image.new("RGB", (40, 24)).save(tmp_path / "odd.png")
    p = run(
        "envmap",
        "convert",
        str(tmp_path / "odd.png"),
        "-o",
        str(tmp_path / "o.png"),
        "--to",
        "cube",
    )
    assert p.returncode == 2 and "not a cross" in p.stderr
    p = run("envmap", "capture", scene_file, "--at", "0,2", "-o", str(tmp_path / "o.png"))
    assert p.returncode == 2 and "--at" in p.stderr


def _refract(d, n, eta):
    c = -np.sum(d * n, axis=-1, keepdims=True)
    k = 1 - eta**2 * (1 - c**2)
    return eta * d + (eta * c - np.sqrt(np.maximum(k, 0))) * n


@pytest.mark.parametrize("model", ["solid", "surface"])
def test_refraction_through_a_glass_sphere_matches_the_optics(renderer, model):
    """Each pixel of a glass sphere shows the environment where the refracted ray
    goes: in through the front and, for "solid", out through the back (Snell's law
    at both interfaces, computed here in numpy)."""
    from gloam.colors import srgb_to_linear

    from .conftest import pixel_rays

    w, h = 121, 121
    cam = {"position": [0, 0, 5], "target": [0, 0, 0], "fov": 30}
    x = (np.arange(256) + 0.5) / 256
    y = (np.arange(128) + 0.5) / 128
    uu, vv = np.meshgrid(x, y)
    coded = EnvImage("equirect", np.stack([uu, vv, np.zeros_like(uu)], -1).astype(np.float32))
    import tempfile

    from gloam.techniques.envmap.convert import write_hdr

    with tempfile.TemporaryDirectory() as tmp:
        write_hdr(Path(tmp) / "coded.hdr", coded.data)
        s = scene(
            render={"width": w, "height": h, "samples": 1},
            camera=cam,
            environment={"map": str(Path(tmp) / "coded.hdr"), "background": False},
            lights=[],
            objects=[
                {
                    "mesh": "sphere",
                    "radius": 1,
                    "segments": 256,
                    "rings": 128,
                    "material": {
                        "refract": 1.0,
                        "ior": 1.5,
                        "refraction": model,
                        "diffuse": [0, 0, 0],
                        "specular": [0, 0, 0],
                    },
                }
            ],
        )
        img = renderer.render(s).astype(float)
    eye, dirs, _ = pixel_rays(cam, w, h)
    b = dirs @ eye
    disc = b * b - (eye @ eye - 1)
    hit = disc > 0
    t = -b - np.sqrt(np.maximum(disc, 0))
    p = eye + t[..., None] * dirs
    n = p / np.linalg.norm(p, axis=-1, keepdims=True)
    t1 = _refract(dirs, n, 1 / 1.5)
    if model == "solid":
        b2 = np.sum(t1 * p, axis=-1)
        t_out = -b2 + np.sqrt(np.maximum(b2 * b2 - (np.sum(p * p, -1) - 1), 0))
        xo = p + t_out[..., None] * t1
        t1 = _refract(t1, -xo, 1.5)
    u, v = direction_to_equirect(t1.reshape(-1, 3))
    u, v = u.reshape(h, w), v.reshape(h, w)
    got = srgb_to_linear(img / 255.0)
    r = np.hypot(*np.meshgrid(np.arange(w) - 60, np.arange(h) - 60))
    inner = hit & (r < 0.6 * 60 / (5 * np.tan(np.radians(15))))  # away from the rim
    du = np.abs(got[..., 0] - u)
    du = np.minimum(du, 1 - du)[inner]
    dv = np.abs(got[..., 1] - v)[inner]
    assert inner.sum() > 300
    assert np.median(du) < 0.01 and np.median(dv) < 0.01, (np.median(du), np.median(dv))
    assert np.percentile(du, 95) < 0.03 and np.percentile(dv, 95) < 0.03


def moving_cube_scene(tmp_path, update: str):
    objs = [
        {**MIRROR, "material": {**MIRROR["material"], "env": "dynamic", "env_update": update}},
        {"mesh": "cube", "size": 1, "position": [2.5, 0, 0], "material": {"diffuse": [1, 1, 1]}},
    ]
    s = env_scene({"map": face_cube(tmp_path), "dynamic_size": 32}, objs, width=121, height=81)
    s.lights = [gloam.AmbientLight()]
    return s


@pytest.mark.parametrize("update", ["every-frame", "faces-per-frame:2", "once"])
def test_env_update_modes(renderer, tmp_path, update):
    """Faces rendered per frame by each mode while the cube beside the mirror moves,
    and what the reflection shows once it stops."""
    s = moving_cube_scene(tmp_path, update)
    faces = lambda: renderer.stats["env_capture_faces"]  # noqa: E731
    f0 = faces()
    first = renderer.render(s)
    assert faces() - f0 == 6  # the first frame always captures the whole cube
    renderer.render(s)
    assert faces() - f0 == 6  # a frame where nothing moved re-uses it
    per_frame = []
    for x in (2.3, 2.1):  # the cube moves in two frames, then stays
        s.objects[1].position = (x, 0.0, 0.0)
        n = faces()
        renderer.render(s)
        per_frame.append(faces() - n)
    for _ in range(3):  # frames after the move
        n = faces()
        last = renderer.render(s)
        per_frame.append(faces() - n)
    fresh = moving_cube_scene(tmp_path, "every-frame")
    fresh.objects[1].position = (2.1, 0.0, 0.0)
    with gloam.Renderer() as other:
        truth = other.render(fresh)
    if update == "every-frame":
        assert per_frame == [6, 6, 0, 0, 0]
        assert np.array_equal(last, truth)
    elif update == "faces-per-frame:2":
        assert per_frame == [2, 2, 2, 2, 0]  # a change restarts the six, two at a time
        assert np.array_equal(last, truth)  # every face caught up
    else:
        assert per_frame == [0, 0, 0, 0, 0]
        assert not np.array_equal(last, truth) and np.array_equal(
            last[:, :85], first[:, :85]
        )  # the mirror still shows the first frame


def test_env_update_is_validated():
    with pytest.raises(gloam.SceneError, match="faces-per-frame:N"):
        gloam.Material(env_update="faces-per-frame:7")
    assert gloam.Material(env_update="faces-per-frame:3").env_update == "faces-per-frame:3"
