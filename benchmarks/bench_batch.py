"""Batch throughput: the 40-job batch of tests/test_batch.py (2 scenes x 4 orbits
x 5 shadow filters, depth and id AOVs) with 1 and 2 local workers and 2 Ray
actors, against 40 separate `gloam render` processes. Prints jobs/s, the ratios
and Ray's per-job overhead over the local engine. Each engine renders into a
fresh folder (no job is skipped); start-up (processes, Ray runtime) counts.

    .venv/bin/python benchmarks/bench_batch.py [--size 320x240] [--no-ray]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import tomli_w

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from gloam.batch import load_jobs, run  # noqa: E402
from tests.test_batch import JOBS_40, SCENE_A, SCENE_B  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", default="320x240", help="every job's image size")
    ap.add_argument("--no-ray", action="store_true")
    args = ap.parse_args()
    w, h = (int(v) for v in args.size.split("x"))
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        for name, text in (("a.toml", SCENE_A), ("b.toml", SCENE_B)):
            text = text.replace("width = 48", f"width = {w}").replace(
                "height = 36", f"height = {h}"
            )
            text = text.replace("width = 40", f"width = {w}").replace(
                "height = 30", f"height = {h}"
            )
            (d / name).write_text(text)
        (d / "jobs.toml").write_text(JOBS_40)
        jobs = load_jobs(d / "jobs.toml")
        n = len(jobs)
        results: dict[str, float] = {}

        def timed(label: str, fn) -> None:
            t0 = time.perf_counter()
            fn()
            results[label] = time.perf_counter() - t0
            print(
                f"{label:28s} {results[label]:7.2f} s  {n / results[label]:6.2f} jobs/s", flush=True
            )

        timed("local, 1 worker", lambda: run(d / "jobs.toml", d / "l1", workers=1))
        timed("local, 2 workers", lambda: run(d / "jobs.toml", d / "l2", workers=2))
        if not args.no_ray:
            timed("ray, 2 actors", lambda: run(d / "jobs.toml", d / "r2", engine="ray", workers=2))
            import ray

            ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
            timed("ray, 2 actors, runtime up",
                  lambda: run(d / "jobs.toml", d / "r3", engine="ray", workers=2))  # fmt: skip
            ray.shutdown()

        def separate() -> None:
            (d / "sep").mkdir()
            for j in jobs:
                f = d / f".{j.name}.toml"
                f.write_text(tomli_w.dumps(j.data))
                subprocess.run([sys.executable, "-m", "gloam", "render", str(f), "-o",
                                str(d / "sep" / f"{j.name}.png"), "--aov", "depth,id", "-q"],
                               check=True)  # fmt: skip

        timed(f"{n} x gloam render", separate)
        base = results[f"{n} x gloam render"]
        print("\nspeed-up over separate gloam render processes:")
        for k, v in results.items():
            print(f"  {k:28s} {base / v:5.2f}x")
        for label in ("ray, 2 actors", "ray, 2 actors, runtime up"):
            if label in results:
                extra = (results[label] - results["local, 2 workers"]) / n * 1000
                print(f"Ray's overhead over the local engine ({label}): {extra:+.0f} ms a job")


if __name__ == "__main__":
    main()
