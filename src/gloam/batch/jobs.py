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

import glob
import hashlib
import itertools
import json
import math
import re
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import GloamError, SceneError
from ..overrides import apply_overrides as _apply_overrides
from ..overrides import copy_data, split_key
from ..overrides import set_key as _set_key
from ..validation import clip

#: the keys of a job file
TOP_KEYS = {"aov", "jobs", "sweep", "max_jobs", "max_output_gb"}
#: top-level keys that make a TOML file a job file (not a scene file)
JOB_FILE_KEYS = ("jobs", "sweep")


def is_job_file(data: dict) -> bool:
    """Whether TOML data is a job file's (it has jobs or a sweep) rather than a scene's."""
    return any(k in data for k in JOB_FILE_KEYS)
JOB_KEYS = {"name", "scene", "overrides"}

#: a batch's default limits: more jobs, or more estimated output, is refused
#: before anything is built unless the job file raises them (max_jobs,
#: max_output_gb) or the run is told to go beyond (--yes, allow_large=True).
#: 10 000 jobs take about 20 s to validate and 50 MB to hold, and an hour or more
#: to render at 1280x720 on a CPU; 50 GB is a large share of a laptop's disk.
MAX_JOBS = 10_000
MAX_OUTPUT_GB = 50.0
#: bytes per pixel of each AOV's files: (the .npy data, the preview PNG at most)
AOV_BYTES = {"depth": (4, 1), "normal": (12, 3), "albedo": (12, 3), "position": (12, 3),
             "visibility": (4, 1), "id": (2, 3)}  # fmt: skip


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

        return scene_from_dict(copy_data(self.data), source=self.name, base_dir=self.base_dir)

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


# --- override paths (gloam.overrides, with this module's error) -------------------------


def _split(path: str, where: str) -> list:
    return split_key(path, where, BatchError)


def set_key(data: dict, path: str, value, where: str) -> None:
    """Set ``path`` in scene data; ``objects.NAME`` picks an object by name."""
    _set_key(data, path, value, where, BatchError)


def apply_overrides(data: dict, overrides: dict, where: str) -> dict:
    """A copy of scene data with the overrides set (camera.orbit and
    camera.elevation applied last, to the overridden camera)."""
    return _apply_overrides(data, overrides, where, BatchError)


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


def _limit(doc: dict, key: str, default, kind, where: str):
    value = doc.get(key, default)
    ok = not isinstance(value, bool) and isinstance(value, int if kind is int else int | float)
    if not ok or not math.isfinite(value) or value <= 0:
        what = "a positive integer" if kind is int else "a positive number"
        raise BatchError(f"{where}: {key}: expected {what}, got {clip(repr(value))}")
    return value


def _size_arg(value, what: str) -> int | None:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= 16384:
        raise BatchError(f"{what}: expected an integer in 1..16384, got {clip(repr(value))}")
    return value


@dataclass
class _Sweep:
    """[sweep]: the scenes, the lists (their product) and the random samples."""

    scenes: list[Path]
    lists: dict[str, list]
    ranges: dict[str, tuple[float, float]]
    count: int | None  # random samples per combination; None without [sweep.random]
    seed: int

    @property
    def per_scene(self) -> int:
        return math.prod(len(v) for v in self.lists.values()) * (self.count or 1)

    def samples(self) -> Iterator[dict]:
        """The random samples, the same sequence for every combination (seeded)."""
        if self.count is None:
            yield {}
            return
        rng = np.random.default_rng(self.seed)
        for _ in range(self.count):
            yield {k: float(rng.uniform(lo, hi)) for k, (lo, hi) in self.ranges.items()}

    def specs(self) -> Iterator[tuple[Path, dict]]:
        keys = list(self.lists)
        for scene in self.scenes:
            for combo in itertools.product(*(self.lists[k] for k in keys)):
                base = dict(zip(keys, combo, strict=True))
                for sample in self.samples():
                    yield scene, {**base, **sample}


class BatchTooLarge(BatchError):
    """A batch over the limits (job count or estimated output size): refused
    unless ``allow_large=True`` (``--yes``) or the job file raises its limits."""


def _big(n: int) -> str:
    """A count for a message: 6,401; beyond 10^15, its order of magnitude."""
    return f"{n:,}" if n < 10**15 else f"about 10^{len(str(n)) - 1}"


def _si(n: int, unit: str) -> str:
    """1_500_000, "B" -> "1.5 MB"; beyond exa, the order of magnitude."""
    if n < 1000:
        return f"{n} {unit}"
    for k, prefix in enumerate("kMGTPE", 1):
        if n < 1000 ** (k + 1) or prefix == "E":
            if n >= 1000**7:
                return f"about 10^{len(str(n)) - 1} {unit}"
            return f"{n / 1000**k:.3g} {prefix}{unit}"
    raise AssertionError  # pragma: no cover


def human_bytes(n: int) -> str:
    return _si(int(n), "B")


def megapixels(n: int) -> str:
    """69_120 -> "69,120 pixels"; 5.9e9 -> "5.9 gigapixels"."""
    if n < 10**6:
        return f"{n:,} pixels"
    for k, prefix in enumerate(("mega", "giga", "tera", "peta", "exa"), 2):
        if n < 1000 ** (k + 1):
            return f"{n / 1000**k:.3g} {prefix}pixels"
    return f"about 10^{len(str(n)) - 1} pixels"


def _is_render_key(key: str) -> bool:
    return key == "render" or key.startswith(("render.", "render["))


def _physical_memory() -> int | None:
    import os

    try:
        return int(os.sysconf("SC_PAGE_SIZE")) * int(os.sysconf("SC_PHYS_PAGES"))
    except (AttributeError, ValueError, OSError):  # pragma: no cover - not POSIX
        return None


def _keys_given_twice(entries: list[tuple[str, str]], data: dict | None, where: str,
                      scene: Path | None = None, values: dict | None = None) -> None:  # fmt: skip
    """BatchError if two override keys set the same scene key: the same key in two
    places ([sweep] and [sweep.random]), two spellings of it (lights[01] and
    lights[1], objects.NAME and objects[i]) or a table and a key inside it
    (camera and camera.orbit)."""
    normed = []
    for key, place in entries:
        parts = _split(str(key), f"{where}: {place}")
        by_name = len(parts) > 1 and parts[0] == "objects" and isinstance(parts[1], str)
        if data is not None and by_name:
            objs = data.get("objects") if isinstance(data, dict) else None
            idx = next((i for i, o in enumerate(objs if isinstance(objs, list) else [])
                        if isinstance(o, dict) and o.get("name") == parts[1]), None)  # fmt: skip
            if idx is not None:
                parts[1] = idx
        normed.append((tuple(parts), str(key), place))
    for i, (a, ka, pa) in enumerate(normed):
        for b, kb, pb in normed[i + 1 :]:
            n = min(len(a), len(b))
            if a[:n] != b[:n]:
                continue
            if ka == kb:
                raise BatchError(f"{where}: {ka!r} is given twice, in {pa} and in {pb}: "
                                 "give each key in one place")  # fmt: skip
            longer = a if len(a) >= len(b) else b
            path = "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in longer).lstrip(".")
            of = f" of {scene.name}" if scene is not None else ""
            both = f"{ka!r} in {pa} and {kb!r} in {pb}"
            if pa == pb:
                both = f"{ka!r} and {kb!r} in {pa}"
            short = ka if len(a) < len(b) else kb
            table = (values or {}).get(short)
            hint = ""
            if isinstance(table, dict) and table:
                inner = next(iter(table))
                hint = (f" (unquoted, {short}.{inner} = ... is the TOML table {short!r}: "
                        f'quote it, "{short}.{inner}" = ...)')  # fmt: skip
            raise BatchError(
                f"{where}: {both} set the same key ({path}{of}): give one of them{hint}"
            )


#: scene-file keys: a job file that has them is likely a scene file
_SCENE_KEYS = {"render", "camera", "lights", "objects", "environment", "fog", "animation"}


class Plan:
    """A job file read and checked, its jobs counted and their output estimated,
    none of them built yet: :meth:`jobs` builds (and validates) them. Counting
    first is what lets a batch of a billion jobs be refused in milliseconds.

    ``count``: the number of jobs; ``pixels``: their pixels; ``bytes``: an upper
    bound of the files they write (PNGs counted uncompressed, ``.npy`` exactly);
    ``max_jobs`` / ``max_bytes``: the limits (the job file's ``max_jobs`` and
    ``max_output_gb``, else :data:`MAX_JOBS` and :data:`MAX_OUTPUT_GB`)."""

    def __init__(self, path: str | Path, aov=None, width: int | None = None,
                 height: int | None = None) -> None:  # fmt: skip
        path = Path(path)
        doc = _read_toml(path, "job file")
        self.path = path
        self.where = where = str(path)
        extra = set(doc) - TOP_KEYS
        if extra:
            hint = (" (this looks like a scene file: gloam batch takes a job file, "
                    "see docs/batch.md)") if extra & _SCENE_KEYS else ""  # fmt: skip
            raise BatchError(f"{where}: unknown key {sorted(extra)[0]!r} "
                             f"(expected {', '.join(sorted(TOP_KEYS))}){hint}")  # fmt: skip
        self.aov = _aov_list(aov if aov is not None else doc.get("aov"), where)
        self.size = (_size_arg(width, "--width"), _size_arg(height, "--height"))
        self.max_jobs = int(_limit(doc, "max_jobs", MAX_JOBS, int, where))
        self.max_bytes = int(_limit(doc, "max_output_gb", MAX_OUTPUT_GB, float, where) * 1e9)
        folder = path.resolve().parent
        self.explicit: list[tuple[str | None, Path, dict, str]] = []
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
            overrides = j.get("overrides", {})
            if not isinstance(overrides, dict):
                raise BatchError(f"{w}.overrides: expected a table of key = value")
            self.explicit.append((name, folder / j["scene"], overrides, f"jobs[{k}].overrides"))
        self.sweep = _sweep(doc["sweep"], folder, f"{where}: sweep") if "sweep" in doc else None
        if not self.explicit and self.sweep is None:
            raise BatchError(f"{where}: no jobs ([[jobs]] or [sweep] with scenes)")
        self.scenes: dict[Path, dict] = {}
        for scene in [s for _, s, _, _ in self.explicit] + self._sweep_scenes():
            if scene not in self.scenes:
                self.scenes[scene] = _read_toml(scene, "scene file")
        for _, scene, overrides, place in self.explicit:
            entries = [(k, place) for k in overrides]
            _keys_given_twice(entries, self.scenes[scene], where, scene, overrides)
        if self.sweep is not None:
            entries = [(k, "[sweep]") for k in self.sweep.lists]
            entries += [(k, "[sweep.random]") for k in self.sweep.ranges]
            _keys_given_twice(entries, None, f"{where}: sweep")
            if any(str(k).startswith("objects.") for k, _ in entries):
                for scene in self.sweep.scenes:
                    _keys_given_twice(entries, self.scenes[scene], f"{where}: sweep", scene)
        n_sweep = len(self.sweep.scenes) * self.sweep.per_scene if self.sweep else 0
        self.count: int = len(self.explicit) + n_sweep
        self.pixels, self.bytes = self._estimate()

    def _sweep_scenes(self) -> list[Path]:
        return list(self.sweep.scenes) if self.sweep is not None else []

    # --- the estimate -------------------------------------------------------------------

    def frame_size(self, data: dict, overrides: dict) -> tuple[int, int]:
        """The image size of a job (its render.* overrides and --width/--height)."""
        from ..scene import RenderSettings

        fields = RenderSettings.model_fields
        r = data.get("render") if isinstance(data, dict) else None
        tmp = {"render": copy_data(r) if isinstance(r, dict) else {}}
        for key, value in overrides.items():
            if _is_render_key(str(key)):
                try:
                    set_key(tmp, str(key), copy_data(value), self.where)
                except BatchError:
                    pass  # reported when the job is built
        r = tmp["render"] if isinstance(tmp["render"], dict) else {}
        out = []
        for axis, given in (("width", self.size[0]), ("height", self.size[1])):
            v = given if given is not None else r.get(axis)
            ok = isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)
            out.append(min(max(int(v), 1), 16384) if ok else int(fields[axis].default))
        return out[0], out[1]

    def _job_bytes(self, w: int, h: int, data: dict) -> int:
        """An upper bound of one job's files: the PNGs uncompressed, the .npy exact."""
        px = w * h
        total = 3 * px + 1024  # the image (RGB) and its manifest line
        lights = data.get("lights") if isinstance(data, dict) else None
        lit = sum(1 for x in (lights if isinstance(lights, list) else [])
                  if not (isinstance(x, dict) and x.get("type") == "ambient"))  # fmt: skip
        for name in self.aov:
            npy, png = AOV_BYTES[name]
            total += (lit if name == "visibility" else 1) * ((npy + png) * px + 128)
        return total

    def _estimate(self) -> tuple[int, int]:
        pixels = out = 0
        for _, scene, overrides, _ in self.explicit:
            data = self.scenes[scene]
            w, h = self.frame_size(data, overrides)
            pixels += w * h
            out += self._job_bytes(w, h, data)
        sw = self.sweep
        if sw is not None:
            lists = {k: v for k, v in sw.lists.items() if _is_render_key(str(k))}
            mid = {k: (lo + hi) / 2 for k, (lo, hi) in sw.ranges.items() if _is_render_key(str(k))}
            combos = [
                {**dict(zip(lists, c, strict=True)), **mid}
                for c in itertools.islice(itertools.product(*lists.values()), 10_000)
            ]
            for scene in sw.scenes:
                data = self.scenes[scene]
                sizes = [self.frame_size(data, c) for c in combos]
                n = sw.per_scene
                pixels += sum(w * h for w, h in sizes) * n // len(sizes)
                out += sum(self._job_bytes(w, h, data) for w, h in sizes) * n // len(sizes)
        return pixels, out

    def describe(self) -> str:
        """ "40 jobs of 2 scenes, 0.0691 megapixels, output up to 1.2 MB" """
        n = len({s for _, s, _, _ in self.explicit} | set(self._sweep_scenes()))
        return (f"{_big(self.count)} job{'s' * (self.count != 1)} of {n} scene{'s' * (n != 1)}, "
                f"{megapixels(self.pixels)}, output up to {human_bytes(self.bytes)}")  # fmt: skip

    def over_limits(self) -> str | None:
        """ "10,000 jobs and 50 GB of output" when the batch is over them, else None."""
        over = []
        if self.count > self.max_jobs:
            over.append(f"{self.max_jobs:,} jobs")
        if self.bytes > self.max_bytes:
            over.append(f"{human_bytes(self.max_bytes)} of output")
        return " and ".join(over) or None

    def check_limits(self, allow_large: bool = False) -> None:
        """BatchTooLarge over the limits (unless ``allow_large``); BatchError when
        holding the jobs would not fit in this machine's memory (even then)."""
        over = self.over_limits()
        if over and not allow_large:
            keys = ["max_jobs"] * (self.count > self.max_jobs)
            keys += ["max_output_gb"] * (self.bytes > self.max_bytes)
            raise BatchTooLarge(
                f"{self.where}: {self.describe()}: over the limit of {over}; to go beyond, "
                f"pass --yes (Python: allow_large=True) or set {' and '.join(keys)} in the "
                "job file (gloam batch --dry-run lists the jobs)"
            )
        mem = self.count * (
            6 * max(len(json.dumps(d, default=repr)) for d in self.scenes.values()) + 1500
        )  # fmt: skip  (a job's scene data and fields, measured)
        have = _physical_memory()
        if have and mem > have:
            raise BatchError(
                f"{self.where}: {_big(self.count)} jobs: holding them would take about "
                f"{human_bytes(mem)} of memory, more than this machine's {human_bytes(have)}: "
                "split the job file"
            )

    # --- the jobs -----------------------------------------------------------------------

    def specs(self) -> Iterator[tuple[str, Path, dict]]:
        """(name, scene file, overrides) of every job, in order, lazily."""
        counters: dict[str, int] = {}

        def auto(scene: Path) -> str:
            counters[scene.stem] = counters.get(scene.stem, -1) + 1
            return f"{scene.stem}-{counters[scene.stem]:03d}"

        for name, scene, overrides, _ in self.explicit:
            yield (name or auto(scene)), scene, overrides
        if self.sweep is not None:
            for scene, overrides in self.sweep.specs():
                yield auto(scene), scene, overrides

    def build(self, name: str, scene: Path, overrides: dict) -> Job:
        """One job, its scene data validated like a scene file (BatchError)."""
        w = f"{self.where}: job {name!r}"
        data = apply_overrides(self.scenes[scene], overrides, w)
        for axis, value in zip(("width", "height"), self.size, strict=True):
            if value is not None:
                set_key(data, f"render.{axis}", value, w)
        job = Job(name, scene, dict(overrides), data, scene.parent, self.aov)
        try:
            job.scene_object()  # validated like a scene file, before anything renders
        except SceneError as exc:
            msg = str(exc).removeprefix(f"{name}: ")
            raise BatchError(f"{w} ({scene.name}): {msg}") from None
        job.files = scene_files(data, scene.parent)
        return job

    def jobs(self, limit: int | None = None) -> list[Job]:
        """The first ``limit`` jobs (all by default), built and validated; with
        all of them, names must be unique, and jobs that would render the same
        image as an earlier one are warned about (GloamWarning)."""
        out: list[Job] = []
        try:
            for spec in itertools.islice(self.specs(), limit):
                out.append(self.build(*spec))
        except MemoryError:
            n = len(out)
            out.clear()
            raise BatchError(f"{self.where}: out of memory after {n:,} of {_big(self.count)} "
                             "jobs: split the job file") from None  # fmt: skip
        if limit is None:
            from collections import Counter

            dup = next((n for n, c in Counter(j.name for j in out).items() if c > 1), None)
            if dup is not None:
                raise BatchError(f"{self.where}: two jobs are named {dup!r}: names must be unique")
            first: dict[str, str] = {}
            same = [(j.name, first.setdefault(j.key, j.name)) for j in out]
            same = [(a, b) for a, b in same if a != b]
            if same:
                from ..errors import warn

                eg = ", ".join(f"{a} = {b}" for a, b in same[:3]) + ", ..." * (len(same) > 3)
                warn(f"{self.where}: {len(same):,} of {len(out):,} jobs render the same image "
                     f"as an earlier job ({eg}): {len(first):,} distinct")  # fmt: skip
        return out


def plan_jobs(path: str | Path, aov=None, *, width: int | None = None,
              height: int | None = None) -> Plan:  # fmt: skip
    """Read and check a job file and count its jobs without building them."""
    return Plan(path, aov, width, height)


def load_jobs(path: str | Path, aov=None, *, allow_large: bool = False, width: int | None = None,
              height: int | None = None) -> list[Job]:  # fmt: skip
    """Expand a job file into validated jobs (BatchError / SceneError on the
    first problem, naming the job and the key). A batch over the limits
    (:class:`Plan`) is refused before any job is built, unless ``allow_large``.
    ``width`` / ``height`` override every job's image size."""
    plan = Plan(path, aov, width, height)
    plan.check_limits(allow_large)
    return plan.jobs()


def _safe_name(name: str) -> bool:
    return bool(re.fullmatch(r"[A-Za-z0-9._-]{1,120}", name)) and name not in (".", "..")


def _not_a_table(value, key: str, where: str) -> None:
    if isinstance(value, dict):
        inner = next(iter(value), "KEY")
        raise BatchError(
            f"{where}.{key}: expected a list of values, got a table; quote a dotted key "
            f'("{key}.{inner}" = ...): unquoted, {key}.{inner} is a TOML table'
        )


def _sweep(sweep, folder: Path, where: str) -> _Sweep:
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
        _not_a_table(v, k, where)
        if not isinstance(v, list) or not v:
            raise BatchError(f"{where}.{k}: expected a non-empty list of values")
    rand = sweep.get("random")
    ranges: dict[str, tuple[float, float]] = {}
    count = None
    if rand is not None:
        if not isinstance(rand, dict):
            raise BatchError(f"{where}.random: expected a table")
        count = rand.get("count")
        if isinstance(count, bool) or not isinstance(count, int) or count < 1:
            raise BatchError(f"{where}.random.count: expected a positive integer")
        for k, v in rand.items():
            if k == "count":
                continue
            _not_a_table(v, k, f"{where}.random")
            ok = isinstance(v, list) and len(v) == 2 and all(
                isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x)
                for x in v
            )  # fmt: skip
            if not ok or v[0] > v[1]:
                raise BatchError(f"{where}.random.{k}: expected [lo, hi] numbers, lo <= hi")
            ranges[k] = (float(v[0]), float(v[1]))
    return _Sweep(scenes, lists, ranges, count, seed)
