"""The switching function of the sliding-mode laws (AVSC, Eq. 29, and the nominal VSC
baseline): ``sat`` with a boundary layer or the discontinuous ``sgn`` (SPEC section 8)."""

from __future__ import annotations

from typing import Literal

import numpy as np

from ..base.jit import jit

SAT, SGN = 0, 1
"""Compiled codes of ``switching: sat`` and ``switching: sgn``."""
SWITCHING = {"sat": SAT, "sgn": SGN}
Switching = Literal["sat", "sgn"]


@jit
def switch(z2, eps, switching):
    """``sat(z2 / eps)`` elementwise (``|v| <= eps``: ``v/eps``; else ``sgn(v)``) or ``sgn(z2)``."""
    if switching == SGN:
        return (np.sign(z2[0]), np.sign(z2[1]), np.sign(z2[2]))
    return (
        min(1.0, max(-1.0, z2[0] / eps)),
        min(1.0, max(-1.0, z2[1] / eps)),
        min(1.0, max(-1.0, z2[2] / eps)),
    )


__all__ = ["SAT", "SGN", "SWITCHING", "Switching", "switch"]
