"""``gloam render`` and ``gloam demo``: one frame (and its AOVs) to files."""

from __future__ import annotations

import sys
import time

from .common import (
    device_options,
    frame_options,
    name_list,
    positive,
    quiet,
    set_option,
    set_overrides,
)


def _aov_names() -> tuple[str, ...]:
    from ..renderer import AOV_NAMES

    return AOV_NAMES


def add_parsers(sub) -> None:
    r = sub.add_parser("render", help="render a scene file to an image")
    r.add_argument("scene", help="scene file (TOML, see docs/scene-format.md)")
    r.add_argument("-o", "--output", required=True, help="output image (.png, .jpg, ...)")
    frame_options(r)
    r.add_argument(
        "--aov",
        type=name_list("AOV", _aov_names),
        default=[],
        metavar="NAMES",
        help="also write buffers: comma list of depth, normal, albedo, position, visibility, id "
        "(OUT.NAME.npy float data and OUT.NAME.png preview)",
    )
    set_option(r)
    quiet(r)
    profile_option(r)
    device_options(r)
    r.set_defaults(handler=run_render)
    d = sub.add_parser("demo", help="render the built-in demo scene")
    d.add_argument("-o", "--output", default="gloam-demo.png", help="output image")
    frame_options(d)
    set_option(d)
    quiet(d)
    profile_option(d)
    device_options(d)
    d.set_defaults(handler=run_demo)


def profile_option(p) -> None:
    p.add_argument(
        "--profile",
        nargs="?",
        type=positive,
        const=5,
        default=None,
        metavar="FRAMES",
        help="render FRAMES more times (default 5) after a warm-up frame and print the "
        "median time of each pass (glFinish at each pass boundary) on stderr",
    )


def demo_scene(overrides: dict | None = None):
    """The built-in demo scene shipped in the package (``overrides``: as
    :func:`gloam.load_scene`'s)."""
    from importlib import resources
    from pathlib import Path

    from ..scene_file import scene_from_dict, tomllib

    data = resources.files("gloam").joinpath("data")
    text = data.joinpath("demo.toml").read_text(encoding="utf-8")
    return scene_from_dict(tomllib.loads(text), source="<built-in demo>",
                           base_dir=Path(str(data)), overrides=overrides)  # fmt: skip


def render_to(scene, args, aovs, out) -> None:
    """Render and write; ``out`` was checked by check_outputs before any work."""
    from ..outputs import write_outputs
    from ..renderer import Renderer
    from ..scene_edits import apply_fog_override

    scene = apply_fog_override(scene, getattr(args, "fog", None))
    t0 = time.perf_counter()
    traced = [
        i
        for i, light in enumerate(scene.lights)
        if getattr(light, "shadow", None) is not None and light.shadow.technique == "raytraced"
    ]
    with Renderer() as r:
        if args.samples is not None:
            r.check_samples(args.samples, "--samples")
        if traced and not args.quiet:
            from ..progress import Progress

            bar = Progress(100, "ray tracing shadows", unit="%")

            def report(done: int, total: int) -> None:
                pct = int(100 * done / max(total, 1))
                if pct > bar.done:
                    bar.update(pct - bar.done)

            r.progress = report
        frames = 1 + (getattr(args, "profile", None) or 0)
        if frames > 1:
            from ..profile import Profiler

            r.profiler = Profiler()
        for _ in range(frames):
            image = r.render(scene, width=args.width, height=args.height, samples=args.samples)
        if r.profiler is not None:
            print(r.profiler.table(), file=sys.stderr)
            r.profiler = None
        r.progress = None
        buffers = r.render_aovs(scene, aovs, width=args.width, height=args.height) if aovs else {}
    written = write_outputs(out, image, buffers)
    if not args.quiet:
        ms = (time.perf_counter() - t0) * 1000
        h, w = image.shape[:2]
        print(f"wrote {', '.join(str(p) for p in written)} ({w}x{h}, {ms:.0f} ms)")


def run_render(args) -> int:
    from ..outputs import check_outputs
    from ..scene_file import load_scene

    out = check_outputs(args.output, args.aov)
    scene = load_scene(args.scene, set_overrides(args))
    render_to(scene, args, args.aov, out)
    return 0


def run_demo(args) -> int:
    from ..outputs import check_outputs

    render_to(demo_scene(set_overrides(args)), args, [], check_outputs(args.output))
    return 0
