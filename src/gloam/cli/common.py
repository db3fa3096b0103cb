"""Shared pieces of the command line: the parser that reports a user's mistake
in one line, argument types, and the options every rendering command takes."""

from __future__ import annotations

import argparse

EXIT_USAGE = 2


class Parser(argparse.ArgumentParser):
    """argparse, with a user's mistake reported in one line (and exit code 2)."""

    def error(self, message: str):
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def positive(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {value}")
    return value


def name_list(what: str, choices):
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


def point(text: str) -> tuple[float, float, float]:
    try:
        x, y, z = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected X,Y,Z (three numbers), got {text!r}") from None
    return (x, y, z)


def quiet(p: argparse.ArgumentParser, help: str = "print nothing on success") -> None:
    p.add_argument("-q", "--quiet", action="store_true", help=help)


def device_index(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected an EGL device index (see gloam info --devices), got {text!r}"
        ) from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a device index >= 0, got {value}")
    return value


def device_options(p: argparse.ArgumentParser) -> None:
    """``--device`` and ``--require-gpu``: every command that renders takes them."""
    p.add_argument(
        "--device",
        type=device_index,
        metavar="N",
        help="render on EGL device N (gloam info --devices lists them; default: GLOAM_DEVICE, "
        "else the GPU CUDA_VISIBLE_DEVICES allows, else the first GPU, else software)",
    )
    p.add_argument(
        "--require-gpu",
        action="store_true",
        help="fail rather than render on a software renderer (as GLOAM_REQUIRE_GPU=1)",
    )


class device_environment:
    """While a command runs: its ``--device``/``--require-gpu`` as the
    ``GLOAM_DEVICE``/``GLOAM_REQUIRE_GPU`` every Renderer it makes reads."""

    def __init__(self, args) -> None:
        self.values = {}
        if getattr(args, "device", None) is not None:
            self.values["GLOAM_DEVICE"] = str(args.device)
        if getattr(args, "require_gpu", False):
            self.values["GLOAM_REQUIRE_GPU"] = "1"

    def __enter__(self):
        import os

        self.saved = {k: os.environ.get(k) for k in self.values}
        os.environ.update(self.values)
        return self

    def __exit__(self, *exc) -> None:
        import os

        for k, v in self.saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def frame_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--width", type=positive, help="image width (default: the scene's)")
    p.add_argument("--height", type=positive, help="image height (default: the scene's)")
    p.add_argument("--samples", type=positive, help="MSAA samples, 1 = off (default: scene's)")
    p.add_argument(
        "--fog",
        choices=("none", "linear", "exp", "exp2", "height", "volumetric"),
        help="override the scene's fog mode (its other [fog] keys kept; none: no fog)",
    )


def key_value(text: str) -> tuple[str, object]:
    """``KEY=VALUE``: VALUE read as a TOML value (``0.5``, ``[1, 2, 3]``,
    ``true``, ``"x"``), else taken as a string (``msm``)."""
    from ..scene_file import tomllib

    key, sep, value = text.partition("=")
    key = key.strip()
    if not sep or not key:
        raise argparse.ArgumentTypeError(f"expected KEY=VALUE, got {text!r}")
    try:
        parsed = tomllib.loads(f"v = {value.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        parsed = value.strip()
    return key, parsed


def set_option(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--set",
        type=key_value,
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="set a scene key before the scene is validated (repeatable; the dotted keys of "
        "batch overrides: lights[1].shadow.filter=msm, objects.ball.position=[0,1,0], "
        "fog.density=0.1, camera.orbit=30)",
    )


def set_overrides(args) -> dict:
    """The ``--set`` pairs as an overrides table (a key set twice: the last wins)."""
    return dict(getattr(args, "set", None) or [])
