"""Progress for long CLI work: a tqdm bar on a terminal, plain lines otherwise,
nothing with ``quiet``. All of it goes to stderr (stdout stays for results)."""

from __future__ import annotations

import sys
import time


class Progress:
    def __init__(self, total: int, what: str, quiet: bool = False, unit: str = "frame") -> None:
        self.total, self.what, self.quiet, self.unit = total, what, quiet, unit
        self.done = 0
        self._bar = None
        self._t0 = time.perf_counter()
        self._last = 0.0
        if not quiet and sys.stderr.isatty():
            from tqdm import tqdm

            self._bar = tqdm(total=total, desc=what, unit=unit, file=sys.stderr, leave=True)

    def update(self, n: int = 1, note: str = "") -> None:
        self.done += n
        if self.quiet:
            return
        if self._bar is not None:
            self._bar.update(n)
            if note:
                self._bar.set_postfix_str(note)
            return
        now = time.perf_counter()
        if self.done == self.total or now - self._last >= 1.0:
            self._last = now
            rate = self.done / max(now - self._t0, 1e-9)
            eta = (self.total - self.done) / rate if rate > 0 else 0.0
            extra = f", {note}" if note else ""
            units = self.unit if self.unit == "%" else f"{self.unit}s"
            print(
                f"gloam: {self.what}: {self.done}/{self.total} {units}, "
                f"{rate:.2f}/s, ETA {eta:.0f} s{extra}",
                file=sys.stderr,
                flush=True,
            )

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
