"""The third-order command generators (SPEC section 6).

``(s^3 + 3 l s^2 + 3 l^2 s + l^3) y_r = l^3 y*`` for phi_r and alpha_r, with state
``(y_r, y_r', y_r'')`` so that ``y_r'''`` is available to the control laws; ``beta_r = 0``.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from .layout import BlockSpec


def command_rhs(yr, y_star, lam_r):
    """SPEC 6: ``d/dt (y, y', y'')`` (3,) for the state ``yr = (y, y', y'')``, target ``y_star``:
    ``y''' = l^3 (y* - y) - 3 l^2 y' - 3 l y''``."""
    return ca.vertcat(yr[1], yr[2],
                      lam_r**3 * (y_star - yr[0]) - 3.0 * lam_r**2 * yr[1] - 3.0 * lam_r * yr[2])


def x1r_derivatives(ref):
    """``x1r``, ``x1r'``, ``x1r''`` (each (3,), order phi, alpha, beta) from the generators'
    state ``ref = (phi_r, phi_r', phi_r'', alpha_r, alpha_r', alpha_r'')`` (6,); ``beta_r = 0``."""
    return (ca.vertcat(ref[0], ref[3], 0.0), ca.vertcat(ref[1], ref[4], 0.0),
            ca.vertcat(ref[2], ref[5], 0.0))


def command_analytic(t, y0: float, y_star: float, lam_r: float) -> np.ndarray:
    """Closed-form response from rest at ``y0``: ``y* + (y0 - y*) e^{-lt}(1 + lt + (lt)^2/2)``.

    Returns an array ``(len(t), 3)`` of ``(y, y', y'')``: the triple pole at ``-l`` with all
    derivatives zero at ``t = 0``. Used by tests and by the command-filter settling estimate.
    """
    t = np.asarray(t, dtype=float)
    s = lam_r * t
    e = np.exp(-s)
    d = y0 - y_star
    y = y_star + d * e * (1.0 + s + 0.5 * s**2)
    yd = -d * lam_r * e * 0.5 * s**2
    ydd = -d * lam_r**2 * e * (s - 0.5 * s**2)
    return np.stack([y, yd, ydd], axis=-1)


REFERENCE = BlockSpec(
    "reference",
    ("phi_r", "phi_r_d", "phi_r_dd", "alpha_r", "alpha_r_d", "alpha_r_dd"),
    "rad, rad/s, rad/s^2",
)
"""The generators' state: (phi_r, phi_r', phi_r'', alpha_r, alpha_r', alpha_r'') (SPEC 6)."""
PARAMS = (BlockSpec("targets", ("phi_star", "alpha_star", "lambda_r"), "rad, rad, 1/s"),)
"""The targets phi*, alpha* and the pole lambda_r."""


def initial_reference(alpha0: float) -> np.ndarray:
    """SPEC 6: command generators at rest with ``phi_r(0) = 0``, ``alpha_r(0) = alpha0``."""
    return np.array([0.0, 0.0, 0.0, alpha0, 0.0, 0.0])


def reference_rates(ref, targets):
    """``d/dt`` of the generators' state (6,) for ``targets = (phi*, alpha*, lambda_r)``."""
    return ca.vertcat(command_rhs(ref[0:3], targets[0], targets[2]), command_rhs(ref[3:6], targets[1],
                                                                                  targets[2]))
