"""``gloam compare``: one light's shadow with each technique, against ray tracing."""

from __future__ import annotations

from .common import device_options, name_list, positive, quiet, set_option, set_overrides


def _techniques() -> tuple[str, ...]:
    from ..compare import TECHNIQUES

    return TECHNIQUES


def add_parsers(sub) -> None:
    c = sub.add_parser(
        "compare",
        help="render one light's shadow with each technique and measure it against ray tracing",
    )
    c.add_argument("scene", help="scene file (TOML)")
    c.add_argument("-o", "--output", required=True, help="contact sheet image (.png, ...)")
    c.add_argument(
        "--techniques",
        type=name_list("technique", _techniques),
        default=None,
        metavar="LIST",
        help="comma list of planar, hard, pcf, pcss, vsm, evsm, msm, raytraced (default: all)",
    )
    c.add_argument(
        "--light",
        type=int,
        default=None,
        help="index in the scene's lights (default: the first with a shadow)",
    )
    c.add_argument("--frames", type=positive, default=10, help="timed frames per technique")
    c.add_argument(
        "--reference-samples",
        type=positive,
        default=128,
        help="ray-traced reference: rays per pixel for a light with a size (default 128)",
    )
    c.add_argument("--width", type=positive, help="image width (default: the scene's)")
    c.add_argument("--height", type=positive, help="image height (default: the scene's)")
    c.add_argument("--json", action="store_true", help="print the table as JSON")
    set_option(c)
    quiet(c, "no progress lines")
    device_options(c)
    c.set_defaults(handler=run)


def run(args) -> int:
    import json

    from ..compare import TECHNIQUES, compare, contact_sheet
    from ..images import check_output_path, write_image
    from ..progress import Progress
    from ..renderer import Renderer
    from ..scene_file import load_scene

    out = check_output_path(args.output)
    scene = load_scene(args.scene, set_overrides(args))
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
