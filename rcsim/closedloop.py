"""The closed loop: plant (full or design model) + the chosen law, as one vector field.

One right-hand-side signature for every law, ``rhs(t, y, args)`` with
``args = (c, model, kn, lp)``: the true coefficients (plant only), the plant selector
(:data:`rcsim.plant.FULL` or :data:`~rcsim.plant.DESIGN`), the controller's knowledge
(:class:`rcsim.aircraft.Known`) and the law's :class:`rcsim.laws.LawParams`.
The state layout is :mod:`rcsim.layout`'s.
"""

from __future__ import annotations

import numpy as np

from ._jit import jit
from .laws import ADAPTIVE, AVSC, adaptive, avsc, open_loop
from .layout import ALPHA, BETA, N_PLANT, PHI, THETA
from .plant import det_G1, plant_rhs


@jit
def control(t, y, kn, lp):
    """Dispatch to the configured law: ``(delta, lawdot, z1, z2, x2d)``."""
    if lp.law == AVSC:
        return avsc.control(t, y, kn, lp)
    if lp.law == ADAPTIVE:
        return adaptive.control(t, y, kn, lp)
    return open_loop.control(t, y, kn, lp)


@jit
def rhs(t, y, args):
    """The closed-loop vector field ``y' = F(t, y)`` (n,) for the layout of ``args``' law."""
    c, model, kn, lp = args
    delta, lawdot, z1, z2, x2d = control(t, y, kn, lp)
    out = np.empty(y.size)
    out[:N_PLANT] = plant_rhs(y[:N_PLANT], delta, c, model)
    out[N_PLANT:] = lawdot
    return out


@jit
def region_margin(y, kn, theta_max, det_min):
    """Distance to the edge of the model's region (SPEC 2); negative outside.

    ``min(theta_max - |theta|, |det G1| - det_min)``; NaN if the state is not finite.
    """
    theta = y[THETA]
    x1 = (y[PHI], y[ALPHA], y[BETA])
    return min(theta_max - abs(theta), abs(det_G1(x1, theta, kn)) - det_min)


@jit
def outputs(t, Y, args):
    """Re-evaluate the law along a stored trajectory ``Y`` (N, n) at times ``t`` (N,).

    Returns ``delta``, ``z1``, ``z2``, ``x2d``, each (N, 3).
    """
    c, model, kn, lp = args
    N = Y.shape[0]
    D, Z1, Z2, X2D = np.empty((N, 3)), np.empty((N, 3)), np.empty((N, 3)), np.empty((N, 3))
    for k in range(N):
        delta, lawdot, z1, z2, x2d = control(t[k], Y[k], kn, lp)
        for i in range(3):
            D[k, i], Z1[k, i], Z2[k, i], X2D[k, i] = delta[i], z1[i], z2[i], x2d[i]
    return D, Z1, Z2, X2D
