"""Per-pass frame timing (``--profile``): the time of each pass of a frame.

Each pass boundary calls ``glFinish`` and reads the CPU clock, so a pass's time
is the wall time until the GL has finished its commands. On llvmpipe (the GL
runs on the CPU) that is the pass's cost; on a GPU it includes the CPU work
that issues the pass, so it is an upper bound. Passes of views nested in a
frame (environment captures) are summed under ``capture: NAME``.
"""

from __future__ import annotations

import statistics
import time
from collections import defaultdict


class Profiler:
    """Collects per-pass milliseconds of every frame rendered while it is set
    as ``Renderer.profiler``."""

    def __init__(self) -> None:
        self.frames: list[dict[str, float]] = []
        self._last = 0.0

    def begin(self, ctx) -> None:
        ctx.finish()
        self._last = time.perf_counter()
        self.frames.append(defaultdict(float))

    def mark(self, ctx, name: str, depth: int = 0) -> None:
        if not self.frames:
            return
        ctx.finish()
        now = time.perf_counter()
        key = name if depth == 0 else f"capture: {name}"
        self.frames[-1][key] += (now - self._last) * 1000.0
        self._last = now

    def add(self, name: str, ms: float) -> None:
        """Time measured outside the passes (scene sync, encoding, writing)."""
        if self.frames:
            self.frames[-1][name] += ms

    def medians(self, skip_first: bool = True) -> dict[str, float]:
        """Median ms of each pass over the frames (the first left out when there
        are several: it compiles programs and fills caches)."""
        frames = self.frames[1:] if skip_first and len(self.frames) > 1 else self.frames
        names: list[str] = []
        for f in frames:
            names += [n for n in f if n not in names]
        return {n: statistics.median(f.get(n, 0.0) for f in frames) for n in names}

    def table(self, skip_first: bool = True) -> str:
        """A plain-text table: pass, median ms, share of the frame."""
        med = self.medians(skip_first)
        total = sum(med.values()) or 1e-9
        n = len(self.frames) - (1 if skip_first and len(self.frames) > 1 else 0)
        width = max([len(k) for k in med] + [10])
        lines = [f"{'pass':<{width}}  {'ms':>9}  {'share':>6}   (median of {n} frame(s))"]
        for k, v in med.items():
            lines.append(f"{k:<{width}}  {v:9.2f}  {100 * v / total:5.1f}%")
        lines.append(f"{'total':<{width}}  {total:9.2f}  100.0%")
        return "\n".join(lines)
