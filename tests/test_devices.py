"""GPU choice: EGL device listing, selection (explicit, GLOAM_DEVICE,
CUDA_VISIBLE_DEVICES), GLOAM_REQUIRE_GPU, and one-line errors.

On this CPU machine EGL lists Mesa's software device only; the multi-GPU rules
are tested on fake device tables."""

from __future__ import annotations

import numpy as np
import pytest

import gloam
from gloam import devices as dv
from gloam.cli import main
from gloam.context import open_context
from gloam.errors import GLUnavailableError

from .conftest import REPO

SMALL = ["--width", "64", "--height", "48", "--samples", "1"]

MESA_SW = "EGL_MESA_device_software EGL_EXT_device_drm_render_node"
MESA_HW = "EGL_EXT_device_drm EGL_EXT_device_drm_render_node"
NV = "EGL_NV_device_cuda EGL_EXT_device_drm"


def nvidia(index, cuda=None, drm=None):
    return dv.Device(index, drm, False, cuda, NV)


def software(index):
    return dv.Device(index, None, True, None, MESA_SW)


def mesa_gpu(index, drm="/dev/dri/card1"):
    return dv.Device(index, drm, False, None, MESA_HW)


# --- on this machine ------------------------------------------------------------


def test_listing_has_the_software_device():
    found = dv.enumerate_devices(probe=True)
    assert found, "EGL device enumeration found nothing"
    soft = [d for d in found if d.software]
    assert soft, [d.label for d in found]
    assert soft[0].renderer and dv.is_software(soft[0].renderer)
    assert soft[0].version and "Core" in soft[0].version


def _image(**kw):
    scene = gloam.load_scene(REPO / "examples" / "reference.toml")
    return gloam.render(scene, width=64, height=48, samples=1, **kw)


def test_selecting_the_software_device_renders_the_same_image(monkeypatch):
    monkeypatch.delenv("GLOAM_DEVICE", raising=False)
    soft = next(d for d in dv.enumerate_devices(probe=False) if d.software)
    default = _image()
    chosen = _image(device=soft.index)
    assert np.array_equal(default, chosen)
    monkeypatch.setenv("GLOAM_DEVICE", str(soft.index))
    assert np.array_equal(default, _image())
    with gloam.Renderer(device=soft.index) as r:
        assert r.selection.index == soft.index
        assert r.info()["device"].startswith(f"device {soft.index}")


def test_an_index_out_of_range_is_a_one_line_error(capsys):
    n = len(dv.enumerate_devices(probe=False))
    with pytest.raises(GLUnavailableError) as err:
        gloam.Renderer(device=n + 3)
    msg = str(err.value)
    assert "\n" not in msg and f"device {n + 3}" in msg and "devices: 0:" in msg
    assert main(["info", "--device", str(n + 3)]) == 2
    out = capsys.readouterr().err.strip().splitlines()
    assert len(out) == 1 and "no such EGL device" in out[0]


def test_a_bad_gloam_device_is_a_clean_error(monkeypatch, capsys):
    monkeypatch.setenv("GLOAM_DEVICE", "gpu0")
    with pytest.raises(GLUnavailableError, match="GLOAM_DEVICE: expected a device index"):
        gloam.Renderer()
    assert main(["info", "-q"]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1


def test_require_gpu_fails_cleanly_on_llvmpipe(monkeypatch, tmp_path, capsys):
    if not all(d.software for d in dv.enumerate_devices(probe=True)):
        pytest.fail("this machine has a hardware EGL device: run the GPU check instead")
    monkeypatch.setenv("GLOAM_REQUIRE_GPU", "1")
    with pytest.raises(GLUnavailableError, match="a GPU is required") as err:
        gloam.Renderer()
    assert "\n" not in str(err.value) and "llvmpipe" in str(err.value)
    monkeypatch.delenv("GLOAM_REQUIRE_GPU")
    with pytest.raises(GLUnavailableError, match="software renderer"):
        gloam.Renderer(require_gpu=True)
    out = tmp_path / "demo.png"
    assert main(["demo", "-o", str(out), *SMALL, "--require-gpu"]) == 2
    assert not out.exists() and not list(tmp_path.iterdir())
    err_lines = capsys.readouterr().err.strip().splitlines()
    assert len(err_lines) == 1 and "--require-gpu" in err_lines[0]
    import os

    assert "GLOAM_REQUIRE_GPU" not in os.environ  # the option does not leak out of main()
    assert main(["demo", "-o", str(out), *SMALL, "-q"]) == 0


def test_info_devices_lists_and_marks_the_choice(capsys):
    assert main(["info", "--devices"]) == 0
    text = capsys.readouterr().out
    assert "software" in text and "llvmpipe" in text
    assert "* the device gloam picks here:" in text
    assert main(["info", "--devices", "--json"]) == 0
    import json

    data = json.loads(capsys.readouterr().out)
    assert data["devices"][0]["index"] == 0 and "device" in data


def test_device_selection_needs_egl(monkeypatch):
    with pytest.raises(GLUnavailableError, match="needs the egl backend"):
        open_context("x11", device=0)


def test_every_rendering_command_takes_the_device_options():
    from gloam.cli import build_parser

    p = build_parser()
    for argv in (
        ["render", "s.toml", "-o", "x.png"],
        ["demo"],
        ["animate", "s.toml", "-o", "x.mp4"],
        ["compare", "s.toml", "-o", "x.png"],
        ["envmap", "capture", "s.toml", "--at", "0,0,0", "-o", "x.png"],
        ["envmap", "convert", "x.png", "--to", "cross", "-o", "y.png"],
        ["view", "s.toml"],
        ["info"],
    ):
        args = p.parse_args([*argv, "--device", "1", "--require-gpu"])
        assert args.device == 1 and args.require_gpu, argv


# --- the rules, on fake device tables ---------------------------------------------


def test_default_prefers_hardware_then_software():
    assert dv.choose([software(0), mesa_gpu(1)], env={})[0] == 1
    assert dv.choose([software(0)], env={})[0] == 0
    failed = mesa_gpu(1)
    failed.error = "no GL 3.3"
    assert dv.choose([software(0), failed], env={})[0] == 0
    assert dv.choose([], env={}) == (None, "EGL lists no devices: the default display")
    assert dv.fallbacks([software(0), mesa_gpu(1), nvidia(2)], 1) == [2, 0]


def test_explicit_choice_wins_over_cuda_visible_devices():
    table = [nvidia(0, cuda=1), nvidia(1, cuda=0), software(2)]
    env = {"CUDA_VISIBLE_DEVICES": "1", "GLOAM_DEVICE": "2"}
    assert dv.choose(table, env=env)[0] == 2
    assert dv.choose(table, requested=0, env=env)[0] == 0
    with pytest.raises(GLUnavailableError, match="device 5: no such EGL device"):
        dv.choose(table, requested=5, env={})


def test_cuda_mapping_by_egl_cuda_device_nv():
    # EGL's order differs from CUDA's; the driver reports each device's CUDA
    # ordinal in this process (CUDA_VISIBLE_DEVICES applied): the first visible
    # GPU is CUDA device 0, wherever EGL lists it.
    table = [software(0), nvidia(1, cuda=None), nvidia(2, cuda=0), nvidia(3, cuda=None)]
    index, why = dv.choose(table, env={"CUDA_VISIBLE_DEVICES": "2"}, gpus=[])
    assert index == 2 and "EGL_CUDA_DEVICE_NV" in why
    # Ray gives each GPU worker its GPU this way
    table = [nvidia(0, cuda=1), nvidia(1, cuda=0)]
    assert dv.choose(table, env={"CUDA_VISIBLE_DEVICES": "1,0"})[0] == 1


def test_cuda_mapping_by_pci_bus_id(monkeypatch):
    pci = {"/dev/dri/card1": "0000:3b:00.0", "/dev/dri/card2": "0000:86:00.0"}
    monkeypatch.setattr(dv, "drm_pci_address", lambda drm: pci.get(drm))
    table = [software(0), nvidia(1, drm="/dev/dri/card2"), nvidia(2, drm="/dev/dri/card1")]
    smi = "0, GPU-aaaa-1111, 00000000:3B:00.0\n1, GPU-bbbb-2222, 00000000:86:00.0\n"
    gpus = dv.nvidia_smi_gpus(run=lambda: smi)
    assert gpus[0] == {"index": 0, "uuid": "GPU-aaaa-1111", "pci": "0000:3b:00.0"}
    index, why = dv.choose(table, env={"CUDA_VISIBLE_DEVICES": "0"}, gpus=gpus)
    assert index == 2 and "PCI bus id 0000:3b:00.0" in why
    assert dv.choose(table, env={"CUDA_VISIBLE_DEVICES": "1"}, gpus=gpus)[0] == 1
    assert dv.choose(table, env={"CUDA_VISIBLE_DEVICES": "GPU-bbbb"}, gpus=gpus)[0] == 1


def test_cuda_mapping_by_nvidia_order_without_attributes():
    table = [software(0), nvidia(1), nvidia(2), nvidia(3)]
    index, why = dv.choose(table, env={"CUDA_VISIBLE_DEVICES": "2,0"}, gpus=[])
    assert index == 3 and "NVIDIA EGL device number 2" in why
    # an ordinal past the GPUs there are: the ordinary default
    assert dv.choose(table, env={"CUDA_VISIBLE_DEVICES": "7"}, gpus=[])[0] == 1


def test_cuda_visible_devices_parsing():
    assert dv.cuda_visible({}) is None
    assert dv.cuda_visible({"CUDA_VISIBLE_DEVICES": ""}) == []
    assert dv.cuda_visible({"CUDA_VISIBLE_DEVICES": "3, 1"}) == ["3", "1"]
    assert dv.cuda_visible({"CUDA_VISIBLE_DEVICES": "2,-1,0"}) == ["2"]
    assert dv.cuda_visible({"CUDA_VISIBLE_DEVICES": "GPU-1a2b"}) == ["GPU-1a2b"]


def test_hidden_gpus_keep_the_process_off_them():
    # Ray's CPU-only workers get CUDA_VISIBLE_DEVICES="": render in software
    table = [nvidia(0, cuda=None), software(1)]
    index, why = dv.choose(table, env={"CUDA_VISIBLE_DEVICES": ""})
    assert index == 1 and "hides every GPU" in why
    assert dv.choose(table, env={})[0] == 0


def test_a_failing_default_device_falls_back_with_a_warning(monkeypatch):
    import moderngl

    real = moderngl.create_context
    soft = next(d for d in dv.enumerate_devices(probe=False) if d.software)
    fake = [mesa_gpu(soft.index + 1), *dv.enumerate_devices(probe=False)]
    fake.sort(key=lambda d: d.index)
    monkeypatch.setattr(dv, "enumerate_devices", lambda probe=False: fake)

    def create(**kw):
        if kw.get("device_index") == soft.index + 1:
            raise RuntimeError("eglInitialize failed (0x3001)")
        return real(**kw)

    monkeypatch.setattr(moderngl, "create_context", create)
    with pytest.warns(gloam.GloamWarning, match="no OpenGL 3.3 context on the chosen device"):
        ctx, sel = open_context()
    try:
        assert sel.index == soft.index and "eglInitialize failed" in sel.why
    finally:
        ctx.release()
    # asked for by index: no fall-back, a one-line error naming the devices
    with pytest.raises(GLUnavailableError, match=r"eglInitialize failed.*devices: 0:") as err:
        open_context(device=soft.index + 1)
    assert "\n" not in str(err.value)
