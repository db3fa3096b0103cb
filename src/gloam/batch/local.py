"""The local engine: N worker processes (spawned, not forked: a GL context must
not cross a fork), each holding one Renderer for its life. Jobs and results
travel over pipes; a worker that dies is noticed by its process sentinel."""

from __future__ import annotations

import multiprocessing as mp
from multiprocessing.connection import wait


def _worker_main(conn, label: str) -> None:  # pragma: no cover - runs in the child
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the driver handles Ctrl-C
    from ..errors import GloamError
    from .work import Worker

    try:
        worker = Worker(label)
    except GloamError as exc:
        conn.send({"fatal": str(exc)})
        return
    conn.send({"ready": label})
    try:
        while True:
            job = conn.recv()
            if job is None:
                break
            conn.send(worker.render(job))
    except (EOFError, KeyboardInterrupt, BrokenPipeError):
        pass
    finally:
        worker.close()


class LocalEngine:
    name = "local"

    def __init__(self, workers: int) -> None:
        self.ctx = mp.get_context("spawn")
        self.n = workers
        self.procs: dict[int, tuple] = {}  # worker id -> (process, conn)
        self.jobs: dict[int, object] = {}  # worker id -> job in flight
        self._next = 0

    def start(self) -> list[int]:
        ids = [self._spawn() for _ in range(self.n)]
        for wid in ids:
            self._ready(wid)
        return ids

    def _spawn(self) -> int:
        wid = self._next
        self._next += 1
        parent, child = self.ctx.Pipe()
        p = self.ctx.Process(target=_worker_main, args=(child, f"local-{wid}"), daemon=True)
        p.start()
        child.close()
        self.procs[wid] = (p, parent)
        return wid

    def _ready(self, wid: int) -> None:
        from ..errors import GloamError

        p, conn = self.procs[wid]
        try:
            msg = conn.recv()
        except EOFError:
            raise GloamError(f"batch worker local-{wid} died while starting") from None
        if "fatal" in msg:
            raise GloamError(f"batch worker local-{wid}: {msg['fatal']}")

    def label(self, wid: int) -> str:
        return f"local-{wid}"

    def submit(self, wid: int, job) -> None:
        self.jobs[wid] = job
        self.procs[wid][1].send(job)

    def poll(self, timeout: float) -> list[tuple]:
        """[("result", wid, job, result) | ("died", wid, job)]"""
        busy = {wid: self.procs[wid] for wid in self.jobs}
        if not busy:
            return []
        by_conn = {pc[1]: wid for wid, pc in busy.items()}
        by_sentinel = {pc[0].sentinel: wid for wid, pc in busy.items()}
        ready = wait([*by_conn, *by_sentinel], timeout)
        out, seen = [], set()
        for r in ready:
            if r in by_conn:
                wid = by_conn[r]
                try:
                    result = r.recv()
                except (EOFError, OSError):
                    continue  # died: its sentinel reports it
                seen.add(wid)
                out.append(("result", wid, self.jobs.pop(wid), result))
        for r in ready:
            wid = by_sentinel.get(r)
            if wid is not None and wid not in seen and wid in self.jobs:
                out.append(("died", wid, self.jobs.pop(wid)))
        return out

    def replace(self, wid: int) -> int:
        """A new worker for a dead one (its id)."""
        p, conn = self.procs.pop(wid)
        conn.close()
        p.join(timeout=1)
        new = self._spawn()
        self._ready(new)
        return new

    def stop(self, force: bool = False) -> None:
        for p, conn in self.procs.values():
            try:
                if force:
                    p.terminate()
                else:
                    conn.send(None)
            except (OSError, BrokenPipeError):
                pass
        for p, conn in self.procs.values():
            p.join(timeout=5)
            if p.is_alive():
                p.kill()
            conn.close()
        self.procs.clear()
