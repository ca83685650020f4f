"""Step 1 of the backstepping design, shared by every law built on it (Eqs. 13-19, 22-23).

Symbols as in the paper: ``x1 = (phi, alpha, beta)``, ``x2 = (p, r, q)``, ``theta = x3``;
``x1r``, ``x1r_d``, ``x1r_dd`` the reference and its first two derivatives; ``xt = x1 - x1r``;
``xs`` the integral of ``xt``; ``lambda_hat`` the estimate of ``lambda = (z_alpha, y_beta)``.
Vectors are 3-tuples, matrices tuples of rows (:mod:`rcsim.model.linalg3`).

``kn`` holds what the controller knows of the airframe (``gV = g0/V``, ``alpha0``, ``theta0``:
the known functions f10, f11, G1); ``g`` the gains ``C1`` (scalar), ``K0`` (diagonal, 3) and
``Gamma1_inv`` (diagonal of Gamma1^-1, 2).
"""

from __future__ import annotations

import numpy as np

from ..base.jit import jit
from ..model.linalg3 import add, col, inv3, mul, mv, scale, sub
from ..model.plant import G1, f10, f11_mtv, f11_mv


@jit
def step1(x1, x2, theta, xs, x1r, x1r_d, lambda_hat, kn, g):
    """Eqs. (13), (15): the tracking errors and the virtual control.

    ``z1 = xt + K0 xs``, ``x2d = G1^-1 v`` with ``v = -f10 - f11 lambda_hat - C1 z1 + x1r' - K0 xt``
    (Eq. 15), ``z2 = x2 - x2d``. Returns ``xt, z1, x2d, z2, G1_, G1_inv``.
    """
    xt = sub(x1, x1r)
    z1 = add(xt, mul(g.K0, xs))
    f11_lh = f11_mv(x1, lambda_hat, kn)
    v = sub(sub(sub(x1r_d, f10(x1, theta, kn)), f11_lh), add(scale(g.C1, z1), mul(g.K0, xt)))
    G1_ = G1(x1, theta, kn)
    G1_inv = inv3(G1_)
    x2d = mv(G1_inv, v)
    z2 = sub(x2, x2d)
    return xt, z1, x2d, z2, G1_, G1_inv


@jit
def lambda_hat_dot(x1, z1, kn, g):
    """Eq. (19): ``lambda_hat' = Gamma1^-1 f11^T z1`` (2-tuple)."""
    f = f11_mtv(x1, z1, kn)
    return (g.Gamma1_inv[0] * f[0], g.Gamma1_inv[1] * f[1])


@jit
def x2d_dot_split(x1, x2, theta, xt, z1, x2d, x1r_d, x1r_dd, lambda_hat, G1_, G1_inv, kn, g):
    """Eqs. (22)-(23): ``x2d' = h10 + h11 lambda`` along the design model (5).

    The unknown lambda enters only through ``x1' = a + f11 lambda`` with ``a = f10 + G1 x2``.
    Differentiating ``G1 x2d = v`` gives ``x2d' = G1^-1 (v' - G1' x2d)`` and, collecting the
    ``x1'`` terms into ``P`` (3 x 3) and the rest into ``c``,

        x2d' = G1^-1 (P x1' + c),
        P = -df10/dx1 - d(f11 lambda_hat)/dx1 - (C1 I + K0) - M,   M[:, k] = (dG1/dx1_k) x2d,
        c = (C1 I + K0) x1r' - C1 K0 xt - (df10/dtheta + (dG1/dtheta) x2d) theta'
            - f11 lambda_hat' + x1r''.

    The ``-C1 K0 xt`` term comes from the integral state xs (Eq. 22 omits it; SPEC 9).
    Returns ``h10`` and the two columns of ``h11 = G1^-1 P f11`` (the coefficients of z_alpha
    and of y_beta): ``h10 = G1^-1 (P a + c)``.
    """
    phi, alpha, beta = x1
    p, r, q = x2
    cph, sph = np.cos(phi), np.sin(phi)
    cth, sth = np.cos(theta), np.sin(theta)
    tth = sth / cth
    gV = kn.gV
    dalpha = alpha - kn.alpha0
    CK = add((g.C1, g.C1, g.C1), g.K0)  # C1 I + K0 (diagonal)
    # (dG1/dphi) x2d: only the first row of G1 depends on phi.
    m_phi = -tth * sph * x2d[1] + tth * cph * x2d[2]
    P = (
        (-CK[0] - m_phi, 0.0, 0.0),
        (gV * cth * sph, -lambda_hat[0] - CK[1], x2d[0]),
        (-gV * cth * cph, -x2d[0], -lambda_hat[1] - CK[2]),
    )
    theta_d = q * cph - r * sph
    df10_dtheta = (0.0, -gV * sth * cph, -gV * sth * sph)
    dG1_dtheta_x2d = ((cph * x2d[1] + sph * x2d[2]) / cth**2, 0.0, 0.0)
    lh_d = lambda_hat_dot(x1, z1, kn, g)
    c = add(
        sub(
            sub(mul(CK, x1r_d), scale(g.C1, mul(g.K0, xt))),
            add(scale(theta_d, add(df10_dtheta, dG1_dtheta_x2d)), f11_mv(x1, lh_d, kn)),
        ),
        x1r_dd,
    )
    a = add(f10(x1, theta, kn), mv(G1_, x2))
    h10 = mv(G1_inv, add(mv(P, a), c))
    # f11 = [dalpha e_alpha, beta e_beta]: its columns pick columns 1 and 2 of P.
    h11_z_alpha = mv(G1_inv, scale(dalpha, col(P, 1)))
    h11_y_beta = mv(G1_inv, scale(beta, col(P, 2)))
    return h10, h11_z_alpha, h11_y_beta
