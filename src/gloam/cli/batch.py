"""``gloam batch JOBS.toml -o OUTDIR``: many jobs over local worker processes or
a Ray cluster (gloam.batch); ``--dry-run`` counts and lists them instead."""

from __future__ import annotations

from .common import device_options, name_list, positive, quiet
from .render import _aov_names


def add_parsers(sub) -> None:
    b = sub.add_parser(
        "batch",
        help="render a job file's jobs and sweeps (local worker pool or Ray)",
        description="Render every job of JOBS.toml into OUTDIR (NAME.png, NAME.AOV.npy, "
        "manifest.jsonl); a rerun renders only jobs whose outputs are missing or stale. "
        "A batch of more than 10,000 jobs or 50 GB of estimated output is refused unless "
        "--yes (or the job file's max_jobs / max_output_gb).",
    )
    b.add_argument("jobs", help="job file (TOML: [[jobs]] and/or [sweep], see docs/batch.md)")
    b.add_argument(
        "-o", "--output", metavar="OUTDIR", help="output folder (required unless --dry-run)"
    )
    b.add_argument(
        "--dry-run",
        action="store_true",
        help="print the job count, distinct jobs, estimated pixels and output size and the "
        "first jobs (and with -o, how many are current); render and write nothing",
    )
    b.add_argument(
        "--yes",
        action="store_true",
        help="go beyond the limits (10,000 jobs, 50 GB of estimated output)",
    )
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
    b.add_argument("--width", type=positive, help="image width of every job (default: its own)")
    b.add_argument("--height", type=positive, help="image height of every job (default: its own)")
    quiet(b)
    device_options(b)  # GLOAM_DEVICE / GLOAM_REQUIRE_GPU: the workers inherit them
    b.set_defaults(handler=run_batch)


def run_batch(args) -> int:
    from ..batch import BatchError, dry_run, format_dry_run, run

    if args.retries < 0:
        raise BatchError(f"--retries: expected an integer >= 0, got {args.retries}")
    if args.address and args.engine != "ray":
        raise BatchError("--address is for --engine ray")
    if args.dry_run:
        info = dry_run(args.jobs, args.output, aov=args.aov, allow_large=args.yes,
                       width=args.width, height=args.height)  # fmt: skip
        print(format_dry_run(info))
        return 0
    if not args.output:
        raise BatchError("-o/--output OUTDIR is required (or --dry-run to render nothing)")
    rows = run(args.jobs, args.output, engine=args.engine, workers=args.workers,
               address=args.address, retries=args.retries, aov=args.aov,
               quiet=args.quiet, allow_large=args.yes, width=args.width,
               height=args.height)  # fmt: skip
    return 1 if any(r.get("status") == "failed" for r in rows) else 0
