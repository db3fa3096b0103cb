"""``gloam info``: the OpenGL renderer, version and limits gloam finds, the
device it picked and why; ``--devices``: every EGL device."""

from __future__ import annotations

import json

from .common import device_options, quiet


def add_parsers(sub) -> None:
    i = sub.add_parser(
        "info", help="print the OpenGL renderer, version and limits (--devices: every GPU)"
    )
    i.add_argument(
        "--devices",
        action="store_true",
        help="list every EGL device (index, DRM file or software, GL renderer, CUDA device)",
    )
    i.add_argument("--json", action="store_true", help="print JSON")
    device_options(i)
    quiet(i, "print nothing: exit 0 if OpenGL works (on the device asked for), else 2")
    i.set_defaults(handler=run)


def run(args) -> int:
    from ..context import gl_info, open_context

    ctx, selection = open_context()
    try:
        info = gl_info(ctx, selection=selection)
    finally:
        ctx.release()
    if args.quiet:
        return 0
    listing = _devices(selection) if args.devices else None
    if args.json:
        out = dict(info)
        if listing is not None:
            out["devices"] = listing
        print(json.dumps(out, indent=2))
        return 0
    width = max(len(k) for k in info)
    for key, value in info.items():
        print(f"{key.replace('_', ' '):<{width}}  {value}")
    if listing is not None:
        print()
        if not listing:
            print("EGL lists no devices (no EGL_EXT_device_enumeration): the default display")
        for d in listing:
            mark = "*" if d["index"] == selection.index else " "
            where = d["drm"] or ("software" if d["software"] else "-")
            what = d["renderer"] or f"no GL 3.3 context: {d['error']}"
            version = f", GL {d['gl_version']}" if d["gl_version"] else ""
            cuda = f", CUDA device {d['cuda']}" if d["cuda"] is not None else ""
            print(f"{mark} {d['index']}  {where:<20} {what}{version}{cuda}")
        print("* the device gloam picks here:", selection.why)
    return 0


def _devices(selection) -> list[dict]:
    from ..devices import enumerate_devices

    return [
        {
            "index": d.index,
            "drm": d.drm,
            "software": d.software,
            "renderer": d.renderer,
            "gl_version": d.version,
            "cuda": d.cuda,
            "error": d.error,
        }
        for d in enumerate_devices(probe=True)
    ]
