"""What a batch worker does with one job (the same in a local worker process and
in a Ray actor): render the image and the AOVs with a Renderer kept for the
worker's life, and return plain arrays (the driver writes every file)."""

from __future__ import annotations

import os
import time

import numpy as np

#: fault injection for the tests: "crash:NAME" makes a worker die (os._exit)
#: the first time it starts job NAME; "sleep:SECONDS" slows every job
FAULT_ENV = "GLOAM_BATCH_FAULT"


class Worker:
    """One Renderer for the worker's life: jobs of the same scene hit its caches
    (meshes, textures, shadow buffers)."""

    def __init__(self, label: str) -> None:
        from ..renderer import Renderer

        self.label = label
        self.renderer = Renderer()
        self.seen: set[str] = set()

    def render(self, job) -> dict:
        """{"image", "aovs", "ms", "worker", "camera", "objects"} or {"error"}."""
        from ..camera import intrinsics
        from ..errors import GloamError, GLStateError

        fault = os.environ.get(FAULT_ENV, "")
        if fault.startswith("crash:") and fault[6:] == job.name and job.attempts == 0:
            os._exit(9)  # a worker dying mid-job (the test of retries)
        if fault.startswith("sleep:"):
            time.sleep(float(fault[6:]))
        t0 = time.perf_counter()
        try:
            scene = job.scene_object()
            r = self.renderer
            image = np.asarray(r.render(scene))
            aovs = r.render_aovs(scene, list(job.aov)) if job.aov else {}
            err = r.ctx.error
            if err != "GL_NO_ERROR":
                return {"error": f"GL error {err} after the frame", "worker": self.label}
        except (GloamError, GLStateError) as exc:
            return {"error": str(exc), "worker": self.label}
        h, w = image.shape[:2]
        return {
            "image": image,
            "aovs": aovs,
            "ms": (time.perf_counter() - t0) * 1000.0,
            "worker": self.label,
            "camera": intrinsics(scene.camera, w, h),
            "objects": {str(i + 1): o.name or f"objects[{i}]" for i, o in enumerate(scene.objects)},
        }

    def close(self) -> None:
        self.renderer.close()
