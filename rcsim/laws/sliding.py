"""The switching function of the sliding-mode laws (AVSC, Eq. 29, and the nominal VSC
baseline): ``sat`` with a boundary layer or the discontinuous ``sgn`` (SPEC section 8)."""

from __future__ import annotations

from typing import Literal

import casadi as ca
from pydantic import Field

from ..base.schema import Model, PosFloat, Vec3Pos
from ..model.layout import vector

Switching = Literal["sat", "sgn"]
PARAMS = (vector("K", 3, "rad/s^2"), vector("eps", 1, "rad/s"))
"""The switching term's parameters: K (diagonal), the boundary layer eps."""


class SlidingMode(Model):
    """The switching term's keys, shared by the sliding-mode laws: ``- K sat(z2 / eps)``."""

    K: Vec3Pos = Field(description="switching gains (diagonal K)")
    switching: Switching = "sat"
    eps_radps: PosFloat = Field(0.9, description="boundary layer of sat (rad/s)")


def sliding_params(ctl: SlidingMode) -> dict:
    """The values of :data:`PARAMS`."""
    return {"K": [float(v) for v in ctl.K], "eps": float(ctl.eps_radps)}


def sat(v, eps):
    """``sat(v / eps)`` elementwise: ``v / eps`` for ``|v| <= eps``, ``sgn(v)`` otherwise."""
    return ca.fmin(1.0, ca.fmax(-1.0, v / eps))


SWITCH = {"sat": sat, "sgn": lambda v, eps: ca.sign(v)}
"""``switching`` -> the switching function ``(z2, eps) -> (3,)`` (a structural choice)."""


__all__ = ["PARAMS", "SWITCH", "SlidingMode", "Switching", "sat", "sliding_params"]
