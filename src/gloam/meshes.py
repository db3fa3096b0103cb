"""Mesh data: built-in primitives generated in numpy and files loaded with trimesh.

Plain data, no GL. Every mesh becomes one or more :class:`MeshPart` (one per
material in the file), each with float32 positions, normals and (optional) UVs
and uint32 triangle indices, counter-clockwise seen from the front.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np

from .errors import SceneError
from .scene import PRIMITIVES, is_trimesh, trimesh_content


@dataclass
class MeshPart:
    positions: np.ndarray  # (N, 3) float32
    normals: np.ndarray  # (N, 3) float32, unit
    indices: np.ndarray  # (M, 3) uint32
    uvs: np.ndarray | None = None  # (N, 2) float32, v up (OpenGL)
    #: from the file's material: linear diffuse factor and an sRGB texture (H, W, 4) uint8
    diffuse_linear: tuple[float, float, float] | None = None
    texture: np.ndarray | None = field(default=None, repr=False)
    tangents: np.ndarray | None = None  # (N, 4) xyz unit, w handedness (file or generated)
    #: the file's tangent-space normal map (H, W, 3) uint8, linear
    normal_texture: np.ndarray | None = field(default=None, repr=False)
    #: per-vertex colours (N, 4) float32, linear RGB and alpha (trimesh's vertex colours)
    colors: np.ndarray | None = field(default=None, repr=False)

    @property
    def triangle_count(self) -> int:
        return int(len(self.indices))

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(min, max) corners of the box around the positions (computed once:
        parts are not changed after they are made)."""
        box = self.__dict__.get("_box")
        if box is None:
            box = self.__dict__["_box"] = (self.positions.min(axis=0), self.positions.max(axis=0))
        return box

    @cached_property
    def bounding_sphere(self) -> tuple[np.ndarray, float]:
        """(centre, radius) in object space: the box's centre and the farthest
        vertex from it (exact for the sphere primitive)."""
        lo, hi = self.bounds()
        centre = (lo.astype(np.float64) + hi) / 2
        return centre, float(np.linalg.norm(self.positions - centre, axis=1).max())


def _part(pos, nrm, uv, idx) -> MeshPart:
    return MeshPart(
        positions=np.ascontiguousarray(pos, dtype=np.float32),
        normals=np.ascontiguousarray(nrm, dtype=np.float32),
        uvs=None if uv is None else np.ascontiguousarray(uv, dtype=np.float32),
        indices=np.ascontiguousarray(idx, dtype=np.uint32),
    )


# --- primitives -----------------------------------------------------------------


def plane(size: float = 1.0) -> MeshPart:
    """Square in y = 0 centred at the origin, normal +Y; u along +X, v along -Z."""
    h = size / 2.0
    pos = [[-h, 0, h], [h, 0, h], [h, 0, -h], [-h, 0, -h]]
    nrm = [[0, 1, 0]] * 4
    uv = [[0, 0], [1, 0], [1, 1], [0, 1]]
    return _part(pos, nrm, uv, [[0, 1, 2], [0, 2, 3]])


def cube(size: float = 1.0) -> MeshPart:
    """Axis-aligned cube centred at the origin, 24 vertices (flat faces), UVs per face."""
    h = size / 2.0
    pos, nrm, uv, idx = [], [], [], []
    # each face: normal, and the (u, v) axes so that u x v = normal
    faces = [
        ((1, 0, 0), (0, 0, -1), (0, 1, 0)),
        ((-1, 0, 0), (0, 0, 1), (0, 1, 0)),
        ((0, 1, 0), (1, 0, 0), (0, 0, -1)),
        ((0, -1, 0), (1, 0, 0), (0, 0, 1)),
        ((0, 0, 1), (1, 0, 0), (0, 1, 0)),
        ((0, 0, -1), (-1, 0, 0), (0, 1, 0)),
    ]
    for n, u, v in faces:
        n, u, v = np.array(n, float), np.array(u, float), np.array(v, float)
        base = len(pos)
        for su, sv in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
            pos.append((n + su * u + sv * v) * h)
            nrm.append(n)
            uv.append(((su + 1) / 2, (sv + 1) / 2))
        idx += [[base, base + 1, base + 2], [base, base + 2, base + 3]]
    return _part(pos, nrm, uv, idx)


def _grid_indices(rows: int, cols: int) -> np.ndarray:
    """Two CCW triangles per cell of a (rows+1) x (cols+1) vertex grid, row-major."""
    r, c = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
    a = (r * (cols + 1) + c).ravel()
    b, d = a + 1, a + cols + 1
    e = d + 1
    return np.concatenate([np.stack([a, d, b], 1), np.stack([b, d, e], 1)])


def sphere(radius: float = 0.5, segments: int = 32, rings: int = 16) -> MeshPart:
    """UV sphere centred at the origin; u around +Y (from +X towards -Z), v from the bottom."""
    v = np.linspace(0.0, 1.0, rings + 1)  # 0 = south pole
    u = np.linspace(0.0, 1.0, segments + 1)
    vv, uu = np.meshgrid(v, u, indexing="ij")
    theta = (1.0 - vv) * math.pi  # polar angle from +Y
    phi = uu * 2.0 * math.pi
    n = np.stack([np.sin(theta) * np.cos(phi), np.cos(theta), -np.sin(theta) * np.sin(phi)], -1)
    n = n.reshape(-1, 3)
    uv = np.stack([uu, vv], -1).reshape(-1, 2)
    idx = _grid_indices(rings, segments)
    # rows go from the south pole up; _grid_indices winds CCW for +v upward
    idx = idx[:, [0, 2, 1]]
    return _part(n * radius, n, uv, _drop_degenerate(idx, n * radius))


def _drop_degenerate(idx: np.ndarray, pos: np.ndarray) -> np.ndarray:
    p = pos[idx]
    area = np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
    return idx[area > 1e-12]


def cylinder(radius: float = 0.5, height: float = 1.0, segments: int = 32) -> MeshPart:
    """Capped cylinder along Y, centred at the origin."""
    h = height / 2.0
    phi = np.linspace(0.0, 2.0 * math.pi, segments + 1)
    cs, sn = np.cos(phi), -np.sin(phi)
    # side: two rings
    side_pos = np.concatenate(
        [
            np.stack([cs * radius, np.full_like(cs, -h), sn * radius], 1),
            np.stack([cs * radius, np.full_like(cs, h), sn * radius], 1),
        ]
    )
    side_nrm = np.concatenate([np.stack([cs, 0 * cs, sn], 1)] * 2)
    side_uv = np.concatenate(
        [np.stack([phi / (2 * math.pi), 0 * cs], 1), np.stack([phi / (2 * math.pi), 0 * cs + 1], 1)]
    )
    side_idx = _grid_indices(1, segments)[:, [0, 2, 1]]
    parts_pos, parts_nrm, parts_uv, parts_idx = [side_pos], [side_nrm], [side_uv], [side_idx]
    base = len(side_pos)
    for y, ny in ((h, 1.0), (-h, -1.0)):
        ring = np.stack([cs * radius, np.full_like(cs, y), sn * radius], 1)
        pos = np.concatenate([[[0.0, y, 0.0]], ring])
        nrm = np.tile([0.0, ny, 0.0], (len(pos), 1))
        uv = np.concatenate([[[0.5, 0.5]], np.stack([0.5 + cs / 2, 0.5 - sn / 2 * ny], 1)])
        k = np.arange(segments)
        tri = np.stack([np.zeros_like(k), k + 1, k + 2], 1)
        if ny < 0:
            tri = tri[:, [0, 2, 1]]
        parts_pos.append(pos)
        parts_nrm.append(nrm)
        parts_uv.append(uv)
        parts_idx.append(tri + base)
        base += len(pos)
    return _part(
        np.concatenate(parts_pos),
        np.concatenate(parts_nrm),
        np.concatenate(parts_uv),
        np.concatenate(parts_idx),
    )


def torus(radius: float = 1.0, tube: float = 0.25, segments: int = 48, rings: int = 16) -> MeshPart:
    """Torus around the Y axis: ``radius`` to the tube's centre, ``tube`` its radius."""
    u = np.linspace(0.0, 1.0, segments + 1)  # around Y
    v = np.linspace(0.0, 1.0, rings + 1)  # around the tube
    vv, uu = np.meshgrid(v, u, indexing="ij")
    phi, psi = uu * 2 * math.pi, vv * 2 * math.pi
    centre = np.stack([np.cos(phi), 0 * phi, -np.sin(phi)], -1)
    n = centre * np.cos(psi)[..., None] + np.array([0, 1.0, 0]) * np.sin(psi)[..., None]
    pos = centre * radius + n * tube
    idx = _grid_indices(rings, segments)[:, [0, 2, 1]]
    # v runs around the tube starting outward then upward: winding check below
    pos, n = pos.reshape(-1, 3), n.reshape(-1, 3)
    uv = np.stack([uu, vv], -1).reshape(-1, 2)
    return _part(pos, n, uv, _orient_outward(idx, pos, n))


def _orient_outward(idx: np.ndarray, pos: np.ndarray, nrm: np.ndarray) -> np.ndarray:
    """Flip triangles whose winding disagrees with the vertex normals."""
    p = pos[idx]
    fn = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    wrong = np.einsum("ij,ij->i", fn, nrm[idx].sum(axis=1)) < 0
    idx = idx.copy()
    idx[wrong] = idx[wrong][:, [0, 2, 1]]
    return idx


def primitive(name: str, **params) -> MeshPart:
    """A primitive of the given sizes. The topology (indices, normals, UVs, the
    winding check) is made once per shape and resolution and shared; only the
    positions are computed per size (many objects of distinct sizes stay cheap)."""
    params = {k: v for k, v in params.items() if v is not None}
    sizes = {k: params.pop(k) for k in ("size", "radius", "height", "tube") if k in params}
    t = _template(name, tuple(sorted(params.items())))
    if name in ("plane", "cube"):
        pos = t.positions * np.float32(sizes.get("size", 1.0))
    elif name == "sphere":
        pos = t.positions * np.float32(sizes.get("radius", 0.5))
    elif name == "cylinder":
        r, h = sizes.get("radius", 0.5), sizes.get("height", 1.0)
        pos = t.positions * np.array([r, h, r], np.float32)
    else:  # torus: the tube's centre circle times radius, plus its normal times tube
        centre = t.positions - t.normals  # the unit template has radius 1, tube 1
        pos = centre * np.float32(sizes.get("radius", 1.0)) + t.normals * np.float32(
            sizes.get("tube", 0.25)
        )
    return MeshPart(
        positions=np.ascontiguousarray(pos, dtype=np.float32),
        normals=t.normals,
        indices=t.indices,
        uvs=t.uvs,
    )


_TEMPLATES: dict[tuple, MeshPart] = {}


def _template(name: str, shape: tuple) -> MeshPart:
    """The unit-size primitive (size 1, radius 1, height 1, tube 1) of a shape."""
    key = (name, shape)
    t = _TEMPLATES.get(key)
    if t is None:
        make = {"plane": plane, "cube": cube, "sphere": sphere, "cylinder": cylinder,
                "torus": torus}[name]  # fmt: skip
        unit = {"plane": {"size": 1.0}, "cube": {"size": 1.0}, "sphere": {"radius": 1.0},
                "cylinder": {"radius": 1.0, "height": 1.0},
                "torus": {"radius": 1.0, "tube": 1.0}}[name]  # fmt: skip
        part = make(**unit, **dict(shape))
        part.indices = _orient_outward(part.indices, part.positions, part.normals)
        for a in (part.positions, part.normals, part.indices, part.uvs):
            a.setflags(write=False)
        t = _TEMPLATES[key] = part
    return t


# --- normals --------------------------------------------------------------------


def smooth_normals(positions: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """Area-weighted vertex normals, shared across vertices at the same position
    (so UV seams, where a file splits vertices, do not show as creases)."""
    pos = np.asarray(positions, dtype=np.float64)
    _, inverse = np.unique(np.round(pos, 6), axis=0, return_inverse=True)
    inverse = inverse.ravel()
    p = pos[indices]
    fn = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])  # length = 2 * area
    acc = np.zeros((inverse.max() + 1, 3))
    for k in range(3):
        np.add.at(acc, inverse[indices[:, k]], fn)
    n = acc[inverse]
    length = np.linalg.norm(n, axis=1, keepdims=True)
    return (n / np.where(length == 0, 1, length)).astype(np.float32)


def flatten(part: MeshPart) -> MeshPart:
    """Un-share vertices and give each triangle its face normal (flat shading)."""
    idx = part.indices.reshape(-1)
    pos = part.positions[idx]
    tri = pos.reshape(-1, 3, 3).astype(np.float64)
    fn = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    fn /= np.maximum(np.linalg.norm(fn, axis=1, keepdims=True), 1e-30)
    out = MeshPart(
        positions=np.ascontiguousarray(pos),
        normals=np.repeat(fn, 3, axis=0).astype(np.float32),
        indices=np.arange(len(idx), dtype=np.uint32).reshape(-1, 3),
        uvs=None if part.uvs is None else np.ascontiguousarray(part.uvs[idx]),
        diffuse_linear=part.diffuse_linear,
        texture=part.texture,
        colors=None if part.colors is None else np.ascontiguousarray(part.colors[idx]),
    )
    return out


# --- files ----------------------------------------------------------------------

MESH_SUFFIXES = (".obj", ".gltf", ".glb", ".ply", ".stl", ".off")


def load_mesh_file(path: Path, smooth: bool = True, where: str = "") -> list[MeshPart]:
    """Load a mesh file with trimesh; one MeshPart per geometry, node transforms applied."""
    import trimesh

    prefix = f"{where}: " if where else ""
    if path.suffix.lower() not in MESH_SUFFIXES:
        raise SceneError(
            f"{prefix}{path}: unsupported mesh format {path.suffix or '(none)'!r} "
            f"(expected one of {', '.join(MESH_SUFFIXES)})"
        )
    from .scene_file import check_file

    check_file(Path(path), prefix.rstrip(": ") or str(path), "a mesh file")
    if path.suffix.lower() == ".gltf":  # trimesh would open a FIFO and block forever
        for f in gltf_external_files(path):
            check_file(Path(f), f"{prefix}{path}", "a file")
    kind = path.suffix.lower().lstrip(".").upper()
    try:
        import warnings

        with warnings.catch_warnings():  # trimesh's numpy warnings on broken UVs
            warnings.simplefilter("ignore", RuntimeWarning)
            loaded = trimesh.load(str(path), process=False, maintain_order=True)
    except IndexError:  # a face naming a vertex the file does not have
        raise SceneError(
            f"{prefix}{path}: not a valid {kind} file (a face refers to a vertex that "
            "does not exist)"
        ) from None
    except Exception as exc:  # trimesh raises many types for bad files
        reason = str(exc).splitlines()[0][:200] if str(exc) else type(exc).__name__
        raise SceneError(f"{prefix}{path}: not a valid {kind} file ({reason})") from None
    file_tangents = []
    if path.suffix.lower() in (".gltf", ".glb"):
        file_tangents = gltf_tangents(path)
    return parts_from_trimesh(loaded, smooth, f"{prefix}{path}", f"{kind} file", file_tangents)


def parts_from_trimesh(
    loaded, smooth: bool = True, where: str = "mesh", kind: str = "mesh", file_tangents=()
) -> list[MeshPart]:
    """MeshParts of a ``trimesh.Trimesh`` or ``trimesh.Scene`` (node transforms
    applied), with their visuals: UVs and texture, material colour, or vertex /
    face colours."""
    import trimesh

    items: list[tuple[object, np.ndarray]] = []
    if isinstance(loaded, trimesh.Scene):
        for node in loaded.graph.nodes_geometry:
            transform, geom_name = loaded.graph[node]
            geom = loaded.geometry[geom_name]
            if isinstance(geom, trimesh.Trimesh):
                items.append((geom, np.asarray(transform, dtype=np.float64)))
    elif isinstance(loaded, trimesh.Trimesh):
        items.append((loaded, np.eye(4)))
    for m, t in items:
        faces = np.asarray(m.faces)
        if len(faces) and (faces.min() < 0 or faces.max() >= len(m.vertices)):
            raise SceneError(
                f"{where}: not a valid {kind} (a face refers to vertex "
                f"{int(faces.max()) + 1}, there are {len(m.vertices)})"
            )
        if not np.isfinite(np.asarray(m.vertices, dtype=np.float64)).all():
            raise SceneError(f"{where}: not a valid {kind} (a vertex is not a finite number)")
        if not np.isfinite(t).all():
            raise SceneError(f"{where}: not a valid {kind} (a node's transform is not finite)")
        # a singular node matrix (a scale of 0: hidden or flattened parts) is drawn as
        # it is; its normals come from the cofactor matrix (_normal_transform)
    from PIL import Image

    try:  # trimesh decodes embedded images lazily: a broken one fails here
        parts = [_from_trimesh(m, t, smooth, file_tangents) for m, t in items if len(m.faces)]
    except (OSError, ValueError, SyntaxError, Image.DecompressionBombError) as exc:
        reason = str(exc).splitlines()[0][:120] if str(exc) else type(exc).__name__
        raise SceneError(f"{where}: not a valid {kind} (an embedded image: {reason})") from None
    if not parts:
        raise SceneError(f"{where}: the {kind} contains no triangles")
    return parts


def object_parts(scene, index: int, obj) -> list[MeshPart]:
    """The mesh parts of ``scene.objects[index]``: a primitive, a file, or a trimesh
    object given from Python (in object space; see :func:`fit_matrix`)."""
    where = f"{scene.source}: objects[{index}].mesh"
    if is_trimesh(obj.mesh):
        return parts_from_trimesh(obj.mesh, obj.smooth, where, f"trimesh.{type(obj.mesh).__name__}")
    if obj.mesh in PRIMITIVES:
        params = {k: getattr(obj, k) for k in PRIMITIVES[obj.mesh]}
        return [primitive(obj.mesh, **params)]
    return load_mesh_file(scene.resolve(obj.mesh), obj.smooth, where)


def mesh_key(scene, obj) -> tuple:
    """What identifies an object's mesh data (a cache key): the primitive and its
    sizes, the resolved file, or a trimesh object's content (geometry and visuals)."""
    m = obj.mesh
    if is_trimesh(m):
        return ("trimesh", trimesh_content(m), obj.smooth)
    if m in PRIMITIVES:
        return ("primitive", m, tuple(sorted((k, getattr(obj, k)) for k in PRIMITIVES[m])))
    return ("file", str(scene.resolve(m)), obj.smooth)


def fit_matrix(parts: list[MeshPart], fit: float | None) -> np.ndarray:
    """``fit = SIZE``: the object-space 4x4 that scales the mesh so its bounding
    box's largest side is SIZE and moves it so that box stands on y = 0, centred
    on the object's origin in x and z (identity without fit)."""
    if fit is None:
        return np.eye(4)
    lo = np.min([p.bounds()[0] for p in parts], axis=0).astype(np.float64)
    hi = np.max([p.bounds()[1] for p in parts], axis=0).astype(np.float64)
    extent = float((hi - lo).max())
    s = fit / extent if extent > 0 else 1.0
    m = np.eye(4)
    m[:3, :3] *= s
    m[:3, 3] = -s * np.array([(lo[0] + hi[0]) / 2, lo[1], (lo[2] + hi[2]) / 2])
    return m


def _from_trimesh(mesh, transform: np.ndarray, smooth: bool, file_tangents=()) -> MeshPart:
    pos = np.asarray(mesh.vertices, dtype=np.float64)
    idx = np.asarray(mesh.faces, dtype=np.uint32)
    had_normals = "vertex_normals" in mesh._cache.cache  # noqa: SLF001 (trimesh keeps file normals there)
    pos_w = pos @ transform[:3, :3].T + transform[:3, 3]
    if np.linalg.det(transform[:3, :3]) < 0:
        idx = idx[:, [0, 2, 1]]
    uvs = None
    visual = getattr(mesh, "visual", None)
    if (
        visual is not None
        and getattr(visual, "uv", None) is not None
        and len(visual.uv) == len(pos)
    ):
        uvs = np.asarray(visual.uv, dtype=np.float32)
    diffuse, texture = _material_of(visual)
    if had_normals:
        nrm = np.asarray(mesh.vertex_normals, dtype=np.float64) @ _normal_transform(transform).T
        nrm /= np.maximum(np.linalg.norm(nrm, axis=1, keepdims=True), 1e-30)
        part = MeshPart(pos_w.astype(np.float32), nrm.astype(np.float32), idx, uvs)
    else:
        part = MeshPart(pos_w.astype(np.float32), smooth_normals(pos_w, idx), idx, uvs)
        if not smooth:
            part = flatten(part)
    part.diffuse_linear, part.texture = diffuse, texture
    colors = _vertex_colors(visual, len(pos), len(idx))
    if colors is not None:
        if colors.shape[0] == len(idx):  # per face: every triangle its own vertices
            face_colors = colors
            part = flatten(part) if not had_normals else _unshare(part)
            colors = np.repeat(face_colors, 3, axis=0)
        part.colors = colors
    # glTF TANGENT (read by gloam.techniques.normalmap: trimesh drops it), matched by POSITION
    local = np.asarray(mesh.vertices, dtype=np.float64)
    for fpos, ftan in file_tangents:
        if fpos.shape == local.shape and np.allclose(fpos, local, atol=1e-6):
            t = ftan[:, :3] @ transform[:3, :3].T
            t /= np.maximum(np.linalg.norm(t, axis=1, keepdims=True), 1e-30)
            w = ftan[:, 3] * np.sign(np.linalg.det(transform[:3, :3]))
            if had_normals and len(t) == len(part.positions):
                part.tangents = np.concatenate([t, w[:, None]], 1).astype(np.float32)
            break
    mat = getattr(visual, "material", None)
    normal_image = getattr(mat, "normalTexture", None) if mat is not None else None
    if normal_image is not None and uvs is not None:
        part.normal_texture = np.asarray(normal_image.convert("RGB"))
    return part


def _vertex_colors(visual, n_vertices: int, n_faces: int) -> np.ndarray | None:
    """Linear RGBA float32 colours of a trimesh ColorVisuals: (n_vertices, 4) for
    vertex colours, (n_faces, 4) for face colours; None for the default colour."""
    from .colors import srgb_to_linear

    kind = getattr(visual, "kind", None)
    if type(visual).__name__ != "ColorVisuals" or kind not in ("vertex", "face"):
        return None
    raw = np.asarray(visual.vertex_colors if kind == "vertex" else visual.face_colors)
    if raw.ndim != 2 or raw.shape[0] != (n_vertices if kind == "vertex" else n_faces):
        return None
    rgba = raw[:, :4].astype(np.float64) / 255.0
    rgba[:, :3] = srgb_to_linear(rgba[:, :3])  # trimesh's colours are 8-bit sRGB
    return rgba.astype(np.float32)


def _unshare(part: MeshPart) -> MeshPart:
    """Every triangle its own three vertices (normals and UVs kept)."""
    idx = part.indices.reshape(-1)
    return MeshPart(
        positions=np.ascontiguousarray(part.positions[idx]),
        normals=np.ascontiguousarray(part.normals[idx]),
        indices=np.arange(len(idx), dtype=np.uint32).reshape(-1, 3),
        uvs=None if part.uvs is None else np.ascontiguousarray(part.uvs[idx]),
        diffuse_linear=part.diffuse_linear,
        texture=part.texture,
    )


_TRIMESH_GREY = np.array([102, 102, 102, 255])


def _material_of(visual) -> tuple[tuple[float, float, float] | None, np.ndarray | None]:
    """(linear diffuse factor, sRGB texture) from a trimesh visual, when the file has them.

    glTF's baseColorFactor is linear; an OBJ's Kd is taken as sRGB, like scene colours."""
    from .colors import srgb_to_linear

    mat = getattr(visual, "material", None)
    if mat is None:
        return None, None
    image = getattr(mat, "baseColorTexture", None)
    factor = getattr(mat, "baseColorFactor", None)
    srgb_factor = False
    if image is None and factor is None:
        image = getattr(mat, "image", None)
        if getattr(mat, "diffuse", None) is not None:
            factor, srgb_factor = mat.diffuse, True
            # trimesh fills an unset colour with its grey (102, 102, 102): with a
            # texture that is no colour of the file's (or the user's), not a tint
            if image is not None and np.array_equal(np.asarray(factor).ravel(), _TRIMESH_GREY):
                factor = None
    tex = None
    if image is not None:
        arr = np.asarray(image.convert("RGBA"))
        # trimesh gives an OBJ without a material a uniform 2x2 placeholder: not a texture
        if arr.shape[0] * arr.shape[1] > 4 or not (arr == arr.reshape(-1, 4)[0]).all():
            tex = arr
        elif getattr(mat, "name", "") == "material_0":
            return None, None
    rgb = None
    if factor is not None:
        raw = np.asarray(factor).ravel()[:3]
        f = raw.astype(np.float64) / (255.0 if raw.dtype.kind in "ui" else 1.0)
        if srgb_factor:
            f = srgb_to_linear(f)
        rgb = tuple(float(x) for x in f)
    return rgb, tex


def _normal_transform(transform: np.ndarray) -> np.ndarray:
    """The matrix that carries normals under ``transform`` (its 3x3 part):
    the cofactor matrix, det(M) inv(M)^T with the sign of det(M), which also
    exists for a singular node matrix (a scale of 0 flattens a part; its
    normals turn to the flattened axis instead of failing to invert)."""
    m = np.asarray(transform, dtype=np.float64)[:3, :3]
    c0, c1, c2 = m[:, 0], m[:, 1], m[:, 2]
    cof = np.stack([np.cross(c1, c2), np.cross(c2, c0), np.cross(c0, c1)], axis=1)
    det = float(np.linalg.det(m))
    return cof * (-1.0 if det < 0 else 1.0)


def gltf_external_files(path: Path) -> list[str]:
    """The files a .gltf's buffers and images name (not data: URIs), resolved."""
    import json
    from urllib.parse import unquote

    try:
        doc = json.loads(Path(path).read_bytes())
    except (OSError, ValueError, RecursionError):
        return []  # trimesh reports the broken file
    if not isinstance(doc, dict):
        return []
    out = []
    for key in ("buffers", "images"):
        items = doc.get(key, [])
        for item in items if isinstance(items, list) else []:
            uri = item.get("uri") if isinstance(item, dict) else None
            if isinstance(uri, str) and uri and not uri.startswith("data:"):
                out.append(str(Path(path).parent / unquote(uri)))
    return out


def gltf_tangents(path) -> list[tuple[np.ndarray, np.ndarray]]:
    """(POSITION, TANGENT) float arrays of every primitive of a glTF/glb file that
    has TANGENT (trimesh does not load them); [] when none or unreadable."""
    import json
    import struct

    p = Path(path)
    try:
        data = p.read_bytes()
        if data[:4] == b"glTF":
            length = struct.unpack_from("<I", data, 12)[0]
            doc = json.loads(data[20 : 20 + length])
            off = 20 + length
            bin_len = struct.unpack_from("<I", data, off)[0]
            buffers = [data[off + 8 : off + 8 + bin_len]]
        else:
            doc = json.loads(data)
            buffers = []
            for b in doc.get("buffers", []):
                uri = b.get("uri", "")
                if uri.startswith("data:"):
                    import base64

                    buffers.append(base64.b64decode(uri.split(",", 1)[1]))
                else:
                    from urllib.parse import unquote

                    f = p.parent / unquote(uri)
                    # a FIFO or device would block: regular files only (load_mesh_file
                    # has refused the file already; this is for direct callers)
                    buffers.append(f.read_bytes() if f.is_file() else b"")
    except (OSError, ValueError, struct.error, RecursionError, AttributeError, TypeError):
        return []

    def accessor(i) -> np.ndarray | None:
        acc = doc["accessors"][i]
        if acc.get("componentType") != 5126 or "bufferView" not in acc:
            return None
        view = doc["bufferViews"][acc["bufferView"]]
        ncomp = {"VEC3": 3, "VEC4": 4}.get(acc["type"])
        if ncomp is None:
            return None
        buf = buffers[view["buffer"]]
        start = int(view.get("byteOffset", 0)) + int(acc.get("byteOffset", 0))
        stride = int(view.get("byteStride", 4 * ncomp))
        count = int(acc["count"])
        if count < 1 or stride < 4 * ncomp or start < 0:
            return None
        if start + stride * (count - 1) + 4 * ncomp > len(buf):
            return None  # the accessor runs past its buffer
        raw = np.frombuffer(buf, np.uint8, count=stride * (count - 1) + 4 * ncomp, offset=start)
        rows = np.lib.stride_tricks.as_strided(raw, (count, 4 * ncomp), (stride, 1))
        return np.ascontiguousarray(rows).view("<f4").reshape(count, ncomp).astype(np.float64)

    out = []
    for mesh in doc.get("meshes", []) if isinstance(doc, dict) else []:
        for prim in mesh.get("primitives", []) if isinstance(mesh, dict) else []:
            attrs = prim.get("attributes", {}) if isinstance(prim, dict) else {}
            if not isinstance(attrs, dict) or "TANGENT" not in attrs or "POSITION" not in attrs:
                continue
            try:  # a missing accessor, view or buffer: the file's tangents are not used
                pos, tan = accessor(attrs["POSITION"]), accessor(attrs["TANGENT"])
            except (IndexError, KeyError, TypeError, ValueError, AttributeError):
                continue
            if pos is not None and tan is not None and len(pos) == len(tan):
                out.append((pos, tan))
    return out
