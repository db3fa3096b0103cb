"""GLSL program composition: ``#include "folder/chunk.glsl"`` resolved in Python
(recursively, with a cycle guard and ``#line`` directives), features switched
by ``#define``s, a chunk's ``#extension`` lines hoisted under ``#version``,
plug points filled by the active features, and compile errors that print the
failing source lines.

Each program is a vertex and a fragment file in ``gloam/shaders/`` (one folder
per technique, ``core/`` for the passes); the sorted define set and the plugs
are the program-cache key (three.js' WebGLPrograms habit). Every program starts
with the shared constants of :mod:`gloam.constants`.

Plug points (``#plug NAME`` in a core shader) are where techniques attach
without the core naming them (see :data:`PLUG_POINTS`): a *single* plug is one
function a feature provides, else a default chunk; a *hook* plug chains every
feature's function in order, e.g. ``color``: ``c = apply_envmap(c, s, P, V);
c = apply_fog_hook(c, s, P, V);``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from importlib import resources

from .constants import glsl_header
from .errors import ShaderCompileError


@dataclass(frozen=True)
class Plug:
    """A feature's GLSL contribution at a plug point: ``chunk`` (a shader file)
    is included there; for hook points ``function`` is called in the chain."""

    point: str
    chunk: str
    function: str | None = None
    #: place in a hook chain (lower first): the owning feature's choice
    order: int = 50


@dataclass(frozen=True)
class PlugPoint:
    """``single``: one provider (a chunk defining ``signature``'s function) or
    ``default``. ``hooks``: a chain, generated as ``signature`` whose body calls
    each plugged function with ``call`` (``{f}`` is its name)."""

    kind: str
    signature: str
    default: str | None = None
    call: str = ""
    result: str = ""


#: the plug points of the core shaders and their contracts
PLUG_POINTS: dict[str, PlugPoint] = {
    # float light_visibility(int i, vec3 P, vec3 N): light i's visibility at P
    "visibility": PlugPoint(
        "single", "float light_visibility(int i, vec3 P, vec3 N)", "core/no_shadows.glsl"
    ),
    # vec3 shade(Surface s, vec3 P, vec3 V): the lit colour (linear)
    "shade": PlugPoint("single", "vec3 shade(Surface s, vec3 P, vec3 V)", "core/unlit.glsl"),
    # vec3 shading_normal(vec3 N): the normal the surface shades with
    "normal": PlugPoint("single", "vec3 shading_normal(vec3 N)", "core/geometric_normal.glsl"),
    # per fragment, once the surface is known, in uniform control flow (a hook may
    # take derivatives): void f(Surface s, vec3 P)
    "surface": PlugPoint("hooks", "void plug_surface(Surface s, vec3 P)", call="{f}(s, P);"),
    # per vertex, after the transform (world position and normal)
    "vertex": PlugPoint("hooks", "void plug_vertex(vec3 P, vec3 N)", call="{f}(P, N);"),
    # after shading, in order: c = f(c, s, P, V)
    "color": PlugPoint(
        "hooks",
        "vec3 plug_color(vec3 c, Surface s, vec3 P, vec3 V)",
        call="c = {f}(c, s, P, V);",
        result="return c;",
    ),
    # the background (sky) pass: c = f(c, origin, dir)
    "sky": PlugPoint(
        "hooks",
        "vec3 plug_sky(vec3 c, vec3 origin, vec3 dir)",
        call="c = {f}(c, origin, dir);",
        result="return c;",
    ),
}


def plug_lines(point: str, plugs: tuple[Plug, ...]) -> list[str]:
    """The GLSL that replaces ``#plug point`` (before its includes are expanded)."""
    spec = PLUG_POINTS.get(point)
    if spec is None:
        raise ShaderCompileError(f"#plug {point}: no such plug point ({', '.join(PLUG_POINTS)})")
    mine = [p for p in plugs if p.point == point]
    if spec.kind == "single":
        if len(mine) > 1:
            names = ", ".join(p.chunk for p in mine)
            raise ShaderCompileError(f"#plug {point} takes one provider, got {names}")
        chunk = mine[0].chunk if mine else spec.default
        return [f'#include "{chunk}"']
    lines = [f'#include "{c}"' for c in dict.fromkeys(p.chunk for p in mine)]
    body = [spec.call.format(f=p.function) for p in mine]
    lines += [spec.signature + " {", *("    " + b for b in body)]
    if spec.result:
        lines.append("    " + spec.result)
    lines.append("}")
    return lines


GLSL_VERSION = "#version 330 core"
_INCLUDE = re.compile(r'^\s*#include\s+"([^"]+)"\s*$')
_PLUG = re.compile(r"^\s*#plug\s+(\w+)\s*$")
# Mesa: "0:12(5): error: ..."; NVIDIA: "0(12) : error C1008: ..."
_LOG_LINE = re.compile(r"^\s*(\d+)(?::(\d+)\(\d+\)|\((\d+)\))\s*:?\s*(.*)$")


#: chunks given as text instead of package files (register_chunk)
_REGISTERED: dict[str, str] = {}


def register_chunk(name: str, text: str) -> None:
    """Make ``text`` includable as ``name`` (a feature living outside the package,
    a test's dummy technique)."""
    _REGISTERED[name] = text


def read_chunk(name: str) -> str:
    if name in _REGISTERED:
        return _REGISTERED[name]
    try:
        return resources.files("gloam").joinpath("shaders", name).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ShaderCompileError(f"shader file not found in the package: {name}") from None


@dataclass
class Source:
    text: str
    files: list[str]  # index = GLSL source-string number used in #line

    def line(self, file_index: int, line_no: int) -> str | None:
        if not 0 <= file_index < len(self.files):
            return None
        lines = read_chunk(self.files[file_index]).splitlines()
        return lines[line_no - 1] if 0 < line_no <= len(lines) else None


def compose(
    name: str, defines: dict[str, object] | None = None, plugs: tuple[Plug, ...] = ()
) -> Source:
    """Full GLSL source of ``name`` with includes expanded, plug points filled
    from ``plugs`` and the constants and defines prepended."""
    files: list[str] = []
    plugged: set[str] = set()  # chunks a plug brought in: once per program

    def expand(fname: str, stack: tuple[str, ...], lines=None) -> list[str]:
        if fname in stack:
            chain = " -> ".join((*stack, fname))
            raise ShaderCompileError(f"#include cycle: {chain}")
        if fname not in files:
            files.append(fname)
        index = files.index(fname)
        out = [f"#line 1 {index}"]
        for no, line in enumerate(read_chunk(fname).splitlines(), start=1):
            m = _INCLUDE.match(line)
            p = _PLUG.match(line)
            if m:
                out.extend(expand(m.group(1), (*stack, fname)))
                out.append(f"#line {no + 1} {index}")
            elif p:
                for generated in plug_lines(p.group(1), plugs):
                    g = _INCLUDE.match(generated)
                    if g:
                        if g.group(1) not in plugged:
                            plugged.add(g.group(1))
                            out.extend(expand(g.group(1), (*stack, fname)))
                    else:
                        out.append(generated)
                out.append(f"#line {no + 1} {index}")
            else:
                out.append(line)
        return out

    head = [GLSL_VERSION]
    body = expand(name, ())
    # a chunk's #extension lines must precede all code: hoist them under #version
    extensions = [line for line in body if line.lstrip().startswith("#extension")]
    head += list(dict.fromkeys(e.strip() for e in extensions))
    body = ["" if line.lstrip().startswith("#extension") else line for line in body]
    head.append(glsl_header())
    for key in sorted(defines or {}):
        value = (defines or {})[key]
        head.append(f"#define {key}" if value is True else f"#define {key} {value}")
    return Source("\n".join(head + body) + "\n", files)


def explain_log(log: str, source: Source, context: int = 2) -> str:
    """Annotate a driver's compile log with the failing lines and their neighbours."""
    out: list[str] = []
    for raw in log.strip().splitlines():
        out.append(raw)
        m = _LOG_LINE.match(raw)
        if not m:
            continue
        file_index = int(m.group(1))
        line_no = int(m.group(2) or m.group(3))
        if not 0 <= file_index < len(source.files):
            continue
        fname = source.files[file_index]
        for k in range(line_no - context, line_no + context + 1):
            text = source.line(file_index, k)
            if text is not None:
                mark = ">>" if k == line_no else "  "
                out.append(f"  {mark} {fname}:{k}: {text}")
    return "\n".join(out)


class ProgramCache:
    """Compiled programs keyed by (vertex file, fragment file, sorted defines)."""

    def __init__(self, ctx) -> None:
        self.ctx = ctx
        self._programs: dict[tuple, object] = {}

    def get(
        self,
        vertex: str,
        fragment: str,
        defines: dict[str, object] | None = None,
        plugs: tuple[Plug, ...] = (),
    ):
        key = (vertex, fragment, tuple(sorted((defines or {}).items())), tuple(plugs))
        prog = self._programs.get(key)
        if prog is None:
            prog = self._programs[key] = self._build(vertex, fragment, defines or {}, plugs)
        return prog

    def _build(self, vertex: str, fragment: str, defines: dict[str, object], plugs=()):
        vs, fs = compose(vertex, defines, plugs), compose(fragment, defines, plugs)
        try:
            return self.ctx.program(vertex_shader=vs.text, fragment_shader=fs.text)
        except Exception as exc:  # moderngl raises a plain Exception with the GL log
            log = str(exc)
            stage = fs if "fragment_shader" in log.lower() else vs
            raise ShaderCompileError(
                f"GLSL program {vertex} + {fragment} failed to build "
                f"(defines {defines}):\n{explain_log(log, stage)}"
            ) from None

    def release(self) -> None:
        for prog in self._programs.values():
            prog.release()
        self._programs.clear()
