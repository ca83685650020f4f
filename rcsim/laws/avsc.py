"""The adaptive variable structure control law (Eq. 29, SPEC section 8)."""

from __future__ import annotations

import numpy as np

from ..base.jit import jit
from ..model.layout import N_PLANT
from ..model.linalg3 import mtv, mul, scale, sub
from ..model.regressor import psi_a
from . import SGN
from .backstep import x2d_dot_split
from .common import backstep_front, solve_triangular_law


@jit
def switch(z2, eps, switching):
    """``sat(z2 / eps)`` elementwise (``|v| <= eps``: ``v/eps``; else ``sgn(v)``) or ``sgn(z2)``."""
    if switching == SGN:
        return (np.sign(z2[0]), np.sign(z2[1]), np.sign(z2[2]))
    return (min(1.0, max(-1.0, z2[0] / eps)), min(1.0, max(-1.0, z2[1] / eps)),
            min(1.0, max(-1.0, z2[2] / eps)))


@jit
def control(t, y, kn, lp, la, L, out):
    """Eq. (29):

        delta = Ds^-1 { -G1^T z1 - C2 z2 - psi_a w_a* - [gamma1 sgn(D1) u_s1* delta_r, 0, 0]^T
                        - K sat(z2) }

    with Step 1 (Eqs. 13-19). The regressor is evaluated only when a nonzero nominal w_a* is
    configured (the paper's runs use w_a* = 0 and u_s1* = 0 and need none).
    """
    x1, x2, theta, xt, z1, x2d, z2, G1_, G1_inv, x1r_d, x1r_dd, lambda_hat = (
        backstep_front(y, kn, lp, L, out))
    u = sub(sub(scale(-1.0, mtv(G1_, z1)), scale(lp.C2, z2)),
            mul(lp.K, switch(z2, lp.eps, lp.switching)))
    if lp.use_nominal:
        h10, h11a, h11b = x2d_dot_split(x1, x2, theta, xt, z1, x2d, x1r_d, x1r_dd, lambda_hat,
                                        G1_, G1_inv, kn, lp)
        psi_w = psi_a(y[0:N_PLANT], h10, h11a, h11b, kn) @ la.w_a_star
        u = sub(u, (psi_w[0], psi_w[1], psi_w[2]))
    gamma1 = abs(lp.ds[0])
    delta = solve_triangular_law(u, lp.ds, gamma1 * lp.sgn_D1 * lp.u_s1_star)
    return delta, z1, z2, x2d


__all__ = ["control", "switch"]
