"""``gloam check FILE...``: validate a scene file or a job file the way ``gloam
render`` and ``gloam batch`` would before rendering (parse, schema, every file the
scene names read: meshes, textures, normal and height maps, environment maps),
without opening OpenGL. One ``ok:`` line a file, or the usual one-line error."""

from __future__ import annotations

import json
from pathlib import Path

from .common import quiet


def add_parsers(sub) -> None:
    c = sub.add_parser(
        "check",
        help="validate a scene file or a job file without rendering",
        description="Validate each FILE as gloam render (a scene file) or gloam batch (a job "
        "file: [[jobs]] or [sweep]) would before rendering: TOML, keys and values, and every "
        "mesh, texture, normal or height map and environment map it names read. Renders "
        "nothing and opens no OpenGL context. Prints one 'ok: ...' line a file.",
    )
    c.add_argument("files", nargs="+", metavar="FILE", help="scene or job files (TOML)")
    c.add_argument(
        "--as",
        dest="kind",
        choices=("auto", "scene", "jobs"),
        default="auto",
        help="what the files are (default auto: a job file has [[jobs]] or [sweep])",
    )
    c.add_argument(
        "--yes",
        action="store_true",
        help="check a job file over gloam batch's limits all the same (as gloam batch --yes)",
    )
    quiet(c, "print nothing on success (the exit code tells)")
    c.set_defaults(handler=run_check)


def run_check(args) -> int:
    for name in args.files:
        path = Path(name)
        kind = args.kind if args.kind != "auto" else detect(path)
        line = check_jobs(path, args.yes) if kind == "jobs" else check_scene(path)
        if not args.quiet:
            print(line, flush=True)
    return 0


def detect(path: Path) -> str:
    """ "jobs" for a job file (top-level jobs or sweep), else "scene"."""
    from ..batch.jobs import is_job_file
    from ..scene_file import read_toml

    return "jobs" if is_job_file(read_toml(path, "scene or job file")) else "scene"


def _plural(n: int, what: str) -> str:
    return f"{n:,} {what}{'s' * (n != 1)}"


def check_scene(path: Path) -> str:
    """Load a scene file fully, as gloam render would (SceneError / GloamError)."""
    from ..scene_file import load_scene

    scene = load_scene(path)
    files = read_scene_files(scene, {})
    r = scene.render
    return (
        f"ok: {path}: scene file, {r.width}x{r.height}, {_plural(len(scene.lights), 'light')}, "
        f"{_plural(len(scene.objects), 'object')}, {_plural(files, 'file')} read"
    )


def read_scene_files(scene, cache: dict) -> int:
    """Read every file ``scene`` names the way the renderer does, on the CPU: mesh
    files (trimesh), textures and normal maps (decoded), height maps, the
    environment map (and a mapped mesh must have UVs). ``cache`` holds what was
    read already (shared across the jobs of a job file). Returns the number of
    files read now. Raises the renderer's own GloamError / SceneError."""
    from ..errors import SceneError
    from ..images import read_image_rgba8
    from ..meshes import object_parts
    from ..scene import PRIMITIVES
    from ..techniques.envmap.io import load_env
    from ..techniques.normalmap.reference import read_height

    before = len(cache)
    for i, obj in enumerate(scene.objects):
        parts = None
        if isinstance(obj.mesh, str) and obj.mesh not in PRIMITIVES:
            key = ("mesh", str(scene.resolve(obj.mesh)), obj.smooth)
            if key not in cache:
                cache[key] = object_parts(scene, i, obj)
            parts = cache[key]
        mat = obj.material
        mapped = []
        for attr in ("texture", "normal_map", "height_map"):
            f = getattr(mat, attr)
            if f is None:
                continue
            mapped.append(attr)
            p = scene.resolve(f)
            key = ("height" if attr == "height_map" else "image", str(p))
            if key not in cache:
                where = f"{scene.source}: objects[{i}].material.{attr}"
                if attr == "height_map":
                    read_height(p, where)
                else:
                    read_image_rgba8(p, where)
                cache[key] = True
        if mapped and parts is not None and any(part.uvs is None for part in parts):
            raise SceneError(
                f"{scene.source}: objects[{i}].material.{mapped[0]}: mesh {obj.mesh!r} has no UVs"
            )
    env = scene.environment
    if env is not None:
        key = ("env", json.dumps([env.map, env.layout, str(scene.base_dir)], sort_keys=True))
        if key not in cache:
            load_env(env.map, env.layout, scene.base_dir, f"{scene.source}: environment.map")
            cache[key] = True
    return len(cache) - before


def check_jobs(path: Path, allow_large: bool = False) -> str:
    """Validate a job file as gloam batch would before rendering (every job's
    overrides and scene data), then read the files each distinct set of jobs
    names. Raises BatchError (BatchTooLarge over the limits)."""
    from ..batch import BatchError, plan_jobs
    from ..errors import GloamError

    plan = plan_jobs(path)
    plan.check_limits(allow_large)
    jobs = plan.jobs()
    cache: dict = {}
    seen: set = set()
    for job in jobs:
        env = job.data.get("environment") if isinstance(job.data, dict) else None
        group = (job.scene, tuple(sorted(job.files.items())), json.dumps(env, default=str))
        if group in seen:
            continue
        seen.add(group)
        try:
            read_scene_files(job.scene_object(), cache)
        except GloamError as exc:
            msg = str(exc).removeprefix(f"{job.name}: ")
            raise BatchError(f"{path}: job {job.name!r} ({job.scene.name}): {msg}") from None
    distinct = len({j.key for j in jobs})
    return (
        f"ok: {path}: job file, {plan.describe()}; {distinct:,} distinct, "
        f"{_plural(len(cache), 'file')} read"
    )
