"""Open loop: constant deflections (the paper's Fig. 1 inputs): one module, one law."""

from __future__ import annotations

import math
from typing import Literal, NamedTuple

import numpy as np

from ..base.jit import jit
from ..base.schema import Float, Model
from .registry import Built, Law, register


class OpenLoop(Model):
    """Constant deflections (the paper's Fig. 1)."""

    law: Literal["open_loop"]
    delta_a_deg: Float = 0.0
    delta_r_deg: Float = 0.0
    delta_e_deg: Float = 0.0


class OpenLoopParams(NamedTuple):
    """``delta_open``: the constant deflections (rad)."""

    delta_open: tuple[float, float, float]


@jit
def control(t, y, kn, lp, la, L, out):
    """``delta = delta_open``; no law states; z1 = z2 = x2d = 0."""
    zero = (0.0, 0.0, 0.0)
    return lp.delta_open, zero, zero, zero


def build(ctx) -> Built:
    ctl = ctx.controller
    lp = OpenLoopParams(tuple(math.radians(v) for v in (ctl.delta_a_deg, ctl.delta_r_deg, ctl.delta_e_deg)))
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
