"""Shadow comparison metrics: a shadow technique's visibility against a reference.

Both images are per-pixel light visibility in [0, 1] (1 = lit, 0 = umbra), such
as :func:`gloam.techniques.shadows.raytraced.visibility` gives. A pixel is *shadowed* when
its visibility is below ``threshold`` and *lit* otherwise.
"""

from __future__ import annotations

import numpy as np


def compare_visibility(
    test: np.ndarray,
    reference: np.ndarray,
    mask: np.ndarray | None = None,
    threshold: float = 0.5,
) -> dict[str, float | int]:
    """Compare a visibility image ``test`` with the ground truth ``reference``.

    ``test``, ``reference``: (H, W) visibilities. ``mask``: (H, W) bool, the pixels
    to judge (e.g. those with a surface); ``None`` = all. Pixels where either
    image is not finite are left out as well. Call the judged pixels M, and
    ``T`` / ``R`` those of M that are shadowed (``< threshold``) in the test /
    the reference. Returns:

    - ``pixels``: ``|M|``, the number of judged pixels (int).
    - ``iou``: ``|T & R| / |T | R|``, intersection over union of the shadowed
      regions; 1.0 when both are empty (the images agree there is no shadow).
    - ``mae``: mean over M of ``|test - reference|``, the mean absolute
      visibility error (so penumbra differences count, not just the threshold).
    - ``false_shadow_rate``: ``|T - R| / |M|``, the fraction of **all judged
      pixels** that are lit in the reference but shadowed in the test.
    - ``missed_shadow_rate``: ``|R - T| / |R|``, the fraction of the
      **reference's shadowed pixels** that the test shows lit; 0.0 when the
      reference has no shadow.

    With no judged pixels (``|M| = 0``) every rate is 0.0 and ``iou`` is 1.0:
    check ``pixels``.
    """
    t = np.asarray(test, dtype=np.float64)
    r = np.asarray(reference, dtype=np.float64)
    if t.shape != r.shape:
        raise ValueError(f"test and reference differ in shape: {t.shape} vs {r.shape}")
    m = np.ones(t.shape, dtype=bool) if mask is None else np.asarray(mask, dtype=bool)
    if m.shape != t.shape:
        raise ValueError(f"mask shape {m.shape} differs from the images' {t.shape}")
    m = m & np.isfinite(t) & np.isfinite(r)
    tv, rv = t[m], r[m]
    pixels = int(m.sum())
    ts, rs = tv < threshold, rv < threshold
    union = int((ts | rs).sum())
    ref_shadowed = int(rs.sum())
    return {
        "iou": float((ts & rs).sum() / union) if union else 1.0,
        "mae": float(np.abs(tv - rv).mean()) if pixels else 0.0,
        "false_shadow_rate": float((ts & ~rs).sum() / pixels) if pixels else 0.0,
        "missed_shadow_rate": float((rs & ~ts).sum() / ref_shadowed) if ref_shadowed else 0.0,
        "pixels": pixels,
    }
