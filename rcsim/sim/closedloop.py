"""The closed loop: plant (full or design model), actuators and the chosen law, as one
vector field in the solvers' signature (:mod:`rcsim.solvers.common`).

``rhs(t, y, d, loop)``, ``sample(t, y, d, loop)`` and ``margin(y, loop)`` take the state
``y`` (layout: :mod:`rcsim.model.layout`), the sampled-data memory ``d`` (held command,
measurement error: :mod:`rcsim.sim.actuators`) and a :class:`Loop`, the named record of
everything else. The ``advance_*`` functions bind the generic compiled solvers to this
vector field (one small cached function per method, see :data:`rcsim.base.jit.jit_inline`).
"""

from __future__ import annotations

import types
from typing import Any, NamedTuple

import numba
import numpy as np

from ..base.jit import jit
from ..laws.registry import law_control, law_margin
from ..model.aircraft import Coefficients, Known
from ..model.layout import ALPHA, BETA, PHI, THETA, Offsets
from ..model.plant import det_G1, plant_rhs
from ..solvers import dopri5, radau5
from ..solvers.common import spectral_radius
from .actuators import HELD, Actuator, actuate, draw_noise, hold, measured, seed

LEFT_THETA, LEFT_DET, LAW_SINGULAR, NONFINITE_STATE = range(4)
"""Which edge of the region a run left by (:func:`exit_kind`)."""


class Loop(NamedTuple):
    """Everything the closed-loop vector field needs besides ``t``, ``y`` and ``d``.

    ``c``: the true coefficients (plant only); ``model``: :data:`rcsim.model.plant.FULL` or
    :data:`~rcsim.model.plant.DESIGN`; ``kn``: what the controller knows
    (:class:`rcsim.model.aircraft.Known`); ``lp``, ``la``: the law's
    parameter record and arrays record (:mod:`rcsim.laws`: the law is the one whose record
    ``lp`` is); ``L``: the state
    layout's :class:`rcsim.model.layout.Offsets`; ``act``: the :class:`rcsim.sim.actuators.Actuator`;
    ``theta_max`` (rad) and ``det_min``: the region's bounds (SPEC 2).
    """

    c: Coefficients
    model: int
    kn: Known
    lp: Any
    la: Any
    L: Offsets
    act: Actuator
    theta_max: float
    det_min: float


@jit
def rhs(t, y, d, loop):
    """The closed-loop vector field ``y' = F(t, y; d)`` (n,)."""
    out = np.empty(y.size)
    act = loop.act
    ym = measured(y, act, d) if act.noisy else y
    delta_cmd, z1, z2, x2d = law_control(t, ym, loop.kn, loop.lp, loop.la, loop.L, out)
    delta = actuate(y, delta_cmd, act, d, loop.L, out) if act.active else delta_cmd
    plant_rhs(y, delta, loop.c, loop.model, out)
    return out


@jit
def sample(t, y, d, loop):
    """At a sample instant of a sampled-data controller: draw the measurement error and
    hold the law's command (:mod:`rcsim.sim.actuators`)."""
    act = loop.act
    if act.noisy:
        draw_noise(act, d)
    scratch = np.empty(y.size)
    delta_cmd, z1, z2, x2d = law_control(t, measured(y, act, d), loop.kn, loop.lp, loop.la, loop.L, scratch)
    hold(delta_cmd, act, d, loop.L)


@jit
def margins(y, loop):
    """Distances to the edges of where the run is valid, each negative outside (SPEC 2):
    ``(theta_max - |theta|, |det G1| - det_min, the law's own margin)`` (a law without one:
    inf; :func:`rcsim.laws.registry.law_margin`)."""
    theta = y[THETA]
    x1 = (y[PHI], y[ALPHA], y[BETA])
    return (loop.theta_max - abs(theta), abs(det_G1(x1, theta, loop.kn)) - loop.det_min,
            law_margin(y, loop.lp, loop.L))


@jit
def margin(y, loop):
    """The smallest of :func:`margins`: negative outside the region, NaN if not finite."""
    m_theta, m_det, m_law = margins(y, loop)
    return min(m_theta, m_det, m_law)


@jit
def exit_kind(y, loop):
    """Which edge of the region a state at (or past) it is closest to: the constraint with the
    smallest of :func:`margins` (:data:`LEFT_THETA`, ...), or :data:`NONFINITE_STATE`."""
    if not np.all(np.isfinite(y)):
        return NONFINITE_STATE
    m_theta, m_det, m_law = margins(y, loop)
    if m_theta <= m_det and m_theta <= m_law:
        return LEFT_THETA
    return LAW_SINGULAR if m_law < m_det else LEFT_DET


@jit
def advance_dopri5(loop, t_out, Y, D, y, d, st, opts):
    """:func:`rcsim.solvers.dopri5.advance` bound to this closed loop."""
    if st.n_out == 0 and loop.act.noisy:
        seed(loop.act)
    return dopri5.advance(rhs, sample, margin, loop, t_out, Y, D, y, d, st, opts)


@jit
def advance_radau5(loop, t_out, Y, D, y, d, st, opts):
    """:func:`rcsim.solvers.radau5.advance` bound to this closed loop."""
    if st.n_out == 0 and loop.act.noisy:
        seed(loop.act)
    return radau5.advance(rhs, sample, margin, loop, t_out, Y, D, y, d, st, opts)


@jit
def stiffness(t, y, d, loop, iterations):
    """:func:`rcsim.solvers.common.spectral_radius` of this closed loop at ``(t, y)``."""
    return spectral_radius(rhs, t, y, d, loop, rhs(t, y, d, loop), iterations)


@jit
def outputs(t, Y, M, loop):
    """Re-evaluate the law along a stored trajectory ``Y`` (m, n) at times ``t`` (m,), with
    the sampled-data memory ``M`` (m, MEM_SIZE) the integrator recorded.

    Returns the applied deflections, the law's command, ``z1``, ``z2``, ``x2d``, each (m, 3).
    """
    act = loop.act
    m = Y.shape[0]
    D, Dc = np.empty((m, 3)), np.empty((m, 3))
    Z1, Z2, X2D = np.empty((m, 3)), np.empty((m, 3)), np.empty((m, 3))
    scratch = np.empty(Y.shape[1])
    for k in range(m):
        mem_k = M[k].copy()
        delta_cmd, z1, z2, x2d = law_control(t[k], measured(Y[k], act, mem_k), loop.kn, loop.lp, loop.la,
                                             loop.L, scratch)
        delta = actuate(Y[k], delta_cmd, act, mem_k, loop.L, scratch)
        for i in range(3):
            D[k, i], Z1[k, i], Z2[k, i], X2D[k, i] = delta[i], z1[i], z2[i], x2d[i]
            Dc[k, i] = mem_k[HELD + i] if act.zoh else delta_cmd[i]
    return D, Dc, Z1, Z2, X2D


class Functions(NamedTuple):
    """The closed loop's compiled functions, as one set: the package's own (cached on disk)
    or, for a law defined outside the package, uncached copies (:func:`functions`)."""

    rhs: Any
    margin: Any
    exit_kind: Any
    advance_dopri5: Any
    advance_radau5: Any
    stiffness: Any
    outputs: Any


_FUNCTIONS = ("rhs", "sample", "margins", "margin", "exit_kind", "advance_dopri5", "advance_radau5",
              "stiffness", "outputs")
CACHED = Functions(rhs, margin, exit_kind, advance_dopri5, advance_radau5, stiffness, outputs)
_UNCACHED: list[Functions] = []


def functions(external: bool) -> Functions:
    """The closed loop's functions for a law of the package (cached on disk) or one defined
    elsewhere (``external``). numba stores every type a cached function was compiled for in
    one index per function; a law record from a module other processes cannot import would
    make that index unreadable for them, and an edit of the law would go unnoticed. So an
    external law gets copies of these functions that are compiled in memory only (its own
    control function may still be cached: it is indexed in its own file)."""
    if not external:
        return CACHED
    if not _UNCACHED:
        namespace = dict(globals())
        for name in _FUNCTIONS:
            py = globals()[name].py_func
            copy = types.FunctionType(py.__code__, namespace, name, py.__defaults__, py.__closure__)
            copy.__doc__ = py.__doc__
            namespace[name] = numba.njit(copy)
        _UNCACHED.append(Functions(*(namespace[f] for f in Functions._fields)))
    return _UNCACHED[0]
