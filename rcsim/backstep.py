"""Step 1 of the backstepping design, shared by every law built on it (Eqs. 13-19, 22-23).

Symbols as in the paper: ``x1 = (phi, alpha, beta)``, ``x2 = (p, r, q)``, ``theta = x3``;
``x1r``, ``x1r'``, ``x1r''`` the reference and its derivatives; ``xt = x1 - x1r``; ``xs`` the
integral of ``xt``; ``lambda_hat`` the estimate of ``lambda = (z_alpha, y_beta)``.

``kn`` holds what the controller knows of the airframe (``gV = g0/V``, ``alpha0``, ``theta0``:
the known functions f10, f11, G1 of the design model); ``g`` holds the gains ``C1`` (scalar),
``K0`` (3,) (the diagonal of K0) and ``Gamma1_inv`` (2,) (the diagonal of Gamma1^-1).
"""

from __future__ import annotations

import numpy as np

from ._jit import jit
from .linalg3 import inv3, mm, mtv, mv
from .plant import G1, f10, f11


@jit
def step1(x1, x2, theta, xs, x1r, x1r_d, lambda_hat, kn, g):
    """Eqs. (13), (15), (19): the virtual control and the Step-1 adaptation.

    Returns ``xt, z1, x2d, z2, G1_, G1_inv`` (vectors (3,), matrices (3, 3)), where
    ``z1 = xt + K0 xs``, ``v = -f10 - f11 lambda_hat - C1 z1 + x1r' - K0 xt`` and
    ``x2d = G1^-1 v`` (Eq. 15), ``z2 = x2 - x2d``.
    """
    xt = x1 - x1r
    z1 = xt + g.K0 * xs
    v = -f10(x1, theta, kn) - mv(f11(x1, kn), lambda_hat) - g.C1 * z1 + x1r_d - g.K0 * xt
    G1_ = G1(x1, theta, kn)
    G1_inv = inv3(G1_)
    x2d = mv(G1_inv, v)
    z2 = x2 - x2d
    return xt, z1, x2d, z2, G1_, G1_inv


@jit
def lambda_hat_dot(x1, z1, kn, g):
    """Eq. (19): ``lambda_hat' = Gamma1^-1 f11^T z1`` (2,)."""
    return g.Gamma1_inv * mtv(f11(x1, kn), z1)


@jit
def x2d_dot_split(x1, x2, theta, xt, z1, x2d, x1r_d, x1r_dd, lambda_hat, G1_, G1_inv, kn, g):
    """Eqs. (22)-(23): ``x2d' = h10 + h11 lambda`` along the design model (5).

    The unknown lambda enters only through ``x1' = a + f11 lambda`` with ``a = f10 + G1 x2``.
    Differentiating ``G1 x2d = v`` gives ``x2d' = G1^-1 (v' - G1' x2d)`` and, collecting the
    ``x1'`` terms into ``P`` (3, 3) and the rest into ``c``,

        x2d' = G1^-1 (P x1' + c),
        P = -df10/dx1 - d(f11 lambda_hat)/dx1 - (C1 I + K0) - M,   M[:, k] = (dG1/dx1_k) x2d,
        c = (C1 I + K0) x1r' - C1 K0 xt - (df10/dtheta + (dG1/dtheta) x2d) theta'
            - f11 lambda_hat' + x1r''.

    The ``-C1 K0 xt`` term comes from the integral state xs (Eq. 22 omits it; SPEC 9).
    Returns ``h10`` (3,) and ``h11`` (3, 2): ``h11 = G1^-1 P f11``, ``h10 = G1^-1 (P a + c)``.
    """
    phi, alpha, beta = x1[0], x1[1], x1[2]
    p, r, q = x2[0], x2[1], x2[2]
    cph, sph = np.cos(phi), np.sin(phi)
    cth, sth = np.cos(theta), np.sin(theta)
    tth = sth / cth
    gV = kn.gV
    F11 = f11(x1, kn)

    P = np.zeros((3, 3))
    # -d f10 / d x1: only phi enters f10.
    P[1, 0] += gV * cth * sph
    P[2, 0] += -gV * cth * cph
    # -d (f11 lambda_hat) / d x1: f11 lambda_hat = (0, dalpha lh1, beta lh2).
    P[1, 1] += -lambda_hat[0]
    P[2, 2] += -lambda_hat[1]
    # -(C1 I + K0)
    for i in range(3):
        P[i, i] += -(g.C1 + g.K0[i])
    # -M: (dG1/dphi) x2d, (dG1/dalpha) x2d, (dG1/dbeta) x2d as columns.
    P[0, 0] += -(-tth * sph * x2d[1] + tth * cph * x2d[2])
    P[2, 1] += -x2d[0]
    P[1, 2] += x2d[0]

    theta_d = q * cph - r * sph
    dG1_dtheta_x2d = np.array([(cph * x2d[1] + sph * x2d[2]) / cth**2, 0.0, 0.0])
    df10_dtheta = np.array([0.0, -gV * sth * cph, -gV * sth * sph])
    c = ((g.C1 + g.K0) * x1r_d - g.C1 * g.K0 * xt
         - (df10_dtheta + dG1_dtheta_x2d) * theta_d
         - mv(F11, lambda_hat_dot(x1, z1, kn, g)) + x1r_dd)
    a = f10(x1, theta, kn) + mv(G1_, x2)
    h11 = mm(G1_inv, mm(P, F11))
    h10 = mv(G1_inv, mv(P, a) + c)
    return h10, h11
