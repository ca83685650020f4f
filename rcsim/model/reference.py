"""The third-order command generators (SPEC section 6).

``(s^3 + 3 l s^2 + 3 l^2 s + l^3) y_r = l^3 y*`` for phi_r and alpha_r, with state
``(y_r, y_r', y_r'')`` so that ``y_r'''`` is available to the control laws; ``beta_r = 0``.
"""

from __future__ import annotations

import numpy as np

from ..base.jit import jit


@jit
def command_rhs(yr, y_star, lam_r):
    """SPEC 6: ``d/dt (y, y', y'')`` for state ``yr = (y, y', y'')``, target ``y_star``.

    ``y''' = l^3 (y* - y) - 3 l^2 y' - 3 l y''``.
    """
    return (yr[1], yr[2],
            lam_r**3 * (y_star - yr[0]) - 3.0 * lam_r**2 * yr[1] - 3.0 * lam_r * yr[2])


@jit
def x1r_derivatives(ref):
    """``x1r``, ``x1r'``, ``x1r''`` (3-tuples, order phi, alpha, beta) from the generators.

    ``ref = (phi_r, phi_r', phi_r'', alpha_r, alpha_r', alpha_r'')`` (6,); ``beta_r = 0``.
    ``x1r''`` uses the state ``y''`` directly; ``x1r'''`` is not needed (Eq. 22 uses x1r'').
    """
    return (ref[0], ref[3], 0.0), (ref[1], ref[4], 0.0), (ref[2], ref[5], 0.0)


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
