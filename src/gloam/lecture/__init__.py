"""The lecture companion: one page per slide group of the seed lecture (CS 4731,
environment mapping, then shadows and fog), in the lecture's order. Each page
has the slide's idea, its formula, the numbers it works out (computed here, and
asserted by ``tests/test_lecture.py``), scenes rendered side by side, and the
function and GLSL chunk that implement it.

``gloam lecture`` lists the pages; ``gloam lecture NAME -o DIR`` renders one;
the documentation site builds its lecture section from :data:`PAGES`.

Everything a page needs is generated or shipped in the package (a procedural
cube map of six coloured, gridded faces; the demo's tile height map), so the
pages render from a ``pip install`` too.
"""

from __future__ import annotations

import math
import os
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from ..errors import GloamError

#: each cube face's colour (linear) in the procedural map: +x red, -x cyan, +y
#: green, -y magenta, +z blue, -z yellow, so a reflection shows its face
FACE_COLOURS = {
    "+x": (0.85, 0.12, 0.1),
    "-x": (0.1, 0.75, 0.8),
    "+y": (0.15, 0.8, 0.2),
    "-y": (0.75, 0.15, 0.75),
    "+z": (0.15, 0.25, 0.9),
    "-z": (0.9, 0.8, 0.1),
}


@dataclass
class Page:
    name: str
    title: str
    slides: str
    idea: str
    formula: str
    code: list[str]  # "module:function" or "shaders/chunk.glsl"
    numbers: Callable[[], dict] = field(default=lambda: {})
    pictures: Callable[[Path], dict] = field(default=lambda folder: {})  # label -> scene dict
    #: (renderer, folder, width, height) -> ({label: image}, {quantity: value}): what
    #: needs the renderer itself (a buffer's contents, a counter)
    measured: Callable | None = None


def procedural_cube(folder: Path, size: int = 64) -> Path:
    """Six face PNGs (px.png ...) of the procedural map in ``folder``."""
    from ..colors import linear_to_srgb
    from ..images import write_image

    folder.mkdir(parents=True, exist_ok=True)
    names = {"+x": "px", "-x": "nx", "+y": "py", "-y": "ny", "+z": "pz", "-z": "nz"}
    i, j = np.indices((size, size)) // (size // 8)
    g = (i + j) % 2  # an 8 x 8 checker
    for face, rgb in FACE_COLOURS.items():
        img = np.asarray(rgb)[None, None, :] * (0.55 + 0.45 * g[..., None])
        srgb = np.round(linear_to_srgb(img) * 255).astype(np.uint8)
        write_image(folder / f"{names[face]}.png", srgb)  # atomic: processes may share it
    return folder


def asset_folder() -> Path:
    """A cache folder of generated assets (the procedural cube map)."""
    from .. import __version__

    # per version and user: a cache made by another gloam is never reused
    folder = Path(tempfile.gettempdir()) / f"gloam-lecture-{__version__}-{os.getuid()}-v1"
    if not (folder / "cube" / "nz.png").is_file():
        procedural_cube(folder / "cube")
    return folder


def tiles_height() -> str:
    return str(resources.files("gloam").joinpath("data").joinpath("tiles_height.png"))


# --- the scenes ----------------------------------------------------------------------------

GROUND = {"name": "ground", "mesh": "plane", "size": 8, "material": {"diffuse": [0.75, 0.75, 0.72]}}


def _base(camera=None, lights=None, objects=None, **extra) -> dict:
    return {
        "render": {"width": 480, "height": 270, "samples": 4},
        "camera": camera or {"position": [3.5, 2.6, 4.5], "target": [0, 0.6, 0], "fov": 45},
        "lights": lights
        or [
            {"type": "ambient", "intensity": 0.25},
            {"type": "point", "position": [2, 4, 1], "intensity": 18},
        ],
        "objects": objects or [GROUND],
        **extra,
    }


def _mirror_scene(folder: Path, env: dict, **material) -> dict:
    return _base(
        camera={"position": [0, 0.6, 3.2], "target": [0, 0.6, 0], "fov": 40},
        lights=[{"type": "ambient", "intensity": 0.2}],
        objects=[
            {
                "mesh": "sphere",
                "radius": 0.8,
                "position": [0, 0.6, 0],
                "segments": 64,
                "rings": 32,
                "material": {"reflect": 1.0, **material},
            }
        ],  # fmt: skip
        environment=env,
    )


def _caster_scene(shadow: dict | None, light_type: str = "point", radius: float = 0.0) -> dict:
    light = {"type": "point", "position": [1.5, 3.5, 1.0], "intensity": 16, "radius": radius}
    if light_type == "directional":
        light = {"type": "directional", "direction": [-0.4, -1, -0.3], "intensity": 1.2}
    if shadow is not None:
        light["shadow"] = shadow
    return _base(
        lights=[{"type": "ambient", "intensity": 0.25}, light],
        objects=[
            GROUND,
            {
                "name": "box",
                "mesh": "cube",
                "position": [0, 0.5, 0],
                "rotation": [0, 30, 0],
                "material": {"diffuse": [0.8, 0.25, 0.2]},
            },
            {
                "name": "pole",
                "mesh": "cylinder",
                "radius": 0.06,
                "height": 1.6,
                "position": [-1.3, 0.8, 0.6],
                "material": {"diffuse": [0.3, 0.6, 0.9]},
            },
            {
                "name": "ball",
                "mesh": "sphere",
                "radius": 0.35,
                "position": [1.1, 0.9, -0.4],
                "material": {"diffuse": [0.9, 0.8, 0.3]},
            },
        ],  # fmt: skip
    )


def _fog_scene(fog: dict | None) -> dict:
    objs = [GROUND | {"size": 60}]
    for k in range(6):
        objs.append({"mesh": "cube", "position": [-1.5 + (k % 2) * 3, 0.5, -2.0 - 4.0 * (k // 2)],
                     "material": {"diffuse": [0.8, 0.3 + 0.1 * k, 0.2]}})  # fmt: skip
    s = _base(
        camera={"position": [0, 1.6, 4], "target": [0, 1.0, -6], "fov": 60},
        lights=[{"type": "ambient", "intensity": 0.3},
                {"type": "directional", "direction": [-0.3, -1, -0.5], "intensity": 1.0}],
        objects=objs,
        render={"width": 480, "height": 270, "samples": 4, "background": [0.6, 0.65, 0.7]},
    )  # fmt: skip
    if fog is not None:
        s["fog"] = {"color": [0.6, 0.65, 0.7], **fog}
    return s


# --- the numbers ---------------------------------------------------------------------------


def _cube_numbers() -> dict:
    from ..techniques.envmap.mapping import direction_to_cube

    r = (-4.0, 3.0, -1.0)
    face, s, t = direction_to_cube(r, convention="lecture")
    gface, gs, gt = direction_to_cube(r, convention="opengl")
    n, v = np.array([0.0, 1.0, 0.0]), np.array([0.6, 0.8, 0.0])
    refl = 2 * n.dot(v) * n - v
    return {"R": r, "lecture": (face, s, t), "opengl": (gface, gs, gt),
            "reflect N=(0,1,0) V=(0.6,0.8,0)": tuple(float(x) for x in refl)}  # fmt: skip


def _sphere_numbers() -> dict:
    from ..techniques.envmap.mapping import direction_to_equirect, direction_to_sphere

    r = np.array([0.0, 0.0, 1.0])  # towards the viewer (eye space): the disc's centre
    s, t = direction_to_sphere(r)
    u, v = direction_to_equirect(np.array([1.0, 0.0, 0.0]))
    return {"sphere map of R=(0,0,1)": (float(s), float(t)),
            "equirect of +x": (float(u), float(v))}  # fmt: skip


def _shadow_numbers() -> dict:
    from ..techniques.shadows.planar import ground_shadow_matrix

    light = (1.5, 3.5, 1.0)
    m = ground_shadow_matrix(light)
    v = np.array([0.5, 1.0, 0.5, 1.0])
    p = m @ v
    m = m.round(6) + 0.0  # + 0.0: no "-0.0" on the page
    projected = tuple(float(x) + 0.0 for x in (p[:3] / p[3]).round(6))
    return {"light": light, "P[3][1] = -1/y_l": -1.0 / light[1], "M": m.tolist(),
            "V=(0.5,1,0.5) -> V'": projected}  # fmt: skip


def _fog_numbers() -> dict:
    from ..techniques.fog.reference import fog_factor

    d = 10.0
    return {
        "distance": d,
        "linear (start 2, end 20)": float(fog_factor(d, "linear", start=2, end=20)),
        "exp (density 0.05) = Beer's law": float(fog_factor(d, "exp", density=0.05)),
        "exp2 (density 0.05)": float(fog_factor(d, "exp2", density=0.05)),
    }


def _radial_numbers() -> dict:
    angle = 27.0  # degrees off the optical axis
    z = 10.0
    return {"off-axis angle": angle, "planar distance z": z,
            "radial distance z / cos": z / math.cos(math.radians(angle))}  # fmt: skip


def _envs(folder: Path) -> dict:
    return {"map": str(folder / "cube")}


PAGES: list[Page] = [
    Page(
        "cubemap-indexing",
        "Indexing into a cube map",
        "slides 1, 4",
        "The reflected view vector R = 2 (N.V) N - V picks the cube face of its largest "
        "component; the other two components, divided by it, give the texture "
        "coordinates. A mirror sphere shows the six faces (here coloured: +x red, "
        "-x cyan, +y green, -y magenta, +z blue, -z yellow).",
        "R = 2 (N.V) N - V;  face = argmax |R_i|;  s, t = (0.5 + 0.5 R_a / |R_m|, "
        "0.5 + 0.5 R_b / |R_m|) (lecture), OpenGL's table for (s, t) on each face",
        [
            "gloam.techniques.envmap.mapping:direction_to_cube",
            "gloam.techniques.envmap.mapping:reflect",
            "shaders/envmap/env_material.glsl",
        ],
        _cube_numbers,
        lambda f: {"mirror sphere in the cube map": _mirror_scene(f, _envs(f))},
    ),  # fmt: skip
    Page(
        "cubemap-layout",
        "The cube map layout",
        "slides 2-3",
        "Six square faces, each a 90-degree view from the centre: +x, -x, +y, -y, +z, "
        "-z. Laid out as a cross, every shared edge meets its neighbour. gloam reads "
        "a folder of faces, a horizontal or vertical cross, an equirectangular image "
        "or a sphere map, and converts between them on the GPU.",
        "face directions: +x (1, 0, 0) ... -z (0, 0, -1); "
        "cross: [. +y . .] [-x +z +x -z] [. -y . .]",
        [
            "gloam.techniques.envmap.io:join_cross",
            "gloam.techniques.envmap.convert:convert",
            "shaders/envmap/envmap.glsl",
        ],
        lambda: {"faces": list(FACE_COLOURS)},
        lambda f: {
            "skybox: looking at +x": _base(
                camera={"position": [0, 0, 0], "target": [1, 0, 0], "fov": 90},
                objects=[{"mesh": "cube", "size": 0.01, "visible": False}],
                environment=_envs(f),
            ),
            "skybox: looking at -z": _base(
                camera={"position": [0, 0, 0], "target": [0, 0, -1], "fov": 90},
                objects=[{"mesh": "cube", "size": 0.01, "visible": False}],
                environment=_envs(f),
            ),
        },
    ),  # fmt: skip
    Page(
        "sphere-mapping",
        "Sphere mapping",
        "slides 5-8",
        "A cube can be replaced by a sphere: Blinn and Newell's latitude-longitude "
        "map, or OpenGL's sphere map (the image of a mirror ball, looked up with the "
        "eye-space reflection vector, so it turns with the camera). The same "
        "environment through three mappings:",
        "OpenGL sphere map: m = 2 sqrt(Rx^2 + Ry^2 + (Rz + 1)^2), "
        "(s, t) = (Rx / m + 1/2, Ry / m + 1/2)",
        [
            "gloam.techniques.envmap.mapping:direction_to_sphere",
            "gloam.techniques.envmap.mapping:direction_to_equirect",
            "shaders/envmap/envmap.glsl",
        ],
        _sphere_numbers,
        lambda f: {
            "cube map": _mirror_scene(f, _envs(f)),
            "sphere map": _mirror_scene(f, {"map": str(f / "sphere.png")}),
            "lat-long (equirect)": _mirror_scene(f, {"map": str(f / "equirect.png")}),
        },
    ),  # fmt: skip
    Page(
        "capturing",
        "Capturing an environment map",
        "slide 9",
        "To reflect the scene itself, render it six times from the object's centre "
        "with a 90-degree view (leaving the object out) and use the six images as a "
        'cube map: gloam envmap capture, or env = "dynamic" every frame.',
        "six views: fov 90, aspect 1, looking along +x, -x, +y, -y, +z, -z",
        [
            "gloam.techniques.envmap.gpu:EnvTextures.capture",
            "gloam.techniques.envmap.gpu:EnvTextures.dynamic",
        ],
        lambda: {"views": 6},
        lambda f: {
            "static map (does not see the box)": _capture_scene(f, "scene"),
            "dynamic capture (sees the box)": _capture_scene(f, "dynamic"),
        },
    ),  # fmt: skip
    Page(
        "normal-mapping",
        "Normal mapping",
        "slide 10",
        "Store normals in a texture (here derived from a height map of tiles) and "
        "perturb the surface normal per pixel in the tangent frame (T, B, N): flat "
        "geometry lit as if bumped.",
        "n = normalize(TBN (2 c - 1)),  TBN = [T B N] from the UV derivatives",
        [
            "gloam.techniques.normalmap.reference:height_to_normal",
            "shaders/normalmap/normal_map.glsl",
        ],
        lambda: {},
        lambda f: {"without the normal map": _wall(False), "with the normal map": _wall(True)},
    ),  # fmt: skip
    Page(
        "projective-shadows",
        "Projective shadows",
        "slides 12-22",
        "The oldest method: project each face of the object from the light onto the "
        "ground plane and draw the projection dark. For y = 0 and a point light at "
        "(x_l, y_l, z_l): translate the light to the origin, project, translate back; "
        "display() draws the object, then its shadow polygon.",
        "M = T(l) P T(-l),  P = identity with P[3][1] = -1 / y_l and P[3][3] = 0",
        [
            "gloam.techniques.shadows.planar:ground_shadow_matrix",
            "gloam.techniques.shadows.planar:planar_shadow_matrix",
            "shaders/shadows/planar_shadow.vert",
        ],
        _shadow_numbers,
        lambda f: {
            "lit, no shadow": _caster_scene(None),
            "projective shadow": _caster_scene({"technique": "planar", "receiver": "ground"}),
        },
    ),  # fmt: skip
    Page(
        "shadow-buffer",
        "The shadow buffer",
        "slides 23-30",
        "Render the depth of the scene from the light (the shadow buffer); when "
        "rendering from the eye, a point is in shadow when it is farther from the "
        "light than the depth stored along its direction. The buffer is re-rendered "
        "only when the light or a caster moves: the eye moving costs nothing.",
        "shadowed = d_light(P) - bias > depth_buffer(project_light(P))",
        ["gloam.techniques.shadows.maps:ShadowMaps", "shaders/shadows/shadow_map.glsl"],
        lambda: {},
        lambda f: {
            "shadow buffer (hard)": _caster_scene({"filter": "hard"}),
            "shadow buffer (pcf)": _caster_scene({"filter": "pcf"}),
        },
        lambda r, f, w, h: _shadow_buffer_measured(r, w, h),
    ),  # fmt: skip
    Page(
        "soft-shadows",
        "Soft shadows: umbra and penumbra",
        "slide 31",
        "A light with a size casts an umbra (no part of the light visible) and a "
        "penumbra (part of it visible). The penumbra widens with the distance from "
        "the caster: sharp at the pole's foot, soft at its top (contact hardening).",
        "penumbra width ~ light size x (d_receiver - d_blocker) / d_blocker",
        [
            "gloam.techniques.shadows.maps:ShadowMaps",
            "shaders/shadows/shadow_map.glsl",
            "shaders/shadows/moments.glsl",
        ],
        lambda: {},
        lambda f: {
            "hard (a point light)": _caster_scene({"filter": "hard"}),
            "pcss (radius 0.6)": _caster_scene({"filter": "pcss"}, radius=0.6),
            "msm (radius 0.6)": _caster_scene({"filter": "msm"}, radius=0.6),
        },
    ),  # fmt: skip
    Page(
        "raytraced-shadows",
        "Ray-traced shadows",
        "slides 31-32",
        "The reference the other methods approximate: from each visible point, cast "
        "rays to points on the light and count the ones that reach it (Embree on the "
        "CPU). Exact umbra and penumbra, at a cost per pixel.",
        "V(P) = (1/n) sum_k [ray P -> L_k unoccluded]",
        [
            "gloam.techniques.shadows.raytraced:SceneBVH",
            "gloam.techniques.shadows.raytraced:light_samples",
            "gloam.techniques.shadows.screen:ScreenVisibility",
        ],
        lambda: {},
        lambda f: {
            "ray traced (radius 0.3, 64 rays)": _caster_scene(
                {"technique": "raytraced", "samples": 64}, radius=0.3
            ),
            "pcss (radius 0.3)": _caster_scene({"filter": "pcss"}, radius=0.3),
        },
    ),  # fmt: skip
    Page(
        "fog",
        "Fog: linear, exp, exp2, Beer's law and the fog table",
        "slides 33-37",
        "Blend each fragment with the fog colour by a factor f of its distance z: "
        "c = f c_surface + (1 - f) c_fog. Exponential fog is Beer's law for a "
        "homogeneous medium; a table of f over distance replaces the formula (the "
        "lecture's fog optimization).",
        "linear f = (end - z) / (end - start);  exp f = e^(-density z);  "
        "exp2 f = e^(-(density z)^2)",
        [
            "gloam.techniques.fog.reference:fog_factor",
            "gloam.techniques.fog.reference:fog_table",
            "shaders/fog/fog.glsl",
        ],
        _fog_numbers,
        lambda f: {
            "linear": _fog_scene({"mode": "linear", "start": 2, "end": 20}),
            "exp": _fog_scene({"mode": "exp", "density": 0.05}),
            "exp2": _fog_scene({"mode": "exp2", "density": 0.05}),
        },
    ),  # fmt: skip
    Page(
        "planar-vs-radial",
        "Planar vs radial fog",
        "slide 38",
        "The distance can be the depth along the camera axis (planar: cheap, but "
        "the fog changes as the camera turns) or the true distance to the eye "
        "(radial). They agree on the axis and differ towards the image's edges.",
        "planar z = |z_eye|;  radial z = |P - E| = z_planar / cos(angle off axis)",
        ["gloam.techniques.fog.reference:fog_distance", "shaders/fog/fog.glsl"],
        _radial_numbers,
        lambda f: {
            "planar": _fog_scene({"mode": "exp", "density": 0.1, "distance": "planar"}),
            "radial": _fog_scene({"mode": "exp", "density": 0.1, "distance": "radial"}),
        },
    ),  # fmt: skip
]


def _shadow_buffer_measured(renderer, w: int, h: int) -> tuple[dict, dict]:
    """The light's depth buffer as an image, and how many times it is rendered
    while only the eye moves (0) and when the light moves (1)."""
    from PIL import Image

    from ..scene_file import scene_from_dict

    s = scene_from_dict(_caster_scene({"filter": "hard"}, "directional"), source="shadow-buffer")
    renderer.render(s, width=w, height=h)
    maps = [m for cached in renderer.feature("shadows").maps.maps.values() for m in cached.values()]
    depth = np.frombuffer(maps[-1].texture.read(), "f4").reshape(maps[-1].frustum.atlas[::-1])
    img = np.round((1 - depth[::-1]) ** 0.5 * 255).astype(np.uint8)
    side = min(w, h)
    view = np.asarray(Image.fromarray(img).convert("RGB").resize((side, side)))
    canvas = np.full((h, w, 3), 255, np.uint8)
    canvas[:, (w - side) // 2 : (w - side) // 2 + side] = view[:h]
    before = renderer.stats["shadow_passes"]
    for k in range(3):  # the eye orbits
        s.camera.position = (4.0 * math.cos(k), 2.6, 4.0 * math.sin(k) + 1.0)
        renderer.render(s, width=w, height=h)
    eye_only = renderer.stats["shadow_passes"] - before
    s.lights[1].direction = (-0.5, -1.0, -0.2)
    renderer.render(s, width=w, height=h)
    light_moved = renderer.stats["shadow_passes"] - before - eye_only
    return (
        {"the light's depth buffer (near = bright)": canvas},
        {"buffer renders while the eye moves (3 frames)": eye_only,
         "buffer renders when the light moves": light_moved},
    )  # fmt: skip


def _capture_scene(folder: Path, env: str) -> dict:
    return _base(
        camera={"position": [0, 0.8, 3.4], "target": [0, 0.6, 0], "fov": 45},
        objects=[
            GROUND,
            {
                "mesh": "sphere",
                "radius": 0.6,
                "position": [0, 0.6, 0],
                "segments": 64,
                "rings": 32,
                "material": {"reflect": 0.9, "env": env, "diffuse": [0.2, 0.2, 0.2]},
            },
            {
                "mesh": "cube",
                "size": 0.7,
                "position": [1.4, 0.35, -0.6],
                "material": {"diffuse": [0.9, 0.2, 0.15]},
            },
        ],  # fmt: skip
        environment=_envs(folder) | {"dynamic_size": 128},
    )


def _wall(normal_map: bool) -> dict:
    mat = {"diffuse": [0.8, 0.75, 0.7], "specular": [0.4, 0.4, 0.4], "shininess": 40}
    if normal_map:
        mat |= {"height_map": tiles_height(), "height_scale": 3}
    return _base(
        camera={"position": [0, 2.6, 2.2], "target": [0, 0, 0], "fov": 50},
        lights=[{"type": "ambient", "intensity": 0.15},
                {"type": "point", "position": [1.5, 1.2, 0.5], "intensity": 5}],
        objects=[{"mesh": "plane", "size": 4, "material": mat}],
    )  # fmt: skip


def page(name: str) -> Page:
    for p in PAGES:
        if p.name == name:
            return p
    raise GloamError(f"no lecture page {name!r} (pages: {', '.join(p.name for p in PAGES)})")


def prepare(renderer) -> Path:
    """The generated assets: the procedural cube map and, converted from it on
    the GPU, its sphere map and equirectangular image."""
    from ..techniques.envmap.convert import convert, write_env
    from ..techniques.envmap.io import load_env

    folder = asset_folder()
    if not (folder / "equirect.png").is_file():
        cube = load_env(str(folder / "cube"))
        write_env(convert(renderer, cube, "sphere", 128), folder / "sphere.png", "sphere")
        write_env(convert(renderer, cube, "equirect", 128), folder / "equirect.png", "equirect")
    return folder


def render_page(renderer, name: str, width: int = 480, height: int = 270) -> dict:
    """{label: image} of one page's pictures."""
    import warnings

    from ..errors import GloamWarning
    from ..scene_file import scene_from_dict

    p = page(name)
    folder = prepare(renderer)
    out = {}
    for label, data in p.pictures(folder).items():
        s = scene_from_dict(data, source=f"lecture {name}: {label}", base_dir=folder)
        with warnings.catch_warnings():  # a skybox alone is meant: no "no objects" warning
            warnings.simplefilter("ignore", GloamWarning)
            out[label] = renderer.render(s, width=width, height=height)
    if p.measured is not None:
        images, _numbers = p.measured(renderer, folder, width, height)
        out.update(images)
    return out


def measured_numbers(renderer, name: str, width: int = 96, height: int = 54) -> dict:
    """The numbers of a page that the renderer measures (empty for most pages)."""
    p = page(name)
    if p.measured is None:
        return {}
    return p.measured(renderer, prepare(renderer), width, height)[1]
