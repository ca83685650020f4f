"""What every backstepping law does first: read its states, advance the command generators
and run Step 1 (Eqs. 13-19). One definition, shared by the AVSC and adaptive laws."""

from __future__ import annotations

import numpy as np

from .._jit import jit
from ..backstep import lambda_hat_dot, step1
from ..layout import ALPHA, BETA, LAM, N_PLANT, PHI, REF, THETA, XS, P, Q, R
from ..reference import command_rhs, x1r_derivatives


@jit
def backstep_front(y, kn, lp):
    """Unpack the closed-loop state ``y`` and evaluate Step 1.

    Returns ``(x1, x2, theta, xt, z1, x2d, z2, G1_, G1_inv, x1r_d, x1r_dd, lambda_hat, head)``;
    ``head`` (array) is the derivative of the blocks reference, xs and lambda_hat, in layout order.
    """
    x1 = (y[PHI], y[ALPHA], y[BETA])
    x2 = (y[P], y[R], y[Q])
    theta = y[THETA]
    ref = (y[REF], y[REF + 1], y[REF + 2], y[REF + 3], y[REF + 4], y[REF + 5])
    xs = (y[XS], y[XS + 1], y[XS + 2])
    lambda_hat = (y[LAM], y[LAM + 1])
    x1r, x1r_d, x1r_dd = x1r_derivatives(ref)
    xt, z1, x2d, z2, G1_, G1_inv = step1(x1, x2, theta, xs, x1r, x1r_d, lambda_hat, kn, lp)
    head = np.empty(LAM + 2 - N_PLANT)
    o = REF - N_PLANT
    head[o], head[o + 1], head[o + 2] = command_rhs(ref[0:3], lp.phi_star, lp.lam_r)
    head[o + 3], head[o + 4], head[o + 5] = command_rhs(ref[3:6], lp.alpha_star, lp.lam_r)
    o = XS - N_PLANT
    head[o], head[o + 1], head[o + 2] = xt
    o = LAM - N_PLANT
    head[o], head[o + 1] = lambda_hat_dot(x1, z1, kn, lp)
    return x1, x2, theta, xt, z1, x2d, z2, G1_, G1_inv, x1r_d, x1r_dd, lambda_hat, head


@jit
def solve_triangular_law(u, ds, gamma1_sgn_D1_u_s1):
    """Eq. (26): solve ``Ds delta + [gamma1 sgn(D1) u_s1 delta_r, 0, 0] = u`` for delta.

    ``delta_r`` and ``delta_e`` come first; ``delta_a`` then uses ``delta_r`` (no algebraic
    loop). ``ds`` is the diagonal of ``Ds``.
    """
    delta_r = u[1] / ds[1]
    delta_e = u[2] / ds[2]
    delta_a = (u[0] - gamma1_sgn_D1_u_s1 * delta_r) / ds[0]
    return (delta_a, delta_r, delta_e)
