"""Open loop: constant deflections (the paper's Fig. 1 inputs)."""

from __future__ import annotations

from ..base.jit import jit


@jit
def control(t, y, kn, lp, la, L, out):
    """``delta = delta_open``; no law states; z1 = z2 = x2d = 0."""
    zero = (0.0, 0.0, 0.0)
    return lp.delta_open, zero, zero, zero
