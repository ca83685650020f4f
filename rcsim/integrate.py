"""A compiled Dormand-Prince 5(4) integrator for the closed loop (``method: dopri5``).

Why not ``scipy.integrate.solve_ivp``: the z2 loops are stiff enough that a 10 s run needs
~10^4-10^5 right-hand-side evaluations, and solve_ivp spends tens of microseconds of Python
per step. This is the same method as solve_ivp's ``RK45`` (coefficients and step control as in
Hairer, Norsett & Wanner, *Solving ODEs I*, II.4-5, and scipy/integrate/_ivp/rk.py), compiled
together with the vector field. solve_ivp remains available as a config choice
(:mod:`rcsim.simulate`), and tests check that both give the same trajectories.

Error norm: RMS over components of ``err_i / (atol + rtol * max(|y_i|, |y_new_i|))``.
"""

from __future__ import annotations

import numpy as np

from ._jit import jit
from .actuators import seed
from .closedloop import margins, region_margin, rhs, sample

# Butcher tableau of Dormand & Prince (1980), notation as in scipy's RK45.
C = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0])
A = np.array([
    [0.0, 0.0, 0.0, 0.0, 0.0],
    [1 / 5, 0.0, 0.0, 0.0, 0.0],
    [3 / 40, 9 / 40, 0.0, 0.0, 0.0],
    [44 / 45, -56 / 15, 32 / 9, 0.0, 0.0],
    [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0.0],
    [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656],
])
B = np.array([35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84])
E = np.array([-71 / 57600, 0.0, 71 / 16695, -71 / 1920, 17253 / 339200, -22 / 525, 1 / 40])
# Dense output (Hairer's 4th-order continuous extension): y(t + s h) = y + h K^T P (s, s^2, s^3, s^4)
P = np.array([
    [1.0, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
    [0.0, 0.0, 0.0, 0.0],
    [0.0, 131558114200 / 32700410799, -68118460800 / 10900136933, 87487479700 / 32700410799],
    [0.0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
    [0.0, 127303824393 / 49829197408, -318862633887 / 49829197408, 701980252875 / 199316789632],
    [0.0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
    [0.0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423],
])
SAFETY = 0.9  # step-size safety factor
MIN_FACTOR = 0.2  # largest step decrease in one go
MAX_FACTOR = 10.0  # largest step increase in one go
ERROR_EXPONENT = -1.0 / 5.0  # -1 / (order of the error estimator + 1)
BISECTIONS = 40  # halvings of a step to locate a region exit (2^-40 of a step)

# Integer outcomes; rcsim.result.Status maps them to messages.
COMPLETED, LEFT_THETA, LEFT_DET, NONFINITE, MAX_STEPS, STEP_UNDERFLOW, LAW_SINGULAR = range(7)


@jit
def _dense(y_old, K, h, s):
    """The continuous extension at ``t_old + s h``, 0 <= s <= 1."""
    out = y_old.copy()
    for j in range(7):
        bj = h * (P[j, 0] * s + P[j, 1] * s**2 + P[j, 2] * s**3 + P[j, 3] * s**4)
        for i in range(y_old.size):
            out[i] += bj * K[j, i]
    return out


@jit
def _norm(e, y, y_new, rtol, atol):
    total = 0.0
    for i in range(e.size):
        sc = atol + rtol * max(abs(y[i]), abs(y_new[i]))
        total += (e[i] / sc) ** 2
    return np.sqrt(total / e.size)


@jit
def exit_code(y, args, theta_max, det_min):
    """Which edge of the region a state at (or past) it is closest to: the constraint with the
    smallest of :func:`rcsim.closedloop.margins`."""
    if not np.all(np.isfinite(y)):
        return NONFINITE
    m_theta, m_det, m_law = margins(y, args, theta_max, det_min)
    if m_theta <= m_det and m_theta <= m_law:
        return LEFT_THETA
    return LAW_SINGULAR if m_law < m_det else LEFT_DET


@jit
def dopri5(t_out, y0, args, rtol, atol, max_step, max_steps, theta_max, det_min):
    """Integrate ``rhs`` from ``t_out[0]`` to ``t_out[-1]``, sampling at ``t_out`` (m,).

    Stops at the first sign change of :func:`rcsim.closedloop.region_margin` (located by
    bisection on the dense output), at a non-finite state, or after ``max_steps`` steps.
    With a sampled-data controller (``args``' actuator has ``zoh``) steps end on the sample
    instants ``t_out[0] + k dt``, where :func:`rcsim.closedloop.sample` refreshes the held
    command and the measurement error.

    Returns ``(code, Y, M, n_out, t_stop, y_stop, nfev, naccept, nreject)``: ``Y`` (m, n)
    holds ``n_out`` valid rows and ``M`` the sampled-data memory (held command, measurement
    error; :mod:`rcsim.actuators`) at those times; ``t_stop``/``y_stop`` the last time and
    state reached.
    """
    act, mem = args[6], args[7]
    n = y0.size
    m = t_out.size
    Y = np.full((m, n), np.nan)
    M = np.zeros((m, mem.size))
    t, y = t_out[0], y0.copy()
    t_end = t_out[-1]
    k_sample = 0
    t_next = np.inf
    if act.noisy:
        seed(act)
    if act.zoh:
        sample(t, y, args)
        k_sample = 1
        t_next = t_out[0] + act.dt
    Y[0], M[0] = y, mem
    n_out = 1
    K = np.empty((7, n))
    y_stage, y_new, e_vec = np.empty(n), np.empty(n), np.empty(n)
    f = rhs(t, y, args)
    nfev = 1
    # Initial step (Hairer, II.4): h0 from the size of y and f.
    d0 = _norm(y, y, y, rtol, atol)
    d1 = _norm(f, y, y, rtol, atol)
    h = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h = min(h, max_step, t_end - t)
    naccept, nreject = 0, 0
    code = COMPLETED
    if not region_margin(y, args, theta_max, det_min) >= 0.0:
        return exit_code(y, args, theta_max, det_min), Y, M, n_out, t, y, nfev, naccept, nreject
    while t < t_end:
        if naccept + nreject >= max_steps:
            code = MAX_STEPS
            break
        if h < 1e-14 * max(1.0, abs(t)):
            code = STEP_UNDERFLOW
            break
        h = min(h, t_end - t)
        at_sample = False
        if t + h >= t_next - 1e-12 * max(1.0, abs(t_next)):
            h = t_next - t
            at_sample = True
        K[0] = f
        for s in range(1, 6):
            for i in range(n):
                acc = 0.0
                for j in range(s):
                    acc += A[s, j] * K[j, i]
                y_stage[i] = y[i] + h * acc
            K[s] = rhs(t + C[s] * h, y_stage, args)
        for i in range(n):
            acc = 0.0
            for j in range(6):
                acc += B[j] * K[j, i]
            y_new[i] = y[i] + h * acc
        f_new = rhs(t + h, y_new, args)
        nfev += 6
        K[6] = f_new
        for i in range(n):
            acc = 0.0
            for j in range(7):
                acc += E[j] * K[j, i]
            e_vec[i] = h * acc
        err = _norm(e_vec, y, y_new, rtol, atol)
        if not np.isfinite(err) or err > 1.0:
            nreject += 1
            if np.isfinite(err):
                h *= max(MIN_FACTOR, SAFETY * err**ERROR_EXPONENT)
            else:
                h *= MIN_FACTOR
            continue
        naccept += 1
        t_new = t_next if at_sample else t + h
        margin = region_margin(y_new, args, theta_max, det_min)
        s_stop = 1.0
        if not margin >= 0.0:
            lo, hi = 0.0, 1.0
            for _ in range(BISECTIONS):
                mid = 0.5 * (lo + hi)
                if region_margin(_dense(y, K, h, mid), args, theta_max, det_min) >= 0.0:
                    lo = mid
                else:
                    hi = mid
            s_stop = hi
            code = exit_code(_dense(y, K, h, s_stop), args, theta_max, det_min)
        # Samples inside (t, t + s_stop h]; a sample at a sample instant is taken after the
        # held command is refreshed (the next step's start), so held values are right-continuous.
        t_lim = t + s_stop * h
        t_take = t_lim - 1e-12 * max(1.0, abs(t_lim)) if (at_sample and code == COMPLETED) else t_lim
        while n_out < m and t_out[n_out] <= t_take:
            Y[n_out] = _dense(y, K, h, max(0.0, (t_out[n_out] - t) / h))
            M[n_out] = mem
            n_out += 1
        if code != COMPLETED:
            return code, Y, M, n_out, t_lim, _dense(y, K, h, s_stop), nfev, naccept, nreject
        factor = MAX_FACTOR if err == 0.0 else min(MAX_FACTOR, SAFETY * err**ERROR_EXPONENT)
        h_next = min(h * factor, max_step)
        t = t_new
        y[:] = y_new
        if at_sample:
            sample(t, y, args)
            k_sample += 1
            t_next = t_out[0] + k_sample * act.dt
            f = rhs(t, y, args)
            nfev += 1
        else:
            f = f_new
        h = h_next
    if code == COMPLETED:
        # Close any sample lost to rounding at t_end.
        while n_out < m:
            Y[n_out], M[n_out] = y, mem
            n_out += 1
    return code, Y, M, n_out, t, y, nfev, naccept, nreject
