"""The switching function of the sliding-mode laws (AVSC, Eq. 29, and the nominal VSC
baseline): ``sat`` with a boundary layer or the discontinuous ``sgn`` (SPEC section 8)."""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field

from ..base.jit import jit
from ..base.schema import Model, PosFloat, Vec3Pos

SAT, SGN = 0, 1
"""Compiled codes of ``switching: sat`` and ``switching: sgn``."""
SWITCHING = {"sat": SAT, "sgn": SGN}
Switching = Literal["sat", "sgn"]


class SlidingMode(Model):
    """The switching term's keys, shared by the sliding-mode laws: ``- K sat(z2 / eps)``."""

    K: Vec3Pos = Field(description="switching gains (diagonal K)")
    switching: Switching = "sat"
    eps_radps: PosFloat = Field(0.9, description="boundary layer of sat (rad/s)")


def sliding_params(ctl: SlidingMode) -> dict:
    """The compiled records' fields of the switching term: ``K``, ``eps``, ``switching``."""
    return {"K": tuple(float(v) for v in ctl.K), "eps": float(ctl.eps_radps),
            "switching": SWITCHING[ctl.switching]}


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


__all__ = ["SAT", "SGN", "SWITCHING", "SlidingMode", "Switching", "sliding_params", "switch"]
