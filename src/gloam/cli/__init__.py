"""The ``gloam`` command line: one module per command, each adding its parser
(``add_parsers``) and its handler. User mistakes print one line and exit with
code 2; likely mistakes that still render print one ``gloam: warning:`` line."""

from __future__ import annotations

import sys

from ..errors import GloamError, GLStateError, ShaderCompileError
from . import animate, batch, check, compare, envmap, info, lecture, normalmap, render, view
from .common import EXIT_USAGE, Parser, device_environment
from .render import demo_scene

COMMANDS = (render, view, animate, batch, check, compare, normalmap, envmap, lecture, info)


def build_parser() -> Parser:
    from .. import __version__

    p = Parser(
        prog="gloam",
        description="Real-time rendering of the classic lighting techniques, headless on OpenGL.",
    )
    p.add_argument("--version", action="version", version=f"gloam {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for command in COMMANDS:
        command.add_parsers(sub)
    return p


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """gloam's warnings on the command line: one line, no source location."""
    from ..errors import GloamWarning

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
    if _default_showwarning is None:
        _default_showwarning = warnings.showwarning
    warnings.showwarning = _show_warning
    try:
        with device_environment(args):
            rc = args.handler(args)
        sys.stdout.flush()  # inside the try: a closed pipe is reported here
        return rc
    except BrokenPipeError:
        return _quiet_broken_pipe()
    except GloamError as exc:
        print(f"gloam: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except (ShaderCompileError, GLStateError) as exc:
        print(f"gloam: internal error (please report): {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("gloam: interrupted", file=sys.stderr)
        return 130
    finally:
        warnings.showwarning = _default_showwarning


__all__ = ["build_parser", "demo_scene", "main"]
