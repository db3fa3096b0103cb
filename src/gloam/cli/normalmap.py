"""``gloam normalmap from-height``: a tangent-space normal map from a height map."""

from __future__ import annotations

import argparse

from .common import quiet


def green(text: str) -> str:
    """``--green``: opengl | directx (or +y | -y) -> the material's +y / -y."""
    from ..scene import NORMAL_GREEN_ALIASES

    value = NORMAL_GREEN_ALIASES.get(text.strip().lower())
    if value is None:
        raise argparse.ArgumentTypeError(
            f"expected opengl or directx (or +y / -y, as --green=-y), got {text!r}"
        )
    return value


def add_parsers(sub) -> None:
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
        type=green,
        default="+y",
        metavar="opengl|directx",
        help="the green channel's convention: opengl (green up, as glTF; the default) or "
        "directx (green down); also +y / -y, written --green=-y",
    )
    quiet(fh)
    fh.set_defaults(handler=run)


def run(args) -> int:
    from ..images import check_output_path, write_image
    from ..techniques.normalmap import encode_normals, height_to_normal, read_height

    out = check_output_path(args.output)
    height = read_height(args.height)
    normals = height_to_normal(height, args.strength, wrap=args.wrap, method=args.method)
    write_image(out, encode_normals(normals, args.green))
    if not args.quiet:
        h, w = height.shape
        name = "opengl" if args.green == "+y" else "directx"
        print(f"wrote {out} ({w}x{h}, strength {args.strength}, green {name})")
    return 0
