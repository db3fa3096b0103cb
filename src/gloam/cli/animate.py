"""``gloam animate``: a scene's animation to MP4, GIF or a folder of PNGs."""

from __future__ import annotations

from ..errors import GloamError
from .common import device_options, frame_options, positive, quiet, set_option, set_overrides


def add_parsers(sub) -> None:
    a = sub.add_parser("animate", help="render a scene's animation to a video or PNG frames")
    a.add_argument("scene", help="scene file (TOML) with an optional [animation] table")
    a.add_argument(
        "-o",
        "--output",
        required=True,
        help="OUT.mp4, OUT.gif, or a folder DIR/ of PNG frames (resumable)",
    )
    a.add_argument("--frames", type=positive, help="frame count (default: the scene's, or 48)")
    a.add_argument("--fps", type=float, help="frames per second (default: the scene's, or 24)")
    a.add_argument(
        "--orbit",
        type=float,
        metavar="DEGREES",
        help="circle the camera about its target by DEGREES over the animation",
    )
    frame_options(a)
    set_option(a)
    quiet(a, "no progress bar")
    device_options(a)
    a.set_defaults(handler=run)


def run(args) -> int:
    from ..animation import animate, check_output
    from ..progress import Progress
    from ..renderer import Renderer
    from ..scene_edits import apply_fog_override
    from ..scene_file import load_scene

    check_output(args.output)
    if args.fps is not None and not 0 < args.fps <= 240:
        raise GloamError(f"--fps: expected a value in (0, 240], got {args.fps}")
    scene = apply_fog_override(load_scene(args.scene, set_overrides(args)), args.fog)
    n = args.frames or (scene.animation.frames if scene.animation else 48)
    with Renderer() as r, Progress(n, "animate", args.quiet) as bar:
        if args.samples is not None:
            r.check_samples(args.samples, "--samples")
        result = animate(
            r,
            scene,
            args.output,
            args.frames,
            args.fps,
            args.orbit,
            args.width,
            args.height,
            args.samples,
            bar,
        )
        passes = r.stats["shadow_passes"]
    if not args.quiet:
        fps = result["rendered"] / max(result["seconds"], 1e-9)
        print(
            f"wrote {result['path']} ({result['frames']} frames, {result['rendered']} rendered, "
            f"{fps:.1f} frames/s, {passes} shadow-buffer renders)"
        )
    return 0
