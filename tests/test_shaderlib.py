"""GLSL composition: includes, defines, #line mapping and readable compile errors."""

from __future__ import annotations

import pytest

import gloam.shaderlib as sl
from gloam.errors import ShaderCompileError

CHUNKS = {
    "main.frag": (
        'uniform float a;\n#include "inc.glsl"\nout vec4 c;\nvoid main() { c = vec4(f()); }\n'
    ),
    "inc.glsl": "float f() {\n    return a;\n}\n",
    "broken.frag": (
        'out vec4 c;\n#include "inc.glsl"\nvoid main() {\n    c = vec4(undeclared_thing);\n}\n'
    ),
    "cyc_a.glsl": '#include "cyc_b.glsl"\n',
    "cyc_b.glsl": '#include "cyc_a.glsl"\n',
}


@pytest.fixture
def fake_chunks(monkeypatch):
    real = sl.read_chunk
    monkeypatch.setattr(sl, "read_chunk", lambda n: CHUNKS[n] if n in CHUNKS else real(n))


def test_includes_and_defines(fake_chunks):
    src = sl.compose("main.frag", {"B": 2, "A": True})
    lines = src.text.splitlines()
    assert lines[0] == "#version 330 core"
    # the shared constants, then the defines, sorted (the program-cache key)
    from gloam.constants import glsl_names

    n = len(glsl_names())
    assert lines[1 : 1 + n] == [f"#define {k} {v}" for k, v in glsl_names().items()]
    assert lines[1 + n : 3 + n] == ["#define A", "#define B 2"]
    assert "float f() {" in lines
    assert src.files == ["main.frag", "inc.glsl"]
    # after the include, line numbering resumes in main.frag at its line 3
    k = lines.index("out vec4 c;")
    assert lines[k - 1] == "#line 3 0"


def test_include_cycle_is_reported(fake_chunks):
    with pytest.raises(ShaderCompileError, match="cyc_a.glsl -> cyc_b.glsl -> cyc_a.glsl"):
        sl.compose("cyc_a.glsl")


def test_compile_error_shows_the_failing_source_line(fake_chunks, renderer):
    cache = sl.ProgramCache(renderer.ctx)
    with pytest.raises(ShaderCompileError) as e:
        cache.get("core/mesh.vert", "broken.frag")
    msg = str(e.value)
    assert ">> broken.frag:4:     c = vec4(undeclared_thing);" in msg


def test_every_shipped_program_compiles(renderer):
    cache = sl.ProgramCache(renderer.ctx)
    for frag in ("forward.frag", "bare.frag", "aov.frag"):
        for defines in ({}, {"NUM_LIGHTS": 3}, {"NUM_LIGHTS": 16, "HAS_DIFFUSE_MAP": True}):
            cache.get("core/mesh.vert", f"core/{frag}", defines)
    cache.release()


def test_nvidia_style_log_is_understood():
    src = sl.Source("", ["core/forward.frag"])
    out = sl.explain_log("0(3) : error C1008: undefined variable", src)
    assert ">> core/forward.frag:3:" in out
