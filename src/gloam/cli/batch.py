"""``gloam batch JOBS.toml -o OUTDIR``: many jobs over local worker processes or
a Ray cluster (gloam.batch)."""

from __future__ import annotations

from .common import device_options, name_list, positive, quiet
from .render import _aov_names


def add_parsers(sub) -> None:
    b = sub.add_parser(
        "batch",
        help="render a job file's jobs and sweeps (local worker pool or Ray)",
        description="Render every job of JOBS.toml into OUTDIR (NAME.png, NAME.AOV.npy, "
        "manifest.jsonl); a rerun renders only jobs whose outputs are missing or stale.",
    )
    b.add_argument("jobs", help="job file (TOML: [[jobs]] and/or [sweep], see docs/batch.md)")
    b.add_argument("-o", "--output", required=True, metavar="OUTDIR", help="output folder")
    b.add_argument("--workers", type=positive, help="worker processes or actors (default: CPUs)")
    b.add_argument("--engine", choices=("local", "ray"), default="local")
    b.add_argument("--address", help="Ray: the cluster to join (default: start a local runtime)")
    b.add_argument(
        "--retries",
        type=int,
        default=2,
        help="retries of a failing job, each on another worker (default 2)",
    )
    b.add_argument(
        "--aov",
        type=name_list("AOV", _aov_names),
        default=None,
        metavar="NAMES",
        help="comma list of AOVs for every job (default: the job file's aov)",
    )
    quiet(b)
    device_options(b)  # GLOAM_DEVICE / GLOAM_REQUIRE_GPU: the workers inherit them
    b.set_defaults(handler=run_batch)


def run_batch(args) -> int:
    from ..batch import BatchError, run

    if args.retries < 0:
        raise BatchError(f"--retries: expected an integer >= 0, got {args.retries}")
    if args.address and args.engine != "ray":
        raise BatchError("--address is for --engine ray")
    rows = run(args.jobs, args.output, engine=args.engine, workers=args.workers,
               address=args.address, retries=args.retries, aov=args.aov,
               quiet=args.quiet)  # fmt: skip
    return 1 if any(r.get("status") == "failed" for r in rows) else 0
