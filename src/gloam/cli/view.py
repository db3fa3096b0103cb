"""``gloam view``: the interactive window (gloam.viewer)."""

from __future__ import annotations

import argparse

from .common import device_options, positive, quiet


def add_parsers(sub) -> None:
    from ..viewer import keys_help

    v = sub.add_parser(
        "view",
        help="open an interactive window on a scene",
        epilog=keys_help(),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    v.add_argument("scene", help="scene file (TOML); reloaded when it changes")
    v.add_argument("--width", type=positive, default=960)
    v.add_argument("--height", type=positive, default=540)
    v.add_argument("--screenshots", default=".", help="folder for screenshots (P), created")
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
    quiet(v, "no messages on reload and screenshots")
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
