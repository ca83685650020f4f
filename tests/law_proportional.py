"""A law defined outside the package that builds on the paper's Step 1 (the shared
:func:`rcsim.laws.step1.front`): Step 1 as in the paper (Eqs. 13-19), then a proportional
Step 2 on the surfaces that act most directly on each rate: ``delta = k * z2`` elementwise
(delta_a on z2_p, delta_r on z2_r, delta_e on z2_q; FC1's l_da, n_dr and mbar_de are negative,
so k > 0 is negative feedback). The law also owns a state block, ``elapsed``, whose rate is 1:
at the end of a run it equals the run's time, which the tests check.
"""

from __future__ import annotations

from typing import Literal

from rcsim.base.schema import Vec3Pos
from rcsim.laws import Built, Law, LawInput, LawOutput, register, step1
from rcsim.model.layout import BlockSpec, Role, SignalSpec, vector

ELAPSED = BlockSpec("elapsed", ("elapsed",), "s")


class ProportionalConfig(step1.AdaptiveStep1):
    """``controller: {law: proportional, C1, C2, k: [k_a, k_r, k_e]}`` (C2 is not used)."""

    law: Literal["proportional"]
    k: Vec3Pos


def control(inp: LawInput) -> LawOutput:
    """Step 1, then ``delta = k * z2``; ``elapsed' = 1``."""
    f = step1.front(inp)
    return LawOutput(inp.p["k"] * f.s.z2, {**f.rates, "elapsed": 1.0},
                     {**f.signals, "elapsed": inp.s["elapsed"]})


def build(ctx) -> Built:
    return Built(params={**step1.step1_params(ctx), "k": ctx.controller.k},
                 true_values=step1.true_lambda(ctx))


LAW = register(Law(name="proportional", label="proportional Step 2 (test law)", config=ProportionalConfig,
                   control=control, build=build, params=(*step1.PARAMS, vector("k", 3, "rad s")),
                   blocks=(*step1.BLOCKS, ELAPSED),
                   signals=(*step1.SIGNALS, SignalSpec("elapsed", ("elapsed",), "s", Role.INTERNAL))))
