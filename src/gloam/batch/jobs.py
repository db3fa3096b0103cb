"""Batch job files (``JOBS.toml``): explicit jobs and sweeps, expanded into
:class:`Job` objects whose scene data has the overrides applied and has been
validated like a scene file, before anything renders.

Override keys are dotted paths into the scene file's own keys:
``camera.position``, ``lights[1].shadow.filter``, ``objects[2].material.reflect``
or ``objects.NAME.position`` (an object by its ``name``), ``render.width``.
Two keys exist only here: ``camera.orbit`` (degrees about the camera target,
around +Y, from the file's camera position) and ``camera.elevation`` (degrees
above the target's horizontal plane, keeping the distance and the azimuth).
"""

from __future__ import annotations

import copy
import glob
import hashlib
import itertools
import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import GloamError, SceneError
from ..validation import clip

#: keys of a job file besides [[jobs]] and [sweep]
TOP_KEYS = {"aov", "jobs", "sweep"}
JOB_KEYS = {"name", "scene", "overrides"}
SWEEP_ONLY = ("camera.orbit", "camera.elevation")
_PART = re.compile(r"([A-Za-z_][A-Za-z0-9_-]*)((?:\[\d+\])*)")


class BatchError(GloamError):
    """A job file, an override or an output folder is invalid (one line)."""


@dataclass
class Job:
    """One render: ``data`` is the scene file's data with the overrides applied
    (paths still relative to ``base_dir``)."""

    name: str
    scene: Path
    overrides: dict
    data: dict
    base_dir: Path
    aov: tuple[str, ...] = ()
    attempts: int = 0
    files: dict[str, str] = field(default_factory=dict)  # key path -> resolved file or folder

    def scene_object(self):
        """The validated :class:`gloam.Scene` (raises SceneError)."""
        from ..scene_file import scene_from_dict

        return scene_from_dict(copy.deepcopy(self.data), source=self.name, base_dir=self.base_dir)

    @property
    def key(self) -> str:
        """A hash of everything the job's outputs depend on: the scene data, the
        bytes of every file it names, the AOVs and gloam's version."""
        from .. import __version__

        h = hashlib.sha256()
        h.update(json.dumps(self.data, sort_keys=True, default=repr).encode())
        h.update(json.dumps(sorted(self.aov)).encode())
        h.update(__version__.encode())
        for k in sorted(self.files):
            h.update(k.encode() + b"\0" + content_hash(Path(self.files[k])).encode())
        return h.hexdigest()[:20]

    @property
    def scene_hash(self) -> str:
        """The scene file's own content hash (jobs of one scene share caches)."""
        return content_hash(self.scene)


_hashes: dict[tuple, str] = {}


def content_hash(path: Path) -> str:
    """sha256 of a file, or of a folder's regular files (names and bytes), cached
    by (path, size, mtime)."""
    p = Path(path)
    try:
        st = p.stat()
    except OSError:
        return "missing"
    key = (str(p), st.st_size, st.st_mtime_ns)
    got = _hashes.get(key)
    if got is None:
        h = hashlib.sha256()
        if p.is_dir():
            for f in sorted(p.iterdir()):
                if f.is_file():
                    h.update(f.name.encode() + b"\0" + f.read_bytes())
        elif p.is_file():
            h.update(p.read_bytes())
        got = _hashes[key] = h.hexdigest()
    return got


# --- override paths -------------------------------------------------------------------


def _split(path: str, where: str) -> list:
    """``lights[1].shadow.filter`` -> ["lights", 1, "shadow", "filter"]."""
    out: list = []
    for part in path.split("."):
        m = _PART.fullmatch(part)
        if m is None:
            raise BatchError(f"{where}: override key {clip(path)!r}: not a key path")
        out.append(m.group(1))
        out += [int(i) for i in re.findall(r"\[(\d+)\]", m.group(2))]
    return out


def set_key(data: dict, path: str, value, where: str) -> None:
    """Set ``path`` in scene data; ``objects.NAME`` picks an object by name."""
    parts = _split(path, where)
    node = data
    for k, part in enumerate(parts[:-1]):
        nxt = parts[k + 1]
        if isinstance(part, int):
            if not isinstance(node, list) or part >= len(node):
                n = len(node) if isinstance(node, list) else 0
                raise BatchError(f"{where}: override {clip(path)!r}: index {part} is beyond "
                                 f"the {n} item(s) there")  # fmt: skip
            node = node[part]
            continue
        if not isinstance(node, dict):
            raise BatchError(f"{where}: override {clip(path)!r}: {part!r} is not a table")
        if part == "objects" and isinstance(nxt, str) and k == 0:
            objs = node.get("objects", [])
            named = [o for o in objs if isinstance(o, dict) and o.get("name") == nxt]
            if not named:
                names = ", ".join(str(o.get("name")) for o in objs if o.get("name")) or "none"
                raise BatchError(f"{where}: override {clip(path)!r}: no object named {nxt!r} "
                                 f"(named objects: {names})")  # fmt: skip
            parts[k + 1] = objs.index(named[0])
            node = objs
            continue
        if part not in node:
            node[part] = [] if isinstance(nxt, int) else {}
        node = node[part]
    last = parts[-1]
    if isinstance(last, int):
        if not isinstance(node, list) or last >= len(node):
            raise BatchError(f"{where}: override {clip(path)!r}: index {last} is out of range")
        node[last] = value
    elif isinstance(node, dict):
        node[last] = value
    else:
        raise BatchError(f"{where}: override {clip(path)!r}: not a table")


def _camera_moves(data: dict, orbit, elevation, where: str) -> None:
    cam = data.setdefault("camera", {})
    from ..scene import Camera

    defaults = Camera()
    pos = np.asarray(cam.get("position", defaults.position), float)
    tgt = np.asarray(cam.get("target", defaults.target), float)
    d = pos - tgt
    dist = float(np.linalg.norm(d))
    if dist == 0:
        raise BatchError(f"{where}: camera.orbit/elevation: the camera is at its target")
    azimuth = math.atan2(d[0], d[2])
    elev = math.asin(max(-1.0, min(1.0, d[1] / dist)))
    if orbit is not None:
        azimuth += math.radians(_number(orbit, "camera.orbit", where))
    if elevation is not None:
        elev = math.radians(_number(elevation, "camera.elevation", where))
        if abs(elev) >= math.pi / 2:
            raise BatchError(f"{where}: camera.elevation: expected a value in (-90, 90)")
    ce = math.cos(elev)
    new = tgt + dist * np.array([ce * math.sin(azimuth), math.sin(elev), ce * math.cos(azimuth)])
    cam["position"] = [round(float(v), 12) for v in new]


def _number(value, key: str, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise BatchError(f"{where}: {key}: expected a number, got {clip(repr(value))}")
    return float(value)


def apply_overrides(data: dict, overrides: dict, where: str) -> dict:
    """A copy of scene data with the overrides set (camera.orbit and
    camera.elevation applied last, to the overridden camera)."""
    out = copy.deepcopy(data)
    if not isinstance(overrides, dict):
        raise BatchError(f"{where}: overrides: expected a table of key = value")
    for key, value in overrides.items():
        if key not in SWEEP_ONLY:
            set_key(out, str(key), copy.deepcopy(value), where)
    if any(k in overrides for k in SWEEP_ONLY):
        _camera_moves(out, overrides.get("camera.orbit"), overrides.get("camera.elevation"), where)
    return out


# --- files a scene names -----------------------------------------------------------------


def scene_files(data: dict, base_dir: Path) -> dict[str, str]:
    """{key path: resolved file or folder} of every file the scene data names."""
    from ..scene import PRIMITIVES

    out: dict[str, str] = {}

    def add(key: str, value) -> None:
        if isinstance(value, str) and value:
            p = Path(value).expanduser()
            out[key] = str(p if p.is_absolute() else base_dir / p)

    for i, obj in enumerate(data.get("objects", []) if isinstance(data, dict) else []):
        if not isinstance(obj, dict):
            continue
        mesh = obj.get("mesh")
        if isinstance(mesh, str) and mesh not in PRIMITIVES:
            add(f"objects[{i}].mesh", mesh)
        mat = obj.get("material")
        if isinstance(mat, dict):
            for k in ("texture", "normal_map", "height_map"):
                add(f"objects[{i}].material.{k}", mat.get(k))
    env = data.get("environment") if isinstance(data, dict) else None
    if isinstance(env, dict):
        m = env.get("map")
        if isinstance(m, dict):
            for face, f in m.items():
                add(f"environment.map.{face}", f)
        else:
            add("environment.map", m)
    return out


# --- the job file -----------------------------------------------------------------------


def _read_toml(path: Path, what: str) -> dict:
    from ..scene_file import read_toml

    return read_toml(path, what, BatchError)


def _aov_list(value, where: str) -> tuple[str, ...]:
    from ..renderer import AOV_NAMES

    if value is None:
        return ()
    if isinstance(value, str):
        value = [v.strip() for v in value.split(",") if v.strip()]
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise BatchError(f"{where}: aov: expected a list of names ({', '.join(AOV_NAMES)})")
    bad = [v for v in value if v not in AOV_NAMES]
    if bad:
        raise BatchError(f"{where}: aov: unknown AOV {bad[0]!r} (expected: {', '.join(AOV_NAMES)})")
    return tuple(dict.fromkeys(value))


def load_jobs(path: str | Path, aov=None) -> list[Job]:
    """Expand a job file into validated jobs (BatchError / SceneError on the
    first problem, naming the job and the key)."""
    path = Path(path)
    doc = _read_toml(path, "job file")
    where = str(path)
    extra = set(doc) - TOP_KEYS
    if extra:
        raise BatchError(f"{where}: unknown key {sorted(extra)[0]!r} (expected aov, jobs, sweep)")
    aovs = _aov_list(aov if aov is not None else doc.get("aov"), where)
    folder = path.resolve().parent
    specs: list[tuple[str | None, Path, dict]] = []
    jobs_list = doc.get("jobs", [])
    if not isinstance(jobs_list, list):
        raise BatchError(f"{where}: jobs: expected [[jobs]] tables")
    for k, j in enumerate(jobs_list):
        w = f"{where}: jobs[{k}]"
        if not isinstance(j, dict):
            raise BatchError(f"{w}: expected a table")
        bad = set(j) - JOB_KEYS
        if bad:
            raise BatchError(
                f"{w}: unknown key {sorted(bad)[0]!r} (expected name, scene, overrides)"
            )
        if not isinstance(j.get("scene"), str):
            raise BatchError(f"{w}.scene: required: the scene file, relative to the job file")
        name = j.get("name")
        if name is not None and (not isinstance(name, str) or not _safe_name(name)):
            raise BatchError(
                f"{w}.name: expected a file name (letters, digits, . _ -), got {name!r}"
            )
        specs.append((name, folder / j["scene"], j.get("overrides", {})))
    if "sweep" in doc:
        specs += _sweep(doc["sweep"], folder, f"{where}: sweep")
    if not specs:
        raise BatchError(f"{where}: no jobs ([[jobs]] or [sweep] with scenes)")
    scenes: dict[Path, dict] = {}
    out: list[Job] = []
    counters: dict[str, int] = {}
    for name, scene, overrides in specs:
        if scene not in scenes:
            scenes[scene] = _read_toml(scene, "scene file")
        stem = scene.stem
        if name is None:
            counters[stem] = counters.get(stem, -1) + 1
            name = f"{stem}-{counters[stem]:03d}"
        w = f"{where}: job {name!r}"
        data = apply_overrides(scenes[scene], overrides, w)
        job = Job(name, scene, dict(overrides), data, scene.parent, aovs)
        try:
            job.scene_object()  # validated like a scene file, before anything renders
        except SceneError as exc:
            msg = str(exc).removeprefix(f"{name}: ")
            raise BatchError(f"{w} ({scene.name}): {msg}") from None
        job.files = scene_files(data, scene.parent)
        out.append(job)
    names = [j.name for j in out]
    dup = next((n for n in names if names.count(n) > 1), None)
    if dup is not None:
        raise BatchError(f"{where}: two jobs are named {dup!r}: names must be unique")
    return out


def _safe_name(name: str) -> bool:
    return bool(re.fullmatch(r"[A-Za-z0-9._-]{1,120}", name)) and name not in (".", "..")


def _sweep(sweep, folder: Path, where: str) -> list[tuple[None, Path, dict]]:
    if not isinstance(sweep, dict):
        raise BatchError(f"{where}: expected a table")
    patterns = sweep.get("scenes")
    if isinstance(patterns, str):
        patterns = [patterns]
    if not isinstance(patterns, list) or not patterns:
        raise BatchError(f"{where}.scenes: required: a list of scene files or globs")
    scenes: list[Path] = []
    for pat in patterns:
        if not isinstance(pat, str):
            raise BatchError(f"{where}.scenes: expected strings, got {pat!r}")
        found = sorted(Path(p) for p in glob.glob(str(folder / pat)))
        if not found:
            raise BatchError(f"{where}.scenes: {pat!r} matches no file (relative to {folder})")
        scenes += [p for p in found if p not in scenes]
    seed = sweep.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int):
        raise BatchError(f"{where}.seed: expected an integer")
    lists = {k: v for k, v in sweep.items() if k not in ("scenes", "seed", "random")}
    for k, v in lists.items():
        if not isinstance(v, list) or not v:
            raise BatchError(f"{where}.{k}: expected a non-empty list of values")
    rand = sweep.get("random")
    samples: list[dict] = [{}]
    if rand is not None:
        if not isinstance(rand, dict):
            raise BatchError(f"{where}.random: expected a table")
        count = rand.get("count")
        if isinstance(count, bool) or not isinstance(count, int) or count < 1:
            raise BatchError(f"{where}.random.count: expected a positive integer")
        ranges = {k: v for k, v in rand.items() if k != "count"}
        for k, v in ranges.items():
            ok = isinstance(v, list) and len(v) == 2 and all(
                isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x)
                for x in v
            )  # fmt: skip
            if not ok or v[0] > v[1]:
                raise BatchError(f"{where}.random.{k}: expected [lo, hi] numbers, lo <= hi")
        rng = np.random.default_rng(seed)
        samples = [
            {k: float(rng.uniform(lo, hi)) for k, (lo, hi) in ranges.items()} for _ in range(count)
        ]
    keys = list(lists)
    out = []
    for scene in scenes:
        for combo in itertools.product(*(lists[k] for k in keys)):
            for sample in samples:
                out.append((None, scene, {**dict(zip(keys, combo, strict=True)), **sample}))
    return out
