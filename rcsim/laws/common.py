"""What every backstepping law does first: read its states, advance the command generators
and run Step 1 (Eqs. 13-19). One definition, shared by the AVSC and adaptive laws."""

from __future__ import annotations

import numpy as np

from .._jit import jit
from ..backstep import lambda_hat_dot, step1
from ..layout import LAM, N_PLANT, REF, THETA, X1, X2, XS
from ..reference import command_rhs, x1r_derivatives


@jit
def backstep_front(y, kn, lp):
    """Unpack the closed-loop state and evaluate Step 1.

    Returns ``(x1, x2, theta, xt, z1, x2d, z2, G1_, G1_inv, x1r_d, x1r_dd, lambda_hat, head)`` where
    ``head`` is the derivative of the blocks reference, xs and lambda_hat (11,).
    """
    x1, x2, theta = y[X1:X1 + 3], y[X2:X2 + 3], y[THETA]
    ref = y[REF:XS]
    xs = y[XS:LAM]
    lambda_hat = y[LAM:LAM + 2]
    x1r, x1r_d, x1r_dd = x1r_derivatives(ref, lp.phi_star, lp.alpha_star, lp.lam_r)
    xt, z1, x2d, z2, G1_, G1_inv = step1(x1, x2, theta, xs, x1r, x1r_d, lambda_hat, kn, lp)
    head = np.empty(LAM + 2 - N_PLANT)
    head[REF - N_PLANT:REF - N_PLANT + 3] = command_rhs(ref[0:3], lp.phi_star, lp.lam_r)
    head[REF - N_PLANT + 3:XS - N_PLANT] = command_rhs(ref[3:6], lp.alpha_star, lp.lam_r)
    head[XS - N_PLANT:LAM - N_PLANT] = xt
    head[LAM - N_PLANT:] = lambda_hat_dot(x1, z1, kn, lp)
    return x1, x2, theta, xt, z1, x2d, z2, G1_, G1_inv, x1r_d, x1r_dd, lambda_hat, head


@jit
def solve_triangular_law(u, ds, gamma1_sgn_D1_u_s1):
    """Eq. (26): solve ``Ds delta + [gamma1 sgn(D1) u_s1 delta_r, 0, 0] = u`` for delta.

    ``delta_r`` and ``delta_e`` come first; ``delta_a`` then uses ``delta_r`` (no algebraic
    loop). ``u`` (3,), ``ds`` (3,) the diagonal of ``Ds``.
    """
    delta = np.empty(3)
    delta[1] = u[1] / ds[1]
    delta[2] = u[2] / ds[2]
    delta[0] = (u[0] - gamma1_sgn_D1_u_s1 * delta[1]) / ds[0]
    return delta
