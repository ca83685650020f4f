"""Open loop: constant deflections (the paper's Fig. 1 inputs)."""

from __future__ import annotations

import numpy as np

from .._jit import jit


@jit
def control(t, y, kn, lp):
    """``delta = delta_open``; no law states; z1 = z2 = x2d = 0."""
    zero = (0.0, 0.0, 0.0)
    return lp.delta_open, np.zeros(0), zero, zero, zero
