"""Radau IIA of order 5, compiled: the stiff method (``solver.method: radau5``).

The three-stage collocation method of Hairer & Wanner, *Solving ODEs II* (HNW II), IV.8, as
in their RADAU5 code and scipy's ``Radau`` (whose notation this follows): L-stable, order 5,
an embedded error estimate of order 3 filtered through ``(mu/h I - J)^-1``, the cubic
collocation polynomial as dense output, simplified Newton iterations on the stage increments
``Z`` in the eigenbasis of the coefficient matrix (one real and one complex linear system of
size n per iteration), and Gustafsson's predictive step-size controller.

The Jacobian ``J`` is a finite-difference approximation (:func:`rcsim.solvers.common.fd_jacobian`),
reused across steps for as long as Newton converges fast (contraction rate below
``Options.jac_theta``); the LU factors are reused while the step size does not change. With
``Options.n_coupled = m < n``, ``J[m:, m:]`` is taken as zero and only m x m matrices are
factorised (:mod:`rcsim.solvers.linalg`); an approximate Jacobian only slows Newton, it never
changes the solution the error test accepts.
"""

from __future__ import annotations

import numpy as np

from ..base.jit import jit, jit_inline
from .common import (
    EPS,
    State,
    begin,
    clip_step,
    fd_jacobian,
    fill_final,
    finish_step,
    initial_step,
    next_sample_time,
    rms_norm,
    step_guard,
)
from .linalg import schur_factor, schur_product, schur_solve
from .results import EVENT, NONFINITE, SUCCESSFUL

S6 = 6.0**0.5
C = np.array([(4.0 - S6) / 10.0, (4.0 + S6) / 10.0, 1.0])
"""Collocation nodes."""
E = np.array([-13.0 - 7.0 * S6, -13.0 + 7.0 * S6, -1.0]) / 3.0
"""Error estimate: ``err = (mu_real/h I - J)^-1 (f(y) + sum_i E_i Z_i / h)``."""
MU_REAL = 3.0 + 3.0 ** (2.0 / 3.0) - 3.0 ** (1.0 / 3.0)
MU_COMPLEX = (3.0 + 0.5 * (3.0 ** (1.0 / 3.0) - 3.0 ** (2.0 / 3.0))
              - 0.5j * (3.0 ** (5.0 / 6.0) + 3.0 ** (7.0 / 6.0)))
"""Eigenvalues of the inverse of the coefficient matrix A (one real, one complex pair)."""
T = np.array([
    [0.09443876248897524, -0.14125529502095421, 0.03002919410514742],
    [0.25021312296533332, 0.20412935229379994, -0.38294211275726192],
    [1.0, 1.0, 0.0]])
TI = np.array([
    [4.17871859155190428, 0.32768282076106237, 0.52337644549944951],
    [-4.17871859155190428, -0.32768282076106237, 0.47662355450055044],
    [0.50287263494578682, -2.57192694985560522, 0.59603920482822492]])
"""``A = T diag(mu)^-1 T^-1``, ``TI = T^-1``."""
P = np.array([
    [13.0 / 3.0 + 7.0 * S6 / 3.0, -23.0 / 3.0 - 22.0 * S6 / 3.0, 10.0 / 3.0 + 5.0 * S6],
    [13.0 / 3.0 - 7.0 * S6 / 3.0, -23.0 / 3.0 + 22.0 * S6 / 3.0, 10.0 / 3.0 - 5.0 * S6],
    [1.0 / 3.0, -8.0 / 3.0, 10.0 / 3.0]])
"""Dense output: ``y(t + x h) = y + Q (x, x^2, x^3)`` with ``Q = Z^T P``."""
NEWTON_MAXITER = 6
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
KEEP_STEP = 1.2
"""A predicted step growth below this keeps the step (and the LU factors) unchanged."""
ERROR_ORDER = 3
LU_REUSE = 1e-3
"""The LU factors of step ``h0`` serve a step ``h`` with ``|h - h0| <= LU_REUSE h0`` (a step cut
to a sample instant or to the end): simplified Newton converges to the same solution with a
slightly different iteration matrix."""


@jit
def predict_factor(h, h_old, err, err_old):
    """Gustafsson's predictive controller (HNW II, IV.8, (8.25)): ``min(1, h/h_old
    (err_old/err)^(1/4)) err^(-1/4)``, one-step form without history."""
    if err == 0.0:
        return MAX_FACTOR
    mult = 1.0
    if err_old > 0.0 and h_old > 0.0:
        mult = h / h_old * (err_old / err) ** 0.25
    return min(1.0, mult) * err ** -0.25


@jit
def dense(y_old, Q, h, s, out):
    """The collocation polynomial at ``t_old + s h``: ``y_old + Q (s, s^2, s^3)``, into ``out``
    (``h`` is in ``Q``; the argument keeps the signature of :func:`rcsim.solvers.dopri5.dense`)."""
    for i in range(y_old.size):
        out[i] = y_old[i] + s * (Q[i, 0] + s * (Q[i, 1] + s * Q[i, 2]))


@jit
def _factor(h, J, JJ, mc, LUr, pivr, LUc, pivc):
    ok_r = schur_factor(MU_REAL / h, J, JJ, mc, LUr, pivr)
    ok_c = schur_factor(MU_COMPLEX / h, J, JJ, mc, LUc, pivc)
    return ok_r and ok_c


@jit_inline
def _jacobian(fun, t, y, d, p, f, J, JJ, mc, rows):
    """A fresh finite-difference Jacobian, its Schur product and the nonzero rows of ``J12``.
    Returns ``(evaluations, number of nonzero rows)``."""
    used = fd_jacobian(fun, t, y, d, p, f, J)
    n_rows = schur_product(J, mc, JJ, rows) if mc < y.size else 0
    return used, n_rows


@jit_inline
def _newton(fun, p, t, y, d, h, Z, W, F, work, scale, tol, faccon, J, mc, rows, n_rows, LUr, pivr, LUc,
            pivc):
    """Simplified Newton on the collocation system in the eigenbasis of A (HNW II, IV.8;
    RADAU5's iteration and stopping rule): ``Z`` (3, n) holds the initial guess and receives
    the solution.

    The iteration stops when ``faccon ||dW|| <= tol`` with ``faccon = theta / (1 - theta)``
    from the observed contraction ``theta`` (at the first iteration, ``faccon`` of the previous
    step, RADAU5's ``FACCON^0.8``), and fails when ``theta >= 1`` or the predicted error after
    the remaining iterations exceeds ``tol``. Returns ``(converged, iterations, theta,
    faccon, evaluations)``.
    """
    n = y.size
    a_r, a_c = MU_REAL / h, MU_COMPLEX / h
    y_stage, f_r, f_c, dW = work
    for i in range(3):
        for j in range(n):
            W[i, j] = TI[i, 0] * Z[0, j] + TI[i, 1] * Z[1, j] + TI[i, 2] * Z[2, j]
    faccon = max(faccon, EPS) ** 0.8
    norm_old, theta, thq_old = -1.0, 0.0, 0.0
    nfev = 0
    for k in range(NEWTON_MAXITER):
        for i in range(3):
            for j in range(n):
                y_stage[j] = y[j] + Z[i, j]
            F[i] = fun(t + C[i] * h, y_stage, d, p)
        nfev += 3
        finite = True
        for i in range(3):
            for j in range(n):
                finite = finite and np.isfinite(F[i, j])
        if not finite:
            return False, k + 1, 1.0, faccon, nfev
        for j in range(n):
            f_r[j] = TI[0, 0] * F[0, j] + TI[0, 1] * F[1, j] + TI[0, 2] * F[2, j] - a_r * W[0, j]
            re = TI[1, 0] * F[0, j] + TI[1, 1] * F[1, j] + TI[1, 2] * F[2, j]
            im = TI[2, 0] * F[0, j] + TI[2, 1] * F[1, j] + TI[2, 2] * F[2, j]
            f_c[j] = (re + 1j * im) - a_c * (W[1, j] + 1j * W[2, j])
        schur_solve(a_r, J, mc, rows, n_rows, LUr, pivr, f_r)
        schur_solve(a_c, J, mc, rows, n_rows, LUc, pivc, f_c)
        total = 0.0
        for j in range(n):
            dW[0, j], dW[1, j], dW[2, j] = f_r[j], f_c[j].real, f_c[j].imag
            total += (dW[0, j] ** 2 + dW[1, j] ** 2 + dW[2, j] ** 2) / scale[j] ** 2
        dW_norm = np.sqrt(total / (3 * n))
        if norm_old > 0.0:
            thq = dW_norm / norm_old
            theta = thq if k == 1 else np.sqrt(thq * thq_old)
            thq_old = thq
            if not theta < 0.99:
                return False, k + 1, theta, faccon, nfev
            faccon = theta / (1.0 - theta)
            if faccon * dW_norm * theta ** (NEWTON_MAXITER - 1 - k) / tol >= 1.0:
                return False, k + 1, theta, faccon, nfev
        norm_old = max(dW_norm, EPS)
        for i in range(3):
            for j in range(n):
                W[i, j] += dW[i, j]
        for i in range(3):
            for j in range(n):
                Z[i, j] = T[i, 0] * W[0, j] + T[i, 1] * W[1, j] + T[i, 2] * W[2, j]
        if faccon * dW_norm <= tol:
            return True, k + 1, theta, faccon, nfev
    return False, NEWTON_MAXITER, theta, faccon, nfev


@jit_inline
def advance(fun, sample, margin, p, t_out, Y, D, y, d, st, opts):
    """Advance ``(st, y, d)`` towards ``opts.t_end`` (see :mod:`rcsim.solvers.common`).

    Fills ``Y[st.n_out:]``, ``D[st.n_out:]`` at the output times reached; ``y`` and ``d``
    hold the state reached on return (at a margin crossing: the state there). Returns
    ``(code, State)`` with a code of :mod:`rcsim.solvers.results`.
    """
    t, h, h_old, err_old = st.t, st.h, st.h_old, st.err_old
    nfev, njev, nlu, naccept, nreject = st.nfev, st.njev, st.nlu, st.naccept, st.nreject
    n = y.size
    mc = opts.n_coupled if 0 < opts.n_coupled < n else n
    t_end = opts.t_end
    n_out, k_sample, inside = begin(sample, margin, p, Y, D, y, d, st, opts)
    if not inside:
        return EVENT, State(t, h, n_out, k_sample, st.h_old, st.err_old, st.rejected, st.n_stiff,
                            st.n_nonstiff, nfev, st.njev, st.nlu, st.naccept, st.nreject)
    t_next = next_sample_time(opts, k_sample)
    f = fun(t, y, d, p)
    nfev += 1
    # RADAU5 reads the tolerances for its order-3 error estimate as (10 rtol)^(3/2): the user's
    # rtol then bounds the order-5 solution's error, as for the explicit method.
    rtol = 0.1 * opts.rtol ** (2.0 / 3.0)
    atol = rtol * (opts.atol / opts.rtol)
    newton_tol = max(10.0 * EPS / rtol, min(0.03, rtol**0.5))
    if h == 0.0:
        h, used = initial_step(fun, t, y, d, p, f, ERROR_ORDER, rtol, atol, opts.max_step)
        nfev += used
    J, JJ = np.empty((n, n)), np.zeros((mc, mc))
    LUr, LUc = np.empty((mc, mc)), np.empty((mc, mc), dtype=np.complex128)
    pivr, pivc = np.empty(mc, dtype=np.int64), np.empty(mc, dtype=np.int64)
    Z, W, F = np.empty((3, n)), np.empty((3, n)), np.empty((3, n))
    work = (np.empty(n), np.empty(n), np.empty(n, dtype=np.complex128), np.empty((3, n)))
    faccon = 1.0
    Q = np.zeros((n, 3))
    y_poly, y_new, y_out, scale = y.copy(), np.empty(n), np.empty(n), np.empty(n)
    err_vec, ZE = np.empty(n), np.empty(n)
    rows = np.empty(mc, dtype=np.int64)
    used, n_rows = _jacobian(fun, t, y, d, p, f, J, JJ, mc, rows)
    nfev += used
    njev += 1
    jac_current, lu_valid, have_poly = True, False, False
    lu_h, t_poly, h_poly = 0.0, t, h
    code = SUCCESSFUL
    steps = 0
    rejected = st.rejected
    while t < t_end:
        code = step_guard(t, h, naccept + nreject, steps, opts)
        if code != SUCCESSFUL:
            break
        steps += 1
        h, at_sample, to_end = clip_step(t, h, t_end, t_next)
        if not lu_valid or abs(h - lu_h) > LU_REUSE * lu_h:
            lu_valid = _factor(h, J, JJ, mc, LUr, pivr, LUc, pivc)
            lu_h = h
            nlu += 2
        for j in range(n):
            scale[j] = atol + rtol * abs(y[j])
        if have_poly:  # extrapolate the last collocation polynomial to this step's nodes
            for i in range(3):
                dense(y_poly, Q, h_poly, (t + C[i] * h - t_poly) / h_poly, y_out)
                Z[i] = y_out - y
        else:
            Z[:] = 0.0
        converged, n_iter, rate = False, 0, 1.0
        if lu_valid:
            converged, n_iter, rate, faccon, used = _newton(
                fun, p, t, y, d, h, Z, W, F, work, scale, newton_tol, faccon, J, mc, rows, n_rows, LUr, pivr,
                LUc, pivc)
            nfev += used
        if not converged:
            if not jac_current:  # first retry with a fresh Jacobian, then with a smaller step
                used, n_rows = _jacobian(fun, t, y, d, p, f, J, JJ, mc, rows)
                nfev += used
                njev += 1
                jac_current, lu_valid = True, False
            else:
                h *= 0.5
                lu_valid, rejected = False, True
                nreject += 1
            continue
        for j in range(n):
            y_new[j] = y[j] + Z[2, j]
            ZE[j] = (E[0] * Z[0, j] + E[1] * Z[1, j] + E[2] * Z[2, j]) / h
            err_vec[j] = f[j] + ZE[j]
        schur_solve(MU_REAL / h, J, mc, rows, n_rows, LUr, pivr, err_vec)
        err = rms_norm(err_vec, y, y_new, rtol, atol)
        safety = 0.9 * (2 * NEWTON_MAXITER + 1) / (2 * NEWTON_MAXITER + n_iter)
        if (rejected or naccept == 0) and err > 1.0:
            # HNW II, IV.8 (8.20): a sharper estimate after a rejection or at the first step.
            err_vec = fun(t, y + err_vec, d, p) + ZE
            nfev += 1
            schur_solve(MU_REAL / h, J, mc, rows, n_rows, LUr, pivr, err_vec)
            err = rms_norm(err_vec, y, y_new, rtol, atol)
        if not err <= 1.0:
            factor = predict_factor(h, h_old, err, err_old) if np.isfinite(err) else MIN_FACTOR
            h *= max(MIN_FACTOR, safety * factor)
            lu_valid, rejected = False, True
            nreject += 1
            continue
        naccept += 1
        recompute_jac = rate > opts.jac_theta  # RADAU5: reuse J while Newton contracts fast
        factor = min(MAX_FACTOR, safety * predict_factor(h, h_old, err, err_old))
        if rejected:
            factor = min(1.0, factor)  # no increase right after a rejection (RADAU5)
        if not recompute_jac and factor < KEEP_STEP:
            factor = 1.0
        for i in range(n):
            for j in range(3):
                Q[i, j] = Z[0, i] * P[0, j] + Z[1, i] * P[1, j] + Z[2, i] * P[2, j]
        y_poly[:] = y
        t_poly, h_poly, have_poly = t, h, True
        t_new = t_next if at_sample else (t_end if to_end else t + h)
        code, n_out, t_lim = finish_step(dense, margin, p, t_out, Y, D, d, n_out, y_poly, Q, t, h, t_new,
                                         at_sample, y_new, y_out)
        if code == EVENT:
            y[:] = y_out
            t = t_lim
            break
        h_old, err_old = h, err
        h_next = min(h * factor, opts.max_step)
        t = t_new
        y[:] = y_new
        if at_sample:
            sample(t, y, d, p)
            k_sample += 1
            t_next = next_sample_time(opts, k_sample)
            have_poly = False  # the right-hand side changed at the sample: no extrapolation across it
        f = fun(t, y, d, p)
        nfev += 1
        if not np.all(np.isfinite(f)):
            code = NONFINITE
            break
        if recompute_jac:
            used, n_rows = _jacobian(fun, t, y, d, p, f, J, JJ, mc, rows)
            nfev += used
            njev += 1
            jac_current, lu_valid = True, False
        else:
            jac_current = False
        h = h_next
        rejected = False
    if code == SUCCESSFUL:
        n_out = fill_final(t_out, Y, D, y, d, n_out, t)
    return code, State(t, h, n_out, k_sample, h_old, err_old, rejected, 0, 0, nfev, njev, nlu, naccept,
                       nreject)


__all__ = ["advance", "dense", "predict_factor"]
