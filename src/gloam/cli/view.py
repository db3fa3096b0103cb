"""``gloam view``: the interactive window (gloam.viewer)."""

from __future__ import annotations

import argparse

from .common import device_options, positive, quiet


def add_parsers(sub) -> None:
    from ..viewer import keys_help

    v = sub.add_parser(
        "view",
        help="open an interactive window on a scene",
        description=(
            "Open an interactive window on a scene. Its frames come from gloam render's\n"
            "renderer; at exit one line says how many frames ran, at what rate, and how\n"
            "many screenshots (P) were written where. The window's OpenGL context is EGL,\n"
            "like the renderer's, where glfw can open one, else the platform's own (GLX\n"
            "on X11: a few ms a frame slower on a software renderer);\n"
            "GLOAM_VIEWER_CONTEXT=egl or native picks one."
        ),
        epilog=keys_help(),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    v.add_argument("scene", help="scene file (TOML); reloaded when it changes")
    v.add_argument("--width", type=positive, default=960)
    v.add_argument("--height", type=positive, default=540)
    v.add_argument(
        "--screenshots",
        default=".",
        help="folder for screenshots (P: what the view shows; see the keys), created",
    )
    v.add_argument(
        "--keys",
        default="",
        help="scripted key presses, one per frame, e.g. 'p t p quit' (testing, demos)",
    )
    v.add_argument("--frames", type=positive, help="quit after this many frames")
    v.add_argument(
        "--samples",
        type=positive,
        help="MSAA samples of the window's frames (default: 1 on a software renderer, "
        "else the scene's; M switches; screenshots keep the scene's)",
    )
    quiet(v, "no messages on reload and screenshots, no summary at exit")
    device_options(v)
    v.set_defaults(handler=run)


def run(args) -> int:
    from ..viewer import run as view

    return view(
        args.scene,
        args.width,
        args.height,
        args.screenshots,
        args.keys.split() or None,
        args.frames,
        args.quiet,
        args.samples,
    )
