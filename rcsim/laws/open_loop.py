"""Open loop: constant deflections (the paper's Fig. 1 inputs): one module, one law.

The paper does not say how its Fig. 1 inputs were applied; by default they are steps at
t = 0, held. ``ramp_s`` (a linear rise from zero) and ``hold_s`` (the deflections return to
zero after that time) are the timings ``rcsim reproduce --readings`` searches over
(docs/readings.md).
"""

from __future__ import annotations

import math
from typing import Literal

import casadi as ca
from pydantic import Field

from ..base.schema import Float, Model, NonNegFloat, PosFloat
from ..model.layout import vector
from .registry import Built, Law, LawInput, LawOutput, register

PARAMS = (vector("delta_open", 3, "rad"), vector("ramp_s", 1, "s"), vector("hold_s", 1, "s"))
"""The deflections, their rise time (0: a step) and the time they return to zero (inf: held)."""


class OpenLoop(Model):
    """Constant deflections (the paper's Fig. 1)."""

    law: Literal["open_loop"]
    delta_a_deg: Float = 0.0
    delta_r_deg: Float = 0.0
    delta_e_deg: Float = 0.0
    ramp_s: NonNegFloat = Field(0.0, description="rise time of the deflections from zero (s; 0: a step)")
    hold_s: PosFloat | None = Field(
        None, description="deflections return to zero after this time (s; none: held)")


def control(inp: LawInput) -> LawOutput:
    """``delta = delta_open``, ramped in over ``ramp_s`` and zero from ``hold_s`` on; no states."""
    p, t = inp.p, inp.t
    ramp = ca.if_else(t < p["ramp_s"], t / p["ramp_s"], 1.0)  # never the first branch if ramp_s = 0
    return LawOutput(ca.if_else(t >= p["hold_s"], 0.0, ramp) * p["delta_open"])


def build(ctx) -> Built:
    ctl = ctx.controller
    return Built(params={"delta_open": [math.radians(v) for v in (ctl.delta_a_deg, ctl.delta_r_deg,
                                                                  ctl.delta_e_deg)],
                         "ramp_s": float(ctl.ramp_s),
                         "hold_s": math.inf if ctl.hold_s is None else float(ctl.hold_s)})


LAW = register(
    Law(name="open_loop", label="open loop", config=OpenLoop, control=control, build=build, params=PARAMS,
        reference=False)
)

__all__ = ["LAW", "OpenLoop", "build", "control"]
