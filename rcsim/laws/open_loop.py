"""Open loop: constant deflections (the paper's Fig. 1 inputs): one module, one law.

The paper does not say how its Fig. 1 inputs were applied; by default they are steps at
t = 0, held. ``ramp_s`` (a linear rise from zero) and ``hold_s`` (the deflections return to
zero after that time) are the timings ``rcsim reproduce --readings`` searches over
(docs/readings.md).
"""

from __future__ import annotations

import math
from typing import Literal, NamedTuple

import numpy as np
from pydantic import Field

from ..base.jit import jit
from ..base.schema import Float, Model, NonNegFloat, PosFloat
from .registry import Built, Law, register


class OpenLoop(Model):
    """Constant deflections (the paper's Fig. 1)."""

    law: Literal["open_loop"]
    delta_a_deg: Float = 0.0
    delta_r_deg: Float = 0.0
    delta_e_deg: Float = 0.0
    ramp_s: NonNegFloat = Field(0.0, description="rise time of the deflections from zero (s; 0: a step)")
    hold_s: PosFloat | None = Field(
        None, description="deflections return to zero after this time (s; none: held)")


class OpenLoopParams(NamedTuple):
    """``delta_open``: the deflections (rad), reached linearly over ``ramp_s`` (0: at once)
    and held until ``hold_s`` (inf: throughout)."""

    delta_open: tuple[float, float, float]
    ramp_s: float = 0.0
    hold_s: float = math.inf


@jit
def control(t, y, kn, lp, la, L, out):
    """``delta = delta_open`` (ramped in over ``ramp_s``, zero after ``hold_s``); no law
    states; z1 = z2 = x2d = 0."""
    zero = (0.0, 0.0, 0.0)
    if t >= lp.hold_s:
        return zero, zero, zero, zero
    if t < lp.ramp_s:
        f = t / lp.ramp_s
        d = lp.delta_open
        return (f * d[0], f * d[1], f * d[2]), zero, zero, zero
    return lp.delta_open, zero, zero, zero


def build(ctx) -> Built:
    ctl = ctx.controller
    lp = OpenLoopParams(tuple(math.radians(v) for v in (ctl.delta_a_deg, ctl.delta_r_deg, ctl.delta_e_deg)),
                        float(ctl.ramp_s), math.inf if ctl.hold_s is None else float(ctl.hold_s))
    return Built(lp=lp, la=np.zeros(1))


LAW = register(
    Law(
        name="open_loop",
        label="open loop",
        config=OpenLoop,
        params_type=OpenLoopParams,
        build=build,
        control=control,
        step1=False,
    )
)

__all__ = ["LAW", "OpenLoop", "OpenLoopParams", "build", "control"]
