"""The adaptive variable structure control law (Eq. 29, SPEC section 8)."""

from __future__ import annotations

import numpy as np

from .._jit import jit
from ..backstep import x2d_dot_split
from ..layout import N_PLANT
from ..linalg3 import mtv, mv
from ..regressor import psi_a
from . import SGN
from .common import backstep_front, solve_triangular_law


@jit
def switch(z2, eps, switching):
    """``sat(z2 / eps)`` elementwise (``|v| <= eps``: ``v/eps``; else ``sgn(v)``) or ``sgn(z2)``."""
    if switching == SGN:
        return np.sign(z2)
    return np.clip(z2 / eps, -1.0, 1.0)


@jit
def control(t, y, kn, lp):
    """Eq. (29):

        delta = Ds^-1 { -G1^T z1 - C2 z2 - psi_a w_a* - [gamma1 sgn(D1) u_s1* delta_r, 0, 0]^T
                        - K sat(z2) }

    with Step 1 (Eqs. 13-19). The regressor is evaluated only when a nonzero nominal w_a* is
    configured (the paper's runs use w_a* = 0 and u_s1* = 0 and need none).
    """
    x1, x2, theta, xt, z1, x2d, z2, G1_, G1_inv, x1r_d, x1r_dd, lambda_hat, head = (
        backstep_front(y, kn, lp))
    u = -mtv(G1_, z1) - lp.C2 * z2 - lp.K * switch(z2, lp.eps, lp.switching)
    if lp.use_nominal:
        h10, h11 = x2d_dot_split(x1, x2, theta, xt, z1, x2d, x1r_d, x1r_dd, lambda_hat, G1_, G1_inv,
                                 kn, lp)
        u = u - mv(psi_a(y[0:N_PLANT], h10, h11, kn), lp.w_a_star)
    gamma1 = abs(lp.ds[0])
    delta = solve_triangular_law(u, lp.ds, gamma1 * lp.sgn_D1 * lp.u_s1_star)
    return delta, head, z1, z2, x2d
