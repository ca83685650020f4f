"""The adaptive variable structure control law (Eq. 29, SPEC section 8): one module, one law."""

from __future__ import annotations

from typing import Literal, NamedTuple

import numpy as np
from pydantic import Field

from ..base.jit import jit
from ..base.schema import Nominal
from ..model.layout import N_PLANT
from ..model.linalg3 import mtv, mul, scale, sub
from ..model.regressor import psi_a
from .backstep import x2d_dot_split
from .registry import Built, Law, register
from .sdu_law import SDULaw, nominal_values, sdu_design, solve_triangular_law
from .sliding import SlidingMode, sliding_params, switch
from .step1 import Step1Params, backstep_front, step1_params


class AVSC(SDULaw, SlidingMode):
    """The adaptive variable structure law, Eq. (29)."""

    law: Literal["avsc"]
    nominal: Nominal | None = Field(
        None, description="the nominal w_a*, u_s1* (default 0: 100 % uncertainty)"
    )


class AVSCParams(NamedTuple):
    """Compiled parameters of Eq. (29): Step 1's ``s1``, ``C2``, ``K`` (3), ``eps``,
    ``switching`` (:data:`rcsim.laws.sliding.SAT` or ``SGN``), ``ds`` (diagonal of Ds),
    ``sgn_D1``, and the nominal ``u_s1*`` (``use_nominal``: a nonzero w_a* is configured)."""

    s1: Step1Params
    C2: float
    K: tuple[float, float, float]
    eps: float
    switching: int
    ds: tuple[float, float, float]
    sgn_D1: float
    use_nominal: bool
    u_s1_star: float


class AVSCArrays(NamedTuple):
    """``w_a_star`` (42): the nominal w_a* (Eq. 29)."""

    w_a_star: np.ndarray


@jit
def control(t, y, kn, lp, la, L, out):
    """Eq. (29):

        delta = Ds^-1 { -G1^T z1 - C2 z2 - psi_a w_a* - [gamma1 sgn(D1) u_s1* delta_r, 0, 0]^T
                        - K sat(z2) }

    with Step 1 (Eqs. 13-19). The regressor is evaluated only when a nonzero nominal w_a* is
    configured (the paper's runs use w_a* = 0 and u_s1* = 0 and need none).
    """
    x1, x2, theta, xt, z1, x2d, z2, G1_, G1_inv, x1r_d, x1r_dd, lambda_hat = backstep_front(
        y, kn, lp.s1, L, out
    )
    u = sub(sub(scale(-1.0, mtv(G1_, z1)), scale(lp.C2, z2)), mul(lp.K, switch(z2, lp.eps, lp.switching)))
    if lp.use_nominal:
        h10, h11a, h11b = x2d_dot_split(
            x1, x2, theta, xt, z1, x2d, x1r_d, x1r_dd, lambda_hat, G1_, G1_inv, kn, lp.s1
        )
        psi_w = psi_a(y[0:N_PLANT], h10, h11a, h11b, kn) @ la.w_a_star
        u = sub(u, (psi_w[0], psi_w[1], psi_w[2]))
    gamma1 = abs(lp.ds[0])
    delta = solve_triangular_law(u, lp.ds, gamma1 * lp.sgn_D1 * lp.u_s1_star)
    return delta, z1, z2, x2d


def build(ctx) -> Built:
    """Eq. (29)'s parameters from the config, the minors' signs and the nominal model."""
    ctl = ctx.controller
    analysis, ds, sgn_D1 = sdu_design(ctx)
    w_star, u_star = nominal_values(ctl.nominal, ctl.gamma, ctx.source, "controller.nominal")
    lp = AVSCParams(
        **sliding_params(ctl),
        s1=step1_params(ctx),
        C2=float(ctl.C2),
        ds=ds,
        sgn_D1=sgn_D1,
        use_nominal=bool(np.any(w_star != 0.0)),
        u_s1_star=float(u_star),
    )
    return Built(lp=lp, la=AVSCArrays(np.array(w_star, dtype=float)), analysis=analysis)


LAW = register(
    Law(name="avsc", label="AVSC (Eq. 29)", config=AVSC, params_type=AVSCParams, build=build, control=control)
)

__all__ = ["AVSC", "AVSCArrays", "AVSCParams", "LAW", "build", "control"]
