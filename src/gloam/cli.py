"""The ``gloam`` command line. User mistakes print one line and exit with code 2."""

from __future__ import annotations

import argparse
import sys
import time
from importlib import resources

from .errors import GloamError, ShaderCompileError

EXIT_USAGE = 2


def _positive(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {value}")
    return value


def _name_list(what: str, choices):
    """An argparse type: a comma list of names, each one of ``choices()`` (a
    callable, so the modules that define them load only when they are needed)."""

    def parse(text: str) -> list[str]:
        allowed = choices()
        names = [n.strip() for n in text.split(",") if n.strip()]
        for n in names:
            if n not in allowed:
                raise argparse.ArgumentTypeError(
                    f"unknown {what} {n!r} (expected a comma list of: {', '.join(allowed)})"
                )
        if not names:
            raise argparse.ArgumentTypeError(
                f"expected a comma list of {what}s ({', '.join(allowed)}), got nothing"
            )
        return names

    return parse


def _aov_names() -> tuple[str, ...]:
    from .renderer import AOV_NAMES

    return AOV_NAMES


def _techniques() -> tuple[str, ...]:
    from .compare import TECHNIQUES

    return TECHNIQUES


class _Parser(argparse.ArgumentParser):
    """argparse, with a user's mistake reported in one line (and exit code 2)."""

    def error(self, message: str):
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    from . import __version__

    p = _Parser(
        prog="gloam",
        description="Real-time rendering of the classic lighting techniques, headless on OpenGL.",
    )
    p.add_argument("--version", action="version", version=f"gloam {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True

    r = sub.add_parser("render", help="render a scene file to an image")
    r.add_argument("scene", help="scene file (TOML, see docs/scene-format.md)")
    r.add_argument("-o", "--output", required=True, help="output image (.png, .jpg, ...)")
    _frame_options(r)
    r.add_argument(
        "--aov",
        type=_name_list("AOV", _aov_names),
        default=[],
        metavar="NAMES",
        help="also write buffers: comma list of depth, normal, albedo, position, visibility "
        "(OUT.NAME.npy float data and OUT.NAME.png preview)",
    )
    r.add_argument("-q", "--quiet", action="store_true", help="print nothing on success")

    d = sub.add_parser("demo", help="render the built-in demo scene")
    d.add_argument("-o", "--output", default="gloam-demo.png", help="output image")
    _frame_options(d)
    d.add_argument("-q", "--quiet", action="store_true", help="print nothing on success")

    from .viewer import keys_help

    v = sub.add_parser(
        "view",
        help="open an interactive window on a scene",
        epilog=keys_help(),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    v.add_argument("scene", help="scene file (TOML); reloaded when it changes")
    v.add_argument("--width", type=_positive, default=960)
    v.add_argument("--height", type=_positive, default=540)
    v.add_argument("--screenshots", default=".", help="folder for screenshots (P)")
    v.add_argument(
        "--keys",
        default="",
        help="scripted key presses, one per frame, e.g. 'p t p quit' (testing, demos)",
    )
    v.add_argument("--frames", type=_positive, help="quit after this many frames")
    v.add_argument(
        "-q", "--quiet", action="store_true", help="no messages on reload and screenshots"
    )

    a = sub.add_parser("animate", help="render a scene's animation to a video or PNG frames")
    a.add_argument("scene", help="scene file (TOML) with an optional [animation] table")
    a.add_argument(
        "-o",
        "--output",
        required=True,
        help="OUT.mp4, OUT.gif, or a folder DIR/ of PNG frames (resumable)",
    )
    a.add_argument("--frames", type=_positive, help="frame count (default: the scene's, or 48)")
    a.add_argument("--fps", type=float, help="frames per second (default: the scene's, or 24)")
    a.add_argument(
        "--orbit",
        type=float,
        metavar="DEGREES",
        help="circle the camera about its target by DEGREES over the animation",
    )
    _frame_options(a)
    a.add_argument("-q", "--quiet", action="store_true", help="no progress bar")

    c = sub.add_parser(
        "compare",
        help="render one light's shadow with each technique and measure it against ray tracing",
    )
    c.add_argument("scene", help="scene file (TOML)")
    c.add_argument("-o", "--output", required=True, help="contact sheet image (.png, ...)")
    c.add_argument(
        "--techniques",
        type=_name_list("technique", _techniques),
        default=None,
        metavar="LIST",
        help="comma list of planar, hard, pcf, pcss, raytraced (default: all)",
    )
    c.add_argument(
        "--light",
        type=int,
        default=None,
        help="index in the scene's lights (default: the first with a shadow)",
    )
    c.add_argument("--frames", type=_positive, default=10, help="timed frames per technique")
    c.add_argument(
        "--reference-samples",
        type=_positive,
        default=128,
        help="ray-traced reference: rays per pixel for a light with a size (default 128)",
    )
    c.add_argument("--width", type=_positive, help="image width (default: the scene's)")
    c.add_argument("--height", type=_positive, help="image height (default: the scene's)")
    c.add_argument("--json", action="store_true", help="print the table as JSON")
    c.add_argument("-q", "--quiet", action="store_true", help="no progress lines")

    nm = sub.add_parser("normalmap", help="normal-map tools")
    nm_sub = nm.add_subparsers(dest="tool", metavar="TOOL")
    nm_sub.required = True
    fh = nm_sub.add_parser(
        "from-height", help="derive a tangent-space normal map from a height map"
    )
    fh.add_argument("height", help="height image: 8- or 16-bit grey (or the luminance of RGB)")
    fh.add_argument("-o", "--output", required=True, help="normal map image (.png, ...)")
    fh.add_argument(
        "--strength", type=float, default=4.0, help="bump height in texels for h = 1 (default 4)"
    )
    fh.add_argument("--wrap", action="store_true", help="the height map tiles: wrap at the edges")
    fh.add_argument("--method", choices=("sobel", "central"), default="sobel")
    fh.add_argument(
        "--green",
        type=_green,
        default="+y",
        metavar="opengl|directx",
        help="the green channel's convention: opengl (green up, as glTF; the default) or "
        "directx (green down); also +y / -y, written --green=-y",
    )
    fh.add_argument("-q", "--quiet", action="store_true", help="print nothing on success")

    env = sub.add_parser("envmap", help="environment-map tools: convert, capture")
    env_sub = env.add_subparsers(dest="tool", metavar="TOOL")
    env_sub.required = True
    targets = ("cube", "cross", "hcross", "vcross", "equirect", "sphere")
    cv = env_sub.add_parser("convert", help="convert an environment map to another layout")
    cv.add_argument("input", help="an image (cross, equirect, sphere) or a folder of six faces")
    cv.add_argument(
        "-o",
        "--output",
        required=True,
        help="output image (.png, .jpg, .hdr); cube: OUT_px.png ... OUT_nz.png",
    )
    cv.add_argument("--to", choices=targets, required=True)
    cv.add_argument(
        "--from",
        dest="layout",
        default="auto",
        choices=("auto", "faces", "hcross", "vcross", "equirect", "sphere"),
        help="the input's layout (default: from the folder or the aspect ratio)",
    )
    cv.add_argument(
        "--size",
        type=_positive,
        help="cube-face size of the output (default: keeps the input's resolution)",
    )
    cv.add_argument("-q", "--quiet", action="store_true")
    cap = env_sub.add_parser("capture", help="capture a scene's environment at a point")
    cap.add_argument("scene", help="scene file (TOML)")
    cap.add_argument("--at", required=True, type=_point, help="X,Y,Z: where to capture")
    cap.add_argument("-o", "--output", required=True, help="output image (.png, .jpg, .hdr)")
    cap.add_argument("--to", choices=targets, default="cross")
    cap.add_argument("--size", type=_positive, default=256, help="cube-face size (default 256)")
    cap.add_argument("-q", "--quiet", action="store_true")

    i = sub.add_parser("info", help="print the OpenGL renderer, version and limits")
    i.add_argument(
        "-q", "--quiet", action="store_true", help="print nothing: exit 0 if OpenGL works, else 2"
    )
    return p


def _green(text: str) -> str:
    """``--green``: opengl | directx (or +y | -y) -> the material's +y / -y."""
    from .scene import NORMAL_GREEN_ALIASES

    value = NORMAL_GREEN_ALIASES.get(text.strip().lower())
    if value is None:
        raise argparse.ArgumentTypeError(
            f"expected opengl or directx (or +y / -y, as --green=-y), got {text!r}"
        )
    return value


def _point(text: str) -> tuple[float, float, float]:
    try:
        x, y, z = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected X,Y,Z (three numbers), got {text!r}") from None
    return (x, y, z)


def _frame_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--width", type=_positive, help="image width (default: the scene's)")
    p.add_argument("--height", type=_positive, help="image height (default: the scene's)")
    p.add_argument("--samples", type=_positive, help="MSAA samples, 1 = off (default: scene's)")
    p.add_argument(
        "--fog",
        choices=("none", "linear", "exp", "exp2", "height", "volumetric"),
        help="override the scene's fog mode (its other [fog] keys kept; none: no fog)",
    )


def apply_fog_override(scene, mode: str | None):
    """``--fog MODE``: the scene with its fog mode replaced (other fog keys kept)."""
    if mode is None:
        return scene
    from pydantic import ValidationError

    from .scene import Fog

    s = scene.model_copy(deep=True)
    if mode == "none":
        s.fog = None
        return s
    keys = s.fog.model_dump(exclude_unset=True) if s.fog is not None else {}
    if mode in ("height", "volumetric"):
        keys.pop("table", None)  # a table serves linear, exp and exp2 only
    try:
        s.fog = Fog(**{**keys, "mode": mode})
    except ValidationError as exc:
        err = exc.errors()[0]
        raise GloamError(f"{scene.source}: --fog {mode}: {err['msg']}") from None
    return s


def demo_scene():
    """The built-in demo scene shipped in the package."""
    from pathlib import Path

    from .scene_file import scene_from_dict, tomllib

    data = resources.files("gloam").joinpath("data")
    text = data.joinpath("demo.toml").read_text(encoding="utf-8")
    return scene_from_dict(tomllib.loads(text), source="<built-in demo>", base_dir=Path(str(data)))


def _render_to(scene, args, aovs, out) -> None:
    """Render and write; ``out`` was checked by check_outputs before any work."""
    from .outputs import write_outputs
    from .renderer import Renderer

    scene = apply_fog_override(scene, getattr(args, "fog", None))
    t0 = time.perf_counter()
    traced = [
        i
        for i, light in enumerate(scene.lights)
        if getattr(light, "shadow", None) is not None and light.shadow.technique == "raytraced"
    ]
    with Renderer() as r:
        if traced and not args.quiet:
            from .progress import Progress

            bar = Progress(100, "ray tracing shadows", unit="%")

            def report(done: int, total: int) -> None:
                pct = int(100 * done / max(total, 1))
                if pct > bar.done:
                    bar.update(pct - bar.done)

            r.progress = report
        image = r.render(scene, width=args.width, height=args.height, samples=args.samples)
        r.progress = None
        buffers = r.render_aovs(scene, aovs, width=args.width, height=args.height) if aovs else {}
    written = write_outputs(out, image, buffers)
    if not args.quiet:
        ms = (time.perf_counter() - t0) * 1000
        h, w = image.shape[:2]
        print(f"wrote {', '.join(str(p) for p in written)} ({w}x{h}, {ms:.0f} ms)")


def cmd_render(args) -> int:
    from .outputs import check_outputs
    from .scene_file import load_scene

    out = check_outputs(args.output, args.aov)
    scene = load_scene(args.scene)
    _render_to(scene, args, args.aov, out)
    return 0


def cmd_demo(args) -> int:
    from .outputs import check_outputs

    _render_to(demo_scene(), args, [], check_outputs(args.output))
    return 0


def cmd_view(args) -> int:
    from .viewer import run

    return run(
        args.scene,
        args.width,
        args.height,
        args.screenshots,
        args.keys.split() or None,
        args.frames,
        args.quiet,
    )


def cmd_animate(args) -> int:
    from .animation import animate, check_output
    from .progress import Progress
    from .renderer import Renderer
    from .scene_file import load_scene

    check_output(args.output)
    if args.fps is not None and not 0 < args.fps <= 240:
        raise GloamError(f"--fps: expected a value in (0, 240], got {args.fps}")
    scene = apply_fog_override(load_scene(args.scene), args.fog)
    n = args.frames or (scene.animation.frames if scene.animation else 48)
    with Renderer() as r, Progress(n, "animate", args.quiet) as bar:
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


def cmd_compare(args) -> int:
    import json

    from .compare import TECHNIQUES, compare, contact_sheet
    from .images import check_output_path, write_image
    from .renderer import Renderer
    from .scene_file import load_scene

    out = check_output_path(args.output)
    scene = load_scene(args.scene)

    from .progress import Progress

    techniques = args.techniques or TECHNIQUES
    bar = Progress(len(techniques) + 1, "compare", args.quiet, unit="step")

    def progress(msg: str) -> None:
        bar.update(1, msg)

    with Renderer() as r, bar:
        result = compare(
            r,
            scene,
            techniques,
            light_index=args.light,
            width=args.width,
            height=args.height,
            frames=args.frames,
            reference_samples=args.reference_samples,
            progress=progress,
        )
    write_image(out, contact_sheet(result))
    if args.json:
        print(json.dumps({**result.as_dict(), "sheet": str(out)}, indent=2))
    else:
        print(result.table())
        print(f"wrote {out}")
    return 0


def cmd_normalmap(args) -> int:
    from .images import check_output_path, write_image
    from .normalmap import encode_normals, height_to_normal, read_height

    out = check_output_path(args.output)
    height = read_height(args.height)
    normals = height_to_normal(height, args.strength, wrap=args.wrap, method=args.method)
    write_image(out, encode_normals(normals, args.green))
    if not args.quiet:
        h, w = height.shape
        green = "opengl" if args.green == "+y" else "directx"
        print(f"wrote {out} ({w}x{h}, strength {args.strength}, green {green})")
    return 0


def cmd_envmap(args) -> int:
    from .envmap.convert import check_output, convert, write_env
    from .envmap.io import load_env
    from .renderer import Renderer

    out = check_output(args.output, args.to)
    t0 = time.perf_counter()
    with Renderer() as r:
        if args.tool == "convert":
            env = load_env(args.input, args.layout)
        else:
            from .progress import Progress
            from .scene_file import load_scene

            with Progress(6, "capture", args.quiet, unit="face") as bar:
                env = r.env.capture(load_scene(args.scene), args.at, args.size, progress=bar)
        result = convert(r, env, args.to, args.size)
    paths = write_env(result, out, args.to)
    if not args.quiet:
        ms = (time.perf_counter() - t0) * 1000
        names = (
            ", ".join(str(p) for p in paths) if len(paths) < 3 else f"{paths[0]} ... {paths[-1]}"
        )
        print(f"wrote {names} ({args.to}, {ms:.0f} ms)")
    return 0


def cmd_info(args) -> int:
    from .context import create_context, gl_info

    ctx = create_context()
    try:
        info = gl_info(ctx)
    finally:
        ctx.release()
    if args.quiet:
        return 0
    width = max(len(k) for k in info)
    for key, value in info.items():
        print(f"{key.replace('_', ' '):<{width}}  {value}")
    return 0


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """gloam's warnings on the command line: one line, no source location."""
    from .errors import GloamWarning

    if not issubclass(category, GloamWarning):
        return _default_showwarning(message, category, filename, lineno, file, line)
    print(f"gloam: warning: {message}", file=file or sys.stderr)


_default_showwarning = None


def _quiet_broken_pipe() -> int:
    """stdout's reader went away (``gloam info | head -1``): stop quietly. Later
    writes, including the interpreter's final flush, go to /dev/null."""
    import os

    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass
    return 0


def main(argv: list[str] | None = None) -> int:
    import warnings

    global _default_showwarning
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except BrokenPipeError:  # --help into head
        return _quiet_broken_pipe()
    handler = {
        "render": cmd_render,
        "demo": cmd_demo,
        "compare": cmd_compare,
        "animate": cmd_animate,
        "view": cmd_view,
        "normalmap": cmd_normalmap,
        "envmap": cmd_envmap,
        "info": cmd_info,
    }[args.command]
    if _default_showwarning is None:
        _default_showwarning = warnings.showwarning
    warnings.showwarning = _show_warning
    try:
        rc = handler(args)
        sys.stdout.flush()  # inside the try: a closed pipe is reported here
        return rc
    except BrokenPipeError:
        return _quiet_broken_pipe()
    except GloamError as exc:
        print(f"gloam: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except ShaderCompileError as exc:
        print(f"gloam: internal error (please report): {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("gloam: interrupted", file=sys.stderr)
        return 130
    finally:
        warnings.showwarning = _default_showwarning


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
