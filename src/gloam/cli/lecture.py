"""``gloam lecture [NAME]``: the lecture companion's pages (gloam.lecture): list
them, or render one page's pictures side by side and print its numbers."""

from __future__ import annotations

import sys

from .common import device_options, positive, quiet


def add_parsers(sub) -> None:
    p = sub.add_parser(
        "lecture",
        help="the lecture companion: list its pages, or render one (pictures and numbers)",
    )
    p.add_argument("name", nargs="?", help="a page (omit to list them)")
    p.add_argument("-o", "--output", default="lecture", metavar="DIR",
                   help="folder for the page's pictures (default: ./lecture)")  # fmt: skip
    p.add_argument("--width", type=positive, default=480)
    p.add_argument("--height", type=positive, default=270)
    p.add_argument("--view", action="store_true",
                   help="open the page's first scene in the viewer (needs a display)")  # fmt: skip
    quiet(p)
    device_options(p)
    p.set_defaults(handler=run_lecture)


def run_lecture(args) -> int:
    from .. import lecture

    if not args.name:
        for pg in lecture.PAGES:
            print(f"{pg.name:20s} {pg.title} ({pg.slides})")
        return 0
    page = lecture.page(args.name)
    if args.view:
        return _view(page, args)
    from pathlib import Path

    import numpy as np

    from ..errors import OutputError
    from ..images import write_image
    from ..renderer import Renderer

    out = Path(args.output)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"{out}: cannot create the folder ({exc.strerror})") from None
    with Renderer() as r:
        images = lecture.render_page(r, page.name, args.width, args.height)
        measured = lecture.measured_numbers(r, page.name, args.width, args.height)
    written = []
    for k, img in enumerate(images.values()):
        written.append(write_image(out / f"{page.name}-{k}.png", img))
    sheet = np.concatenate([np.pad(i, ((0, 0), (0, 4), (0, 0)), constant_values=255)
                            for i in images.values()], axis=1)[:, :-4]  # fmt: skip
    written.append(write_image(out / f"{page.name}.png", sheet))
    if not args.quiet:
        print(f"{page.title} ({page.slides})")
        print(f"  {page.formula}")
        for key, value in {**page.numbers(), **measured}.items():
            print(f"  {key}: {value}")
        for label, path in zip(images, written, strict=False):
            print(f"  {label}: {path}")
        print(f"  side by side: {written[-1]}")
    return 0


def _view(page, args) -> int:
    import os
    import tempfile
    from pathlib import Path

    import tomli_w

    from .. import lecture
    from ..errors import GloamError
    from ..renderer import Renderer

    if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
        raise GloamError("--view needs a display; without one, render the page: "
                         f"gloam lecture {page.name} -o DIR")  # fmt: skip
    with Renderer() as r:
        folder = lecture.prepare(r)
    label, data = next(iter(page.pictures(folder).items()))
    f = Path(tempfile.mkdtemp(prefix="gloam-lecture-")) / f"{page.name}.toml"
    f.write_text(tomli_w.dumps(data))
    print(f"{page.title}: {label} ({f})", file=sys.stderr)
    from .. import viewer

    return viewer.run(f)
