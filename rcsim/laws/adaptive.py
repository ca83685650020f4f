"""The adaptive control law (Eqs. 35 and 37, SPEC section 9): one module, one law."""

from __future__ import annotations

from typing import Annotated, Literal, NamedTuple

import numpy as np
from pydantic import Field

from ..base.jit import jit
from ..base.schema import Nominal, PosFloat
from ..model.layout import N_PLANT, BlockSpec
from ..model.linalg3 import mtv, scale, sub
from ..model.regressor import N_WA, W_A_NAMES, psi_a
from .backstep import x2d_dot_split
from .registry import Built, Law, as_array, register
from .sdu_law import SDULaw, nominal_values, sdu_design, solve_triangular_law
from .step1 import Step1Params, backstep_front, step1_params

W_A_HAT = BlockSpec(
    "w_a_hat", tuple(f"w_a_hat_{i}" for i in range(N_WA)), "mixed (see attribute w_a_names)", self_free=True
)
"""The estimate of w_a (Eq. 37; layout in :mod:`rcsim.model.regressor`). Its rate
``Gamma_a^-1 psi_a^T z2`` does not depend on it."""
U_S1_HAT = BlockSpec("u_s1_hat", ("u_s1_hat",), "1")
"""The estimate of u_s1 (Eq. 37)."""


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


class AdaptiveParams(NamedTuple):
    """Compiled parameters of Eqs. (35), (37): Step 1's ``s1``, ``C2``, ``ds`` (diagonal of
    Ds), ``sgn_D1``, ``Gamma_s_inv``, and the offsets ``wa``, ``us1`` of the law's blocks."""

    s1: Step1Params
    C2: float
    ds: tuple[float, float, float]
    sgn_D1: float
    Gamma_s_inv: float
    wa: int
    us1: int


class AdaptiveArrays(NamedTuple):
    """``Gamma_a_inv`` (42): the diagonal of Gamma_a^-1."""

    Gamma_a_inv: np.ndarray


@jit
def control(t, y, kn, lp, la, L, out):
    """Eq. (35):

        delta = Ds^-1 { -G1^T z1 - psi_a w_a_hat - C2 z2 - [gamma1 sgn(D1) u_s1_hat delta_r, 0, 0]^T }

    and Eq. (37): ``w_a_hat' = Gamma_a^-1 psi_a^T z2``,
    ``u_s1_hat' = Gamma_s^-1 sgn(D1) gamma1 delta_r z2_1``, with Step 1 (Eqs. 13-19).
    """
    x1, x2, theta, xt, z1, x2d, z2, G1_, G1_inv, x1r_d, x1r_dd, lambda_hat = backstep_front(
        y, kn, lp.s1, L, out
    )
    u_s1_hat = y[lp.us1]
    h10, h11a, h11b = x2d_dot_split(
        x1, x2, theta, xt, z1, x2d, x1r_d, x1r_dd, lambda_hat, G1_, G1_inv, kn, lp.s1
    )
    psi = psi_a(y[0:N_PLANT], h10, h11a, h11b, kn)
    pw0, pw1, pw2 = 0.0, 0.0, 0.0
    wa = lp.wa
    for j in range(psi.shape[1]):
        w_j = y[wa + j]
        pw0 += psi[0, j] * w_j
        pw1 += psi[1, j] * w_j
        pw2 += psi[2, j] * w_j
        # Eq. (37): w_a_hat' = Gamma_a^-1 psi_a^T z2
        out[wa + j] = la.Gamma_a_inv[j] * (psi[0, j] * z2[0] + psi[1, j] * z2[1] + psi[2, j] * z2[2])
    u = sub(sub(scale(-1.0, mtv(G1_, z1)), (pw0, pw1, pw2)), scale(lp.C2, z2))
    gamma1 = abs(lp.ds[0])
    delta = solve_triangular_law(u, lp.ds, gamma1 * lp.sgn_D1 * u_s1_hat)
    out[lp.us1] = lp.Gamma_s_inv * lp.sgn_D1 * gamma1 * delta[1] * z2[0]
    return delta, z1, z2, x2d


def build(ctx) -> Built:
    """Eqs. (35), (37)'s parameters; the initial estimates from ``initial_estimates``."""
    ctl = ctx.controller
    analysis, ds, sgn_D1 = sdu_design(ctx)
    lp = AdaptiveParams(
        s1=step1_params(ctx),
        C2=float(ctl.C2),
        ds=ds,
        sgn_D1=sgn_D1,
        Gamma_s_inv=1.0 / float(ctl.Gamma_s),
        wa=ctx.layout["w_a_hat"].start,
        us1=ctx.layout["u_s1_hat"].start,
    )
    initial = {}
    if ctl.initial_estimates is not None:
        w0, u0 = nominal_values(ctl.initial_estimates, ctl.gamma, ctx.source, "controller.initial_estimates")
        initial = {"w_a_hat": w0, "u_s1_hat": [u0]}
    return Built(
        lp=lp,
        la=AdaptiveArrays(1.0 / as_array(ctl.Gamma_a, N_WA)),
        initial=initial,
        analysis=analysis,
        attrs={"w_a_names": list(W_A_NAMES)},
    )


LAW = register(
    Law(
        name="adaptive",
        label="adaptive (Eqs. 35, 37)",
        config=Adaptive,
        params_type=AdaptiveParams,
        build=build,
        control=control,
        blocks=(U_S1_HAT, W_A_HAT),
    )
)

__all__ = ["Adaptive", "AdaptiveArrays", "AdaptiveParams", "LAW", "U_S1_HAT", "W_A_HAT", "build", "control"]
