"""The Ray engine (``pip install "gloam[ray]"``): one actor per worker, each
holding a Renderer. ``address=None`` starts a local Ray runtime; an address
joins a cluster. Actors ask for a GPU when the cluster has GPUs, else a CPU.

No shared filesystem is assumed: every file a job's scene names travels with
it, grouped in bundles (the file's folder, or the folder it is: a cube map),
content-addressed and sent once to each actor, which unpacks them in its own
cache folder; the job's paths are rewritten to point there. Results (arrays)
come back to the driver, which writes every file. See docs/batch.md."""

from __future__ import annotations

import copy
from pathlib import Path

from ..errors import GloamError
from .jobs import content_hash, set_key


def _bundle_of(path: Path) -> tuple[Path, str | None]:
    """(folder to ship, name inside it or None when the path is the folder)."""
    return (path, None) if path.is_dir() else (path.parent, path.name)


def _read_bundle(folder: Path) -> dict[str, bytes]:
    return {f.name: f.read_bytes() for f in sorted(folder.iterdir()) if f.is_file()}


def _actor_class(ray):
    @ray.remote(max_restarts=0)
    class RenderActor:  # pragma: no cover - runs in the actor process
        def __init__(self, label: str) -> None:
            import tempfile

            from .work import Worker

            self.cache = Path(tempfile.mkdtemp(prefix="gloam-ray-"))
            self.have: set[str] = set()
            self.worker = Worker(label)

        def has(self) -> list[str]:
            return sorted(self.have)

        def put(self, digest: str, files: dict) -> None:
            folder = self.cache / digest
            folder.mkdir(exist_ok=True)
            for name, data in files.items():
                (folder / name).write_bytes(data)
            self.have.add(digest)

        def render(self, job):
            job.base_dir = self.cache
            return self.worker.render(job)

    return RenderActor


class RayEngine:
    name = "ray"

    def __init__(self, workers: int, address: str | None = None) -> None:
        try:
            import ray
        except ImportError:
            raise GloamError(
                "--engine ray needs Ray: pip install 'gloam[ray]' (or: pip install ray)"
            ) from None
        self.ray = ray
        self.n = workers
        self.address = address
        self.actors: dict[int, object] = {}
        self.refs: dict[object, tuple[int, object]] = {}  # ObjectRef -> (wid, job)
        self.jobs: dict[int, object] = {}
        self.shipped: dict[int, set[str]] = {}
        self._bundles: dict[str, object] = {}  # digest -> ObjectRef of its files
        self._next = 0
        self._started_here = False

    def start(self) -> list[int]:
        ray = self.ray
        if not ray.is_initialized():
            try:
                if self.address:
                    ray.init(address=self.address, log_to_driver=False)
                else:
                    ray.init(num_cpus=max(self.n, 1), include_dashboard=False,
                             log_to_driver=False)  # fmt: skip
            except Exception as exc:  # noqa: BLE001 - Ray raises many types
                where = self.address or "a local Ray runtime"
                raise GloamError(f"cannot start or join {where}: {exc}") from None
            self._started_here = True
        self.gpus = float(ray.cluster_resources().get("GPU", 0.0)) >= 1.0
        self.cls = _actor_class(ray)
        ids = [self._spawn() for _ in range(self.n)]
        for wid in ids:  # wait until each actor made its Renderer
            self._call(wid, "has")
        return ids

    def _spawn(self) -> int:
        wid = self._next
        self._next += 1
        opts = {"num_gpus": 1, "num_cpus": 1} if self.gpus else {"num_cpus": 1}
        self.actors[wid] = self.cls.options(**opts).remote(f"ray-{wid}")
        self.shipped[wid] = set()
        return wid

    def _call(self, wid: int, method: str, *args):
        try:
            return self.ray.get(getattr(self.actors[wid], method).remote(*args))
        except self.ray.exceptions.RayActorError as exc:
            raise GloamError(f"Ray actor ray-{wid} failed: {str(exc).splitlines()[0]}") from None

    def label(self, wid: int) -> str:
        return f"ray-{wid}"

    def _ship(self, wid: int, job):
        """The job with its files in bundles the actor has (sent if not)."""
        sent = copy.copy(job)
        sent.data = copy.deepcopy(job.data)
        for key, path in job.files.items():
            folder, name = _bundle_of(Path(path))
            if not folder.exists():
                continue  # validation reported it; the actor will too
            digest = content_hash(folder)
            if digest not in self.shipped[wid]:
                ref = self._bundles.get(digest)
                if ref is None:
                    ref = self._bundles[digest] = self.ray.put(_read_bundle(folder))
                self.ray.get(self.actors[wid].put.remote(digest, ref))
                self.shipped[wid].add(digest)
            value = digest if name is None else f"{digest}/{name}"
            if key.startswith("environment.map."):  # a face of a cube map given file by file
                sent.data["environment"]["map"][key.split(".", 2)[2]] = value
            else:
                set_key(sent.data, key, value, job.name)
        return sent

    def submit(self, wid: int, job) -> None:
        self.jobs[wid] = job
        ref = self.actors[wid].render.remote(self._ship(wid, job))
        self.refs[ref] = (wid, job)

    def poll(self, timeout: float) -> list[tuple]:
        if not self.refs:
            return []
        done, _ = self.ray.wait(list(self.refs), num_returns=1, timeout=timeout)
        out = []
        for ref in done:
            wid, job = self.refs.pop(ref)
            self.jobs.pop(wid, None)
            try:
                out.append(("result", wid, job, self.ray.get(ref)))
            except self.ray.exceptions.RayActorError:
                out.append(("died", wid, job))
            except self.ray.exceptions.RayError as exc:
                out.append(("result", wid, job, {"error": str(exc).splitlines()[0],
                                                 "worker": self.label(wid)}))  # fmt: skip
        return out

    def replace(self, wid: int) -> int:
        actor = self.actors.pop(wid)
        self.shipped.pop(wid, None)
        try:
            self.ray.kill(actor)
        except Exception:  # noqa: BLE001 - it is dead already
            pass
        return self._spawn()

    def stop(self, force: bool = False) -> None:
        for actor in self.actors.values():
            try:
                self.ray.kill(actor)
            except Exception:  # noqa: BLE001
                pass
        self.actors.clear()
        if self._started_here:
            self.ray.shutdown()
