"""Dormand-Prince 5(4), compiled: the explicit method (``solver.method: dopri5``).

Coefficients and step control as in Hairer, Norsett & Wanner, *Solving ODEs I* (HNW I),
II.4-5 and their DOPRI5 code, and scipy's ``RK45``; the continuous extension is Hairer's
fourth-order one; the stiffness test is DOPRI5's (``h |lambda| ~ h ||f(y1) - f(y6)|| /
||y1 - y6|| > 3.25`` on 15 accepted steps, reset after 6 non-stiff ones).

Step control: ``h_new = h min(10, max(0.2, 0.9 err^(-1/5)))`` with the RMS norm of
:func:`rcsim.solvers.common.rms_norm`; after a rejected step the next one may not grow.
"""

from __future__ import annotations

import numpy as np

from ..base.jit import jit, jit_inline
from .common import (
    State,
    begin,
    clip_step,
    fill_final,
    finish_step,
    initial_step,
    next_sample_time,
    rms_norm,
    step_guard,
)
from .results import EVENT, NONFINITE, STIFF, SUCCESSFUL
from .tableau import DOPRI5

C, A, B, E = DOPRI5.c, DOPRI5.a, DOPRI5.b, DOPRI5.e
# Dense output (HNW I, II.6): y(t + s h) = y + h sum_j K_j (P_j1 s + P_j2 s^2 + P_j3 s^3 + P_j4 s^4).
P = np.array([
    [1.0, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
    [0.0, 0.0, 0.0, 0.0],
    [0.0, 131558114200 / 32700410799, -68118460800 / 10900136933, 87487479700 / 32700410799],
    [0.0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
    [0.0, 127303824393 / 49829197408, -318862633887 / 49829197408, 701980252875 / 199316789632],
    [0.0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
    [0.0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423],
])
SAFETY = 0.9
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
ERROR_ORDER = DOPRI5.error_order
ERROR_EXPONENT = -1.0 / (ERROR_ORDER + 1)
STIFF_HLAMBDA = 3.25
"""h |lambda| above which a step counts as stiff (the boundary of DOPRI5's stability region)."""
STIFF_STEPS, NONSTIFF_STEPS, STIFF_EVERY = 15, 6, 1000
"""Stiff after 15 stiff steps in a row; 6 non-stiff ones reset the count; tested every 1000
accepted steps, and at every step once a stiff one was seen (DOPRI5's NSTIFF)."""


@jit
def dense(y_old, K, h, s, out):
    """The continuous extension at ``t_old + s h``, 0 <= s <= 1, into ``out`` (n,)."""
    out[:] = y_old
    for j in range(7):
        bj = h * (P[j, 0] * s + P[j, 1] * s**2 + P[j, 2] * s**3 + P[j, 3] * s**4)
        if bj != 0.0:
            for i in range(y_old.size):
                out[i] += bj * K[j, i]


@jit_inline
def advance(fun, sample, margin, p, t_out, Y, D, y, d, st, opts):
    """Advance ``(st, y, d)`` towards ``opts.t_end`` (see :mod:`rcsim.solvers.common`).

    Fills ``Y[st.n_out:]``, ``D[st.n_out:]`` at the output times reached; ``y`` and ``d``
    hold the state reached on return (at a margin crossing: the state there). Returns
    ``(code, State)`` with a code of :mod:`rcsim.solvers.results`.
    """
    t, h = st.t, st.h
    n_stiff, n_nonstiff = st.n_stiff, st.n_nonstiff
    nfev, naccept, nreject = st.nfev, st.naccept, st.nreject
    n = y.size
    t_end = opts.t_end
    n_out, k_sample, inside = begin(sample, margin, p, Y, D, y, d, st, opts)
    if not inside:
        return EVENT, State(t, h, n_out, k_sample, st.h_old, st.err_old, st.rejected, st.n_stiff,
                            st.n_nonstiff, nfev, st.njev, st.nlu, st.naccept, st.nreject)
    t_next = next_sample_time(opts, k_sample)
    f = fun(t, y, d, p)
    nfev += 1
    if h == 0.0:
        h, used = initial_step(fun, t, y, d, p, f, ERROR_ORDER, opts.rtol, opts.atol, opts.max_step)
        nfev += used
    K = np.empty((7, n))
    y_stage, y_new, e_vec, y_out = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    code = SUCCESSFUL
    steps = 0
    rejected = st.rejected
    while t < t_end:
        code = step_guard(t, h, naccept + nreject, steps, opts)
        if code != SUCCESSFUL:
            break
        steps += 1
        h, at_sample, to_end = clip_step(t, h, t_end, t_next)
        K[0] = f
        for s in range(1, 6):
            for i in range(n):
                acc = 0.0
                for j in range(s):
                    acc += A[s, j] * K[j, i]
                y_stage[i] = y[i] + h * acc
            K[s] = fun(t + C[s] * h, y_stage, d, p)
        for i in range(n):
            acc = 0.0
            for j in range(6):
                acc += B[j] * K[j, i]
            y_new[i] = y[i] + h * acc
        K[6] = fun(t + h, y_new, d, p)
        nfev += 6
        for i in range(n):
            acc = 0.0
            for j in range(7):
                acc += E[j] * K[j, i]
            e_vec[i] = h * acc
        err = rms_norm(e_vec, y, y_new, opts.rtol, opts.atol)
        if not err <= 1.0:
            nreject += 1
            rejected = True
            h *= max(MIN_FACTOR, SAFETY * err**ERROR_EXPONENT) if np.isfinite(err) else MIN_FACTOR
            continue
        naccept += 1
        t_new = t_next if at_sample else (t_end if to_end else t + h)
        code, n_out, t_lim = finish_step(dense, margin, p, t_out, Y, D, d, n_out, y, K, t, h, t_new,
                                         at_sample, y_new, y_out)
        if code == EVENT:
            y[:] = y_out
            t = t_lim
            break
        if opts.stiff_switch and (naccept % STIFF_EVERY == 0 or n_stiff > 0):
            # K[5] = f(y6) at the stage-6 argument y_stage (c6 = 1), K[6] = f(y_new).
            num, den = 0.0, 0.0
            for i in range(n):
                num += (K[6, i] - K[5, i]) ** 2
                den += (y_new[i] - y_stage[i]) ** 2
            if den > 0.0 and h * np.sqrt(num / den) > STIFF_HLAMBDA:
                n_nonstiff = 0
                n_stiff += 1
                if n_stiff >= STIFF_STEPS:
                    code = STIFF
            else:
                n_nonstiff += 1
                if n_nonstiff >= NONSTIFF_STEPS:
                    n_stiff = 0
        factor = MAX_FACTOR if err == 0.0 else min(MAX_FACTOR, SAFETY * err**ERROR_EXPONENT)
        if rejected:
            factor = min(1.0, factor)  # no increase right after a rejection (HNW I, II.4)
            rejected = False
        h = min(h * factor, opts.max_step)
        t = t_new
        y[:] = y_new
        if at_sample:
            sample(t, y, d, p)
            k_sample += 1
            t_next = next_sample_time(opts, k_sample)
            f = fun(t, y, d, p)
            nfev += 1
        else:
            f = K[6].copy()
        if not np.all(np.isfinite(f)):
            code = NONFINITE
            break
        if code == STIFF:
            break
    if code == SUCCESSFUL:
        n_out = fill_final(t_out, Y, D, y, d, n_out, t)
    return code, State(t, h, n_out, k_sample, 0.0, 0.0, rejected, n_stiff, n_nonstiff, nfev, st.njev,
                       st.nlu, naccept, nreject)


__all__ = ["advance", "dense"]
