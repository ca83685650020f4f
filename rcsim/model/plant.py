"""The aircraft: full model (Eq. 1, SPEC 2) for simulation, design model (Eq. 5, SPEC 4).

State ``x = (phi, alpha, beta, p, r, q, theta)``: ``x1 = x[0:3]``, ``x2 = x[3:6] = (p, r, q)``
(r before q, as in the paper), ``x3 = theta``. Controls ``delta = (delta_a, delta_r, delta_e)``.
Angles in rad, rates in rad/s. ``c`` is an :class:`rcsim.model.aircraft.Coefficients`.

The design-model pieces (``f10``, ``f11``, ``G1``, ``f2`` and ``w``, ``B``) are what the
controllers may know; ``full_model`` is the truth the plant integrates.
"""

from __future__ import annotations

import numpy as np

from ..base.jit import jit
from .linalg3 import add, mv


@jit
def full_model(x, delta, c):
    """Eq. (1): the full seven-state model. ``x`` (7,), ``delta`` (3,) -> ``xdot`` (7,)."""
    out = np.empty(7)
    full_model_into(x, delta, c, out)
    return out


@jit
def full_model_into(x, delta, c, out):
    """Eq. (1), written into ``out[0:7]`` (the hot path: no allocation)."""
    phi, alpha, beta, p, r, q, theta = x[0], x[1], x[2], x[3], x[4], x[5], x[6]
    da, dr, de = delta[0], delta[1], delta[2]
    dalpha = alpha - c.alpha0
    cth, sth = np.cos(theta), np.sin(theta)
    cph, sph = np.cos(phi), np.sin(phi)
    grav = c.gV * (cth * cph - np.cos(c.theta0))
    pdot = (c.l_beta * beta + c.l_q * q + c.l_r * r
            + (c.l_betaalpha * beta + c.l_ralpha * r) * dalpha + c.l_p * p - c.i1 * q * r
            + (c.l_da + c.l_alphada * dalpha) * da + c.l_dr * dr)
    qdot = (c.mbar_alpha * dalpha + c.mbar_q * q + c.i2 * p * r - c.m_alphadot * p * beta
            + c.m_alphadot * grav + c.mbar_de * de)
    rdot = (c.n_beta * beta + c.n_r * r + c.n_p * p + c.n_palpha * p * dalpha - c.i3 * p * q
            + c.n_q * q + (c.n_da + c.n_alphada * dalpha) * da + c.n_dr * dr)
    alphadot = q - p * beta + c.z_alpha * dalpha + grav + c.z_de * de
    betadot = (c.y_beta * beta + p * (np.sin(c.alpha0) + dalpha) - r * np.cos(c.alpha0)
               + c.gV * cth * sph + c.y_da * da + c.y_dr * dr)
    tth = sth / cth
    phidot = p + q * tth * sph + r * tth * cph
    thetadot = q * cph - r * sph
    out[0], out[1], out[2] = phidot, alphadot, betadot
    out[3], out[4], out[5] = pdot, rdot, qdot
    out[6] = thetadot


@jit
def f10(x1, theta, c):
    """Eq. (5): ``f10 = (0, (g0/V)(cos th cos phi - cos th0), (g0/V) cos th sin phi)``."""
    phi = x1[0]
    return (0.0, c.gV * (np.cos(theta) * np.cos(phi) - np.cos(c.theta0)),
            c.gV * np.cos(theta) * np.sin(phi))


@jit
def f11(x1, c):
    """Eq. (5): ``f11 = [[0, 0], [dalpha, 0], [0, beta]]`` (3 rows of 2), multiplying lambda."""
    return ((0.0, 0.0), (x1[1] - c.alpha0, 0.0), (0.0, x1[2]))


@jit
def f11_mv(x1, lam_, c):
    """``f11 lambda = (0, dalpha lambda_1, beta lambda_2)`` for any 2-vector ``lam_``."""
    return (0.0, (x1[1] - c.alpha0) * lam_[0], x1[2] * lam_[1])


@jit
def f11_mtv(x1, z, c):
    """``f11^T z = (dalpha z_2, beta z_3)`` for a 3-vector ``z``."""
    return ((x1[1] - c.alpha0) * z[1], x1[2] * z[2])


@jit
def G1(x1, theta, c):
    """Eq. (3): ``G1(x1, x3)`` (3 x 3, rows), the x2 -> x1' gain of the kinematics."""
    phi, alpha, beta = x1[0], x1[1], x1[2]
    t = np.tan(theta)
    return (
        (1.0, t * np.cos(phi), t * np.sin(phi)),
        (-beta, 0.0, 1.0),
        (np.sin(c.alpha0) + alpha - c.alpha0, -np.cos(c.alpha0), 0.0),
    )


@jit
def det_G1(x1, theta, c):
    """SPEC 2: ``det G1 = cos a0 + tan th [cos phi (sin a0 + dalpha) + beta sin phi cos a0]``."""
    phi, alpha, beta = x1[0], x1[1], x1[2]
    return np.cos(c.alpha0) + np.tan(theta) * (
        np.cos(phi) * (np.sin(c.alpha0) + alpha - c.alpha0) + beta * np.sin(phi) * np.cos(c.alpha0)
    )


@jit
def f2_rows(x, c):
    """SPEC 4: the rows of ``f2(x)``, so that ``f2 w = (F_p.w_p, F_r.w_r, F_q.w_q)``.

    ``F_p`` (7) = (beta, q, r, beta dalpha, r dalpha, p, q r),
    ``F_r`` (6) = (beta, r, p, p dalpha, q, p q),
    ``F_q`` (4) = (dalpha, q, p beta - (g0/V)(cos th cos phi - cos th0), p r).
    """
    phi, alpha, beta, p, r, q, theta = x[0], x[1], x[2], x[3], x[4], x[5], x[6]
    da = alpha - c.alpha0
    grav = c.gV * (np.cos(theta) * np.cos(phi) - np.cos(c.theta0))
    F_p = (beta, q, r, beta * da, r * da, p, q * r)
    F_r = (beta, r, p, p * da, q, p * q)
    F_q = (da, q, p * beta - grav, p * r)
    return F_p, F_r, F_q


N_WP, N_WR, N_WQ = 7, 6, 4
"""Lengths of w_p, w_r, w_q; w = (w_p, w_r, w_q) (17,) is laid out in that order (Eq. 2)."""
N_W = N_WP + N_WR + N_WQ
"""Entries of w (17)."""
B_ENTRIES = ("l_da", "l_dr", "n_da", "n_dr", "mbar_de")
"""The structurally nonzero entries of B (Eq. 6): b11, b12, b21, b22, b33."""


@jit
def w_vectors(c):
    """Eq. (2): ``w_p`` (7), ``w_r`` (6), ``w_q`` (4), the unknown parameters of ``f2 w``."""
    w_p = (c.l_beta, c.l_q, c.l_r, c.l_betaalpha, c.l_ralpha, c.l_p, -c.i1)
    w_r = (c.n_beta, c.n_r, c.n_p, c.n_palpha, c.n_q, -c.i3)
    w_q = (c.mbar_alpha, c.mbar_q, -c.m_alphadot, c.i2)
    return w_p, w_r, w_q


@jit
def lam(c):
    """Eq. (2): ``lambda = (z_alpha, y_beta)``."""
    return (c.z_alpha, c.y_beta)


@jit
def B_matrix(c):
    """Eq. (6): ``B = G2(0) = [[l_da, l_dr, 0], [n_da, n_dr, 0], [0, 0, mbar_de]]`` (rows p, r, q)."""
    return ((c.l_da, c.l_dr, 0.0), (c.n_da, c.n_dr, 0.0), (0.0, 0.0, c.mbar_de))


@jit
def _dot_n(a, b):
    acc = 0.0
    for i in range(len(a)):
        acc += a[i] * b[i]
    return acc


@jit
def f2w(x, c):
    """``f2(x) w`` in x2 order (p, r, q)."""
    F_p, F_r, F_q = f2_rows(x, c)
    w_p, w_r, w_q = w_vectors(c)
    return (_dot_n(F_p, w_p), _dot_n(F_r, w_r), _dot_n(F_q, w_q))


@jit
def f3(x):
    """Eq. (1): ``theta' = f3(x1, x2) = q cos phi - r sin phi``."""
    return x[5] * np.cos(x[0]) - x[4] * np.sin(x[0])


@jit
def design_model(x, delta, c):
    """Eq. (5): ``x1' = f10 + f11 lambda + G1 x2``, ``x2' = f2 w + B delta``, ``x3' = f3``."""
    x1, x2, theta = (x[0], x[1], x[2]), (x[3], x[4], x[5]), x[6]
    d = (delta[0], delta[1], delta[2])
    x1d = add(add(f10(x1, theta, c), f11_mv(x1, lam(c), c)), mv(G1(x1, theta, c), x2))
    x2d = add(f2w(x, c), mv(B_matrix(c), d))
    out = np.empty(7)
    out[0], out[1], out[2] = x1d
    out[3], out[4], out[5] = x2d
    out[6] = f3(x)
    return out


FULL, DESIGN = 0, 1
"""Plant selectors for the compiled closed loop (``model`` argument of :func:`plant_rhs`)."""


@jit
def plant_rhs(x, delta, c, model, out):
    """The plant the closed loop integrates, ``full_model`` or ``design_model``, written into
    ``out[0:7]``."""
    if model == DESIGN:
        out[0:7] = design_model(x, delta, c)
    else:
        full_model_into(x, delta, c, out)
