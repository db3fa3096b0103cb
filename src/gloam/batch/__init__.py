"""Batch rendering: many jobs (a job file's explicit jobs and sweeps) over a
local pool of worker processes or a Ray cluster, with a manifest that makes a
rerun resume, retries on another worker, and the outputs synthetic-data users
need (images, AOVs including per-object ``id``, camera intrinsics and poses).

>>> rows = gloam.batch.run("jobs.toml", "out/", workers=2)
>>> print(gloam.batch.format_dry_run(gloam.batch.dry_run("jobs.toml")))

``gloam batch JOBS.toml -o OUTDIR`` is the command-line form; docs/batch.md
describes the job file, the manifest, the limits and how the Ray engine maps to
a cluster. A job file is counted before any job is built: a batch over the
limits (:data:`MAX_JOBS` jobs, :data:`MAX_OUTPUT_GB` of estimated output) is
refused unless the job file raises them or ``allow_large=True`` (``--yes``).
"""

from __future__ import annotations

import os
import sys
import time
from collections import Counter, deque
from pathlib import Path

from ..errors import GloamError
from .jobs import (
    MAX_JOBS,
    MAX_OUTPUT_GB,
    BatchError,
    BatchTooLarge,
    Job,
    Plan,
    load_jobs,
    plan_jobs,
)
from .manifest import Manifest

__all__ = [
    "MAX_JOBS",
    "MAX_OUTPUT_GB",
    "BatchError",
    "BatchTooLarge",
    "Job",
    "Plan",
    "dry_run",
    "format_dry_run",
    "load_jobs",
    "plan_jobs",
    "run",
]

ENGINES = ("local", "ray")


def _check_outdir(out: Path) -> None:
    """The checks of the output folder that write nothing."""
    if out.exists() and not out.is_dir():
        raise BatchError(f"{out}: the output folder is a file")
    if not out.exists() and not out.parent.is_dir():
        raise BatchError(f"{out}: cannot create the output folder: {out.parent} does not exist")


def _outdir(out) -> Path:
    from ..images import check_writable

    out = Path(out)
    _check_outdir(out)
    if not out.exists():
        try:
            out.mkdir()
        except OSError as exc:
            raise BatchError(f"{out}: cannot create the output folder ({exc.strerror})") from None
    try:
        check_writable(out / "manifest.jsonl")
    except GloamError:
        raise BatchError(f"{out}: the output folder is not writable") from None
    return out


def _order(jobs: list[Job]) -> list[Job]:
    """Jobs grouped by scene (stable within a scene), so a worker's caches hit."""
    first: dict[Path, int] = {}
    for k, j in enumerate(jobs):
        first.setdefault(j.scene, k)
    return sorted(jobs, key=lambda j: first[j.scene])


def run(
    jobs,
    out,
    *,
    engine: str = "local",
    workers: int | None = None,
    address: str | None = None,
    retries: int = 2,
    aov=None,
    quiet: bool = True,
    allow_large: bool = False,
    width: int | None = None,
    height: int | None = None,
) -> list[dict]:
    """Render ``jobs`` (a job file's path, or a list of :class:`Job`) into the
    folder ``out``; returns the manifest rows of this run's jobs (rendered,
    skipped as current, or failed), in job order. Raises BatchError for a bad
    job file or output folder before anything renders (BatchTooLarge for a job
    file over the limits, unless ``allow_large``); a job that fails after its
    retries is a row with ``status = "failed"``, not an exception. ``width`` /
    ``height`` override every job's image size (a job file only)."""
    from ..outputs import write_outputs
    from ..progress import Progress

    if engine not in ENGINES:
        raise BatchError(f"engine: expected one of {', '.join(ENGINES)}, got {engine!r}")
    if isinstance(retries, bool) or not isinstance(retries, int) or retries < 0:
        raise BatchError(f"retries: expected an integer >= 0, got {retries!r}")
    if not isinstance(jobs, list):
        jobs = load_jobs(jobs, aov=aov, allow_large=allow_large, width=width, height=height)
    elif width is not None or height is not None:
        raise BatchError("width/height: for a job file; set render.width in the jobs' data")
    outdir = _outdir(out)
    manifest = Manifest(outdir)
    todo = [j for j in _order(jobs) if not manifest.done(j)]
    rendering = {id(j) for j in todo}
    skipped = [j for j in jobs if id(j) not in rendering]
    n = workers if workers else (os.cpu_count() or 1)
    n = max(1, min(int(n), len(todo))) if todo else 0
    stats: Counter = Counter(skipped=len(skipped))
    t0 = time.perf_counter()
    rows: dict[str, dict] = {j.name: dict(manifest.rows[j.name], status="skipped")
                             for j in skipped}  # fmt: skip
    bar = Progress(len(todo), "batch", quiet=quiet or not todo, unit="job")
    eng = None
    try:
        if todo:
            if engine == "ray":
                from .rayengine import RayEngine

                eng = RayEngine(n, address)
            else:
                from .local import LocalEngine

                eng = LocalEngine(n)
            idle = deque(eng.start())
        pending = deque(todo)
        last_scene: dict[int, Path] = {}
        avoid: dict[str, set[str]] = {}
        while pending or (eng is not None and eng.jobs):
            while idle and pending:
                wid = idle.popleft()
                label = eng.label(wid)
                pick = next((j for j in pending if j.scene == last_scene.get(wid)
                             and label not in avoid.get(j.name, ())), None)  # fmt: skip
                if pick is None:
                    pick = next((j for j in pending if label not in avoid.get(j.name, ())),
                                pending[0])  # fmt: skip
                pending.remove(pick)
                last_scene[wid] = pick.scene
                eng.submit(wid, pick)
            for event in eng.poll(0.5):
                kind, wid, job = event[:3]
                label = eng.label(wid)
                result = event[3] if kind == "result" else {"error": "the worker died"}
                if kind == "died":
                    stats["crashes"] += 1
                    wid = eng.replace(wid)
                job.attempts += 1
                if "error" in result:
                    if job.attempts <= retries:
                        avoid.setdefault(job.name, set()).add(label)
                        pending.appendleft(job)  # on another worker, first
                    else:
                        row = _row(job, "failed", result, label)
                        manifest.append(row)
                        rows[job.name] = row
                        stats["failed"] += 1
                        bar.update(1, f"{stats['failed']} failed")
                else:
                    written = write_outputs(outdir / f"{job.name}.png", result["image"],
                                            result["aovs"])  # fmt: skip
                    row = _row(job, "ok", result, label, written)
                    manifest.append(row)
                    rows[job.name] = row
                    stats["ok"] += 1
                    bar.update(1, f"{stats['failed']} failed" if stats["failed"] else "")
                idle.append(wid)
    except KeyboardInterrupt:
        if eng is not None:
            eng.stop(force=True)
            eng = None
        bar.close()
        raise
    finally:
        if eng is not None:
            eng.stop()
        bar.close()
    seconds = time.perf_counter() - t0
    if not quiet:
        _summary(stats, seconds, rows, outdir)
    return [rows[j.name] for j in jobs if j.name in rows]


def _row(job: Job, status: str, result: dict, label: str, written=()) -> dict:
    row = {
        "name": job.name,
        "key": job.key,
        "scene": str(job.scene),
        "scene_hash": job.scene_hash,
        "overrides": job.overrides,
        "status": status,
        "attempts": job.attempts,
        "worker": result.get("worker", label),
    }
    if status == "ok":
        from .manifest import file_hash

        row.update(
            ms=round(result["ms"], 2),
            outputs={p.name: file_hash(p) for p in written},
            camera=result["camera"],
            objects=result["objects"],
        )
    else:
        row["error"] = result.get("error", "failed")
    return row


def _summary(stats: Counter, seconds: float, rows: dict[str, dict], outdir: Path) -> None:
    done = stats["ok"]
    if not done and not stats["failed"]:
        n = stats["skipped"]
        print(f"gloam batch: all {n} job{'s' * (n != 1)} current in {outdir}, nothing rendered",
              file=sys.stderr)  # fmt: skip
        return
    rate = f" ({done / seconds:.2f} jobs/s)" if done and seconds > 0 else ""
    by_worker = Counter(r.get("worker") for r in rows.values() if r.get("status") == "ok")
    lines = [
        f"gloam batch: {done} rendered, {stats['skipped']} already current, "
        f"{stats['failed']} failed, in {seconds:.1f} s{rate}"
        + (f"; {stats['crashes']} worker crash(es) retried" if stats["crashes"] else ""),
    ]
    for w, c in sorted(by_worker.items()):
        lines.append(f"  {w}: {c} job(s)")
    for r in rows.values():
        if r.get("status") == "failed":
            lines.append(f"  failed {r['name']}: {r.get('error')}")
    print("\n".join(lines), file=sys.stderr)


def dry_run(
    jobs,
    out=None,
    *,
    aov=None,
    allow_large: bool = False,
    width: int | None = None,
    height: int | None = None,
    show: int = 5,
) -> dict:
    """What ``run`` would do, rendering nothing and writing nothing (``out`` is
    not created): ``{"file", "count", "scenes", "pixels", "bytes", "describe",
    "over_limits", "distinct", "first", "current", "outdir"}``. Every job is
    built and validated (BatchError on the first mistake) unless the batch is
    over the limits without ``allow_large``: then only the first ``show`` are,
    and ``distinct`` is None. ``current``: the jobs already current in ``out``
    (None without ``out``)."""
    plan = plan_jobs(jobs, aov, width=width, height=height)
    over = plan.over_limits()
    every = not over or allow_large
    if every:
        plan.check_limits(allow_large=True)  # only the memory check can refuse now
    built = plan.jobs() if every else plan.jobs(show)
    info: dict = {
        "file": str(plan.path),
        "count": plan.count,
        "scenes": len(plan.scenes),
        "pixels": plan.pixels,
        "bytes": plan.bytes,
        "describe": plan.describe(),
        "over_limits": over,
        "distinct": len({j.key for j in built}) if every else None,
        "first": [
            {
                "name": j.name,
                "scene": str(j.scene),
                "overrides": j.overrides,
                "size": "{}x{}".format(*plan.frame_size(j.data, {})),
            }
            for j in built[:show]
        ],
        "current": None,
        "outdir": None,
    }
    if out is not None:
        outdir = Path(out)
        _check_outdir(outdir)
        info["outdir"] = str(outdir)
        if every:
            manifest = Manifest(outdir)  # reads the manifest if there is one; writes nothing
            info["current"] = sum(1 for j in built if manifest.done(j))
    return info


def _value_text(v) -> str:
    import json

    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, list):
        return "[" + ", ".join(_value_text(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {_value_text(x)}" for k, x in v.items()) + "}"
    return json.dumps(v, default=str)


def _overrides_text(overrides: dict) -> str:
    parts = [f"{k} = {_value_text(v)}" for k, v in overrides.items()]
    return ", ".join(parts) if parts else "(no overrides)"


def format_dry_run(info: dict) -> str:
    """The dry run as the lines ``gloam batch --dry-run`` prints."""
    from ..validation import clip

    distinct = info["distinct"]
    head = f"{info['file']}: {info['describe']}"
    if distinct is not None:
        head += f"; {distinct:,} distinct"
    lines = [head]
    for j in info["first"]:
        text = clip(_overrides_text(j["overrides"]), 160)
        lines.append(f"  {j['name']}  {Path(j['scene']).name}  {j['size']}  {text}")
    more = info["count"] - len(info["first"])
    if more > 0:
        lines.append(f"  ... and {more:,} more")
    if info["over_limits"]:
        lines.append(
            f"over the limit of {info['over_limits']}: gloam batch refuses it without --yes "
            "(or a higher limit in the job file); only the jobs shown were validated"
        )
    if info["outdir"] is not None:
        if info["current"] is None:
            lines.append(f"{info['outdir']}: not read (the batch is over the limits)")
        else:
            todo = info["count"] - info["current"]
            lines.append(f"{info['outdir']}: {info['current']:,} current, {todo:,} to render")
    lines.append("dry run: nothing rendered, nothing written")
    return "\n".join(lines)
