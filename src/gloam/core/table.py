"""Prepared draws: the scene's objects as GPU batches, built once and updated
only where the scene changed.

Every visible object becomes one *entry* per mesh part. An entry's per-object
data (world matrix, material colours, flags) is one 128-byte record in a
single GL buffer, read by the vertex stage as instance attributes
(``core/object_vertex.glsl``); entries that share a mesh, a program and GL
state are one *batch*: one instanced draw call. A frame therefore costs a few
Python calls per batch, not dozens of uniform writes per object.

Change tracking uses the scene models' revisions (:attr:`gloam.scene.Model.revision`):
reading two integers per object tells which objects changed since the last
frame. A changed object whose batch is unchanged (it moved, or its colour
changed) has its record rewritten in place; anything that changes a batch
(its mesh, textures, visibility, single- or double-sidedness) rebuilds the
table.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..colors import srgb_to_linear
from ..constants import OBJECT_DOUBLE_SIDED, OBJECT_FOG, OBJECT_RECEIVE_SHADOWS
from ..errors import GloamError, SceneError
from ..meshes import MeshPart, fit_matrix
from ..scene import changed_since, generation_tracked, object_generation, tracked_ids
from ..shaderlib import Plug
from ..transforms import trs_many

RECORD_FLOATS = 32
RECORD_BYTES = RECORD_FLOATS * 4
#: the record's instance attributes, four floats each (core/object_vertex.glsl)
INSTANCE_ATTRIBUTES = (
    "i_model0",
    "i_model1",
    "i_model2",
    "i_model3",
    "i_diffuse",
    "i_ambient",
    "i_specular",
    "i_extra",
)


class MeshPool:
    """Every mesh part of one vertex layout in one vertex buffer and one index
    buffer (indices made absolute), so that many meshes draw in one call
    (``glMultiDrawElementsIndirect``). Parts are staged and uploaded together
    (:meth:`flush`); a reallocation renews ``generation``, which invalidates the
    vertex arrays built on the old buffers."""

    def __init__(self, ctx, layout: tuple[tuple[str, int], ...]) -> None:
        self.ctx = ctx
        self.layout = layout
        self.floats = sum(n for _, n in layout)
        self.vertices: list[np.ndarray] = []
        self.indices: list[np.ndarray] = []
        self.n_vertices = 0
        self.n_indices = 0
        self.vbo = self.ibo = None
        self._uploaded = (0, 0)  # (vertices, indices) on the GPU
        self.generation = 0

    def add(self, data: np.ndarray, indices: np.ndarray) -> tuple[int, int]:
        """Stage a part: (first index, index count)."""
        first = self.n_indices
        self.vertices.append(data)
        self.indices.append(indices.ravel().astype("u4") + np.uint32(self.n_vertices))
        self.n_vertices += len(data)
        self.n_indices += int(indices.size)
        return first, int(indices.size)

    def flush(self) -> None:
        """Upload what was staged (one write, or a reallocation when it outgrew
        the buffers)."""
        if self._uploaded == (self.n_vertices, self.n_indices):
            return
        vbytes = self.n_vertices * self.floats * 4
        ibytes = self.n_indices * 4
        if self.vbo is None or self.vbo.size < vbytes or self.ibo.size < ibytes:
            for b in (self.vbo, self.ibo):
                if b is not None:
                    b.release()
            v = np.concatenate(self.vertices) if self.vertices else np.zeros((1, self.floats), "f4")
            i = np.concatenate(self.indices) if self.indices else np.zeros(3, "u4")
            self.vbo = self.ctx.buffer(reserve=max(2 * vbytes, 64))
            self.ibo = self.ctx.buffer(reserve=max(2 * ibytes, 64))
            self.vbo.write(v.tobytes())
            self.ibo.write(i.tobytes())
            self.vertices, self.indices = [v], [i]
            self.generation += 1
        else:
            v0, i0 = self._uploaded
            nv = np.concatenate(self.vertices)
            ni = np.concatenate(self.indices)
            self.vbo.write(nv[v0:].tobytes(), offset=v0 * self.floats * 4)
            self.ibo.write(ni[i0:].tobytes(), offset=i0 * 4)
            self.vertices, self.indices = [nv], [ni]
        self._uploaded = (self.n_vertices, self.n_indices)

    def content(self, prog) -> tuple:
        """The vertex-buffer content for ``prog``: attributes it does not read are skipped."""
        fmt, names = [], []
        for name, floats in self.layout:
            if name in prog:
                fmt.append(f"{floats}f")
                names.append(name)
            else:
                fmt.append(f"{4 * floats}x")
        return (self.vbo, " ".join(fmt), *names)

    def release(self) -> None:
        for b in (self.vbo, self.ibo):
            if b is not None:
                b.release()
        self.vbo = self.ibo = None


@dataclass
class GpuMesh:
    """One mesh part in a :class:`MeshPool`: its range of the pool's indices."""

    part: MeshPart
    pool: MeshPool
    first: int  # first index in the pool's index buffer
    count: int  # number of indices

    @classmethod
    def upload(cls, pools: dict, ctx, part: MeshPart) -> GpuMesh:
        n = len(part.positions)
        layout = [("in_position", 3), ("in_normal", 3), ("in_uv", 2)]
        if part.tangents is not None:
            layout.append(("in_tangent", 4))
        if part.colors is not None:
            layout.append(("in_color", 4))
        key = tuple(layout)
        pool = pools.get(key)
        if pool is None:
            pool = pools[key] = MeshPool(ctx, key)
        data = np.zeros((n, pool.floats), "f4")  # interleaved; no UVs: zeros
        data[:, 0:3] = part.positions
        data[:, 3:6] = part.normals
        if part.uvs is not None:
            data[:, 6:8] = part.uvs
        k = 8
        for extra in (part.tangents, part.colors):
            if extra is not None:
                data[:, k : k + 4] = extra
                k += 4
        first, count = pool.add(data, part.indices)
        return cls(part, pool, first, count)


@dataclass
class Batch:
    """Instances that one draw call draws: the same mesh, program inputs and state."""

    mesh: GpuMesh
    first: int  # first record
    count: int
    objects: list[int]  # object index of each instance
    defines: dict[str, object]
    contributions: list  # (feature, DrawContribution)
    textures: dict[str, object]
    double_sided: bool
    mirrored: bool
    cast_shadows: bool
    key: tuple
    dynamic: list = field(default_factory=list)  # features with per-frame draw work
    vaos: dict[int, object] = field(default_factory=dict)
    #: programs by (pass, the frame's contributions): kept across frames
    programs: dict = field(default_factory=dict)

    @property
    def group_key(self) -> tuple:
        """What batches drawn by one multi-draw call share: everything but the mesh
        (the pool, the program's inputs, the textures and the GL state)."""
        return (id(self.mesh.pool), self.key[1:])

    def static_key(self, pass_name: str) -> tuple:
        """What this batch adds to a program's key in ``pass_name``."""
        plugs: list[Plug] = []
        defines = dict(self.defines)
        for _f, c in self.contributions:
            if pass_name in c.passes:
                defines.update(c.defines)
                plugs.extend(c.plugs)
        return (tuple(sorted(defines.items())), tuple(plugs))

    def release_vaos(self) -> None:
        for vao in self.vaos.values():
            vao.release()
        self.vaos.clear()


@dataclass
class Group:
    """Batches of one pool that share program inputs and state: one
    ``glMultiDrawElementsIndirect`` call, one command per batch (its index range,
    instance count and first record as the base instance)."""

    batches: list[Batch]
    commands: object = None  # GL buffer of DrawElementsIndirectCommand
    vaos: dict[tuple, object] = field(default_factory=dict)

    @property
    def first(self) -> Batch:
        return self.batches[0]

    def release(self) -> None:
        for vao in self.vaos.values():
            vao.release()
        self.vaos.clear()
        if self.commands is not None:
            self.commands.release()
            self.commands = None


@dataclass
class _Entry:
    index: int
    gpu: GpuMesh
    model: np.ndarray
    defines: dict
    contributions: list
    textures: dict
    double_sided: bool
    mirrored: bool
    cast_shadows: bool
    key: tuple


class DrawTable:
    """The prepared draws of one scene (see the module docstring)."""

    def __init__(self, renderer) -> None:
        self.r = renderer
        self.batches: list[Batch] = []
        #: multi-draw groups of the batches without per-frame work (GL 4.3)
        self.groups: list[Group] = []
        self.multi_draw = renderer.ctx.version_code >= 430
        self.records = np.zeros((0, RECORD_FLOATS), "f4")
        self.buffer = None
        #: bumps when any record or batch changes
        self.revision = 0
        #: bumps when a caster or a receiver of shadows changes (shadow buffers are
        #: fitted to both)
        self.caster_revision = 0
        #: how many times the batches were rebuilt (not only records rewritten)
        self.rebuilds = 0
        #: (revision, the objects whose records that revision rewrote; None: all)
        self.last_change: tuple[int, frozenset[int] | None] = (0, None)
        self._fingerprint: list = []
        self._structure: tuple | None = None
        self._rows: dict[int, list[int]] = {}  # object index -> its record rows
        self._entries: dict[int, list[_Entry]] = {}
        self._children: dict[int, list[int]] = {}
        self._quick: tuple | None = None
        self._objects: list = []
        #: the objects whose changes need not bump the generation (a trimesh
        #: mesh): compared at every sync
        self._untracked: set[int] = set()
        #: id of an object or of a model nested in it (its material) -> the indices
        #: of the objects holding it
        self._holders: dict[int, set[int]] = {}
        #: per object, (name, parent) at the last rebuild: the hierarchy
        self._links: list[tuple] = []
        #: the objects that cast or receive shadows (their change re-renders shadow
        #: buffers, which are fitted to both)
        self._shadowy: set[int] = set()
        #: names of the features with per-frame work on some draw
        self.dynamic_features: set[str] = set()

    # --- lifetime -------------------------------------------------------------------

    def release(self) -> None:
        for b in self.batches:
            b.release_vaos()
        self.batches.clear()
        for g in self.groups:
            g.release()
        self.groups.clear()
        if self.buffer is not None:
            self.buffer.release()
            self.buffer = None
        self._fingerprint = []
        self._structure = None
        self._quick = None

    # --- change tracking --------------------------------------------------------------

    def _note(self, k: int, o) -> None:
        """Object ``k``'s models in the holders map, and whether it is untracked
        (holders are only added: a stale one costs a comparison, nothing more)."""
        for m in tracked_ids(o):
            self._holders.setdefault(m, set()).add(k)
        if generation_tracked(o):
            self._untracked.discard(k)
        else:
            self._untracked.add(k)

    def _prints(self, objs) -> list:
        """Per object: its revision (its material's and its mesh's content included)."""
        return [o.revision for o in objs]

    def sync(self, scene) -> None:
        """Bring the table up to date with ``scene``. Cheap when nothing changed
        (no object or material changed anywhere since the last sync, the objects
        are the same ones in the same order, and every change to them bumps the
        generation: not so for a trimesh mesh, which changes in place, and whose
        objects are compared every time), and when a few objects changed (the
        generation's change log names them: only they are compared); else every
        object's revision is compared. A sync that fails (a missing texture)
        leaves the table to be rebuilt by the next."""
        try:
            self._sync(scene)
        except BaseException:
            self._quick = None
            self._structure = None
            raise

    def _sync(self, scene) -> None:
        objs = scene.objects
        structure = (len(objs), str(scene.base_dir), scene.source)
        quick = (object_generation(), structure)
        replaced: list[int] | None = None  # indices now holding another object
        if structure == self._structure and len(objs) == len(self._objects):
            replaced = []
            if not all(a is b for a, b in zip(objs, self._objects, strict=True)):
                replaced = [k for k, (a, b) in enumerate(zip(objs, self._objects, strict=True))
                            if a is not b]  # fmt: skip
        if replaced == [] and not self._untracked and quick == self._quick:
            return
        fp = None
        if replaced is not None and self._quick is not None:
            ids = changed_since(self._quick[0])
            if ids is not None:  # only the objects holding a changed model, or new ones
                touched = {k for m in ids for k in self._holders.get(m, ())}
                touched.update(self._untracked)
                touched.update(replaced)
                fp = list(self._fingerprint)
                for k in sorted(touched):
                    fp[k] = objs[k].revision
                    self._note(k, objs[k])  # a material put in its place, a trimesh
        if fp is None:
            fp = self._prints(objs)
            self._untracked, self._holders = set(), {}
            for k, o in enumerate(objs):
                self._note(k, o)
        self._quick = quick
        self._objects = list(objs)
        if structure == self._structure and fp == self._fingerprint:
            return
        if structure != self._structure or len(fp) != len(self._fingerprint):
            self._rebuild(scene, fp, structure)
            return
        changed = [i for i, (a, b) in enumerate(zip(fp, self._fingerprint, strict=True)) if a != b]
        if any(self._links[i] != (objs[i].name, objs[i].parent) for i in changed):
            self._rebuild(scene, fp, structure)  # names or parents: the hierarchy changed
            return
        dirty: set[int] = set()
        stack = list(changed)
        while stack:  # an object's change moves its descendants too
            i = stack.pop()
            if i not in dirty:
                dirty.add(i)
                stack.extend(self._children.get(i, ()))
        if not self._update(scene, sorted(dirty)):
            self._rebuild(scene, fp, structure)
            return
        self._fingerprint = fp

    # --- building -----------------------------------------------------------------------

    def _worlds(self, scene, indices=None) -> dict[int, np.ndarray]:
        """World matrices (parents applied) of ``indices`` (default: every object)."""
        objs = scene.objects
        by_name = {o.name: k for k, o in enumerate(objs) if o.name is not None}
        want = range(len(objs)) if indices is None else indices
        need: set[int] = set()
        for i in want:  # the objects and their ancestors
            seen: list[int] = []
            k = i
            while k is not None and k not in need:
                if k in seen:
                    raise SceneError(
                        f"{scene.source}: objects: parent cycle through {objs[k].name!r}"
                    )
                seen.append(k)
                need.add(k)
                parent = objs[k].parent
                k = by_name.get(parent) if parent is not None else None
        order = sorted(need)
        scales = [
            (o.scale,) * 3 if isinstance(o.scale, int | float) else o.scale
            for o in (objs[k] for k in order)
        ]
        local = trs_many(
            [objs[k].position for k in order], [objs[k].rotation for k in order], scales
        )
        local_of = dict(zip(order, local, strict=True))
        world: dict[int, np.ndarray] = {}

        def resolve(k: int) -> np.ndarray:
            w = world.get(k)
            if w is None:
                parent = objs[k].parent
                w = local_of[k] if parent is None else resolve(by_name[parent]) @ local_of[k]
                world[k] = w
            return w

        return {i: resolve(i) for i in want}

    def _entries_of(self, scene, i: int, world: np.ndarray) -> list[_Entry]:
        obj = scene.objects[i]
        if not obj.visible:
            return []
        parts = self.r.meshes.parts(scene, i, obj)
        model = world if obj.fit is None else world @ fit_matrix([g.part for g in parts], obj.fit)
        m = model
        det = (
            m[0, 0] * (m[1, 1] * m[2, 2] - m[1, 2] * m[2, 1])
            - m[0, 1] * (m[1, 0] * m[2, 2] - m[1, 2] * m[2, 0])
            + m[0, 2] * (m[1, 0] * m[2, 1] - m[1, 1] * m[2, 0])
        )
        mirrored = bool(det < 0)
        out = []
        for gpu in parts:
            contributions = []
            for f in self.r.features:
                c = f.draw_contribution(scene, i, obj, gpu.part)
                if c is not None:
                    contributions.append((f, c))
            for _f, c in contributions:
                if c.mesh is not None:
                    gpu = self.r.meshes.variant(c.mesh[0], gpu, c.mesh[1])
            defines, textures = self._material_inputs(scene, i, obj, gpu.part)
            for _f, c in contributions:
                textures.update(c.textures)
            key = (
                id(gpu),
                tuple(sorted(defines.items())),
                tuple(id(t) for t in textures.values()),
                tuple(textures),
                bool(obj.material.double_sided),
                mirrored,
                bool(obj.cast_shadows),
                tuple((f.name, c.key, tuple(sorted(c.defines.items())), c.plugs)
                      for f, c in contributions),
            )  # fmt: skip
            out.append(
                _Entry(i, gpu, model, defines, contributions, textures,
                       bool(obj.material.double_sided), mirrored, bool(obj.cast_shadows), key)
            )  # fmt: skip
        return out

    def _material_inputs(self, scene, i, obj, part: MeshPart) -> tuple[dict, dict]:
        """The core material's compile-time features and textures of a draw."""
        mat = obj.material
        explicit = mat.model_fields_set
        defines: dict[str, object] = {}
        textures: dict[str, object] = {}
        texture = None
        if mat.texture is not None:
            path = scene.resolve(mat.texture)
            texture = self.r.texture(
                ("file", str(path)),
                path=path,
                where=f"{scene.source}: objects[{i}].material.texture",
            )
        elif part.texture is not None and "texture" not in explicit:
            texture = self.r.texture(("part", id(part)), image=part.texture)
        if texture is not None:
            if part.uvs is None:
                name = (
                    repr(obj.mesh)
                    if isinstance(obj.mesh, str)
                    else f"(a {type(obj.mesh).__name__})"
                )
                raise SceneError(
                    f"{scene.source}: objects[{i}].material.texture: mesh {name} has no UVs"
                )
            defines["HAS_DIFFUSE_MAP"] = True
            textures["u_diffuse_map"] = texture
        if part.colors is not None:
            defines["HAS_VERTEX_COLOR"] = True
        return defines, textures

    def _record(self, scene, e: _Entry) -> np.ndarray:
        return self._records(scene, [e])[0]

    def _records(self, scene, entries: list[_Entry]) -> np.ndarray:
        """The records of ``entries`` (colours converted to linear in one go)."""
        n = len(entries)
        out = np.zeros((n, RECORD_FLOATS), "f4")
        srgb = np.zeros((n, 3, 3))  # diffuse, ambient, specular as given (sRGB)
        is_srgb = np.ones((n, 3), bool)
        for k, e in enumerate(entries):
            obj = scene.objects[e.index]
            mat, part = obj.material, e.gpu.part
            explicit = mat.model_fields_set
            has_map = "u_diffuse_map" in e.textures or part.colors is not None
            if "diffuse" in explicit or part.diffuse_linear is None:
                if has_map and "diffuse" not in explicit:
                    srgb[k, 0], is_srgb[k, 0] = 1.0, False
                else:
                    srgb[k, 0] = mat.diffuse
            else:
                srgb[k, 0], is_srgb[k, 0] = part.diffuse_linear, False
            if mat.ambient is not None:
                srgb[k, 1] = mat.ambient
            else:
                srgb[k, 1], is_srgb[k, 1] = -1.0, False  # = diffuse, below
            srgb[k, 2] = mat.specular
            flags = (
                (OBJECT_DOUBLE_SIDED if mat.double_sided else 0)
                | (OBJECT_RECEIVE_SHADOWS if obj.receive_shadows else 0)
                | (OBJECT_FOG if obj.fog else 0)
            )
            r = out[k]
            r[:16] = e.model.T.ravel()  # columns
            r[19], r[23], r[27] = mat.shininess, flags, e.index
            green = 1.0 if mat.normal_green == "+y" else -1.0
            r[28:32] = (mat.normal_scale, green, -1.0 if e.mirrored else 1.0, 0.0)
        lin = np.where(is_srgb[..., None], srgb_to_linear(np.clip(srgb, 0.0, 1.0)), srgb)
        no_ambient = srgb[:, 1, 0] < 0
        lin[no_ambient, 1] = lin[no_ambient, 0]
        out[:, 16:19] = lin[:, 0]
        out[:, 20:23] = lin[:, 1]
        out[:, 24:27] = lin[:, 2]
        return out

    def _group(self, batches: list[Batch]) -> None:
        for g in self.groups:
            g.release()
        self.groups = []
        if not self.multi_draw:
            return
        by_key: dict[tuple, Group] = {}
        for b in batches:
            if b.dynamic:
                continue  # drawn one by one: per-frame uniforms
            g = by_key.get(b.group_key)
            if g is None:
                g = by_key[b.group_key] = Group([])
                self.groups.append(g)
            g.batches.append(b)
        for g in self.groups:
            cmds = np.array(
                [(b.mesh.count, b.count, b.mesh.first, 0, b.first) for b in g.batches], "u4"
            )
            g.commands = self.r.ctx.buffer(cmds.tobytes())

    def drawables(self, exclude=frozenset(), casters_only: bool = False):
        """What to draw, in calls: multi-draw groups and single batches (those with
        per-frame work, or all of them without multi-draw)."""
        for g in self.groups:
            if casters_only and not g.first.cast_shadows:
                continue
            if exclude and any(not exclude.isdisjoint(b.objects) for b in g.batches):
                raise RuntimeError("an excluded object is in a multi-draw group")
            yield g
        for b in self.batches:
            if self.multi_draw and not b.dynamic:
                continue
            if casters_only and not b.cast_shadows:
                continue
            if exclude and not exclude.isdisjoint(b.objects):
                if b.count > 1:  # never happens: an excludable object has a batch of its own
                    raise RuntimeError("an excluded object shares an instanced batch")
                continue
            yield b

    def _rebuild(self, scene, fp, structure) -> None:
        for b in self.batches:
            b.release_vaos()
        worlds = self._worlds(scene)
        by_name = {o.name: k for k, o in enumerate(scene.objects) if o.name is not None}
        self._children = {}
        for k, o in enumerate(scene.objects):
            if o.parent is not None and o.parent in by_name:
                self._children.setdefault(by_name[o.parent], []).append(k)
        groups: dict[tuple, list[_Entry]] = {}
        self._entries = {}
        for i in range(len(scene.objects)):
            entries = self._entries_of(scene, i, worlds[i])
            self._entries[i] = entries
            for e in entries:
                groups.setdefault(e.key, []).append(e)
        batches, rows, ordered = [], {}, []
        for key, entries in groups.items():
            first = len(ordered)
            for e in entries:
                rows.setdefault(e.index, []).append(len(ordered))
                ordered.append(e)
            e0 = entries[0]
            b = Batch(e0.gpu, first, len(entries), [e.index for e in entries], e0.defines,
                      e0.contributions, e0.textures, e0.double_sided, e0.mirrored,
                      e0.cast_shadows, key)  # fmt: skip
            b.dynamic = [f for f, c in e0.contributions if c.dynamic]
            batches.append(b)
        self.batches = batches
        self.dynamic_features = {f.name for b in batches for f in b.dynamic}
        self.r.meshes.flush()
        self._group(batches)
        self._rows = rows
        self.records = self._records(scene, ordered)
        self._upload(reallocate=True)
        self._fingerprint = fp
        self._structure = structure
        self._links = [(o.name, o.parent) for o in scene.objects]
        self._shadowy = {
            i for i, o in enumerate(scene.objects)
            if self._entries[i] and (o.cast_shadows or o.receive_shadows)
        }  # fmt: skip
        self.revision += 1
        self.caster_revision += 1
        self.last_change = (self.revision, None)
        self.rebuilds += 1

    def _update(self, scene, dirty: list[int]) -> bool:
        """Rewrite the records of ``dirty`` objects; False if a batch must change."""
        worlds = self._worlds(scene, dirty)
        caster = False
        for i in dirty:
            old = self._entries.get(i, [])
            new = self._entries_of(scene, i, worlds[i])
            if [e.key for e in new] != [e.key for e in old]:
                return False
            self._entries[i] = new
            rows = self._rows.get(i, [])
            if rows:
                self.records[rows] = self._records(scene, new)
            o = scene.objects[i]
            shadowy = bool(new) and (o.cast_shadows or o.receive_shadows)
            caster |= shadowy or i in self._shadowy  # a shadow buffer's fit changes
            if shadowy:
                self._shadowy.add(i)
            else:
                self._shadowy.discard(i)
        self._upload(reallocate=False)
        self.revision += 1
        self.last_change = (self.revision, frozenset(dirty))
        if caster:
            self.caster_revision += 1
        return True

    def _upload(self, reallocate: bool) -> None:
        data = np.ascontiguousarray(self.records).tobytes() or bytes(RECORD_BYTES)
        if reallocate or self.buffer is None or self.buffer.size != len(data):
            if self.buffer is not None:
                self.buffer.release()
            self.buffer = self.r.ctx.buffer(data)
            for b in self.batches:
                b.release_vaos()
        else:
            self.buffer.write(data)

    # --- drawing ------------------------------------------------------------------------

    def _vertex_array(self, pool: MeshPool, prog, base: int):
        ctx = self.r.ctx
        vao = ctx.vertex_array(prog, [pool.content(prog)], pool.ibo)
        for k, name in enumerate(INSTANCE_ATTRIBUTES):
            if name in prog:
                vao.bind(prog[name].location, "f", self.buffer, "4f", offset=base + 16 * k,
                         stride=RECORD_BYTES, divisor=1)  # fmt: skip
        return vao

    def vao(self, batch: Batch, prog):
        """The batch's vertex array for ``prog``: its pool per vertex, its records
        (from its first) per instance."""
        key = (prog.glo, batch.mesh.pool.generation)
        vao = batch.vaos.get(key)
        if vao is None:
            vao = batch.vaos[key] = self._vertex_array(
                batch.mesh.pool, prog, batch.first * RECORD_BYTES
            )
        return vao

    def draw(self, item, prog) -> None:
        """One call: a group (multi-draw, base instances) or a batch (instanced)."""
        if isinstance(item, Group):
            pool = item.first.mesh.pool
            key = (prog.glo, pool.generation)
            vao = item.vaos.get(key)
            if vao is None:
                vao = item.vaos[key] = self._vertex_array(pool, prog, 0)
            vao.render_indirect(item.commands, count=len(item.batches))
        else:
            m = item.mesh
            self.vao(item, prog).render(vertices=m.count, first=m.first, instances=item.count)

    def model_for(self, batch: Batch) -> np.ndarray:
        """The world matrix of a one-instance batch's object."""
        for e in self._entries.get(batch.objects[0], []):
            if e.gpu is batch.mesh:
                return e.model
        raise KeyError(batch.objects[0])

    def model_of(self, index: int) -> list[np.ndarray]:
        """The world matrices (fit applied) of an object's entries (tests, bounds)."""
        return [e.model for e in self._entries.get(index, [])]

    def entries(self, objects=None):
        """(object index, GpuMesh, world matrix) of every visible mesh part (of
        the ``objects`` indices only, when given)."""
        items = self._entries.items() if objects is None else (
            (i, self._entries.get(i, ())) for i in sorted(objects))
        for i, entries in items:
            for e in entries:
                yield i, e.gpu, e.model


def check_count(n: int, limit: int, what: str, source: str) -> None:
    if n > limit:
        raise GloamError(f"{source}: at most {limit} {what}, got {n}")
