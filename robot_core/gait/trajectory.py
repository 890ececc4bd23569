"""Swing-foot trajectories: the thesis's half ellipse (3.7, Fig. 3.17)."""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]


def half_ellipse(p_start: FloatArray, p_end: FloatArray, height_m: float, u: float) -> FloatArray:
    """Point at phase ``u`` ∈ [0, 1] of a half ellipse from ``p_start`` to ``p_end``.

    The horizontal motion is the ellipse's cosine projection (slow at lift-off and touchdown),
    the height its sine: ``height_m`` above the straight line between the two ends at mid-swing.
    """
    if u >= 1.0:
        return np.array(p_end, dtype=float)
    u = max(0.0, u)
    s = 0.5 * (1.0 - math.cos(math.pi * u))
    p = p_start + (p_end - p_start) * s
    p = p.copy()
    p[2] += height_m * math.sin(math.pi * u)
    return p
