"""The closed loop: plant (full or design model), actuators and the chosen law, as one
vector field.

One right-hand-side signature for every law, ``rhs(t, y, args)`` with
``args = (c, model, kn, lp, la, L, act, mem)``: the true coefficients (plant only), the plant
selector (:data:`rcsim.plant.FULL` or :data:`~rcsim.plant.DESIGN`), the controller's
knowledge (:class:`rcsim.aircraft.Known`), the law's :class:`rcsim.laws.LawParams` and
:class:`~rcsim.laws.LawArrays`, the state layout's :class:`rcsim.layout.Offsets`, the
:class:`rcsim.actuators.Actuator` and its sampled-data memory ``mem``.
"""

from __future__ import annotations

import numpy as np

from ._jit import jit
from .actuators import HELD, actuate, draw_noise, hold, measured
from .laws import (
    ADAPTIVE,
    ADAPTIVE_INVERSE,
    AVSC,
    BACKSTEPPING_KNOWN,
    VSC_NOMINAL,
    adaptive,
    adaptive_inverse,
    avsc,
    inverse,
    open_loop,
)
from .layout import ALPHA, BETA, PHI, THETA
from .plant import det_G1, plant_rhs


@jit
def control(t, y, kn, lp, la, L, out):
    """Dispatch to the configured law: ``(delta_cmd, z1, z2, x2d)``; law-state derivatives go
    into ``out``."""
    if lp.law == AVSC:
        return avsc.control(t, y, kn, lp, la, L, out)
    if lp.law == ADAPTIVE:
        return adaptive.control(t, y, kn, lp, la, L, out)
    if lp.law == BACKSTEPPING_KNOWN or lp.law == VSC_NOMINAL:
        return inverse.control(t, y, kn, lp, la, L, out)
    if lp.law == ADAPTIVE_INVERSE:
        return adaptive_inverse.control(t, y, kn, lp, la, L, out)
    return open_loop.control(t, y, kn, lp, la, L, out)


@jit
def rhs(t, y, args):
    """The closed-loop vector field ``y' = F(t, y)`` (n,)."""
    c, model, kn, lp, la, L, act, mem = args
    out = np.empty(y.size)
    ym = measured(y, act, mem) if act.noisy else y
    delta_cmd, z1, z2, x2d = control(t, ym, kn, lp, la, L, out)
    delta = actuate(y, delta_cmd, act, mem, L, out) if act.active else delta_cmd
    plant_rhs(y, delta, c, model, out)
    return out


@jit
def sample(t, y, args):
    """At a sample instant of a sampled-data controller: draw the measurement error and
    hold the law's command (:mod:`rcsim.actuators`)."""
    c, model, kn, lp, la, L, act, mem = args
    if act.noisy:
        draw_noise(act, mem)
    scratch = np.empty(y.size)
    delta_cmd, z1, z2, x2d = control(t, measured(y, act, mem), kn, lp, la, L, scratch)
    hold(delta_cmd, act, mem, L)


@jit
def law_margin(y, lp, L):
    """The law's own validity margin (negative outside): only ``adaptive_inverse`` has one."""
    if lp.law == ADAPTIVE_INVERSE:
        return adaptive_inverse.law_margin(y, lp, L)
    return np.inf


@jit
def margins(y, args, theta_max, det_min):
    """Distances to the edges of where the run is valid, each negative outside (SPEC 2):
    ``(theta_max - |theta|, |det G1| - det_min, law margin)`` (:func:`law_margin`)."""
    kn, lp, L = args[2], args[3], args[5]
    theta = y[THETA]
    x1 = (y[PHI], y[ALPHA], y[BETA])
    return theta_max - abs(theta), abs(det_G1(x1, theta, kn)) - det_min, law_margin(y, lp, L)


@jit
def region_margin(y, args, theta_max, det_min):
    """The smallest of :func:`margins`: negative outside the region, NaN if not finite."""
    m_theta, m_det, m_law = margins(y, args, theta_max, det_min)
    return min(m_theta, m_det, m_law)


@jit
def outputs(t, Y, M, args):
    """Re-evaluate the law along a stored trajectory ``Y`` (m, n) at times ``t`` (m,), with
    the sampled-data memory ``M`` (m, MEM_SIZE) the integrator recorded.

    Returns the applied deflections, the law's command, ``z1``, ``z2``, ``x2d``, each (m, 3).
    """
    c, model, kn, lp, la, L, act, mem = args
    m = Y.shape[0]
    D, Dc = np.empty((m, 3)), np.empty((m, 3))
    Z1, Z2, X2D = np.empty((m, 3)), np.empty((m, 3)), np.empty((m, 3))
    scratch = np.empty(Y.shape[1])
    for k in range(m):
        mem_k = M[k].copy()
        delta_cmd, z1, z2, x2d = control(t[k], measured(Y[k], act, mem_k), kn, lp, la, L, scratch)
        delta = actuate(Y[k], delta_cmd, act, mem_k, L, scratch)
        for i in range(3):
            D[k, i], Z1[k, i], Z2[k, i], X2D[k, i] = delta[i], z1[i], z2[i], x2d[i]
            Dc[k, i] = mem_k[HELD + i] if act.zoh else delta_cmd[i]
    return D, Dc, Z1, Z2, X2D
