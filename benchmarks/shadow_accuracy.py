"""Shadow accuracy vs the Embree reference on the reference scene (ground pixels).

Hard 2048 shadow map and planar shadows vs ray-traced at 1280x720 for point, spot and directional
lights (IoU, false- and missed-shadow rates), and PCSS vs a 256-sample estimate.

    .venv/bin/python benchmarks/shadow_accuracy.py
"""

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import gloam  # noqa: E402
from gloam.techniques.shadows.metrics import compare_visibility  # noqa: E402
from gloam.techniques.shadows.raytraced import visibility_from_renderer  # noqa: E402
from tests.test_shadows import POINT, SPOT, SUN, ground_mask, reference  # noqa: E402

TECHNIQUES = {
    "hard map 2048": {"filter": "hard"},
    "planar": {"technique": "planar", "receiver": "ground"},
}

with gloam.Renderer() as r:
    print("| technique | light | IoU | false shadow | missed shadow |")
    print("|---|---|---|---|---|")
    for tname, shadow in TECHNIQUES.items():
        for name, light in (("point", POINT), ("spot", SPOT), ("directional", SUN)):
            s = reference({**light, "shadow": shadow}, width=1280, height=720)
            vis = r.render_aovs(s, ["visibility"])["visibility1"]
            ref = visibility_from_renderer(r, s, 1, samples=1)
            m = compare_visibility(vis, ref, ground_mask(r, s))
            print(
                f"| {tname} | {name} | {m['iou']:.4f} | {100 * m['false_shadow_rate']:.3f} % "
                f"| {100 * m['missed_shadow_rate']:.2f} % |"
            )
    s = reference(
        {**POINT, "radius": 0.3, "shadow": {"filter": "pcss", "samples": 32}}, width=320, height=180
    )
    vis = r.render_aovs(s, ["visibility"])["visibility1"]
    ref = visibility_from_renderer(r, s, 1, samples=256, seed=1)
    mask = ground_mask(r, s)
    print("pcss mae", float(np.abs(vis - ref)[mask].mean()))
