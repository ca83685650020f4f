"""The adaptive variable structure control law (Eq. 29, SPEC section 8): one module, one law."""

from __future__ import annotations

from typing import Literal

import casadi as ca
import numpy as np
from pydantic import Field

from ..base.schema import Nominal
from ..model.layout import vector
from ..model.regressor import N_WA, psi_a
from . import sdu_law, sliding, step1
from .registry import Built, Law, LawInput, LawOutput, register
from .sdu_law import SDULaw, nominal_values, sdu_params, solve_triangular_law
from .sliding import SWITCH, SlidingMode, sliding_params


class AVSC(SDULaw, SlidingMode):
    """The adaptive variable structure law, Eq. (29)."""

    law: Literal["avsc"]
    nominal: Nominal | None = Field(
        None, description="the nominal w_a*, u_s1* (default 0: 100 % uncertainty)"
    )


PARAMS = (*step1.PARAMS, vector("C2", 1, "1/s"), *sliding.PARAMS, *sdu_law.PARAMS,
          vector("u_s1_star", 1, "-"), vector("w_a_star", N_WA, "mixed"))


def structure(ctl: AVSC) -> tuple:
    """``(switching, with a nominal w_a*)``: sat or sgn, and whether ``psi_a w_a*`` is formed
    (the paper's runs have w_a* = 0 and need no regressor)."""
    return (ctl.switching, ctl.nominal is not None)


def control(inp: LawInput) -> LawOutput:
    """Eq. (29):

        delta = Ds^-1 { -G1^T z1 - C2 z2 - psi_a w_a* - [gamma1 sgn(D1) u_s1* delta_r, 0, 0]^T
                        - K sat(z2) }

    with Step 1 (Eqs. 13-19).
    """
    switching, with_nominal = inp.structure
    f, p = step1.front(inp), inp.p
    s = f.s
    u = step1.minus_G1T_z1(s) - p["C2"] * s.z2 - p["K"] * SWITCH[switching](s.z2, p["eps"])
    if with_nominal:
        h10, h11 = f.split()
        u = u - ca.mtimes(psi_a(inp.x, h10, h11, inp.known), p["w_a_star"])
    gamma1 = ca.fabs(p["ds"][0])
    delta = solve_triangular_law(u, p["ds"], gamma1 * p["sgn_D1"] * p["u_s1_star"])
    return LawOutput(delta, f.rates, f.signals)


def build(ctx) -> Built:
    """Eq. (29)'s parameters from the config, the minors' signs and the nominal model."""
    ctl = ctx.controller
    analysis, sdu = sdu_params(ctx)
    w_star, u_star = nominal_values(ctl.nominal, ctl.gamma, ctx.source, "controller.nominal")
    params = {**step1.step1_params(ctx), "C2": float(ctl.C2), **sliding_params(ctl), **sdu,
              "u_s1_star": float(u_star), "w_a_star": np.asarray(w_star, dtype=float)}
    return Built(params=params, analysis=analysis, true_values=step1.true_lambda(ctx))


LAW = register(
    Law(name="avsc", label="AVSC (Eq. 29)", config=AVSC, control=control, build=build, params=PARAMS,
        blocks=step1.BLOCKS, signals=step1.SIGNALS, structure=structure)
)

__all__ = ["AVSC", "LAW", "PARAMS", "build", "control", "structure"]
