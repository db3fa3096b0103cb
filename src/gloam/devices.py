"""EGL devices: which GPUs (and software renderers) headless rendering can use,
and which one gloam picks.

Headless EGL (``EGL_EXT_device_enumeration``) lists every device a driver offers:
NVIDIA GPUs, Mesa's hardware drivers (a DRM device file each) and Mesa's
software renderer (llvmpipe, ``EGL_MESA_device_software``). Left to itself, a
context goes to device 0, which may be the software one on a machine with a GPU.
gloam picks, in order:

1. an explicit choice: ``Renderer(device=N)``, ``--device N`` or ``GLOAM_DEVICE=N``;
2. when ``CUDA_VISIBLE_DEVICES`` restricts the GPUs (CUDA, and Ray, which sets it
   for every worker it gives GPUs), the EGL device of the first visible GPU:
   the device whose ``EGL_CUDA_DEVICE_NV`` is that CUDA ordinal, else the k-th
   NVIDIA device in EGL's order (see :func:`cuda_device_for`);
3. the first hardware device; 4. the software device.

``GLOAM_REQUIRE_GPU=1`` (``--require-gpu``) makes a software renderer an error.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
from dataclasses import dataclass

from .errors import GLUnavailableError

EGL_EXTENSIONS = 0x3055
EGL_DRM_DEVICE_FILE_EXT = 0x3233
EGL_CUDA_DEVICE_NV = 0x323A
SOFTWARE_NAMES = ("llvmpipe", "softpipe", "swrast", "software")


@dataclass
class Device:
    index: int
    drm: str | None  # the DRM device file, or None (NVIDIA's, the software device)
    software: bool
    cuda: int | None  # EGL_CUDA_DEVICE_NV
    extensions: str = ""
    renderer: str | None = None  # GL_RENDERER of a context on it (probe)
    version: str | None = None  # GL_VERSION
    error: str | None = None  # why no GL 3.3 core context could be made on it

    @property
    def label(self) -> str:
        where = "software" if self.software else (self.drm or "hardware")
        what = [w for w in (self.renderer or self.error,) if w]
        if self.cuda is not None:
            what.append(f"CUDA {self.cuda}")
        return f"{self.index}: {where}" + (f" ({', '.join(what)})" if what else "")


def _egl():
    name = ctypes.util.find_library("EGL") or "libEGL.so.1"
    try:
        return ctypes.CDLL(name)
    except OSError:
        return None


def enumerate_devices(probe: bool = True) -> list[Device]:
    """Every EGL device (empty without EGL device enumeration); ``probe``: make a
    GL context on each to read its renderer and version."""
    egl = _egl()
    if egl is None:
        return []
    egl.eglGetProcAddress.restype = ctypes.c_void_p
    egl.eglGetProcAddress.argtypes = [ctypes.c_char_p]
    query_devices = egl.eglGetProcAddress(b"eglQueryDevicesEXT")
    query_string = egl.eglGetProcAddress(b"eglQueryDeviceStringEXT")
    query_attrib = egl.eglGetProcAddress(b"eglQueryDeviceAttribEXT")
    if not query_devices or not query_string:
        return []
    QueryDevices = ctypes.CFUNCTYPE(
        ctypes.c_uint, ctypes.c_int, ctypes.POINTER(ctypes.c_void_p), ctypes.POINTER(ctypes.c_int)
    )(query_devices)
    QueryString = ctypes.CFUNCTYPE(ctypes.c_char_p, ctypes.c_void_p, ctypes.c_int)(query_string)
    attrib_type = ctypes.CFUNCTYPE(
        ctypes.c_uint, ctypes.c_void_p, ctypes.c_int, ctypes.POINTER(ctypes.c_long)
    )
    QueryAttrib = attrib_type(query_attrib) if query_attrib else None
    n = ctypes.c_int(0)
    if not QueryDevices(0, None, ctypes.byref(n)) or n.value <= 0:
        return []
    handles = (ctypes.c_void_p * n.value)()
    QueryDevices(n.value, handles, ctypes.byref(n))
    out = []
    for i in range(n.value):
        ext = (QueryString(handles[i], EGL_EXTENSIONS) or b"").decode(errors="replace")
        names = ext.split()
        drm = None
        if "EGL_EXT_device_drm" in names:
            drm = QueryString(handles[i], EGL_DRM_DEVICE_FILE_EXT)
        cuda = None
        if QueryAttrib is not None and "EGL_NV_device_cuda" in names:
            value = ctypes.c_long(0)
            if QueryAttrib(handles[i], EGL_CUDA_DEVICE_NV, ctypes.byref(value)):
                cuda = int(value.value)
        software = "EGL_MESA_device_software" in names
        out.append(Device(i, drm.decode() if drm else None, software, cuda, ext))
    if probe:
        for d in out:
            _probe(d)
    return out


def _probe(d: Device) -> None:
    import moderngl

    try:
        ctx = moderngl.create_context(standalone=True, backend="egl", device_index=d.index,
                                      require=330)  # fmt: skip
    except Exception as exc:  # glcontext raises plain exceptions
        d.error = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
        return
    try:
        d.renderer = str(ctx.info.get("GL_RENDERER", "?"))
        d.version = str(ctx.info.get("GL_VERSION", "?"))
        if any(s in d.renderer.lower() for s in SOFTWARE_NAMES):
            d.software = True
    finally:
        ctx.release()


def cuda_visible(env=None) -> list[str] | None:
    """The GPUs ``CUDA_VISIBLE_DEVICES`` lets this process use, as written
    (ordinals such as ``"2"`` or UUIDs such as ``"GPU-8f..."``); None: no
    restriction; [] when it hides every GPU. Like CUDA, stops at the first
    invalid entry (a negative ordinal)."""
    env = os.environ if env is None else env
    raw = env.get("CUDA_VISIBLE_DEVICES")
    if raw is None:
        return None
    out = []
    for part in raw.split(","):
        part = part.strip()
        if not part:
            continue
        if part.lstrip("-").isdigit() and int(part) < 0:
            break
        out.append(part)
    return out


def _is_nvidia(d: Device) -> bool:
    return "EGL_NV_device_cuda" in d.extensions.split() or "NVIDIA" in (d.renderer or "").upper()


def drm_pci_address(drm: str | None) -> str | None:
    """The PCI address (``0000:3b:00.0``) of a DRM device file, from sysfs."""
    if not drm:
        return None
    link = os.path.join("/sys/class/drm", os.path.basename(drm), "device")
    try:
        return _normal_pci(os.path.basename(os.path.realpath(link)))
    except OSError:
        return None


def _normal_pci(bus_id: str) -> str | None:
    """``00000000:3B:00.0`` (nvidia-smi) and ``0000:3b:00.0`` (sysfs) alike:
    domain:bus:device.function in lower case, the domain cut to 4 digits."""
    parts = bus_id.strip().lower().split(":")
    if len(parts) != 3 or "." not in parts[2]:
        return None
    return f"{parts[0][-4:].rjust(4, '0')}:{parts[1]}:{parts[2]}"


def nvidia_smi_gpus(run=None) -> list[dict] | None:
    """``nvidia-smi``'s GPUs: [{"index", "uuid", "pci"}], None when it is not
    there. ``run``: a callable returning its CSV output (tests)."""
    if run is None:
        import shutil
        import subprocess

        exe = shutil.which("nvidia-smi")
        if exe is None:
            return None

        def run() -> str:
            return subprocess.run(
                [exe, "--query-gpu=index,uuid,pci.bus_id", "--format=csv,noheader"],
                capture_output=True, text=True, timeout=10, check=True,
            ).stdout  # fmt: skip

    try:
        text = run()
    except Exception:
        return None
    out = []
    for line in text.splitlines():
        cells = [c.strip() for c in line.split(",")]
        if len(cells) == 3 and cells[0].isdigit():
            out.append({"index": int(cells[0]), "uuid": cells[1], "pci": _normal_pci(cells[2])})
    return out


def cuda_device_for(devices: list[Device], entry: str, gpus: list[dict] | None = None
                    ) -> tuple[Device | None, str]:  # fmt: skip
    """The EGL device of the first GPU ``CUDA_VISIBLE_DEVICES`` names (``entry``),
    and how it was matched. In order:

    1. ``EGL_CUDA_DEVICE_NV``: the NVIDIA driver reports, for each EGL device,
       the CUDA device it is *in this process*, where CUDA has already applied
       ``CUDA_VISIBLE_DEVICES``: the first visible GPU is CUDA device 0.
    2. the PCI bus id: the GPU's, from ``nvidia-smi`` (``entry`` an index or a
       UUID), against each EGL device's DRM file in sysfs.
    3. ``entry`` an ordinal k: the k-th NVIDIA device in EGL's order (the driver
       lists every GPU, in PCI order, whatever ``CUDA_VISIBLE_DEVICES`` says).
    """
    for d in devices:
        if d.cuda == 0:
            return d, "EGL_CUDA_DEVICE_NV 0 (the first GPU CUDA may use)"
    if gpus:
        gpu = next(
            (g for g in gpus if entry == str(g["index"]) or (entry.startswith("GPU-") and
             g["uuid"].startswith(entry))),
            None,
        )  # fmt: skip
        if gpu is not None and gpu["pci"]:
            for d in devices:
                if drm_pci_address(d.drm) == gpu["pci"]:
                    return d, f"PCI bus id {gpu['pci']}"
    if entry.isdigit():
        nvidia = [d for d in devices if _is_nvidia(d)]
        k = int(entry)
        if k < len(nvidia):
            return nvidia[k], f"the NVIDIA EGL device number {k}"
    return None, "no EGL device matches"


def choose(devices: list[Device], requested: int | None = None, env=None, gpus=None
           ) -> tuple[int | None, str]:  # fmt: skip
    """(device index, why). ``None`` when EGL enumerates no device (the default
    display is used). ``gpus``: :func:`nvidia_smi_gpus` (looked up when needed)."""
    env = os.environ if env is None else env
    why = "asked for"
    if requested is None and env.get("GLOAM_DEVICE", "").strip():
        raw = env["GLOAM_DEVICE"].strip()
        try:
            requested = int(raw)
        except ValueError:
            raise GLUnavailableError(
                f"GLOAM_DEVICE: expected a device index, got {raw!r} ({names(devices)})"
            ) from None
        why = "GLOAM_DEVICE"
    if requested is not None:
        if not devices:
            if requested == 0:
                return None, f"{why}: device 0 (EGL lists no devices: the default display)"
            raise GLUnavailableError(f"device {requested}: no such EGL device ({names(devices)})")
        if not 0 <= requested < len(devices):
            raise GLUnavailableError(f"device {requested}: no such EGL device ({names(devices)})")
        return requested, f"{why}: device {requested}"
    if not devices:
        return None, "EGL lists no devices: the default display"
    visible = cuda_visible(env)
    if visible and any(_is_nvidia(d) for d in devices):
        if gpus is None and not any(d.cuda is not None for d in devices):
            gpus = nvidia_smi_gpus()
        d, how = cuda_device_for(devices, visible[0], gpus)
        if d is not None:
            raw = env["CUDA_VISIBLE_DEVICES"]
            return d.index, f"CUDA_VISIBLE_DEVICES={raw}: GPU {visible[0]}, matched by {how}"
    hardware = [d for d in devices if not d.software and d.error is None]
    if visible == [] and any(_is_nvidia(d) for d in devices):
        # Ray gives a worker without GPUs CUDA_VISIBLE_DEVICES="": keep off them
        hardware = [d for d in hardware if not _is_nvidia(d)]
        if not hardware:
            software = [d for d in devices if d.software]
            if software:
                why = "CUDA_VISIBLE_DEVICES hides every GPU: the software renderer"
                return software[0].index, why
    if hardware:
        return hardware[0].index, "the first hardware device"
    software = [d for d in devices if d.software and d.error is None]
    if software:
        return software[0].index, "no hardware device: the software renderer"
    return devices[0].index, "no device made a context when probed: device 0"


def fallbacks(devices: list[Device], first: int | None) -> list[int]:
    """The devices to try after ``first`` when gloam chose it by itself: the
    other hardware devices, then the software one."""
    rest = [d.index for d in devices if d.index != first and not d.software]
    rest += [d.index for d in devices if d.index != first and d.software]
    return rest


def names(devices: list[Device], probe: bool = True) -> str:
    """The devices, for an error message: ``devices: 0: software (llvmpipe ...)``.
    ``probe``: make a context on each not yet probed, to name its renderer."""
    if not devices:
        return "EGL lists no devices"
    if probe:
        for d in devices:
            if d.renderer is None and d.error is None:
                _probe(d)
    return "devices: " + "; ".join(d.label for d in devices)


def require_gpu(env=None) -> bool:
    env = os.environ if env is None else env
    return env.get("GLOAM_REQUIRE_GPU", "").strip().lower() in ("1", "true", "yes", "on")


def is_software(renderer: str) -> bool:
    return any(s in renderer.lower() for s in SOFTWARE_NAMES)
