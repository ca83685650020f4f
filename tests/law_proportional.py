"""A law defined outside the package: the proof that a new law takes one file
(docs/writing-a-law.md walks through it).

Step 1 as in the paper (Eqs. 13-19), then a proportional Step 2 on the surfaces that act
most directly on each rate: ``delta = k * z2`` elementwise (delta_a on z2_p, delta_r on z2_r,
delta_e on z2_q; FC1's l_da, n_dr and mbar_de are negative, so k > 0 is negative feedback).
The law also owns a state block, ``elapsed``, whose rate is 1: at the end of a run it equals
the run's time, which the tests check.
"""

from __future__ import annotations

from typing import Literal, NamedTuple

import numpy as np

from rcsim.base.jit import jit
from rcsim.base.schema import Vec3Pos
from rcsim.laws import Built, Law, register
from rcsim.laws.step1 import AdaptiveStep1, Step1Params, backstep_front, step1_params
from rcsim.model.layout import BlockSpec

ELAPSED = BlockSpec("elapsed", ("elapsed",), "s")


class ProportionalConfig(AdaptiveStep1):
    """``controller: {law: proportional, C1, C2, k: [k_a, k_r, k_e]}`` (C2 is not used)."""

    law: Literal["proportional"]
    k: Vec3Pos


class ProportionalParams(NamedTuple):
    s1: Step1Params
    k: tuple[float, float, float]
    elapsed: int


@jit
def control(t, y, kn, lp, la, L, out):
    """Step 1, then ``delta = k * z2``; ``elapsed' = 1``."""
    front = backstep_front(y, kn, lp.s1, L, out)
    z1, x2d, z2 = front[4], front[5], front[6]
    out[lp.elapsed] = 1.0
    return (lp.k[0] * z2[0], lp.k[1] * z2[1], lp.k[2] * z2[2]), z1, z2, x2d


def build(ctx) -> Built:
    k = tuple(float(v) for v in ctx.controller.k)
    return Built(lp=ProportionalParams(step1_params(ctx), k, ctx.layout["elapsed"].start), la=np.zeros(1))


LAW = register(Law(name="proportional", label="proportional Step 2 (test law)", config=ProportionalConfig,
                   params_type=ProportionalParams, build=build, control=control, blocks=(ELAPSED,)))
