"""``gloam envmap convert | capture``: environment maps between layouts, and
captured from a scene."""

from __future__ import annotations

import time

from .common import device_options, point, positive, quiet

TARGETS = ("cube", "cross", "hcross", "vcross", "equirect", "sphere")


def add_parsers(sub) -> None:
    env = sub.add_parser("envmap", help="environment-map tools: convert, capture")
    env_sub = env.add_subparsers(dest="tool", metavar="TOOL")
    env_sub.required = True
    cv = env_sub.add_parser("convert", help="convert an environment map to another layout")
    cv.add_argument("input", help="an image (cross, equirect, sphere) or a folder of six faces")
    cv.add_argument(
        "-o",
        "--output",
        required=True,
        help="output image (.png, .jpg, .hdr); cube: OUT_px.png ... OUT_nz.png",
    )
    cv.add_argument("--to", choices=TARGETS, required=True)
    cv.add_argument(
        "--from",
        dest="layout",
        default="auto",
        choices=("auto", "faces", "hcross", "vcross", "equirect", "sphere"),
        help="the input's layout (default: from the folder or the aspect ratio)",
    )
    cv.add_argument(
        "--size",
        type=positive,
        help="cube-face size of the output (default: keeps the input's resolution)",
    )
    quiet(cv)
    device_options(cv)
    cv.set_defaults(handler=run)
    cap = env_sub.add_parser("capture", help="capture a scene's environment at a point")
    cap.add_argument("scene", help="scene file (TOML)")
    cap.add_argument("--at", required=True, type=point, help="X,Y,Z: where to capture")
    cap.add_argument("-o", "--output", required=True, help="output image (.png, .jpg, .hdr)")
    cap.add_argument("--to", choices=TARGETS, default="cross")
    cap.add_argument("--size", type=positive, default=256, help="cube-face size (default 256)")
    quiet(cap)
    device_options(cap)
    cap.set_defaults(handler=run)


def run(args) -> int:
    from ..renderer import Renderer
    from ..techniques.envmap.convert import check_output, convert, write_env
    from ..techniques.envmap.io import load_env

    out = check_output(args.output, args.to)
    t0 = time.perf_counter()
    with Renderer() as r:
        if args.tool == "convert":
            env = load_env(args.input, args.layout)
        else:
            from ..progress import Progress
            from ..scene_file import load_scene

            scene = load_scene(args.scene)
            with Progress(6, "capture", args.quiet, unit="face") as bar:
                env = r.feature("envmap").textures.capture(scene, args.at, args.size, progress=bar)
        result = convert(r, env, args.to, args.size)
    paths = write_env(result, out, args.to)
    if not args.quiet:
        ms = (time.perf_counter() - t0) * 1000
        names = (
            ", ".join(str(p) for p in paths) if len(paths) < 3 else f"{paths[0]} ... {paths[-1]}"
        )
        print(f"wrote {names} ({args.to}, {ms:.0f} ms)")
    return 0
