"""What every compiled solver shares: options, the resumable integration state, the error
norm, the initial step, sampling of the output grid, finite-difference Jacobians.

A vector field is four compiled functions of one signature family (python-control's
``f(t, x, u, params)`` habit):

- ``fun(t, y, d, p) -> ydot`` (n,): the continuous dynamics;
- ``sample(t, y, d, p)``: at sample instants ``t0 + k dt``, update the discrete state ``d``
  in place (a held command, a measurement error); ``d`` is constant between them;
- ``margin(y, p) -> float``: negative outside the region where ``fun`` is valid (NaN if not
  finite); integration stops at its first sign change, located on the dense output;

``p`` is any numba-typed record of parameters. The kernels (:mod:`~rcsim.solvers.dopri5`,
:mod:`~rcsim.solvers.radau5`) advance a :class:`State` and fill the output arrays ``Y`` (m, n)
and ``D`` (m, k) at the times ``t_out`` (m,) in place; they may be called repeatedly on the
same state (chunked runs), each call bounded by ``Options.budget`` steps.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..base.jit import jit, jit_inline
from .results import BUDGET, EVENT, MAX_STEPS, STEP_UNDERFLOW, SUCCESSFUL

EPS = np.finfo(np.float64).eps
BISECTIONS = 40
"""Halvings of a step to locate a margin crossing (2^-40 of a step)."""


class Options(NamedTuple):
    """Solver settings (seconds; tolerances as in ``scipy.integrate.solve_ivp``).

    ``sample_dt`` > 0 makes steps end on the sample instants ``t_sample0 + k sample_dt``, where
    ``sample`` runs. ``budget``: steps this call may take (then it returns ``BUDGET``).
    ``stiff_switch``: dopri5 returns ``STIFF`` when Hairer's stiffness test fires.
    ``n_coupled``: radau5 treats ``J[m:, m:]`` as zero for ``m = n_coupled`` (states whose
    rates do not depend on themselves; ``n`` for a dense Jacobian).
    ``jac_theta``: radau5 recomputes the Jacobian after a step whose Newton contraction rate
    exceeded this (Hairer's THET; larger = fewer Jacobians).
    """

    rtol: float
    atol: float
    max_step: float
    max_steps: int
    t_end: float
    sample_dt: float
    t_sample0: float
    budget: int
    stiff_switch: bool
    n_coupled: int
    jac_theta: float


class State(NamedTuple):
    """Where a run stands between calls: time, next step size, outputs filled, next sample
    index, step controller memory (whether the last attempt was rejected: the next step may
    then not grow), stiffness test counters and cumulative counts."""

    t: float
    h: float
    n_out: int
    k_sample: int
    h_old: float
    err_old: float
    rejected: bool
    n_stiff: int
    n_nonstiff: int
    nfev: int
    njev: int
    nlu: int
    naccept: int
    nreject: int


def start_state(t0: float) -> State:
    """A state at ``t0`` before the first step (the kernel picks the initial step)."""
    return State(t0, 0.0, 0, 0, 0.0, 0.0, False, 0, 0, 0, 0, 0, 0, 0)


@jit
def rms_norm(e, y, y_new, rtol, atol):
    """RMS over components of ``e_i / (atol + rtol max(|y_i|, |y_new_i|))`` (HNW I, II.4)."""
    total = 0.0
    for i in range(e.size):
        sc = atol + rtol * max(abs(y[i]), abs(y_new[i]))
        total += (e[i] / sc) ** 2
    return np.sqrt(total / e.size)


@jit_inline
def initial_step(fun, t, y, d, p, f0, order, rtol, atol, h_max):
    """Hairer's starting step (HNW I, II.4, p. 169; scipy's ``select_initial_step``):
    ``h0 = 0.01 ||y0|| / ||f0||``, one explicit Euler step to estimate ``||y''||``, then
    ``h1 = (0.01 / max(||f0||, ||y''||))^(1/(order+1))`` and ``h = min(100 h0, h1, h_max)``.
    Returns ``(h, evaluations used)``."""
    d0 = rms_norm(y, y, y, rtol, atol)
    d1 = rms_norm(f0, y, y, rtol, atol)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = min(h0, h_max)
    y1 = y + h0 * f0
    f1 = fun(t + h0, y1, d, p)
    d2 = rms_norm(f1 - f0, y, y, rtol, atol) / h0
    big = max(d1, d2)
    h1 = max(1e-6, h0 * 1e-3) if big <= 1e-15 else (0.01 / big) ** (1.0 / (order + 1))
    return min(100.0 * h0, h1, h_max), 1


@jit_inline
def fd_jacobian(fun, t, y, d, p, f0, J):
    """``J = df/dy`` (n, n) by forward differences, in place; column ``j`` is perturbed by
    ``sqrt(eps max(1e-5, |y_j|))`` (Hairer's RADAU5). Costs n evaluations."""
    n = y.size
    yp = y.copy()
    for j in range(n):
        delta = np.sqrt(EPS * max(1e-5, abs(y[j])))
        yp[j] = y[j] + delta
        fj = fun(t, yp, d, p)
        for i in range(n):
            J[i, j] = (fj[i] - f0[i]) / delta
        yp[j] = y[j]
    return n


@jit_inline
def spectral_radius(fun, t, y, d, p, f0, iterations):
    """An estimate of the largest ``|lambda|`` of ``df/dy`` at ``(t, y)``: power iteration on
    directional differences ``J v ~ (f(y + eps v) - f(y)) / eps`` (one evaluation each).
    Returns ``(rho, evaluations used)``."""
    n = y.size
    v = np.empty(n)
    for i in range(n):
        v[i] = 1.0 + 0.1 * ((i * 7919) % 13)  # a fixed, generic start vector
    v /= np.sqrt(np.sum(v * v))
    ynorm = np.sqrt(np.sum(y * y) / n)
    rho = 0.0
    for _ in range(iterations):
        eps = np.sqrt(EPS) * max(1.0, ynorm)
        w = (fun(t, y + eps * v, d, p) - f0) / eps
        nw = np.sqrt(np.sum(w * w))
        if not nw > 0.0:
            return 0.0 if nw == 0.0 else np.inf, iterations
        rho = nw
        v = w / nw
    return rho, iterations


@jit_inline
def begin(sample, margin, p, Y, D, y, d, st, opts):
    """A run's first call: the sample at ``t0`` (if sampled), the first output row, and the
    margin at the start. Returns ``(n_out, k_sample, inside)``."""
    n_out, k_sample = st.n_out, st.k_sample
    if n_out > 0:
        return n_out, k_sample, True
    if opts.sample_dt > 0.0 and k_sample == 0:
        sample(st.t, y, d, p)
        k_sample = 1
    Y[0], D[0] = y, d
    return 1, k_sample, margin(y, p) >= 0.0


@jit
def step_guard(t, h, attempts, steps, opts):
    """Whether a run may try another step: ``SUCCESSFUL`` to go on, else the reason to stop
    (the run's step budget, this call's budget, a step below the resolution of ``t``)."""
    if attempts >= opts.max_steps:
        return MAX_STEPS
    if steps >= opts.budget:
        return BUDGET
    if h < 1e-14 * max(1.0, abs(t)):
        return STEP_UNDERFLOW
    return SUCCESSFUL


@jit
def clip_step(t, h, t_end, t_next):
    """The step to try from ``t``: ``h`` cut to the end of the interval or to the next sample
    instant. Returns ``(h, at_sample, to_end)``."""
    to_end = h >= t_end - t
    if to_end:
        h = t_end - t
    if t + h >= t_next - 1e-12 * max(1.0, abs(t_next)):
        return t_next - t, True, False
    return h, False, to_end


@jit_inline
def finish_step(dense, margin, p, t_out, Y, D, d, n_out, y, data, t, h, t_new, at_sample, y_new, y_out):
    """After an accepted step from ``(t, y)`` of size ``h`` to ``y_new`` (at ``t_new``), with
    continuous extension ``dense(y, data, h, s, out)``: locate a sign change of ``margin`` by
    bisection, and fill the outputs the step covers. An output at a sample instant is left to
    the next step (taken after the held command is refreshed), so held values are
    right-continuous. Returns ``(code, n_out, t_stop)``; for ``EVENT`` ``y_out`` holds the
    state at ``t_stop``."""
    code, s_stop = SUCCESSFUL, 1.0
    if not margin(y_new, p) >= 0.0:
        lo, hi = 0.0, 1.0
        for _ in range(BISECTIONS):
            mid = 0.5 * (lo + hi)
            dense(y, data, h, mid, y_out)
            if margin(y_out, p) >= 0.0:
                lo = mid
            else:
                hi = mid
        s_stop, code = hi, EVENT
    t_lim = t + s_stop * h if code == EVENT else t_new
    t_take = t_lim - 1e-12 * max(1.0, abs(t_lim)) if (at_sample and code == SUCCESSFUL) else t_lim
    while n_out < t_out.size and t_out[n_out] <= t_take:
        dense(y, data, h, min(1.0, max(0.0, (t_out[n_out] - t) / h)), y_out)
        Y[n_out], D[n_out] = y_out, d
        n_out += 1
    if code == EVENT:
        dense(y, data, h, s_stop, y_out)
    return code, n_out, t_lim


@jit
def fill_final(t_out, Y, D, y, d, n_out, t):
    """Outputs at the end of the interval lost to rounding of the last step: the final state.
    Returns the new ``n_out``."""
    while n_out < t_out.size and t_out[n_out] <= t * (1.0 + 1e-12) + 1e-12:
        Y[n_out], D[n_out] = y, d
        n_out += 1
    return n_out


@jit
def next_sample_time(opts, k_sample):
    """The ``k``-th sample instant, or +inf without sampling."""
    if opts.sample_dt > 0.0:
        return opts.t_sample0 + k_sample * opts.sample_dt
    return np.inf


__all__ = ["BISECTIONS", "Options", "State", "begin", "clip_step", "fd_jacobian", "fill_final", "finish_step",
           "initial_step", "next_sample_time", "rms_norm", "spectral_radius", "start_state", "step_guard"]
