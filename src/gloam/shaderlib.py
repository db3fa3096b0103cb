"""GLSL program composition: ``#include "chunk.glsl"`` resolved in Python
(recursively, with a cycle guard and ``#line`` directives), features switched
by ``#define``s, a chunk's ``#extension`` lines hoisted under ``#version``, and
compile errors that print the failing source lines.

Each program is a vertex and a fragment file in ``gloam/shaders/``; the sorted
define set is the program-cache key (three.js' WebGLPrograms habit)."""

from __future__ import annotations

import re
from dataclasses import dataclass
from importlib import resources

from .errors import ShaderCompileError

GLSL_VERSION = "#version 330 core"
_INCLUDE = re.compile(r'^\s*#include\s+"([^"]+)"\s*$')
# Mesa: "0:12(5): error: ..."; NVIDIA: "0(12) : error C1008: ..."
_LOG_LINE = re.compile(r"^\s*(\d+)(?::(\d+)\(\d+\)|\((\d+)\))\s*:?\s*(.*)$")


def read_chunk(name: str) -> str:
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


def compose(name: str, defines: dict[str, object] | None = None) -> Source:
    """Full GLSL source of ``name`` with includes expanded and defines prepended."""
    files: list[str] = []

    def expand(fname: str, stack: tuple[str, ...]) -> list[str]:
        if fname in stack:
            chain = " -> ".join((*stack, fname))
            raise ShaderCompileError(f"#include cycle: {chain}")
        if fname not in files:
            files.append(fname)
        index = files.index(fname)
        out = [f"#line 1 {index}"]
        for no, line in enumerate(read_chunk(fname).splitlines(), start=1):
            m = _INCLUDE.match(line)
            if m:
                out.extend(expand(m.group(1), (*stack, fname)))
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

    def get(self, vertex: str, fragment: str, defines: dict[str, object] | None = None):
        key = (vertex, fragment, tuple(sorted((defines or {}).items())))
        prog = self._programs.get(key)
        if prog is None:
            prog = self._programs[key] = self._build(vertex, fragment, defines or {})
        return prog

    def _build(self, vertex: str, fragment: str, defines: dict[str, object]):
        vs, fs = compose(vertex, defines), compose(fragment, defines)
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
