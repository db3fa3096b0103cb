"""Each input the reliability fuzzing run found ending in a traceback or a wrong
image (issue: reliability): now a one-line GloamError, exit 2 from the CLI, and
no output file."""

from __future__ import annotations

import base64
import json
import os
import struct
import zlib
from pathlib import Path

import numpy as np
import pytest

import gloam
from gloam.cli import main
from gloam.errors import GloamError

from .conftest import ASSETS

BASE = """[camera]
position = [0, 2, 5]
target = [0, 0, 0]
[[lights]]
type = "point"
position = [2, 4, 2]
intensity = 20
"""
SPHERE = '[[objects]]\nmesh = "sphere"\n'
CUBE_MAP = str(ASSETS / "cubemap" / "humus")


def cli_error(tmp_path: Path, capsys, text: str, *extra: str) -> str:
    """Render ``text`` as a scene file through the CLI: the one-line error it
    must give (exit 2, nothing written)."""
    scene = tmp_path / "s.toml"
    scene.write_text(text)
    out = tmp_path / "out" / "o.png"
    out.parent.mkdir(exist_ok=True)
    rc = main(["render", str(scene), "-o", str(out), "--width", "48", "--height", "32", *extra])
    err = capsys.readouterr().err.strip()
    assert rc == 2, err
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("gloam: error: "), err
    assert "Traceback" not in err
    assert not list(out.parent.iterdir())  # no output, no temporary left
    return lines[0]


# --- 1. nesting ------------------------------------------------------------------


def test_deeply_nested_toml(tmp_path, capsys):
    msg = cli_error(tmp_path, capsys, "a = " + "[" * 500 + "]" * 500 + "\n" + BASE + SPHERE)
    assert "nested too deeply" in msg


def test_deeply_nested_dict():
    data: dict = {}
    node = data
    for _ in range(3000):
        node["a"] = {}
        node = node["a"]
    with pytest.raises(GloamError, match="nested too deeply|unknown key"):
        gloam.scene_from_dict(data)


# --- 2. path components over 255 bytes -------------------------------------------


@pytest.mark.parametrize("where", ["mesh", "texture"])
def test_name_too_long(tmp_path, capsys, where):
    name = "x" * 300
    text = (
        BASE + f'[[objects]]\nmesh = "{name}.obj"\n'
        if where == "mesh"
        else BASE + SPHERE + f'[objects.material]\ntexture = "{name}.png"\n'
    )
    msg = cli_error(tmp_path, capsys, text)
    assert "cannot use the path" in msg and "File name too long" in msg
    assert len(msg) < 500  # the 300-byte name is clipped


def test_fifo_is_not_opened(tmp_path, capsys):
    fifo = tmp_path / "pipe.png"
    os.mkfifo(fifo)
    msg = cli_error(tmp_path, capsys, BASE + SPHERE + f'[objects.material]\ntexture = "{fifo}"\n')
    assert "not a regular file" in msg


# --- 3 and 12. image sizes: the GL's maximum texture size, not Pillow's bomb limit ---


def png_header(path: Path, w: int, h: int) -> Path:
    """A PNG whose header says w x h (its data is one row: decoding would fail)."""

    def chunk(tag: bytes, data: bytes) -> bytes:
        crc = zlib.crc32(tag + data) & 0xFFFFFFFF
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", crc)

    ihdr = struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)
    idat = zlib.compress(b"\0" * (3 * min(w, 64) + 1))
    path.write_bytes(
        b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", idat) + chunk(b"IEND", b"")
    )
    return path


def test_decompression_bomb_is_refused_by_the_gl_limit(tmp_path, capsys):
    bomb = png_header(tmp_path / "bomb.png", 30000, 30000)
    msg = cli_error(tmp_path, capsys, BASE + SPHERE + f'[objects.material]\ntexture = "{bomb}"\n')
    assert "30000x30000" in msg and "GL_MAX_TEXTURE_SIZE" in msg


def test_texture_wider_than_the_gl_allows(tmp_path, capsys, renderer):
    side = renderer.max_texture_size + 1
    from PIL import Image

    wide = tmp_path / "wide.png"
    Image.new("RGB", (side, 1), (200, 10, 10)).save(wide)
    msg = cli_error(tmp_path, capsys, BASE + SPHERE + f'[objects.material]\ntexture = "{wide}"\n')
    assert f"{side}x1" in msg and "GL_MAX_TEXTURE_SIZE" in msg


def test_image_over_pillows_warning_limit_reads_without_a_warning(tmp_path, recwarn):
    """Pillow warns over 89 M pixels (a multi-line warning on stderr); gloam's limit
    is the texture size, and the header is checked before decoding."""
    from gloam.images import open_image

    big = png_header(tmp_path / "big.png", 16000, 6000)  # 96 M pixels
    with open_image(big) as im:
        assert im.size == (16000, 6000)
    assert not [w for w in recwarn if "DecompressionBomb" in type(w.message).__name__]


# --- 4. the .hdr reader -------------------------------------------------------------

HDR_HEAD = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n"


@pytest.mark.parametrize(
    "resolution, data, expected",
    [
        (b"-Y 8 +X 8", b"\x01\x02", "truncated .hdr data"),
        (b"-Y abc +X 8", b"", "unsupported .hdr resolution line"),
        (b"-Y -4 +X 8", b"", "unsupported .hdr resolution line"),
        (b"-Y 100000 +X 100000", b"", "the image is 100000x100000"),
        (b"-Y 0 +X 0", b"", "the image is 0x0"),
        (b"-Y 2 +X 8", b"\x02\x02\x00\x08" + b"\x00" * 60, "truncated or corrupt"),  # empty runs
        (b"-Y 1 +X 8", b"\x02\x02\x00\x08" + b"\xff\x01" * 4, "truncated or corrupt"),  # overrun
    ],
)
def test_bad_hdr_files(tmp_path, capsys, resolution, data, expected):
    hdr = tmp_path / "env.hdr"
    hdr.write_bytes(HDR_HEAD + resolution + b"\n" + data)
    msg = cli_error(tmp_path, capsys, BASE + SPHERE + f'[environment]\nmap = "{hdr}"\n')
    assert expected in msg


def test_hdr_reader_still_reads_flat_and_rle(tmp_path):
    from gloam.techniques.envmap.io import read_hdr

    flat = tmp_path / "flat.hdr"
    flat.write_bytes(HDR_HEAD + b"-Y 1 +X 2\n" + bytes([128, 64, 0, 129, 0, 0, 128, 129]))
    assert np.allclose(read_hdr(flat), [[[1.0, 0.5, 0.0], [0.0, 0.0, 1.0]]])
    rle = tmp_path / "rle.hdr"
    chans = b"".join(bytes([128 + 8, v]) for v in (128, 0, 0, 129))  # 8 pixels of (1, 0, 0)
    rle.write_bytes(HDR_HEAD + b"-Y 1 +X 8\n" + b"\x02\x02\x00\x08" + chans)
    assert np.allclose(read_hdr(rle), np.tile([1.0, 0.0, 0.0], (1, 8, 1)))


# --- 5 to 7. mesh files ---------------------------------------------------------------


def test_ply_face_index_out_of_range(tmp_path, capsys):
    ply = tmp_path / "bad.ply"
    ply.write_text(
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
        "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n"
    )
    msg = cli_error(tmp_path, capsys, BASE + f'[[objects]]\nmesh = "{ply}"\n')
    assert "not a valid PLY file" in msg


def triangle_gltf(path: Path, *, tangent=None, matrix=None, uri=None) -> Path:
    """One triangle with normals and UVs; optionally a TANGENT accessor index, a
    node matrix, an external buffer URI."""
    blob = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0) + struct.pack("<9f", *[0, 0, 1] * 3)
    blob += struct.pack("<6f", 0, 0, 1, 0, 0, 1) + struct.pack("<3H", 0, 1, 2) + b"\0\0"
    data_uri = "data:application/octet-stream;base64," + base64.b64encode(blob).decode()
    views = [(0, 36), (36, 36), (72, 24), (96, 6)]
    attrs = {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}
    if tangent is not None:
        attrs["TANGENT"] = tangent
    doc = {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, **({"matrix": matrix} if matrix is not None else {})}],
        "meshes": [{"primitives": [{"attributes": attrs, "indices": 3}]}],
        "buffers": [{"byteLength": len(blob), "uri": uri or data_uri}],
        "bufferViews": [{"buffer": 0, "byteOffset": o, "byteLength": n} for o, n in views],
        "accessors": [
            {
                "bufferView": 0,
                "componentType": 5126,
                "count": 3,
                "type": "VEC3",
                "min": [0, 0, 0],
                "max": [1, 1, 0],
            },
            {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC2"},
            {"bufferView": 3, "componentType": 5123, "count": 3, "type": "SCALAR"},
        ],  # fmt: skip
    }
    path.write_text(json.dumps(doc))
    return path


def test_gltf_tangent_naming_a_missing_accessor(tmp_path):
    from gloam.meshes import gltf_tangents, load_mesh_file

    f = triangle_gltf(tmp_path / "t.gltf", tangent=7)
    assert gltf_tangents(f) == []
    parts = load_mesh_file(f)
    assert parts[0].tangents is None and len(parts[0].indices) == 1


def test_gltf_singular_node_matrix_renders(tmp_path, renderer):
    """A node scaled to 0 along z (a flattened part) renders; its normals come from
    the cofactor matrix (+z stays +z), not from an inverse that does not exist."""
    from gloam.meshes import load_mesh_file

    flat = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1]  # column-major, z scale 0
    f = triangle_gltf(tmp_path / "flat.gltf", matrix=flat)
    part = load_mesh_file(f)[0]
    assert np.allclose(part.normals, [0, 0, 1])
    zero = triangle_gltf(tmp_path / "zero.gltf", matrix=[0] * 16)
    s = gloam.scene_from_dict(
        {"camera": {"position": [0, 0, 3], "target": [0, 0, 0]},
         "lights": [{"type": "point", "position": [1, 1, 3], "intensity": 10}],
         "objects": [{"mesh": str(f)}, {"mesh": str(zero), "position": [1, 0, 0]}]}
    )  # fmt: skip
    img = renderer.render(s, width=32, height=32, samples=1)
    assert img.std() > 1 and renderer.ctx.error == "GL_NO_ERROR"


def test_gltf_buffer_naming_a_fifo(tmp_path, capsys):
    os.mkfifo(tmp_path / "buf.bin")
    f = triangle_gltf(tmp_path / "p.gltf", uri="buf.bin")
    msg = cli_error(tmp_path, capsys, BASE + f'[[objects]]\nmesh = "{f}"\n')
    assert "buf.bin" in msg and "not a regular file" in msg


# --- 8 to 10 and 13. numbers ----------------------------------------------------------


def test_samples_3(tmp_path, capsys):
    msg = cli_error(tmp_path, capsys, BASE + SPHERE + "[render]\nsamples = 3\n")
    assert "render.samples" in msg and "power of two" in msg


@pytest.mark.parametrize(
    "text, key",
    [
        (BASE.replace("intensity = 20", "intensity = nan"), "lights[0].intensity"),
        (BASE.replace("target = [0, 0, 0]", "target = [0, 0, 0]\nfar = inf"), "camera.far"),
        (BASE.replace("target = [0, 0, 0]", "target = [nan, 0, 0]"), "camera.target[0]"),
        (BASE + '[fog]\nmode = "exp"\ndensity = nan\n', "fog.density"),
        (BASE + '[fog]\nmode = "linear"\nend = inf\n', "fog.end"),
        (BASE + f'[environment]\nmap = "{CUBE_MAP}"\nrotation = inf\n', "environment.rotation"),
        (BASE + f'[environment]\nmap = "{CUBE_MAP}"\nintensity = nan\n', "environment.intensity"),
        (BASE + '[[objects]]\nmesh = "sphere"\nposition = [1e309, 0, 0]\n', "objects[0].position"),
        (BASE + '[[objects]]\nmesh = "cube"\nsize = inf\n', "objects[0].size"),
        (BASE + '[[objects]]\nmesh = "sphere"\nscale = nan\n', "objects[0].scale"),
    ],
)
def test_non_finite_numbers_are_rejected_everywhere(tmp_path, capsys, text, key):
    msg = cli_error(tmp_path, capsys, text + (SPHERE if "objects" not in key else ""))
    assert key in msg and "expected a finite number" in msg


def test_non_finite_from_python_is_rejected_too():
    with pytest.raises(GloamError, match="finite"):
        gloam.Camera(position=(0, 1, float("nan")))
    s = gloam.scene_from_dict({"objects": [{"mesh": "sphere"}]})
    with pytest.raises(GloamError, match="finite"):
        s.objects[0].position = (0.0, float("inf"), 0.0)


@pytest.mark.parametrize(
    "text, key",
    [
        (BASE.replace("position = [0, 2, 5]", "position = [0, 2, 1e300]"), "camera.position[2]"),
        (BASE.replace("position = [2, 4, 2]", "position = [0, 1e20, 0]"), "lights[0].position[1]"),
        (
            '[[lights]]\ntype = "directional"\ndirection = [1e308, -1e308, 0]\n',
            "lights[0].direction[0]",
        ),
    ],
)
def test_huge_numbers_are_rejected(tmp_path, capsys, text, key):
    msg = cli_error(tmp_path, capsys, text + SPHERE)
    assert key in msg and "within +-1e+12" in msg


def test_degenerate_but_valid_vectors_render(renderer):
    """Tiny vectors that pass validation normalize (scaled before the norm)."""
    s = gloam.scene_from_dict(
        {"camera": {"position": [0, 2, 5], "target": [0, 0, 0], "up": [1e-300, 0, 0]},
         "lights": [{"type": "directional", "direction": [1e-300, -1e-300, 0],
                     "shadow": {"filter": "pcf"}},
                    {"type": "point", "position": [0, 1e11, 0], "intensity": 1e12,
                     "shadow": {"filter": "pcf"}}],
         "objects": [{"mesh": "plane", "size": 4}, {"mesh": "sphere"}]}
    )  # fmt: skip
    img = renderer.render(s, width=32, height=24, samples=1)
    assert np.isfinite(img).all() and img.std() > 1
    assert renderer.ctx.error == "GL_NO_ERROR"


# --- 11. framebuffer limits ----------------------------------------------------------


def test_framebuffer_over_the_memory_limit_fails_before_work(tmp_path, capsys):
    msg = cli_error(tmp_path, capsys, BASE + SPHERE + "[render]\nsamples = 2\n",
                    "--width", "16384", "--height", "16384")  # fmt: skip
    assert "16384x16384" in msg and "GiB" in msg and "GLOAM_MAX_TARGET_MB" in msg


def test_aov_buffers_over_the_memory_limit(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("GLOAM_MAX_TARGET_MB", "0.03")  # 48x32: colour 12 KB, AOVs 86 KB
    msg = cli_error(tmp_path, capsys, BASE + SPHERE, "--aov", "depth", "--samples", "1")
    assert "AOV buffers" in msg


def test_a_framebuffer_the_gl_refuses_is_a_gloam_error(renderer, monkeypatch):
    import moderngl

    def refuse(*a, **k):
        raise moderngl.Error("the framebuffer is not complete (INCOMPLETE_ATTACHMENT)")

    monkeypatch.setattr(renderer.ctx, "depth_renderbuffer", refuse)
    s = gloam.scene_from_dict({"lights": [{"type": "ambient"}], "objects": [{"mesh": "sphere"}]})
    with pytest.raises(GloamError, match="cannot allocate a 37x23 framebuffer"):
        renderer.render(s, width=37, height=23, samples=1)
    monkeypatch.undo()
    assert renderer.render(s, width=37, height=23, samples=1).shape == (23, 37, 3)


# --- long keys -----------------------------------------------------------------------


def test_long_keys_and_values_are_clipped_in_messages(tmp_path, capsys):
    msg = cli_error(tmp_path, capsys, BASE + SPHERE + "k" * 70000 + " = 1\n")
    assert "unknown key" in msg and "(70000 characters)" in msg and len(msg) < 300
    msg = cli_error(
        tmp_path, capsys, BASE + '[[objects]]\nmesh = "sphere"\nfit = "' + "v" * 5000 + '"\n'
    )
    assert len(msg) < 300


# --- 14. GLOAM_DEBUG: glGetError after every pass ------------------------------------


def test_debug_mode_names_the_pass_that_left_a_gl_error(monkeypatch):
    monkeypatch.setenv("GLOAM_DEBUG", "1")
    s = gloam.scene_from_dict({"lights": [{"type": "ambient"}], "objects": [{"mesh": "sphere"}]})
    with gloam.Renderer() as r:
        assert r.debug
        r.render(s, width=16, height=16, samples=1)  # a clean frame passes every check
        r._activate()
        r.ctx.disable_direct(0xFFFF)  # glDisable(invalid enum): GL_INVALID_ENUM
        with pytest.raises(gloam.GLStateError, match="GL_INVALID_ENUM after the previous pass"):
            r.render(s, width=16, height=16, samples=1)
        assert r.ctx.error == "GL_NO_ERROR"  # the check consumed it


def test_debug_mode_is_off_by_default(monkeypatch):
    monkeypatch.delenv("GLOAM_DEBUG", raising=False)
    with gloam.Renderer() as r:
        assert not r.debug


# --- 16 to 18. lifetime ----------------------------------------------------------------


def test_a_renderer_dropped_without_close_is_released_with_a_warning(monkeypatch):
    import gc

    import moderngl

    import gloam.renderer as gr

    monkeypatch.setattr(gr, "_warned_unclosed", [False])
    r = gloam.Renderer()
    ctx = r.ctx
    with pytest.warns(ResourceWarning, match="not closed"):
        del r
        gc.collect()
    assert isinstance(ctx.mglo, moderngl.InvalidObject)  # the context is gone
    with warnings_as_errors():  # once per process, as promised
        r2 = gloam.Renderer()
        del r2
        gc.collect()


class warnings_as_errors:
    def __enter__(self):
        import warnings

        self.cm = warnings.catch_warnings()
        self.cm.__enter__()
        warnings.simplefilter("error")

    def __exit__(self, *exc):
        self.cm.__exit__(*exc)


def test_closed_renderers_warn_nothing(recwarn):
    import gc

    for _ in range(3):
        with gloam.Renderer():
            pass
    gc.collect()
    assert not [w for w in recwarn if issubclass(w.category, ResourceWarning)]


def test_render_targets_are_bounded(renderer):
    from gloam.renderer import MAX_TARGETS

    s = gloam.scene_from_dict({"lights": [{"type": "ambient"}], "objects": [{"mesh": "sphere"}]})
    for k in range(3 * MAX_TARGETS):
        renderer.render(s, width=16 + k, height=12, samples=1)
        renderer.render_aovs(s, ["depth"], width=16 + k, height=12)
    assert len(renderer._targets) <= MAX_TARGETS
    assert len(renderer._float_targets) <= MAX_TARGETS
    img = renderer.render(s, width=16, height=12, samples=1)  # an evicted size comes back
    assert img.shape == (12, 16, 3) and renderer.ctx.error == "GL_NO_ERROR"


def test_a_renderer_used_from_another_thread_is_a_clear_error(renderer):
    import threading

    s = gloam.scene_from_dict({"lights": [{"type": "ambient"}], "objects": [{"mesh": "sphere"}]})
    renderer.render(s, width=8, height=8, samples=1)  # warm
    caught: list = []

    def work() -> None:
        try:
            renderer.render(s, width=8, height=8, samples=1)
        except Exception as exc:  # noqa: BLE001 - the test inspects it
            caught.append(exc)

    t = threading.Thread(target=work)
    t.start()
    t.join()
    assert len(caught) == 1 and isinstance(caught[0], GloamError)
    assert "another thread" in str(caught[0])
    renderer._activate()
    assert renderer.render(s, width=8, height=8, samples=1).shape == (8, 8, 3)


def test_one_renderer_per_thread_works():
    import threading

    s = gloam.scene_from_dict(
        {"lights": [{"type": "point", "position": [1, 2, 3], "intensity": 10}],
         "objects": [{"mesh": "sphere"}]}
    )  # fmt: skip
    images: list = []

    def work() -> None:
        with gloam.Renderer() as r:
            images.append(r.render(s, width=24, height=16, samples=1))

    threads = [threading.Thread(target=work) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(images) == 2 and np.array_equal(images[0], images[1]) and images[0].std() > 1


# --- 19. temporaries of killed runs, AOV sets --------------------------------------------


def test_stale_temporaries_are_removed_and_live_ones_kept(tmp_path):
    import subprocess
    import sys

    from gloam.images import write_image

    out = tmp_path / "o.png"
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True, check=True).stdout.strip()  # fmt: skip
    stale = tmp_path / f".o.png.{dead}.abcd1234.tmp"
    legacy = tmp_path / ".o.png.k2j3h4_x.tmp"  # the naming of earlier versions
    live = tmp_path / f".o.png.{os.getppid()}.zzzz.tmp"  # a live process's write
    other = tmp_path / f".other.png.{dead}.abcd.tmp"
    for f in (stale, legacy, live, other):
        f.write_bytes(b"partial")
    write_image(out, np.zeros((2, 2, 3), np.uint8))
    assert out.is_file() and not stale.exists() and not legacy.exists()
    assert live.exists() and other.exists()


def test_the_colour_image_is_written_after_its_aovs(tmp_path, capsys):
    scene = tmp_path / "s.toml"
    scene.write_text(BASE + SPHERE)
    out = tmp_path / "o.png"
    rc = main(["render", str(scene), "-o", str(out), "--width", "24", "--height", "16",
               "--aov", "depth,normal"])  # fmt: skip
    assert rc == 0, capsys.readouterr().err
    aovs = [tmp_path / f"o.{n}.{e}" for n in ("depth", "normal") for e in ("npy", "png")]
    assert all(f.is_file() for f in aovs)
    assert out.stat().st_mtime_ns >= max(f.stat().st_mtime_ns for f in aovs)
    from gloam.outputs import write_outputs

    written = write_outputs(tmp_path / "w.png", np.zeros((2, 2, 3), np.uint8),
                            {"depth": np.ones((2, 2), np.float32)})  # fmt: skip
    assert written[-1] == tmp_path / "w.png"


# --- 15. animations stream their frames -----------------------------------------------


@pytest.mark.parametrize("suffix", [".gif", ".mp4"])
def test_animation_memory_is_flat_in_the_number_of_frames(renderer, tmp_path, suffix):
    """Peak Python memory (tracemalloc: numpy arrays included) of an animation
    with 3x the frames grows by less than two frames' worth (320x240x3 = 230 KB
    a frame): frames go to the encoder (MP4) or to spooled files (GIF), not a list."""
    import tracemalloc

    from gloam.animation import animate

    s = gloam.scene_from_dict(
        {"lights": [{"type": "point", "position": [2, 3, 2], "intensity": 20}],
         "objects": [{"mesh": "plane", "size": 4}, {"mesh": "cube", "position": [0, 0.5, 0]}]}
    )  # fmt: skip
    peaks = []
    for n in (6, 18):
        tracemalloc.start()
        animate(renderer, s, str(tmp_path / f"a{n}{suffix}"), frames=n, orbit=90,
                width=320, height=240, samples=1)  # fmt: skip
        peaks.append(tracemalloc.get_traced_memory()[1])
        tracemalloc.stop()
    assert peaks[1] - peaks[0] < 2 * 320 * 240 * 3, peaks
