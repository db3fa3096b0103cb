"""``gloam info``: the OpenGL renderer, version and limits gloam finds."""

from __future__ import annotations

from .common import quiet


def add_parsers(sub) -> None:
    i = sub.add_parser("info", help="print the OpenGL renderer, version and limits")
    quiet(i, "print nothing: exit 0 if OpenGL works, else 2")
    i.set_defaults(handler=run)


def run(args) -> int:
    from ..context import create_context, gl_info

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
