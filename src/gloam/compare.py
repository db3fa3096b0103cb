"""``gloam compare``: one light's shadow rendered with each technique, side by side.

For each technique the scene is rendered with that light's shadow switched to
it (the light's other shadow settings kept), timed (median ms/frame, shadow
buffers cached), and its visibility compared with a ray-traced reference
(:mod:`gloam.techniques.shadows.raytraced`, ``reference_samples`` rays per pixel for a
light with a size, one for an ideal light) over every surface pixel that
receives shadows and faces the light (N.L > 0): IoU of the shadowed regions,
mean absolute visibility error, false- and missed-shadow rates
(:func:`gloam.techniques.shadows.metrics.compare_visibility`).

The contact sheet has the renders on top (the reference first) and, below each,
its difference from the reference: red where the technique shadows what the
reference lights (false shadow), blue where it misses a shadow, grey levels for
smaller penumbra differences.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .errors import GloamError
from .scene import Scene
from .scene_edits import with_technique
from .techniques.shadows.family import soft_metrics
from .techniques.shadows.metrics import compare_visibility
from .techniques.shadows.raytraced import light_size

TECHNIQUES = ("planar", "hard", "pcf", "pcss", "vsm", "evsm", "msm", "raytraced")


@dataclass
class TechniqueResult:
    technique: str
    ms: float | None  # median ms/frame
    metrics: dict[str, float | int] | None
    image: np.ndarray | None
    difference: np.ndarray | None
    note: str = ""
    #: raytraced: the rays per pixel it traced (the light's shadow.samples, or 1
    #: for a light without a size), which its grain against the reference reflects
    rays: int | None = None

    @property
    def label(self) -> str:
        if self.rays is None:
            return self.technique
        return f"{self.technique} ({self.rays} ray{'s' * (self.rays > 1)})"

    def row(self) -> dict[str, object]:
        out: dict[str, object] = {"technique": self.technique, "ms": self.ms}
        if self.rays is not None:
            out["rays"] = self.rays
        out.update(self.metrics or {})
        if self.note:
            out["note"] = self.note
        return out


@dataclass
class Comparison:
    light_index: int
    width: int
    height: int
    reference_samples: int
    reference: np.ndarray  # (H, W, 3) uint8 render with the reference visibility
    results: list[TechniqueResult] = field(default_factory=list)
    #: whether the light has a size (a soft shadow): the reference then traces
    #: reference_samples rays per pixel, else one
    soft: bool = True

    def reference_rays(self) -> str:
        n = self.reference_samples if self.soft else 1
        return f"{n} ray{'s' * (n > 1)}/pixel"

    def table(self) -> str:
        lines = [
            f"light {self.light_index}, {self.width}x{self.height}, reference: ray-traced "
            f"({self.reference_rays()})",
            "| technique | ms/frame | IoU | MAE | false shadow | missed shadow | penumbra MAE "
            "| penumbra area | grain | bleed |",
            "|---|---|---|---|---|---|---|---|---|---|",
        ]
        for r in self.results:
            if r.metrics is None:
                lines.append(f"| {r.label} | - | - | - | - | - | - | - | - | - |  ({r.note})")
                continue
            m = r.metrics
            lines.append(
                f"| {r.label} | {r.ms:.1f} | {m['iou']:.4f} | {m['mae']:.4f} "
                f"| {100 * m['false_shadow_rate']:.3f} % | {100 * m['missed_shadow_rate']:.2f} % "
                f"| {m['pen_mae']:.3f} | {m['area']:.2f} | {m['grain']:.3f} | {m['bleed']:.3f} |"
            )
        return "\n".join(lines)

    def as_dict(self) -> dict[str, object]:
        return {
            "light": self.light_index,
            "width": self.width,
            "height": self.height,
            "reference_samples": self.reference_samples,
            "reference_rays": self.reference_samples if self.soft else 1,
            "techniques": [r.row() for r in self.results],
        }


def pick_light(scene: Scene, index: int | None) -> int:
    """The light to compare: ``index`` (any non-ambient light), else the first
    with a shadow; an error when no light has one."""
    lit = [i for i, light in enumerate(scene.lights) if light.type != "ambient"]
    if index is not None:
        if index not in lit:
            raise GloamError(
                f"{scene.source}: --light {index}: expected the index of a non-ambient light "
                f"(the scene has {', '.join(map(str, lit)) or 'none'})"
            )
        return index
    shadowed = [i for i in lit if scene.lights[i].shadow is not None]
    if shadowed:
        return shadowed[0]
    if not lit:
        raise GloamError(f"{scene.source}: the scene has no light that could cast shadows")

    def label(i: int) -> str:
        light = scene.lights[i]
        return f"{i} ({light.type}{f' {light.name!r}' if light.name else ''})"

    names = ", ".join(label(i) for i in lit)
    raise GloamError(
        f"{scene.source}: no light has a shadow table, so there is no shadow to compare; "
        f"give one a `shadow = {{ ... }}` or pick one with --light (lights: {names})"
    )


def difference_image(test: np.ndarray, ref: np.ndarray, threshold: float = 0.5) -> np.ndarray:
    """(H, W, 3) uint8: grey |test - ref|, red false shadow, blue missed shadow."""
    d = np.abs(np.nan_to_num(test - ref))
    img = np.repeat((d * 255).astype(np.uint8)[..., None], 3, axis=2)
    false = (test < threshold) & (ref >= threshold)
    missed = (ref < threshold) & (test >= threshold)
    img[false] = (255, 40, 40)
    img[missed] = (60, 120, 255)
    return img


def _median_ms(render: Callable[[], object], frames: int) -> float:
    render()  # warm-up: programs built, buffers rendered
    times = []
    for _ in range(frames):
        t0 = time.perf_counter()
        render()
        times.append((time.perf_counter() - t0) * 1000)
    return statistics.median(times)


def compare(
    renderer,
    scene: Scene,
    techniques=TECHNIQUES,
    *,
    light_index: int | None = None,
    width: int | None = None,
    height: int | None = None,
    frames: int = 10,
    reference_samples: int = 128,
    progress: Callable[[str], None] | None = None,
) -> Comparison:
    """Render, time and measure each technique; see the module docstring."""
    unknown = [t for t in techniques if t not in TECHNIQUES]
    if unknown:
        raise GloamError(
            f"unknown technique {unknown[0]!r} (expected a comma list of: {', '.join(TECHNIQUES)})"
        )
    say = progress or (lambda _msg: None)
    i = pick_light(scene, light_index)
    w, h = scene.render.frame_size(width or None, height or None)
    kw = {"width": w, "height": h}
    say(f"reference: light {i}, {reference_samples} samples/pixel")
    ref_scene = with_technique(scene, i, "raytraced")
    ref_scene.lights[i].shadow = ref_scene.lights[i].shadow.model_copy(
        update={"samples": reference_samples, "seed": 12345}
    )
    key = f"visibility{i}"
    ref_vis = renderer.render_aovs(ref_scene, ["visibility"], **kw)[key]
    ref_image = renderer.render(ref_scene, **kw)
    aov = renderer.render_aovs(scene, ["position", "normal"], **kw)
    mask = _judged_pixels(renderer, scene, i, aov, w, h)
    out = Comparison(i, w, h, reference_samples, ref_image, soft=light_size(scene.lights[i]) > 0)
    for t in techniques:
        s = with_technique(scene, i, t)
        if s is None:
            out.results.append(
                TechniqueResult(t, None, None, None, None, "no plane object to receive")
            )
            continue
        say(t)
        n = max(1, frames // 5) if t == "raytraced" else frames
        ms = _median_ms(lambda s=s: renderer.render(s, **kw), n)
        image = renderer.render(s, **kw)
        vis = renderer.render_aovs(s, ["visibility"], **kw)[key]
        metrics = compare_visibility(vis, ref_vis, mask)
        counts = ("penumbra_pixels", "umbra_pixels")
        metrics.update(
            {k: v for k, v in soft_metrics(vis, ref_vis, mask).items() if k not in counts}
        )
        diff = difference_image(vis, ref_vis)
        diff[~mask] = (0, 0, 0)  # not judged
        rays = None
        if t == "raytraced":
            rays = s.lights[i].shadow.samples if out.soft else 1
        out.results.append(TechniqueResult(t, ms, metrics, image, diff, rays=rays))
    return out


def _judged_pixels(renderer, scene: Scene, i: int, aov, w: int, h: int) -> np.ndarray:
    """The pixels where the light's visibility shows: a surface that receives
    shadows and faces the light (N.L > 0; elsewhere the light adds nothing
    whatever the technique says)."""
    pos, nrm = aov["position"], aov["normal"]
    light = scene.lights[i]
    if light.type == "directional":
        to_light = -np.asarray(light.direction, float)
        to_light = np.broadcast_to(to_light, pos.shape)
    else:
        to_light = np.asarray(light.position, float) - pos
    with np.errstate(invalid="ignore"):
        faces = np.einsum("hwc,hwc->hw", np.nan_to_num(nrm), np.nan_to_num(to_light)) > 0
    return np.isfinite(pos[..., 0]) & faces & _receiving_pixels(renderer, scene, w, h)


def _receiving_pixels(renderer, scene: Scene, w: int, h: int) -> np.ndarray:
    """Pixels whose visible surface receives shadows: the depth is unchanged when
    the objects with ``receive_shadows = false`` are hidden."""
    if all(o.receive_shadows for o in scene.objects):
        return np.ones((h, w), bool)
    full = renderer.render_aovs(scene, ["depth"], width=w, height=h)["depth"]
    s = scene.model_copy(deep=True)
    for o in s.objects:
        if not o.receive_shadows:
            o.visible = False
    only = renderer.render_aovs(s, ["depth"], width=w, height=h)["depth"]
    return np.isfinite(only) & (np.abs(only - full) <= 1e-4 * np.maximum(full, 1.0))


def contact_sheet(comparison: Comparison, tile_width: int = 320, columns: int = 3) -> np.ndarray:
    """(H, W, 3) uint8: a grid of cells, ``columns`` a row (the README's width:
    3 x 320 pixels), the reference first; each cell the technique's render over
    its difference from the reference."""
    from PIL import Image, ImageDraw, ImageFont

    w, h = comparison.width, comparison.height
    tw = min(tile_width, w)
    th = max(1, round(h * tw / w))
    label_h, gap = 22, 6
    cell_w, cell_h = tw + gap, 2 * (th + label_h) + gap
    n = 1 + len(comparison.results)
    cols = max(1, min(columns, n))
    rows = -(-n // cols)
    sheet = Image.new("RGB", (cols * cell_w - gap, rows * cell_h - gap), (24, 24, 28))
    draw = ImageDraw.Draw(sheet)
    font = ImageFont.load_default(size=14)

    def put(img: np.ndarray | None, cell: int, half: int, text: str) -> tuple[int, int]:
        x = (cell % cols) * cell_w
        y = (cell // cols) * cell_h + half * (th + label_h)
        if img is not None:
            sheet.paste(Image.fromarray(img).resize((tw, th), Image.LANCZOS), (x, y + label_h))
        draw.text((x + 4, y + 4), text, fill=(235, 235, 235), font=font)
        return x, y

    put(comparison.reference, 0, 0, f"reference: ray-traced, {comparison.reference_rays()}")
    x, y = put(None, 0, 1, "below each: its difference")
    for k, (text, colour) in enumerate(
        [("red: false shadow", (255, 40, 40)), ("blue: missed shadow", (60, 120, 255)),
         ("grey: |visibility error|", (200, 200, 200))]  # fmt: skip
    ):
        draw.text((x + 4, y + label_h + 6 + 20 * k), text, fill=colour, font=font)
    for c, r in enumerate(comparison.results, start=1):
        head = r.label if r.ms is None else f"{r.label}  {r.ms:.1f} ms"
        put(r.image, c, 0, head if r.metrics else f"{r.label}: {r.note}")
        if r.metrics:
            m = r.metrics
            put(r.difference, c, 1, f"IoU {m['iou']:.3f}  MAE {m['mae']:.3f}")
    return np.asarray(sheet)
