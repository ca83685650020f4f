"""Step 1 of the backstepping design, shared by every law built on it (Eqs. 13-19, 22-23).

Symbols as in the paper: ``x1 = (phi, alpha, beta)``, ``x2 = (p, r, q)``, ``theta = x3``;
``x1r``, ``x1r_d``, ``x1r_dd`` the reference and its first two derivatives; ``xt = x1 - x1r``;
``xs`` the integral of ``xt``; ``lambda_hat`` the estimate of ``lambda = (z_alpha, y_beta)``.
Vectors are CasADi column vectors (3,) (``lambda_hat``: (2,)).

``kn`` holds what the controller knows of the airframe (``gV = g0/V``, ``alpha0``, ``theta0``:
the known functions f10, f11, G1); the gains are ``C1`` (scalar), ``K0`` (3, diagonal) and
``Gamma1_inv`` (2, the diagonal of Gamma1^-1).
"""

from __future__ import annotations

import functools
from typing import NamedTuple

import casadi as ca

from ..model.aircraft import Known
from ..model.plant import G1, f3, f10, f11


class Step1(NamedTuple):
    """Eqs. (13), (15): ``xt``, ``z1``, the virtual control ``x2d``, ``z2 = x2 - x2d`` and
    ``G1`` (3, 3)."""

    xt: ca.SX
    z1: ca.SX
    x2d: ca.SX
    z2: ca.SX
    G1: ca.SX


def step1(x1, x2, theta, xs, x1r, x1r_d, lambda_hat, kn, C1, K0) -> Step1:
    """Eqs. (13), (15): ``z1 = xt + K0 xs``,
    ``x2d = G1^-1 v`` with ``v = x1r' - f10 - f11 lambda_hat - C1 z1 - K0 xt`` (Eq. 15),
    ``z2 = x2 - x2d``."""
    xt = x1 - x1r
    z1 = xt + K0 * xs
    v = x1r_d - f10(x1, theta, kn) - ca.mtimes(f11(x1, kn), lambda_hat) - C1 * z1 - K0 * xt
    G = G1(x1, theta, kn)
    x2d = ca.mtimes(ca.inv(G), v)
    return Step1(xt, z1, x2d, x2 - x2d, G)


def lambda_hat_dot(x1, z1, kn, Gamma1_inv):
    """Eq. (19): ``lambda_hat' = Gamma1^-1 f11^T z1`` (2,)."""
    return Gamma1_inv * ca.mtimes(f11(x1, kn).T, z1)


@functools.cache
def _split_function() -> ca.Function:
    """:func:`x2d_dot_split` as one CasADi function, its derivatives taken once by AD."""
    x1, x2, xs, x1r, x1r_d, x1r_dd, K0 = (ca.SX.sym(n, 3) for n in ("x1", "x2", "xs", "x1r", "x1r_d",
                                                                    "x1r_dd", "K0"))
    theta, C1 = ca.SX.sym("theta"), ca.SX.sym("C1")
    lambda_hat, Gamma1_inv, kns = ca.SX.sym("lambda_hat", 2), ca.SX.sym("Gamma1_inv", 2), ca.SX.sym("kn", 3)
    kn = Known(*ca.vertsplit(kns))
    s = step1(x1, x2, theta, xs, x1r, x1r_d, lambda_hat, kn, C1, K0)
    # x1' along the design model without its unknown part: x1' = a + f11 lambda (Eq. 5).
    a = f10(x1, theta, kn) + ca.mtimes(s.G1, x2)
    theta_d = f3(ca.vertcat(x1, x2, theta))
    lh_d = lambda_hat_dot(x1, s.z1, kn, Gamma1_inv)
    d = functools.partial(ca.jacobian, s.x2d)
    h10 = (ca.mtimes(d(x1), a) + d(theta) * theta_d + ca.mtimes(d(xs), s.xt) + ca.mtimes(d(x1r), x1r_d)
           + ca.mtimes(d(x1r_d), x1r_dd) + ca.mtimes(d(lambda_hat), lh_d))
    h11 = ca.mtimes(d(x1), f11(x1, kn))
    args = [x1, x2, theta, xs, x1r, x1r_d, x1r_dd, lambda_hat, kns, C1, K0, Gamma1_inv]
    return ca.Function("x2d_dot_split", args, [h10, h11])


def x2d_dot_split(x1, x2, theta, xs, x1r, x1r_d, x1r_dd, lambda_hat, kn, C1, K0, Gamma1_inv):
    """Eqs. (22)-(23): ``x2d' = h10 + h11 lambda`` along the design model (5), ``h10`` (3,)
    and ``h11`` (3, 2) (columns: the coefficients of z_alpha and of y_beta).

    The unknown lambda enters ``x2d'`` only through ``x1' = a + f11 lambda`` with
    ``a = f10 + G1 x2``, so by the chain rule over every argument of ``x2d`` (Eq. 15),

        h10 = dx2d/dx1 a + dx2d/dtheta theta' + dx2d/dxs xt + dx2d/dx1r x1r'
              + dx2d/dx1r' x1r'' + dx2d/dlambda_hat lambda_hat',      h11 = dx2d/dx1 f11,

    with ``theta' = f3`` and ``lambda_hat'`` of Eq. (19); the derivatives are exact (CasADi's
    AD). The ``dx2d/dxs xt`` term, through the integral state, is one the paper's Eq. (22)
    omits (SPEC 9); the regressor identity test fails without it.
    """
    return _split_function()(x1, x2, theta, xs, x1r, x1r_d, x1r_dd, lambda_hat, ca.vertcat(*kn), C1, K0,
                             Gamma1_inv)


__all__ = ["Step1", "lambda_hat_dot", "step1", "x2d_dot_split"]
