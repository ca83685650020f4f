"""The adaptive control law (Eqs. 35 and 37, SPEC section 9): one module, one law."""

from __future__ import annotations

from typing import Annotated, Literal

import casadi as ca
from pydantic import Field

from ..base.schema import Nominal, PosFloat
from ..model.layout import BlockSpec, Role, SignalSpec, vector
from ..model.regressor import N_WA, W_A_NAMES, psi_a
from . import sdu_law, step1
from .registry import Built, Law, LawInput, LawOutput, as_array, register
from .sdu_law import SDULaw, nominal_values, sdu_params, solve_triangular_law

W_A_HAT = BlockSpec("w_a_hat", tuple(f"w_a_hat_{i}" for i in range(N_WA)), "mixed (see attribute w_a_names)")
"""The estimate of w_a (Eq. 37; layout in :mod:`rcsim.model.regressor`)."""
U_S1_HAT = BlockSpec("u_s1_hat", ("u_s1_hat",), "1")
"""The estimate of u_s1 (Eq. 37)."""
PARAMS = (*step1.PARAMS, vector("C2", 1, "1/s"), *sdu_law.PARAMS, vector("Gamma_s_inv", 1, "-"),
          vector("Gamma_a_inv", N_WA, "-"))
SIGNALS = (
    *step1.SIGNALS,
    SignalSpec("u_s1_hat", ("u_s1_hat",), "1", Role.ESTIMATE),
    # the paper's Fig. 5 shows w_a10 = s11*z_alpha and w_a13 = s12*y_beta of its own vector
    SignalSpec("w_a_hat", W_A_NAMES, "mixed (see attribute w_a_names)", Role.ESTIMATE,
               highlight=("s11*z_alpha", "s12*y_beta")),
)


class Adaptive(SDULaw):
    """The adaptive law, Eqs. (35) and (37)."""

    law: Literal["adaptive"]
    Gamma_a: PosFloat | Annotated[list[PosFloat], Field(min_length=N_WA, max_length=N_WA)] = Field(
        description="adaptation gains of w_a_hat (one, or one per entry)"
    )
    Gamma_s: PosFloat = Field(description="adaptation gain of u_s1_hat")
    initial_estimates: Nominal | None = Field(
        None, description="w_a_hat(0), u_s1_hat(0) from this nominal airframe (default 0)"
    )


def control(inp: LawInput) -> LawOutput:
    """Eq. (35):

        delta = Ds^-1 { -G1^T z1 - psi_a w_a_hat - C2 z2 - [gamma1 sgn(D1) u_s1_hat delta_r, 0, 0]^T }

    and Eq. (37): ``w_a_hat' = Gamma_a^-1 psi_a^T z2``,
    ``u_s1_hat' = Gamma_s^-1 sgn(D1) gamma1 delta_r z2_1``, with Step 1 (Eqs. 13-19).
    """
    f, p = step1.front(inp), inp.p
    s = f.s
    w_a_hat, u_s1_hat = inp.s["w_a_hat"], inp.s["u_s1_hat"]
    h10, h11 = f.split()
    psi = psi_a(inp.x, h10, h11, inp.known)
    u = step1.minus_G1T_z1(s) - ca.mtimes(psi, w_a_hat) - p["C2"] * s.z2
    gamma1 = ca.fabs(p["ds"][0])
    delta = solve_triangular_law(u, p["ds"], gamma1 * p["sgn_D1"] * u_s1_hat)
    rates = {**f.rates, "w_a_hat": p["Gamma_a_inv"] * ca.mtimes(psi.T, s.z2),
             "u_s1_hat": p["Gamma_s_inv"] * p["sgn_D1"] * gamma1 * delta[1] * s.z2[0]}
    return LawOutput(delta, rates, {**f.signals, "w_a_hat": w_a_hat, "u_s1_hat": u_s1_hat})


def build(ctx) -> Built:
    """Eqs. (35), (37)'s parameters; the initial estimates from ``initial_estimates``."""
    ctl = ctx.controller
    analysis, sdu = sdu_params(ctx)
    params = {**step1.step1_params(ctx), "C2": float(ctl.C2), **sdu, "Gamma_s_inv": 1.0 / float(ctl.Gamma_s),
              "Gamma_a_inv": 1.0 / as_array(ctl.Gamma_a, N_WA)}
    initial = {}
    if ctl.initial_estimates is not None:
        w0, u0 = nominal_values(ctl.initial_estimates, ctl.gamma, ctx.source, "controller.initial_estimates")
        initial = {"w_a_hat": w0, "u_s1_hat": [u0]}
    return Built(params=params, initial=initial, analysis=analysis, attrs={"w_a_names": list(W_A_NAMES)},
                 true_values={**step1.true_lambda(ctx), "w_a_hat": analysis.w_a, "u_s1_hat": analysis.u_s1})


LAW = register(
    Law(name="adaptive", label="adaptive (Eqs. 35, 37)", config=Adaptive, control=control, build=build,
        params=PARAMS, blocks=(*step1.BLOCKS, U_S1_HAT, W_A_HAT), signals=SIGNALS)
)

__all__ = ["Adaptive", "LAW", "PARAMS", "SIGNALS", "U_S1_HAT", "W_A_HAT", "build", "control"]
