"""``OUTDIR/manifest.jsonl``: one JSON line per finished job (appended and
flushed to disk as each job ends), the last line of a job's name winning.

A line: name, key (the hash of everything the outputs depend on), scene and
scene_hash, overrides, status ("ok" or "failed"), attempts, worker, ms, error,
outputs ({file name: sha256}), camera (K and world-to-camera matrices in OpenCV
and OpenGL conventions), objects ({id: object name} for the ``id`` AOV).

A rerun skips a job whose last line is "ok" with the same key and whose
output files still have the hashes written there: a driver killed with
SIGKILL loses only the jobs in flight (their files, written atomically, either
exist whole or not at all, and have no line yet)."""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

NAME = "manifest.jsonl"


def file_hash(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


class Manifest:
    def __init__(self, outdir: Path) -> None:
        self.path = Path(outdir) / NAME
        self.rows: dict[str, dict] = {}
        if self.path.is_file():
            for line in self.path.read_text(encoding="utf-8", errors="replace").splitlines():
                try:
                    row = json.loads(line)
                except ValueError:
                    continue  # a line cut by a kill: that job renders again
                if isinstance(row, dict) and isinstance(row.get("name"), str):
                    self.rows[row["name"]] = row

    def done(self, job) -> bool:
        """The job's outputs are complete and current."""
        row = self.rows.get(job.name)
        if not row or row.get("status") != "ok" or row.get("key") != job.key:
            return False
        folder = self.path.parent
        for name, digest in (row.get("outputs") or {}).items():
            p = folder / name
            if not p.is_file() or file_hash(p) != digest:
                return False
        return bool(row.get("outputs"))

    def append(self, row: dict) -> None:
        line = json.dumps(row, sort_keys=True, default=str) + "\n"
        with open(self.path, "a", encoding="utf-8") as f:
            f.write(line)
            f.flush()
            os.fsync(f.fileno())
        self.rows[row["name"]] = row
