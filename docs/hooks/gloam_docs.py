"""MkDocs hook: the pages generated from the code before each build, so they
cannot drift from it (written under docs/generated/, which git ignores):

- the scene-file reference, from the scene model's fields, defaults and
  descriptions (gloam.scene);
- the CLI reference, from the argument parser (gloam.cli.build_parser);
- the gallery, rendering every scene of examples/ (small, at each scene's own
  samples), captioned with the scene file's leading comment;
- the lecture companion, one page per gloam.lecture.PAGES entry with its
  numbers computed and its pictures rendered.

GLOAM_DOCS_FAST=1 renders the pictures at half size (a quick local build).
"""

from __future__ import annotations

import os
import re
import typing
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"
OUT = DOCS / "generated"


def on_pre_build(config) -> None:
    OUT.mkdir(exist_ok=True)
    (OUT / "lecture").mkdir(exist_ok=True)
    (OUT / "img").mkdir(exist_ok=True)
    scale = 0.5 if os.environ.get("GLOAM_DOCS_FAST") else 1.0
    _write(OUT / "scene-reference.md", scene_reference())
    _write(OUT / "cli.md", cli_reference())
    import gloam

    with gloam.Renderer() as r:
        _write(OUT / "gallery.md", gallery(r, scale))
        lecture_pages(r, scale)


def _write(path: Path, text: str) -> None:
    if not path.is_file() or path.read_text() != text:
        path.write_text(text)


# --- scene reference ----------------------------------------------------------------


def _type_name(annotation) -> str:
    from gloam.scene import Color

    if annotation == Color:
        return "[r, g, b] (sRGB, 0 to 1)"
    origin, args = typing.get_origin(annotation), typing.get_args(annotation)
    if origin is typing.Literal:
        return "one of " + ", ".join(f'"{a}"' if isinstance(a, str) else str(a) for a in args)
    if origin is typing.Annotated:
        return _type_name(args[0])
    if origin is typing.Union or str(origin) == "<class 'types.UnionType'>":
        names = [_type_name(a) for a in args if a is not type(None)]
        names = list(dict.fromkeys(names))
        text = " or ".join(names)
        return text + (" (optional)" if type(None) in args else "")
    if origin is list:
        inner = args[0]
        models = _models(inner)
        if len(models) > 1:
            return "list of tables (" + ", ".join(m.__name__ for m in models) + ")"
        return f"list of {_type_name(inner)}"
    if origin is tuple:
        if len(args) == 3 and all(_type_name(a) == "float" for a in args):
            return "[x, y, z]"
        return "[" + ", ".join(_type_name(a) for a in args) + "]"
    if origin is dict:
        return "table"
    if isinstance(annotation, type):
        return annotation.__name__
    return str(annotation).replace("typing.", "").replace("|", "\\|")


def _default(info) -> str:
    from pydantic_core import PydanticUndefined

    if info.default is PydanticUndefined:
        if info.default_factory is None:
            return "(required)"
        made = info.default_factory()
        return "[]" if isinstance(made, list) else "(a table: its defaults)"
    d = info.default
    if isinstance(d, str):
        return f'"{d}"'
    if isinstance(d, tuple):
        return "[" + ", ".join(f"{v:g}" if isinstance(v, float) else str(v) for v in d) + "]"
    if d is None:
        return "none"
    return str(d).lower() if isinstance(d, bool) else str(d)


def _models(annotation) -> list:
    from pydantic import BaseModel

    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    out = []
    for arg in typing.get_args(annotation):
        out += _models(arg)
    return out


def scene_reference() -> str:
    from gloam.scene import Scene

    lines = ["# Scene file reference", "",
             "Generated from the scene model (`gloam.scene`) when the site builds: every key, "
             "its type, default and description. The user guide with examples is the "
             "[scene format](../scene-format.md) page.", ""]  # fmt: skip
    seen: set = set()
    queue = [("(top level)", Scene)]
    while queue:
        where, model = queue.pop(0)
        if model in seen:
            continue
        seen.add(model)
        doc = (model.__doc__ or "").strip().splitlines()[0] if model.__doc__ else ""
        lines += [f"## `{model.__name__}` — {where}", "", doc, "",
                  "| key | type | default | description |", "|---|---|---|---|"]  # fmt: skip
        for name, info in model.model_fields.items():
            if info.exclude:
                continue
            desc = (info.description or "").replace("|", "\\|").replace("\n", " ")
            lines.append(
                f"| `{name}` | {_type_name(info.annotation)} | {_default(info)} | {desc} |"
            )
            for sub in _models(info.annotation):
                queue.append((f"`{name}`", sub))
        lines.append("")
    return "\n".join(lines)


# --- CLI reference ------------------------------------------------------------------------


def cli_reference() -> str:
    import argparse

    from gloam.cli import build_parser

    p = build_parser()
    lines = ["# Command-line reference", "",
             "Generated from gloam's argument parser when the site builds.", "",
             "```text", p.format_help().strip(), "```", ""]  # fmt: skip
    sub = next(a for a in p._actions if isinstance(a, argparse._SubParsersAction))  # noqa: SLF001
    for name, cmd in sub.choices.items():
        lines += [f"## `gloam {name}`", "", "```text", cmd.format_help().strip(), "```", ""]
        for act in cmd._actions:  # noqa: SLF001
            if isinstance(act, argparse._SubParsersAction):  # noqa: SLF001
                for sname, scmd in act.choices.items():
                    lines += [f"### `gloam {name} {sname}`", "", "```text",
                              scmd.format_help().strip(), "```", ""]  # fmt: skip
    return "\n".join(lines)


# --- gallery ---------------------------------------------------------------------------------

#: a sentence of an example's comment that only says how to render it
_RENDER_SENTENCE = re.compile(r"\s*Render:\s*(?=gloam )")
#: a command line's trailing remark: two or more spaces, then (what it does)
_REMARK = re.compile(r"\s{2,}\((.*)\)\s*$")


def gallery_scenes() -> list[Path]:
    """The scenes the gallery shows: every example of examples/ and examples/fog/."""
    return sorted((ROOT / "examples").glob("*.toml")) + sorted(
        (ROOT / "examples" / "fog").glob("*.toml")
    )


def example_caption(path: Path) -> tuple[str, list[str]]:
    """(caption, commands) of an example scene from its leading comment block.

    The comment's prose lines (``# text``) are joined into the caption, whole;
    its indented lines (``#   gloam ...``) and a closing ``Render: gloam ...``
    sentence are the commands that render it, a trailing ``(remark)`` turned
    into a shell comment."""
    prose: list[str] = []
    commands: list[str] = []
    for line in path.read_text().splitlines():
        if not line.startswith("#"):
            break
        body = line[1:]
        if body.startswith("   ") and body.strip():
            cmd = body.strip()
            commands.append(_REMARK.sub(lambda m: f"  # {m.group(1)}", cmd))
        elif body.strip():
            prose.append(body.strip())
    text = " ".join(prose)
    text, *render = _RENDER_SENTENCE.split(text, maxsplit=1)
    return text.strip(), [r.strip() for r in render] + commands


def gallery(renderer, scale: float, out: Path = OUT) -> str:
    """The gallery page; its pictures are written to ``out/img``."""
    import gloam

    w, h = int(480 * scale), int(270 * scale)
    lines = ["# Gallery", "",
             f"Every scene of `examples/`, rendered by gloam when this site was built ({w}x{h}, "
             "at each scene's own samples). Render one yourself with the commands under "
             "its picture.", ""]  # fmt: skip
    (out / "img").mkdir(parents=True, exist_ok=True)
    for path in gallery_scenes():
        rel = path.relative_to(ROOT)
        s = gloam.load_scene(path)
        samples = s.render.samples
        img = renderer.render(s, width=w, height=h, samples=samples)
        name = str(rel.with_suffix("")).replace("/", "-")
        gloam.save_image(img, out / "img" / f"gallery-{name}.png")
        caption, commands = example_caption(path)
        alt = f"{rel} ({samples} sample{'s' * (samples > 1)} per pixel)"
        lines += [f"## `{rel}`", "", caption, "", f"![{alt}](img/gallery-{name}.png)", ""]
        if commands:
            lines += ["```sh", *commands, "```", ""]
    return "\n".join(lines)


# --- the lecture companion -------------------------------------------------------------------


def _code_link(ref: str) -> str:
    """A code reference as the page prints it (tests/test_lecture.py checks each exists)."""
    if ref.startswith("shaders/"):
        return f"GLSL chunk `src/gloam/{ref}`"
    module, _, name = ref.partition(":")
    return f"`{module}.{name}` (`src/{module.replace('.', '/')}.py`)"


def lecture_pages(renderer, scale: float) -> None:
    import gloam
    from gloam import lecture

    w, h = int(480 * scale), int(270 * scale)
    index = ["# The lecture companion", "",
             "One page per slide group of the seed lecture (CS 4731: environment mapping, "
             "shadows and fog), in the lecture's order. Each page: the idea, the formula, the "
             "numbers the slides work out (computed by gloam and checked by the test suite), "
             "pictures side by side, and the code that implements it. "
             "`gloam lecture` lists them; `gloam lecture NAME -o DIR` renders one.", "",
             "| page | slides |", "|---|---|"]  # fmt: skip
    for k, page in enumerate(lecture.PAGES, start=1):
        index.append(f"| [{k}. {page.title}]({page.name}.md) | {page.slides} |")
        images = lecture.render_page(renderer, page.name, w, h)
        lines = [f"# {k}. {page.title}", "", f"*{page.slides} of the lecture.*", "", page.idea, "",
                 "**Formula**", "", f"    {page.formula}", ""]  # fmt: skip
        numbers = {**page.numbers(), **lecture.measured_numbers(renderer, page.name, w, h)}
        if numbers:
            lines += ["**Worked numbers** (computed by `gloam.lecture`, asserted in "
                      "`tests/test_lecture.py`)", "", "| quantity | value |",
                      "|---|---|"]  # fmt: skip
            for key, value in numbers.items():
                lines.append(f"| `{key}` | `{value}` |")
            lines.append("")
        cells = []
        for j, (label, img) in enumerate(images.items()):
            gloam.save_image(img, OUT / "img" / f"lecture-{page.name}-{j}.png")
            cells.append(f"![{label}](../img/lecture-{page.name}-{j}.png)<br>{label}")
        lines += ["| " + " | ".join(c.split("<br>")[1] for c in cells) + " |",
                  "|" + "---|" * len(cells),
                  "| " + " | ".join(c.split("<br>")[0] for c in cells) + " |", ""]  # fmt: skip
        lines += ["**Implemented by**", ""] + [f"- {_code_link(c)}" for c in page.code] + [""]
        lines += ["**Try it**", "", "```bash", f"gloam lecture {page.name} -o lecture/", "```", ""]
        _write(OUT / "lecture" / f"{page.name}.md", "\n".join(lines))
    _write(OUT / "lecture" / "index.md", "\n".join(index) + "\n")
