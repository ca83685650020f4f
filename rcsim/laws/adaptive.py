"""The adaptive control law (Eqs. 35 and 37, SPEC section 9)."""

from __future__ import annotations

from ..base.jit import jit
from ..model.layout import N_PLANT
from ..model.linalg3 import mtv, scale, sub
from ..model.regressor import psi_a
from .backstep import x2d_dot_split
from .common import backstep_front, solve_triangular_law


@jit
def control(t, y, kn, lp, la, L, out):
    """Eq. (35):

        delta = Ds^-1 { -G1^T z1 - psi_a w_a_hat - C2 z2 - [gamma1 sgn(D1) u_s1_hat delta_r, 0, 0]^T }

    and Eq. (37): ``w_a_hat' = Gamma_a^-1 psi_a^T z2``,
    ``u_s1_hat' = Gamma_s^-1 sgn(D1) gamma1 delta_r z2_1``, with Step 1 (Eqs. 13-19).
    """
    x1, x2, theta, xt, z1, x2d, z2, G1_, G1_inv, x1r_d, x1r_dd, lambda_hat = (
        backstep_front(y, kn, lp, L, out))
    u_s1_hat = y[L.us1]
    h10, h11a, h11b = x2d_dot_split(x1, x2, theta, xt, z1, x2d, x1r_d, x1r_dd, lambda_hat,
                                    G1_, G1_inv, kn, lp)
    psi = psi_a(y[0:N_PLANT], h10, h11a, h11b, kn)
    pw0, pw1, pw2 = 0.0, 0.0, 0.0
    for j in range(psi.shape[1]):
        w_j = y[L.wa + j]
        pw0 += psi[0, j] * w_j
        pw1 += psi[1, j] * w_j
        pw2 += psi[2, j] * w_j
        # Eq. (37): w_a_hat' = Gamma_a^-1 psi_a^T z2
        out[L.wa + j] = la.Gamma_a_inv[j] * (psi[0, j] * z2[0] + psi[1, j] * z2[1] + psi[2, j] * z2[2])
    u = sub(sub(scale(-1.0, mtv(G1_, z1)), (pw0, pw1, pw2)), scale(lp.C2, z2))
    gamma1 = abs(lp.ds[0])
    delta = solve_triangular_law(u, lp.ds, gamma1 * lp.sgn_D1 * u_s1_hat)
    out[L.us1] = lp.Gamma_s_inv * lp.sgn_D1 * gamma1 * delta[1] * z2[0]
    return delta, z1, z2, x2d
