"""The aircraft: full model (Eq. 1, SPEC 2) for simulation, design model (Eq. 5, SPEC 4).

State ``x = (phi, alpha, beta, p, r, q, theta)``: ``x1 = x[0:3]``, ``x2 = x[3:6] = (p, r, q)``
(r before q, as in the paper), ``x3 = theta``. Controls ``delta = (delta_a, delta_r, delta_e)``.
Angles in rad, rates in rad/s. ``c`` is an :class:`rcsim.model.aircraft.Coefficients` whose
fields are numbers or CasADi symbols.

Every function here is written once for both uses: given CasADi symbols (``SX``) it returns
the expression the closed loop is built from; given numbers it returns numbers (CasADi ``DM``
for vectors). The design-model pieces (``f10``, ``f11``, ``G1``, ``f2`` and ``w``, ``B``)
are what the controllers may know; ``full_model`` is the truth the plant integrates.
:func:`plant_function` is Eq. (1) with its exact derivatives, for numeric analysis.
"""

from __future__ import annotations

import functools

import casadi as ca

from .aircraft import Coefficients


def full_model(x, delta, c):
    """Eq. (1): the full seven-state model. ``x`` (7,), ``delta`` (3,) -> ``xdot`` (7,)."""
    phi, alpha, beta, p, r, q, theta = (x[i] for i in range(7))
    da, dr, de = delta[0], delta[1], delta[2]
    dalpha = alpha - c.alpha0
    cth, sth = ca.cos(theta), ca.sin(theta)
    cph, sph = ca.cos(phi), ca.sin(phi)
    grav = c.gV * (cth * cph - ca.cos(c.theta0))
    pdot = (c.l_beta * beta + c.l_q * q + c.l_r * r
            + (c.l_betaalpha * beta + c.l_ralpha * r) * dalpha + c.l_p * p - c.i1 * q * r
            + (c.l_da + c.l_alphada * dalpha) * da + c.l_dr * dr)
    qdot = (c.mbar_alpha * dalpha + c.mbar_q * q + c.i2 * p * r - c.m_alphadot * p * beta
            + c.m_alphadot * grav + c.mbar_de * de)
    rdot = (c.n_beta * beta + c.n_r * r + c.n_p * p + c.n_palpha * p * dalpha - c.i3 * p * q
            + c.n_q * q + (c.n_da + c.n_alphada * dalpha) * da + c.n_dr * dr)
    alphadot = q - p * beta + c.z_alpha * dalpha + grav + c.z_de * de
    betadot = (c.y_beta * beta + p * (ca.sin(c.alpha0) + dalpha) - r * ca.cos(c.alpha0)
               + c.gV * cth * sph + c.y_da * da + c.y_dr * dr)
    tth = sth / cth
    phidot = p + q * tth * sph + r * tth * cph
    thetadot = q * cph - r * sph
    return ca.vertcat(phidot, alphadot, betadot, pdot, rdot, qdot, thetadot)


def f10(x1, theta, c):
    """Eq. (5): ``f10 = (0, (g0/V)(cos th cos phi - cos th0), (g0/V) cos th sin phi)`` (3,)."""
    phi = x1[0]
    return ca.vertcat(0.0, c.gV * (ca.cos(theta) * ca.cos(phi) - ca.cos(c.theta0)),
                      c.gV * ca.cos(theta) * ca.sin(phi))


def f11(x1, c):
    """Eq. (5): ``f11 = [[0, 0], [dalpha, 0], [0, beta]]`` (3, 2), multiplying lambda."""
    return ca.vertcat(ca.horzcat(0.0, 0.0), ca.horzcat(x1[1] - c.alpha0, 0.0), ca.horzcat(0.0, x1[2]))


def G1(x1, theta, c):
    """Eq. (3): ``G1(x1, x3)`` (3, 3), the x2 -> x1' gain of the kinematics."""
    phi, alpha, beta = x1[0], x1[1], x1[2]
    t = ca.tan(theta)
    return ca.vertcat(
        ca.horzcat(1.0, t * ca.cos(phi), t * ca.sin(phi)),
        ca.horzcat(-beta, 0.0, 1.0),
        ca.horzcat(ca.sin(c.alpha0) + alpha - c.alpha0, -ca.cos(c.alpha0), 0.0),
    )


def det_G1(x1, theta, c):
    """SPEC 2: ``det G1 = cos a0 + tan th [cos phi (sin a0 + dalpha) + beta sin phi cos a0]``."""
    phi, alpha, beta = x1[0], x1[1], x1[2]
    return ca.cos(c.alpha0) + ca.tan(theta) * (
        ca.cos(phi) * (ca.sin(c.alpha0) + alpha - c.alpha0) + beta * ca.sin(phi) * ca.cos(c.alpha0)
    )


def f2_rows(x, c):
    """SPEC 4: the rows of ``f2(x)``, so that ``f2 w = (F_p.w_p, F_r.w_r, F_q.w_q)``.

    ``F_p`` (7) = (beta, q, r, beta dalpha, r dalpha, p, q r),
    ``F_r`` (6) = (beta, r, p, p dalpha, q, p q),
    ``F_q`` (4) = (dalpha, q, p beta - (g0/V)(cos th cos phi - cos th0), p r).
    """
    phi, alpha, beta, p, r, q, theta = (x[i] for i in range(7))
    da = alpha - c.alpha0
    grav = c.gV * (ca.cos(theta) * ca.cos(phi) - ca.cos(c.theta0))
    F_p = ca.vertcat(beta, q, r, beta * da, r * da, p, q * r)
    F_r = ca.vertcat(beta, r, p, p * da, q, p * q)
    F_q = ca.vertcat(da, q, p * beta - grav, p * r)
    return F_p, F_r, F_q


N_WP, N_WR, N_WQ = 7, 6, 4
"""Lengths of w_p, w_r, w_q; w = (w_p, w_r, w_q) (17,) is laid out in that order (Eq. 2)."""
N_W = N_WP + N_WR + N_WQ
"""Entries of w (17)."""
B_ENTRIES = ("l_da", "l_dr", "n_da", "n_dr", "mbar_de")
"""The structurally nonzero entries of B (Eq. 6): b11, b12, b21, b22, b33."""


def w_vectors(c):
    """Eq. (2): ``w_p`` (7), ``w_r`` (6), ``w_q`` (4), the unknown parameters of ``f2 w``
    (tuples of numbers or symbols)."""
    w_p = (c.l_beta, c.l_q, c.l_r, c.l_betaalpha, c.l_ralpha, c.l_p, -c.i1)
    w_r = (c.n_beta, c.n_r, c.n_p, c.n_palpha, c.n_q, -c.i3)
    w_q = (c.mbar_alpha, c.mbar_q, -c.m_alphadot, c.i2)
    return w_p, w_r, w_q


def lam(c):
    """Eq. (2): ``lambda = (z_alpha, y_beta)``."""
    return (c.z_alpha, c.y_beta)


def B_matrix(c):
    """Eq. (6): ``B = G2(0) = [[l_da, l_dr, 0], [n_da, n_dr, 0], [0, 0, mbar_de]]`` (rows p, r, q),
    as a tuple of rows."""
    return ((c.l_da, c.l_dr, 0.0), (c.n_da, c.n_dr, 0.0), (0.0, 0.0, c.mbar_de))


def f2_times(x, w, c):
    """``f2(x) w`` (3,) in x2 order (p, r, q) for any parameter vector ``w`` (17,) laid out as
    (w_p, w_r, w_q) (Eq. 2)."""
    F_p, F_r, F_q = f2_rows(x, c)
    w = ca.vertcat(*w) if isinstance(w, list | tuple) else w
    return ca.vertcat(ca.dot(F_p, w[0:N_WP]), ca.dot(F_r, w[N_WP:N_WP + N_WR]),
                      ca.dot(F_q, w[N_WP + N_WR:N_W]))


def f2w(x, c):
    """``f2(x) w`` with the aircraft's own w, in x2 order (p, r, q)."""
    w_p, w_r, w_q = w_vectors(c)
    return f2_times(x, [*w_p, *w_r, *w_q], c)


def f3(x):
    """Eq. (1): ``theta' = f3(x1, x2) = q cos phi - r sin phi``."""
    return x[5] * ca.cos(x[0]) - x[4] * ca.sin(x[0])


def design_model(x, delta, c):
    """Eq. (5): ``x1' = f10 + f11 lambda + G1 x2``, ``x2' = f2 w + B delta``, ``x3' = f3``."""
    x1, x2, theta = ca.vertcat(x[0], x[1], x[2]), ca.vertcat(x[3], x[4], x[5]), x[6]
    d = ca.vertcat(delta[0], delta[1], delta[2])
    x1d = f10(x1, theta, c) + ca.mtimes(f11(x1, c), ca.vertcat(*lam(c))) + ca.mtimes(G1(x1, theta, c), x2)
    x2d = f2w(x, c) + ca.mtimes(_matrix(B_matrix(c)), d)
    return ca.vertcat(x1d, x2d, f3(x))


def _matrix(rows):
    """A CasADi matrix from a tuple of rows of numbers or symbols."""
    return ca.vertcat(*(ca.horzcat(*row) for row in rows))


PLANTS = {"full": full_model, "design": design_model}
"""``config.plant`` -> the model the closed loop integrates."""


@functools.cache
def plant_function(model: str = "full") -> ca.Function:
    """Eq. (1) (or the design model) as a numeric CasADi function with exact derivatives:
    ``(x (7), delta (3), c (33)) -> (xdot (7), A = dxdot/dx (7, 7), B = dxdot/ddelta (7, 3),
    dxdot/dc (7, 33))``, ``c`` in :class:`~rcsim.model.aircraft.Coefficients` order."""
    x, d = ca.SX.sym("x", 7), ca.SX.sym("delta", 3)
    cs = ca.SX.sym("c", len(Coefficients._fields))
    c = Coefficients(*ca.vertsplit(cs))
    xdot = PLANTS[model](x, d, c)
    return ca.Function(f"plant_{model}", [x, d, cs], [xdot, ca.jacobian(xdot, x), ca.jacobian(xdot, d),
                                                      ca.jacobian(xdot, cs)],
                       ["x", "delta", "c"], ["xdot", "A", "B", "dc"])


__all__ = [
    "B_ENTRIES", "B_matrix", "G1", "N_W", "N_WP", "N_WQ", "N_WR", "PLANTS", "det_G1", "design_model", "f10",
    "f11", "f2_rows", "f2_times", "f2w", "f3", "full_model", "lam", "plant_function", "w_vectors",
]
