"""Fuzzing with hypothesis: every outcome of any input is a rendered image (and
no GL error left on the context) or a GloamError with a one-line message;
never another exception, never a hang.

Inputs: the example scenes with values replaced by nasty ones, keys dropped or
added; TOML text damaged byte by byte; garbage text; broken image, mesh and
.hdr files named by a scene. ``GLOAM_FUZZ_EXAMPLES`` sets the examples per
test (default: a CI-sized run); ``GLOAM_FUZZ_SAVE`` (default ``.fuzz-failures``)
is where a failing input is written, to be added to ``tests/fuzz_cases/``,
which every run replays.
"""

from __future__ import annotations

import copy
import json
import math
import os
import signal
import sys
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

import gloam  # noqa: E402
from gloam.errors import GloamError  # noqa: E402

from .conftest import REPO  # noqa: E402

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

EXAMPLES = REPO / "examples"
ASSETS = EXAMPLES / "assets"
CASES = Path(__file__).parent / "fuzz_cases"
SAVE = Path(os.environ.get("GLOAM_FUZZ_SAVE", ".fuzz-failures"))
N = int(os.environ.get("GLOAM_FUZZ_EXAMPLES", "40"))
#: a render that takes longer than this is a hang (a fuzzed frame is 48x32)
HANG_S = 120
OUTCOMES: Counter = Counter()

# the examples, and the demo (dynamic reflection, volumetric fog, moment shadows)
SCENE_FILES = (
    sorted(EXAMPLES.glob("*.toml"))
    + sorted((EXAMPLES / "fog").glob("*.toml"))
    + [REPO / "src" / "gloam" / "data" / "demo.toml"]
)
SCENES = {p: tomllib.loads(p.read_text()) for p in SCENE_FILES}

NASTY = [
    float("nan"), float("inf"), -float("inf"), 0, -1, 1e-300, 1e300, 1e12, -1e12, 2**64,
    10**400, 0.5, 3, 16384, 16385, True, "", "x" * 300, "sphere", "nowhere.png", [], [0],
    [0, 0], [0, 0, 0], [1e-300, 0, 0], [float("nan")] * 3, [1e20, 0, 0], {}, {"a": 1},
    [[0, 0, 0]], "../../../../etc/passwd", "\x00", "🙂",
]  # fmt: skip


def leaves(node, path=()):
    """(path, value) of every leaf and table of plain data."""
    yield path, node
    if isinstance(node, dict):
        for k, v in node.items():
            yield from leaves(v, (*path, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from leaves(v, (*path, i))


def set_at(data, path, value):
    node = data
    for part in path[:-1]:
        node = node[part]
    node[path[-1]] = value


def delete_at(data, path):
    node = data
    for part in path[:-1]:
        node = node[part]
    del node[path[-1]]


@st.composite
def mutated_scene(draw):
    """An example scene's data with 1-3 edits: a value replaced, a key dropped,
    an unknown key added, a list item duplicated."""
    path = draw(st.sampled_from(SCENE_FILES))
    data = copy.deepcopy(SCENES[path])
    for _ in range(draw(st.integers(1, 3))):
        spots = [p for p, _v in leaves(data) if p]
        if not spots:
            break
        where = draw(st.sampled_from(spots))
        action = draw(
            st.sampled_from(["perturb", "perturb", "replace", "replace", "drop", "add", "dup"])
        )
        if action == "perturb":  # a plausible value: the frame renders, and its paths run
            node = data
            for part in where[:-1]:
                node = node[part]
            old = node[where[-1]]
            if isinstance(old, int | float) and not isinstance(old, bool):
                node[where[-1]] = type(old)(old * draw(st.sampled_from([-1, 0, 0.5, 2, 3])))
        elif action == "replace":
            value = draw(
                st.one_of(
                    st.sampled_from(NASTY),
                    st.floats(allow_nan=True, allow_infinity=True),
                    st.integers(-(2**70), 2**70),
                    st.text(max_size=20),
                    st.lists(st.floats(-1e6, 1e6), max_size=5),
                )
            )
            set_at(data, where, copy.deepcopy(value))  # NASTY's lists stay as they are
        elif action == "drop":
            delete_at(data, where)
        elif action == "add":
            node = data
            for part in where[:-1]:
                node = node[part]
            if isinstance(node, dict):
                key = draw(st.sampled_from(["colour", "zz", "type", "mesh", "shadow"]))
                node[key] = copy.deepcopy(draw(st.sampled_from(NASTY)))
        else:
            node = data
            for part in where[:-1]:
                node = node[part]
            if isinstance(node, list) and node:
                node.append(copy.deepcopy(node[-1]))
    return path, data


def toml_text(path: Path, data: dict) -> str | None:
    import tomli_w

    try:
        return tomli_w.dumps(data)
    except (TypeError, ValueError, OverflowError):
        return None  # not representable in TOML (None, 10**400): the dict path tests it


@st.composite
def damaged_toml(draw):
    """An example scene file with byte-level damage."""
    path = draw(st.sampled_from(SCENE_FILES))
    raw = bytearray(path.read_bytes())
    for _ in range(draw(st.integers(1, 6))):
        if not raw:
            break
        i = draw(st.integers(0, len(raw) - 1))
        kind = draw(st.sampled_from(["flip", "insert", "delete", "dup"]))
        if kind == "flip":
            raw[i] = draw(st.integers(0, 255))
        elif kind == "insert":
            raw[i:i] = draw(st.sampled_from([b"[", b"]", b"=", b'"', b"\n", b"nan", b"{", b"#"]))
        elif kind == "delete":
            del raw[i : i + draw(st.integers(1, 40))]
        else:
            j = draw(st.integers(i, min(len(raw), i + 200)))
            raw[j:j] = raw[i:j]
    return path, bytes(raw)


BROKEN_KEYS = {  # where a file goes in a scene
    ".png": ("texture", ".png"),
    ".jpg": ("normal_map", ".jpg"),
    ".hdr": ("environment", ".hdr"),
    ".obj": ("mesh", ".obj"),
    ".ply": ("mesh", ".ply"),
    ".glb": ("mesh", ".glb"),
    ".gltf": ("mesh", ".gltf"),
}
SOURCES = {
    ".png": ASSETS / "meshes" / "spot" / "spot_texture.png",
    ".jpg": ASSETS / "textures" / "bricks102" / "Bricks102_1K-JPG_NormalGL.jpg",
    ".hdr": ASSETS / "env" / "rooitou_park_1k.hdr",
    ".obj": ASSETS / "meshes" / "spot" / "spot_triangulated.obj",
    ".glb": ASSETS / "meshes" / "BoxTextured" / "BoxTextured.glb",
}
GOOD_BYTES = {k: p.read_bytes()[:200_000] for k, p in SOURCES.items()}
GOOD_BYTES[".ply"] = (
    b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
    b"property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
    b"0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"
)
GOOD_BYTES[".gltf"] = json.dumps(
    {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
     "nodes": [{"mesh": 0, "matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]}],
     "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TANGENT": 1}}]}],
     "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64,"
                  "AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}],
     "bufferViews": [{"buffer": 0, "byteLength": 36}],
     "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"},
                   {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC4"}]}
).encode()  # fmt: skip


@st.composite
def broken_file(draw):
    """(suffix, bytes): a real file truncated or damaged, or random bytes."""
    suffix = draw(st.sampled_from(sorted(BROKEN_KEYS)))
    good = GOOD_BYTES[suffix]
    kind = draw(st.sampled_from(["truncate", "flip", "random", "header"]))
    if kind == "truncate":
        data = good[: draw(st.integers(0, len(good)))]
    elif kind == "flip":
        raw = bytearray(good)
        for _ in range(draw(st.integers(1, 20))):
            raw[draw(st.integers(0, len(raw) - 1))] = draw(st.integers(0, 255))
        data = bytes(raw)
    elif kind == "random":
        data = draw(st.binary(max_size=2000))
    else:  # the header, then garbage
        data = good[:64] + draw(st.binary(max_size=500))
    return suffix, data


# --- running one input --------------------------------------------------------------


class Hang(Exception):
    pass


def _alarm(signum, frame):
    raise Hang(f"no outcome within {HANG_S} s")


def save_failure(kind: str, payload: bytes, suffix: str) -> Path:
    SAVE.mkdir(exist_ok=True)
    import hashlib

    name = f"{kind}-{hashlib.sha1(payload).hexdigest()[:12]}{suffix}"
    (SAVE / name).write_bytes(payload)
    return SAVE / name


def outcome(renderer, make, kind: str, payload: bytes, suffix: str) -> str:
    """Run ``make()`` (a Scene), render it small: "render" or "error" (a
    GloamError with a one-line message); anything else fails the test, and the
    input is saved."""
    import warnings

    old = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(HANG_S)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", gloam.GloamWarning)
            try:
                scene = make()
                renderer._activate()
                w = min(scene.render.width, 48)
                h = min(scene.render.height, 32)
                img = renderer.render(
                    scene, width=w, height=h, samples=min(scene.render.samples, 2)
                )
            except GloamError as exc:
                msg = str(exc)
                assert msg and "\n" not in msg and len(msg) < 1000, msg
                OUTCOMES["error"] += 1
                return "error"
        assert img.shape == (h, w, 3) and img.dtype == np.uint8
        err = renderer.ctx.error
        assert err == "GL_NO_ERROR", err
        OUTCOMES["render"] += 1
        return "render"
    except BaseException:
        OUTCOMES["failure"] += 1
        where = save_failure(kind, payload, suffix)
        print(f"fuzz: failing input saved as {where}", file=sys.stderr)
        raise
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


FUZZ = settings(
    max_examples=N,
    deadline=None,
    derandomize=os.environ.get("GLOAM_FUZZ_RANDOM", "") == "",  # CI: the same inputs each run
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    database=None,
)


@FUZZ
@given(mutated_scene())
def test_fuzz_scene_dicts(_session_renderer, case):
    path, data = case
    payload = json.dumps(data, default=repr).encode()
    outcome(
        _session_renderer,
        lambda: gloam.scene_from_dict(data, source=path.name, base_dir=path.parent),
        "dict",
        payload,
        ".json",
    )


@FUZZ
@given(mutated_scene())
def test_fuzz_scene_files(_session_renderer, tmp_path_factory, case):
    path, data = case
    text = toml_text(path, data)
    if text is None:
        return
    f = tmp_path_factory.mktemp("fz") / "scene.toml"
    text = text.replace('= "assets/', f'= "{path.parent}/assets/')
    f.write_text(text)
    outcome(_session_renderer, lambda: gloam.load_scene(f), "toml", text.encode(), ".toml")


@FUZZ
@given(damaged_toml())
def test_fuzz_damaged_toml(_session_renderer, tmp_path_factory, case):
    path, raw = case
    f = tmp_path_factory.mktemp("fz") / "scene.toml"
    f.write_bytes(raw.replace(b'= "assets/', f'= "{path.parent}/assets/'.encode()))
    outcome(_session_renderer, lambda: gloam.load_scene(f), "bytes", raw, ".toml")


@FUZZ
@given(st.one_of(st.text(max_size=300), st.binary(max_size=300).map(lambda b: b.decode("latin-1"))))
def test_fuzz_garbage_text(_session_renderer, tmp_path_factory, text):
    f = tmp_path_factory.mktemp("fz") / "scene.toml"
    f.write_bytes(text.encode("utf-8", "surrogatepass"))
    outcome(_session_renderer, lambda: gloam.load_scene(f), "text", f.read_bytes(), ".toml")


@FUZZ
@given(broken_file())
def test_fuzz_broken_files(_session_renderer, tmp_path_factory, case):
    suffix, data = case
    folder = tmp_path_factory.mktemp("fz")
    f = folder / f"broken{suffix}"
    f.write_bytes(data)
    key, _ = BROKEN_KEYS[suffix]
    scene: dict = {
        "render": {"width": 48, "height": 32, "samples": 1},
        "lights": [{"type": "point", "position": [2, 3, 2], "intensity": 10}],
        "objects": [{"mesh": "sphere"}],
    }
    if key == "mesh":
        scene["objects"] = [{"mesh": str(f), "fit": 1}]
    elif key == "environment":
        scene["environment"] = {"map": str(f)}
        scene["objects"][0]["material"] = {"reflect": 1.0}
    else:
        scene["objects"][0]["material"] = {key: str(f)}
    outcome(_session_renderer, lambda: gloam.scene_from_dict(scene, base_dir=folder), "file",
            data, suffix)  # fmt: skip


@pytest.mark.parametrize("case", sorted(CASES.glob("*")) if CASES.is_dir() else [], ids=str)
def test_saved_fuzz_cases_replay(_session_renderer, tmp_path, case):
    """Inputs an earlier fuzzing run found failing, kept as regression cases."""
    if case.suffix in BROKEN_KEYS:  # a broken mesh or image file, placed as the fuzzer did
        return test_fuzz_broken_files.hypothesis.inner_test(
            _session_renderer, _Factory(tmp_path), (case.suffix, case.read_bytes())
        )
    if case.suffix == ".json":
        data = json.loads(case.read_text())
        make = lambda: gloam.scene_from_dict(data, source=case.name, base_dir=EXAMPLES)  # noqa: E731
    else:
        f = tmp_path / "scene.toml"
        f.write_bytes(case.read_bytes().replace(b'= "assets/', f'= "{EXAMPLES}/assets/'.encode()))
        make = lambda: gloam.load_scene(f)  # noqa: E731
    outcome(_session_renderer, make, "case", case.read_bytes(), case.suffix)


class _Factory:
    """tmp_path_factory's mktemp over one folder (replaying a saved case)."""

    def __init__(self, root: Path) -> None:
        self.root, self.n = root, 0

    def mktemp(self, name: str) -> Path:
        self.n += 1
        (self.root / f"{name}{self.n}").mkdir()
        return self.root / f"{name}{self.n}"


def test_fuzz_outcomes_reported():
    """Prints the outcome counts of this run's fuzzing (run with -s to see them)."""
    total = sum(OUTCOMES.values())
    print(f"\nfuzz outcomes: {dict(OUTCOMES)} of {total} inputs")
    assert OUTCOMES["failure"] == 0
    assert math.isfinite(total)
