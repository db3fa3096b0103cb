"""Animation: the scene at a time, and ``gloam animate``'s frame loop and writers.

``[animation]`` (gloam.scene.Animation) moves the camera (an orbit about its
target around +Y, or keyframes of position and target), lights (position,
target, intensity) and objects (position, rotation, scale) by name. Between
keyframes values are interpolated linearly or with smoothstep ("smooth"); before
the first key and after the last they hold. Frame k is at time k / fps.

One Renderer renders every frame, so programs, meshes and textures are built
once and shadow buffers are re-rendered only for frames where a light or a
caster moved (a camera-only orbit renders each light's buffer once).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .errors import GloamError, OutputError
from .scene import Keyframe, Scene

VIDEO_SUFFIXES = (".mp4", ".gif")


def _interp(keys: list[Keyframe], t: float, attr: str, smooth: bool):
    pts = [(k.time, getattr(k, attr)) for k in keys if getattr(k, attr) is not None]
    if not pts:
        return None
    if t <= pts[0][0]:
        return pts[0][1]
    if t >= pts[-1][0]:
        return pts[-1][1]
    for (t0, a), (t1, b) in zip(pts, pts[1:], strict=False):
        if t0 <= t <= t1:
            u = (t - t0) / (t1 - t0)
            if smooth:
                u = u * u * (3 - 2 * u)
            av = np.asarray(a, dtype=np.float64)
            bv = np.asarray(b, dtype=np.float64)
            v = av + (bv - av) * u
            return float(v) if v.ndim == 0 else tuple(map(float, v))
    return pts[-1][1]


def scene_at(scene: Scene, t: float, orbit: float | None = None) -> Scene:
    """A copy of ``scene`` as its animation has it at time ``t`` (seconds).
    ``orbit`` (degrees over the whole animation) overrides the scene's."""
    anim = scene.animation
    s = scene.model_copy(deep=True)
    if anim is None and orbit is None:
        return s
    frames = anim.frames if anim else 48
    fps = anim.fps if anim else 24.0
    smooth = anim.interpolation == "smooth" if anim else True
    duration = frames / fps
    degrees = orbit if orbit is not None else (anim.orbit if anim else None)
    if degrees is not None:
        a = math.radians(degrees * t / duration)
        p = np.asarray(s.camera.position, float) - np.asarray(s.camera.target, float)
        c, sn = math.cos(a), math.sin(a)
        rotated = np.array([c * p[0] + sn * p[2], p[1], -sn * p[0] + c * p[2]])
        s.camera.position = tuple(map(float, rotated + np.asarray(s.camera.target, float)))
    elif anim is not None and anim.camera:
        for attr in ("position", "target"):
            v = _interp(anim.camera, t, attr, smooth)
            if v is not None:
                setattr(s.camera, attr, v)
    if anim is None:
        return s
    for name, keys in anim.lights.items():
        light = next(x for x in s.lights if x.name == name)
        for attr in ("position", "target", "intensity"):
            v = _interp(keys, t, attr, smooth)
            if v is not None and attr in type(light).model_fields:
                setattr(light, attr, v)
    for name, keys in anim.objects.items():
        obj = s.object(name)
        for attr in ("position", "rotation", "scale"):
            v = _interp(keys, t, attr, smooth)
            if v is not None:
                setattr(obj, attr, v)
    return s


def check_output(out: str) -> tuple[Path, str]:
    """(path, kind): kind "video" (.mp4, .gif) or "folder" (a directory, or a path
    ending in /). Fails early, before any rendering."""
    p = Path(out)
    if out.endswith(("/", "\\")) or p.is_dir():
        if p.exists() and not p.is_dir():
            raise OutputError(f"{p}: exists and is not a folder")
        if not p.parent.is_dir():
            raise OutputError(f"{p}: output folder {p.parent} does not exist")
        return p, "folder"
    if p.suffix.lower() not in VIDEO_SUFFIXES:
        raise OutputError(
            f"{p}: unsupported animation output {p.suffix or '(none)'!r} "
            f"(expected .mp4, .gif or a folder ending in /)"
        )
    from .images import check_output_path

    return check_output_path(p, dict.fromkeys(VIDEO_SUFFIXES, "video")), "video"


MANIFEST = ".gloam-animate.json"


def _same_job(folder: Path, scene: Scene, *settings) -> bool:
    """Whether the folder's frames were made from this scene with these settings
    (a manifest the folder keeps); if not, the manifest is replaced and every
    frame is rendered again."""
    import hashlib
    import json

    from .images import _atomic_write

    key = hashlib.sha1(
        json.dumps(
            [scene.model_dump(mode="json"), [str(x) for x in settings]], sort_keys=True
        ).encode()
    ).hexdigest()
    manifest = folder / MANIFEST
    try:
        same = json.loads(manifest.read_text())["scene"] == key
    except (OSError, ValueError, KeyError, TypeError):
        same = False
    if not same:
        text = json.dumps({"scene": key}) + "\n"
        _atomic_write(manifest, lambda tmp: Path(tmp).write_text(text))
    return same


def _size_of(png: Path) -> tuple[int, int] | None:
    from PIL import Image

    try:
        with Image.open(png) as im:
            return im.size
    except OSError:
        return None  # unreadable (a torn file from another tool): render it again


def _frame_size(scene: Scene, width, height) -> tuple[int, int]:
    return scene.render.frame_size(width or None, height or None)


def frame_path(folder: Path, k: int) -> Path:
    return folder / f"frame_{k:05d}.png"


def animate(
    renderer,
    scene: Scene,
    out: str,
    frames: int | None = None,
    fps: float | None = None,
    orbit: float | None = None,
    width: int | None = None,
    height: int | None = None,
    samples: int | None = None,
    progress=None,
) -> dict[str, object]:
    """Render the animation to ``out`` (.mp4, .gif or a folder of PNGs; a folder
    keeps the frames already there at this size, so an interrupted run resumes). Returns
    {"frames", "rendered", "seconds", "path"}."""
    import time

    from .images import write_image

    path, kind = check_output(out)
    anim = scene.animation
    n = int(frames or (anim.frames if anim else 48))
    rate = float(fps or (anim.fps if anim else 24.0))
    if anim is not None and (frames or fps):
        anim = scene.animation = anim.model_copy(update={"frames": n, "fps": rate})
    elif anim is None:
        from .scene import Animation

        scene = scene.model_copy(update={"animation": Animation(frames=n, fps=rate)})
    resume = True
    if kind == "folder":
        try:
            path.mkdir(exist_ok=True)
        except OSError as exc:
            raise OutputError(f"{path}: cannot create the folder ({exc.strerror})") from None
        resume = _same_job(path, scene, n, rate, orbit, width, height, samples)
    elif path.suffix.lower() == ".mp4":
        w, h = _frame_size(scene, width, height)
        if w % 2 or h % 2:  # before any frame is rendered
            raise GloamError(f"{path}: MP4 needs an even width and height, got {w}x{h}")
    rendered = 0
    t0 = time.perf_counter()
    with _VideoSink(path, rate) if kind == "video" else _NoSink() as sink:
        for k in range(n):
            if kind == "folder" and resume and frame_path(path, k).exists():
                if _size_of(frame_path(path, k)) == _frame_size(scene, width, height):
                    if progress:
                        progress.update(1, "kept")
                    continue  # rendered by an earlier run: resume after it
            s = scene_at(scene, k / rate, orbit)
            img = renderer.render(s, width=width, height=height, samples=samples)
            rendered += 1
            if kind == "folder":
                write_image(frame_path(path, k), img)
            else:
                sink.add(np.asarray(img))
            if progress:
                progress.update(1)
    return {"frames": n, "rendered": rendered, "seconds": time.perf_counter() - t0, "path": path}


class _NoSink:
    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        pass


class _VideoSink:
    """Frames streamed to a video file as they are rendered (memory flat in the
    number of frames), written under a temporary name and renamed when complete.

    MP4: H.264 through imageio-ffmpeg, frame by frame. GIF: each frame goes to a
    temporary PNG; at the end one global 256-colour palette is chosen from a
    sample of every frame's pixels and each frame is mapped to it with
    Floyd-Steinberg dithering (per-frame palettes without dithering band smooth
    shading)."""

    def __init__(self, path: Path, fps: float) -> None:
        import tempfile

        self.path, self.fps = path, fps
        self.gif = path.suffix.lower() == ".gif"
        import os

        from .images import _tmp_prefix, remove_stale_temporaries

        remove_stale_temporaries(path)  # of a run killed before it could clean up
        remove_stale_temporaries(path.with_name(path.name + "-frames"))
        fd, self.tmp = tempfile.mkstemp(
            prefix=f"{_tmp_prefix(path)}{os.getpid()}.", suffix=".tmp", dir=path.parent
        )
        os.close(fd)
        self.writer = None
        self.frames: list[Path] = []
        frames_prefix = f"{_tmp_prefix(path.with_name(path.name + '-frames'))}{os.getpid()}."
        self.folder = (
            tempfile.mkdtemp(prefix=frames_prefix, suffix=".tmp", dir=path.parent)
            if self.gif
            else None
        )

    def __enter__(self) -> _VideoSink:
        return self

    def add(self, img: np.ndarray) -> None:
        if self.gif:
            from PIL import Image

            f = Path(self.folder) / f"{len(self.frames):06d}.png"
            Image.fromarray(img).save(f, compress_level=1)
            self.frames.append(f)
            return
        if self.writer is None:
            import imageio_ffmpeg

            h, w = img.shape[:2]
            self.writer = imageio_ffmpeg.write_frames(
                self.tmp,
                (w, h),
                fps=self.fps,
                codec="libx264",
                quality=8,
                pix_fmt_in="rgb24",
                pix_fmt_out="yuv420p",
                macro_block_size=1,
                output_params=["-f", "mp4"],
            )
            self.writer.send(None)
        self.writer.send(np.ascontiguousarray(img).tobytes())

    def __exit__(self, exc_type, exc, tb) -> None:
        import os
        import shutil

        from .images import _umask

        try:
            if exc_type is None:
                if self.gif:
                    self._write_gif()
                elif self.writer is not None:
                    self.writer.close()
                    self.writer = None
                os.chmod(self.tmp, 0o666 & ~_umask())
                os.replace(self.tmp, self.path)
        finally:
            if self.writer is not None:
                try:
                    self.writer.close()
                except Exception:  # noqa: BLE001 - ffmpeg already gone: the file is dropped
                    pass
            if os.path.exists(self.tmp):
                os.unlink(self.tmp)
            if self.folder:
                shutil.rmtree(self.folder, ignore_errors=True)

    def _write_gif(self) -> None:
        from PIL import Image

        if not self.frames:
            return
        # the palette: median cut over the colours of up to ~1 M pixels sampled
        # from every frame
        samples = []
        with Image.open(self.frames[0]) as first:
            w, h = first.size
        step = max(1, int(np.sqrt(w * h * len(self.frames) / 1_000_000)) + 1)
        for f in self.frames:
            with Image.open(f) as im:
                samples.append(np.asarray(im.convert("RGB"))[::step, ::step].reshape(-1, 3))
        # each colour once (at 6 bits a channel), so that large flat areas (the sky,
        # the ground) do not take the palette from small gradients (a shaded ball),
        # plus as many pixels again as they come, so that frequent colours (greys
        # across a floor) get close entries and the dither does not tint them
        pixels = np.concatenate(samples)
        unique = np.unique(pixels >> 2, axis=0) << 2 | 2
        stride = max(1, len(pixels) // max(len(unique), 1))
        pool = np.concatenate([unique, pixels[::stride]])
        side = int(np.ceil(np.sqrt(len(pool))))
        canvas = np.zeros((side * side, 3), np.uint8)
        canvas[: len(pool)] = pool
        canvas[len(pool) :] = pool[0]
        palette = Image.fromarray(canvas.reshape(side, side, 3)).quantize(
            256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE
        )

        def mapped():
            for f in self.frames:
                with Image.open(f) as im:
                    yield im.convert("RGB").quantize(
                        palette=palette, dither=Image.Dither.FLOYDSTEINBERG
                    )

        frames = mapped()
        head = next(frames)
        head.save(
            self.tmp,
            "GIF",
            save_all=True,
            append_images=frames,
            duration=round(1000 / self.fps),
            loop=0,
            optimize=False,
        )
