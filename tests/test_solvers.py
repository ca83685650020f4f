"""The compiled ODE solvers (rcsim.solvers), tested as scipy's and diffrax's solver tests are:
measured orders of convergence, stiff problems of the Test Set for IVP Solvers against their
published reference solutions with evaluation-count caps, event location, sample instants,
chunked runs, the linear algebra, the tableaus, stiffness detection and ``auto``, the initial
step and the outcome codes.

Errors are normalised as in scipy's tests, ``|y - y_ref| / (atol + rtol |y_ref|)``. The
tolerances bound the *local* error of each step, not the global error, which accumulates the
propagated local errors of all steps: a normalised global error of a few units is normal. The
bounds below are at least ~5 times the worst value measured across the tolerances tried
(quoted next to each), and no looser than the argument given with them.

Every problem is one branch of the vector field in ``solver_problems`` (the kernels are bound
to it once: each binding costs 5-30 s of numba compilation, cached on disk afterwards).
Measured numbers quoted below are those of rcsim d897361.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import scipy.linalg
from solver_problems import (
    BALLISTIC,
    BINDING,
    BLOWUP,
    HELD,
    HIRES,
    LINEAR,
    RAMP,
    ROBER,
    VDP,
    first_step,
    problem,
    rhs,
)

from rcsim.solvers import Settings, driver, solve
from rcsim.solvers.linalg import lu_factor, lu_solve, schur_factor, schur_product, schur_solve
from rcsim.solvers.results import EVENT, MAX_STEPS, STEP_UNDERFLOW, SUCCESSFUL
from rcsim.solvers.tableau import DOPRI5, ButcherTableau

METHODS = ("dopri5", "radau5")
NO_D = np.zeros(1)


def normalised_error(y, y_ref, rtol, atol):
    """scipy's measure: the largest ``|y - y_ref| / (atol + rtol |y_ref|)``."""
    y, y_ref = np.asarray(y), np.asarray(y_ref)
    return float(np.max(np.abs(y - y_ref) / (atol + rtol * np.abs(y_ref))))


def radau5_internal_rtol(rtol):
    """RADAU5's reading of the user's rtol for its order-3 error estimate (radau5.py)."""
    return 0.1 * rtol ** (2.0 / 3.0)


def slope(x, y):
    """Least-squares slope of log(y) against log(x)."""
    return float(np.polyfit(np.log(x), np.log(y), 1)[0])


# --- linear systems with known solutions: y' = A y, y(t) = expm(A t) y0 ---------------------

S = np.array([[1.0, 0.2, -0.3, 0.1], [0.1, 1.0, 0.2, -0.2], [-0.2, 0.1, 1.0, 0.3], [0.3, -0.1, 0.2, 1.0]])
"""A fixed, well-conditioned (cond ~ 3) change of basis, so that A is not normal."""
ROTATION = np.array([[-0.5, 3.0], [-3.0, -0.5]])  # eigenvalues -0.5 +- 3i


def similar(*blocks):
    return S @ scipy.linalg.block_diag(*blocks) @ np.linalg.inv(S)


A_NONSTIFF = similar([[-1.0]], [[-2.0]], ROTATION)
"""Eigenvalues -1, -2, -0.5 +- 3i."""
A_STIFF = similar([[-1.0]], [[-1000.0]], ROTATION)
"""Eigenvalues -1, -1000, -0.5 +- 3i: one stiff mode."""
Y0_LINEAR = np.array([1.0, -0.5, 0.3, 0.8])
T_LINEAR = 4.0
NONSTIFF, STIFF = problem(LINEAR, A=A_NONSTIFF), problem(LINEAR, A=A_STIFF)


def exact_linear(A, t):
    return scipy.linalg.expm(A * t) @ Y0_LINEAR


def fixed_step_errors(p, A, method, steps, rtol_of_h):
    """Global error at T_LINEAR of runs whose step is limited by ``max_step = h``."""
    exact = exact_linear(A, T_LINEAR)
    errors, runs = [], []
    for h in steps:
        tol = rtol_of_h(h)
        sol = solve(BINDING, p, np.array([0.0, T_LINEAR]), Y0_LINEAR, NO_D,
                    Settings(method=method, rtol=tol, atol=tol, max_step=h))
        assert sol.code == SUCCESSFUL
        errors.append(np.max(np.abs(sol.Y[-1] - exact)))
        runs.append(sol)
    return np.array(errors), runs


STEPS = np.array([0.4, 0.2, 0.1, 0.05, 0.025])


def loose(h):
    """Tolerances so loose that every step is the largest allowed: a fixed-step run."""
    return 1e3


def scaled(h):
    """radau5's Newton iteration stops at a fraction of the tolerance, so with a fixed loose
    tolerance its error would stall at that level as h shrinks (measured: at ~4e-7 with
    rtol = 1e3). Its error estimate is ~ h^4 and is compared with rtol' = 0.1 rtol^(2/3):
    rtol ~ h^6 keeps their ratio fixed, so ``max_step`` still limits the step while the Newton
    error shrinks with the truncation error."""
    return 1e-2 * (h / STEPS[0]) ** 6


@pytest.mark.parametrize("method", METHODS)
def test_fixed_step_order_nonstiff(method):
    """Measured order 5 for both methods on the non-stiff system, with the step fixed by
    ``max_step`` (after the first few, smaller, steps of the start)."""
    tolerance = loose if method == "dopri5" else scaled
    errors, runs = fixed_step_errors(NONSTIFF, A_NONSTIFF, method, STEPS, tolerance)
    for h, sol in zip(STEPS, runs, strict=True):
        # max_step-limited: T / h steps plus the start's ramp up from the initial step
        assert sol.stats["nreject"] == 0
        assert sol.stats["naccept"] <= T_LINEAR / h + 2
    # measured: dopri5 5.16 (last pair 5.06); radau5 4.92 (last pair 4.98)
    assert slope(STEPS, errors) == pytest.approx(5.0, abs=0.3)
    assert slope(STEPS[-2:], errors[-2:]) == pytest.approx(5.0, abs=0.3)


def test_fixed_step_convergence_stiff_radau5():
    """radau5 converges on the stiff system with steps up to 400 times the stiff time scale.
    y' = A y is linear with constant coefficients, so y_{n+1} = R(hA) y_n: the non-stiff modes
    see R's full order 5 and the stiff mode is damped by L-stability (|R(-400)| << 1), hence no
    order reduction is expected (Prothero-Robinson-type problems would show the stage order
    3); the documented lower bound is 4, allowing for the stiff transient at the start, where
    the step is error-controlled rather than max_step-limited. Measured: 4.92."""
    errors, runs = fixed_step_errors(STIFF, A_STIFF, "radau5", STEPS, scaled)
    assert all(np.isfinite(errors))
    assert slope(STEPS, errors) >= 4.0
    assert errors[-1] < 1e-9  # measured 3.4e-10


@pytest.mark.parametrize("method", METHODS)
def test_tolerance_proportionality(method):
    """Global error against rtol (atol = 1e-2 rtol) on the non-stiff system. dopri5 controls
    an order-4 estimate (h ~ rtol^(1/5)) and propagates the order-5 solution: error ~ h^5 ~
    rtol^1. radau5 controls an order-3 estimate against rtol' = 0.1 rtol^(2/3) (h ~
    rtol'^(1/4) ~ rtol^(1/6)) and propagates the order-5 solution: error ~ h^5 ~ rtol^(5/6).
    Measured slopes: dopri5 1.02, radau5 0.835; normalised errors <= 3.1."""
    rtols = 10.0 ** -np.arange(4.0, 11.0)
    exact = exact_linear(A_NONSTIFF, T_LINEAR)
    errors, normalised = [], []
    for rtol in rtols:
        sol = solve(BINDING, NONSTIFF, np.array([0.0, T_LINEAR]), Y0_LINEAR, NO_D,
                    Settings(method=method, rtol=rtol, atol=1e-2 * rtol))
        assert sol.code == SUCCESSFUL
        errors.append(np.max(np.abs(sol.Y[-1] - exact)))
        normalised.append(normalised_error(sol.Y[-1], exact, rtol, 1e-2 * rtol))
    expected = 1.0 if method == "dopri5" else 5.0 / 6.0
    assert slope(rtols, errors) == pytest.approx(expected, abs=0.1)
    assert max(normalised) <= 15.0


def test_dopri5_stability_bound_on_stiff_linear():
    """On the stiff system dopri5's steps are bounded by its stability interval (h |lambda| <=
    ~3.3 on the negative real axis), whatever the tolerance: at least 1000 T / 3.3 ~ 1212
    steps, while radau5 needs a few dozen (measured: dopri5 1217 steps / 8492 evaluations,
    radau5 46 steps / 237 evaluations at rtol 1e-4)."""
    exact = exact_linear(A_STIFF, T_LINEAR)
    runs = {}
    for method in METHODS:
        sol = solve(BINDING, STIFF, np.array([0.0, T_LINEAR]), Y0_LINEAR, NO_D,
                    Settings(method=method, rtol=1e-4, atol=1e-6))
        assert sol.code == SUCCESSFUL
        assert normalised_error(sol.Y[-1], exact, 1e-4, 1e-6) <= 15.0
        runs[method] = sol.stats
    assert runs["dopri5"]["naccept"] >= 1000.0 * T_LINEAR / 3.4
    assert runs["radau5"]["naccept"] <= 100
    assert runs["dopri5"]["nfev"] >= 20 * runs["radau5"]["nfev"]


# --- stiff problems of the Test Set for IVP Solvers -------------------------------------------
# F. Mazzia, C. Magherini, Test Set for Initial Value Problem Solvers, release 2.4 (2008),
# University of Bari, http://www.dm.uniba.it/~testset/. Reference values from the problem files'
# ``solut`` routines: vdpol.f and rober.f ("computed using double precision RADAU on an
# Alphaserver DS20E ... rtol = atol = h0 = 1.1d-18"), hires.f ("computed using true double
# precision RADAU5 on Cray C90 ... rtol = atol = h0 = 1.1d-18"). Initial values and end
# times from their ``init`` and ``prob`` routines.

TESTSET = {
    # Van der Pol, eps = 1e-6 (mu = 1000 in the scaled form), t in [0, 2]
    "vdpol": (problem(VDP, a=1e-6), 2.0, [2.0, 0.0],
              [0.1706167732170483e1, -0.8928097010247975e0], 1.0),
    # Robertson, t in [0, 1e11]
    "rober": (problem(ROBER), 1e11, [1.0, 0.0, 0.0],
              [0.2083340149701255e-7, 0.8333360770334713e-13, 0.9999999791665050e0], 1e-4),
    # HIRES, t in [0, 321.8122]
    "hires": (problem(HIRES), 321.8122, [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0057],
              [0.7371312573325668e-3, 0.1442485726316185e-3, 0.5888729740967575e-4, 0.1175651343283149e-2,
               0.2386356198831331e-2, 0.6238968252742796e-2, 0.2849998395185769e-2, 0.2850001604814231e-2],
              1e-4),
}
"""name: (problem, t_end, y0, reference y(t_end), atol / rtol). atol = rtol for vdpol (its
components are O(1)); atol = 1e-4 rtol for rober and hires, whose components fall to
1e-13 and 1e-4 (the Test Set's own runs scale atol likewise)."""


def run_testset(name, method, rtol, **settings):
    p, t_end, y0, ref, atol_factor = TESTSET[name]
    atol = atol_factor * rtol
    sol = solve(BINDING, p, np.array([0.0, t_end]), np.array(y0), NO_D,
                Settings(method=method, rtol=rtol, atol=atol, **settings))
    return sol, normalised_error(sol.y_stop, ref, rtol, atol)


@pytest.mark.parametrize("rtol", [1e-6, 1e-8])
@pytest.mark.parametrize("method", ["radau5", "auto"])
@pytest.mark.parametrize("name", list(TESTSET))
def test_testset_accuracy(name, method, rtol):
    """Normalised error at t_end below 20. Measured (radau5; auto) at rtol 1e-6 / 1e-8:
    vdpol 0.059 / 0.018 (same), rober 3.9 / 3.8 (same), hires 0.74 / 3.6 (auto 2.5 / 3.0)."""
    sol, err = run_testset(name, method, rtol)
    assert sol.code == SUCCESSFUL
    assert sol.t_stop == TESTSET[name][1]
    assert err <= 20.0


def jacobian_py(p, y):
    """Central differences: exact (to rounding) for rober's and hires' quadratic terms."""
    n = y.size
    J = np.empty((n, n))
    for j in range(n):
        dy = np.zeros(n)
        dy[j] = 1e-6 * max(1.0, abs(y[j]))
        J[:, j] = (rhs(0.0, y + dy, NO_D, p) - rhs(0.0, y - dy, NO_D, p)) / (2 * dy[j])
    return J


@pytest.mark.parametrize("name", list(TESTSET))
def test_testset_auto_choice(name):
    """``auto`` applies its documented rule to the Jacobian's spectral radius at t0 (computed
    here independently with numpy): vdpol (|lambda| ~ 3e6), rober (|lambda| ~ 0.04 at y0,
    but 1e11 s long) and hires (|lambda| ~ 10 at y0: ~975 dopri5 steps by stability, over
    AUTO_RATIO x AUTO_MIN_STEPS = 300) start with radau5."""
    p, t_end, y0, _, _ = TESTSET[name]
    rho = np.max(np.abs(np.linalg.eigvals(jacobian_py(p, np.array(y0)))))
    first, _ = driver.choose_method(rho, t_end, 0.0)
    sol, _ = run_testset(name, "auto", 1e-6)
    assert sol.method == ("radau5" if first == "radau5" else "dopri5 -> radau5")
    assert driver.choose_method(sol.stats["stiffness_per_s"], t_end, 0.0)[0] == first
    if name != "rober":
        # rober's estimate (0.32 for 0.04) carries the forward difference's curvature error
        # 3e7 |dy| of the 3e7 y2^2 term; elsewhere curvature x |dy| << rho
        assert sol.stats["stiffness_per_s"] == pytest.approx(rho, rel=0.01)
    assert (first, name) in {("radau5", "vdpol"), ("radau5", "rober"), ("radau5", "hires")}


@pytest.mark.parametrize(("name", "method", "cap"), [
    ("vdpol", "radau5", 12_000),  # measured 5895 (519 steps, 41 rejected, 73 Jacobians)
    ("rober", "radau5", 12_000),  # measured 5692 (347 steps, 192 rejected, 166 Jacobians)
    ("hires", "radau5", 3_200),  # measured 1602 (125 steps, 11 rejected, 37 Jacobians)
    ("hires", "auto", 3_200),  # as radau5: auto starts with it (6853 when auto began with dopri5)
])
def test_testset_evaluation_caps(name, method, cap):
    """Right-hand-side evaluations at rtol 1e-6 (Jacobians by finite differences included),
    capped at ~2x the measured counts so that an efficiency regression fails."""
    sol, _ = run_testset(name, method, 1e-6)
    assert sol.code == SUCCESSFUL
    assert sol.stats["nfev"] <= cap


@pytest.mark.parametrize("name", ["vdpol", "rober"])
def test_dopri5_gives_up_on_stiff_testset(name):
    """dopri5's stability bound |lambda| T / 3.3 is ~1e6 steps for vdpol (|lambda| ~ 2e6 on
    the slow branch) and ~3e14 for rober (|lambda| ~ 1e4 over 1e11 s): with 20000 steps it
    reports MAX_STEPS, having taken exactly that many, short of t_end."""
    sol, _ = run_testset(name, "dopri5", 1e-6, max_steps=20_000)
    assert sol.code == MAX_STEPS
    assert sol.stats["naccept"] + sol.stats["nreject"] == 20_000
    assert sol.t_stop < TESTSET[name][1]
    assert len(sol.t) == 1  # only t0 of the two output times was reached


# --- events -----------------------------------------------------------------------------------

G, H0 = 9.81, 10.0
FALL = problem(BALLISTIC, a=G, m_sign=1.0, m_level=0.0)  # margin = height
T_FALL = np.sqrt(2.0 * H0 / G)


@pytest.mark.parametrize("rtol", [1e-3, 1e-9])
@pytest.mark.parametrize("method", METHODS)
def test_event_ballistic(method, rtol):
    """Height h0 - g t^2 / 2 hits 0 at sqrt(2 h0 / g). The trajectory is a quadratic, which
    both methods and their dense outputs reproduce exactly, so the crossing is located to the
    bisection's resolution (2^-40 of a step, measured ~1e-12 s), whatever the tolerance."""
    t_out = np.linspace(0.0, 3.0, 31)
    sol = solve(BINDING, FALL, t_out, np.array([H0, 0.0]), NO_D,
                Settings(method=method, rtol=rtol, atol=rtol))
    assert sol.code == EVENT
    assert sol.t_stop == pytest.approx(T_FALL, abs=1e-9)
    assert sol.y_stop == pytest.approx([0.0, -G * T_FALL], abs=1e-9)
    assert sol.y_stop[0] <= 0.0  # at or past the edge (closedloop.exit_kind classifies that state)
    assert len(sol.t) == np.count_nonzero(t_out <= T_FALL)
    np.testing.assert_allclose(sol.Y, np.c_[H0 - G * sol.t**2 / 2, -G * sol.t], rtol=0, atol=1e-11)


@pytest.mark.parametrize("method", METHODS)
def test_event_oscillator(method):
    """y'' = -y from (1, 0): y = cos t crosses 0.5 at pi/3. The crossing is found on the dense
    output, so its error is that of the dense output divided by |y'| = sin(pi/3): dopri5's
    continuous extension is accurate to ~rtol, radau5's collocation polynomial to its internal
    rtol' = 0.1 rtol^(2/3) (46 rtol at rtol 1e-8). Measured: dopri5 0.62 rtol, radau5 10 rtol."""
    rtol = 1e-8
    p = problem(LINEAR, A=np.array([[0.0, 1.0], [-1.0, 0.0]]), m_sign=1.0, m_level=0.5)
    sol = solve(BINDING, p, np.linspace(0.0, 3.0, 31), np.array([1.0, 0.0]), NO_D,
                Settings(method=method, rtol=rtol, atol=rtol))
    bound = 5 * rtol if method == "dopri5" else radau5_internal_rtol(rtol)
    assert sol.code == EVENT
    assert abs(sol.t_stop - np.pi / 3) <= bound
    assert abs(sol.y_stop[0] - 0.5) <= 1e-10  # the bisection puts the stop on the level
    assert abs(sol.y_stop[1] + np.sin(np.pi / 3)) <= 2 * bound


@pytest.mark.parametrize("method", METHODS)
def test_event_at_start(method):
    """A start outside the region (negative margin) ends the run at t0 with one output row."""
    y0 = np.array([-1.0, 0.0])
    sol = solve(BINDING, FALL, np.linspace(0.0, 3.0, 31), y0, NO_D, Settings(method=method))
    assert sol.code == EVENT
    assert sol.t_stop == 0.0 and len(sol.t) == 1
    np.testing.assert_array_equal(sol.Y, [y0])
    np.testing.assert_array_equal(sol.y_stop, y0)
    assert sol.stats["naccept"] == 0


# --- sample instants --------------------------------------------------------------------------

@pytest.mark.parametrize("end_offset", [0.0, 0.5])
@pytest.mark.parametrize("method", METHODS)
def test_sample_instants(method, end_offset):
    """y' = d[0], where sample() holds d[0] = cos(w t_k) at t_k = t0 + k dt and counts its
    calls in d[1]. Outputs at every sample instant and half-way between them: D must hold the
    value sampled at the latest t_k <= t (right-continuous: at t_k, the new value), y the exact
    sum of held values times their durations (both methods integrate a constant rate exactly),
    and sample() must run once per instant of [t0, t_end] (t_end included when it is one)."""
    t0, dt, n, w = 0.3, 0.1, 25, 2.0
    t_end = t0 + (n + end_offset) * dt
    half = np.arange(0, 2 * n + 1 + (1 if end_offset else 0))
    t_out = np.where(half % 2 == 0, t0 + (half // 2) * dt, t0 + (half // 2 + 0.5) * dt)
    assert t_out[-1] == pytest.approx(t_end)
    sol = solve(BINDING, problem(HELD, b=w), t_out, np.zeros(1), np.zeros(2),
                Settings(method=method, sample_dt=dt, rtol=1e-8, atol=1e-10))
    assert sol.code == SUCCESSFUL and len(sol.t) == t_out.size
    k = half // 2  # index of the latest sample instant <= t_out
    t_k = t0 + np.arange(n + 1) * dt
    held = np.cos(w * t_k)
    np.testing.assert_array_equal(sol.D[:, 0], held[k])
    np.testing.assert_array_equal(sol.D[:, 1], k + 1)
    y_at_k = np.concatenate([[0.0], np.cumsum(held[:-1] * dt)])
    np.testing.assert_allclose(sol.Y[:, 0], y_at_k[k] + held[k] * (t_out - t_k[k]), rtol=0, atol=1e-13)
    assert sol.d_stop[1] == n + 1  # instants t0, t0 + dt, ..., t0 + n dt <= t_end


# --- chunked runs -----------------------------------------------------------------------------

SMALL_CHUNKS = {"dopri5": 7, "radau5": 5}
HELD_CASE = (problem(HELD, b=2.0), np.linspace(0.0, 2.0, 101), np.zeros(1), np.zeros(2), 0.1)
LINEAR_CASE = (NONSTIFF, np.linspace(0.0, T_LINEAR, 41), Y0_LINEAR, NO_D, 0.0)
VDP_CASE = (problem(VDP, a=0.1), np.linspace(0.0, 10.0, 101), np.array([2.0, 0.0]), NO_D, 0.0)


def one_shot_and_chunked(monkeypatch, case, settings):
    p, t_out, y0, d0, sample_dt = case
    settings = dataclasses.replace(settings, sample_dt=sample_dt)
    whole = solve(BINDING, p, t_out, y0, d0, settings)
    monkeypatch.setattr(driver, "CHUNK_STEPS", SMALL_CHUNKS)
    chunked = solve(BINDING, p, t_out, y0, d0, settings)
    monkeypatch.undo()
    assert whole.stats["chunks"] == 1 and chunked.stats["chunks"] > 3
    return whole, chunked


def assert_identical(whole, chunked):
    assert chunked.code == whole.code
    np.testing.assert_array_equal(chunked.t, whole.t)
    assert np.array_equal(chunked.Y, whole.Y) and np.array_equal(chunked.D, whole.D)
    assert chunked.t_stop == whole.t_stop and np.array_equal(chunked.y_stop, whole.y_stop)
    for count in ("naccept", "nreject"):
        assert chunked.stats[count] == whole.stats[count]


@pytest.mark.parametrize("case", [LINEAR_CASE, HELD_CASE], ids=["linear", "held"])
def test_chunked_dopri5_identical_without_rejections(monkeypatch, case):
    """dopri5 carries all it needs in State between calls: a run cut into 7-step chunks is
    the one-shot run bit for bit (on runs without rejected steps, see the next test)."""
    settings = Settings(method="dopri5", rtol=1e-10, atol=1e-10)
    whole, chunked = one_shot_and_chunked(monkeypatch, case, settings)
    assert whole.stats["nreject"] == 0
    assert_identical(whole, chunked)


def test_chunked_dopri5_identical_with_rejections(monkeypatch):
    """As above on Van der Pol (eps = 0.1), whose run rejects 65 of 447 steps at rtol 1e-6:
    State carries the rejected flag, so a chunk that ends right after a rejection does not let
    the next chunk's first step grow (before State carried it, the 7-step-chunked run's outputs
    differed from t = 1.4 on, by up to 8e-6)."""
    settings = Settings(method="dopri5", rtol=1e-6, atol=1e-6)
    whole, chunked = one_shot_and_chunked(monkeypatch, VDP_CASE, settings)
    assert whole.stats["nreject"] > 0
    assert_identical(whole, chunked)


def test_chunked_radau5_equally_accurate(monkeypatch):
    """radau5 restarts with a fresh Jacobian, fresh LU factors, no Newton extrapolation and a
    reset Newton rate at each chunk, so a chunked run is not the one-shot run bit for bit; it
    is another run at the same tolerance. Both must meet test_testset_accuracy's bound against
    the hires reference at t_end; at the output times in between (dense output: the
    collocation polynomial, accurate to the internal tolerance rtol' = 0.1 rtol^(2/3), ~46 rtol
    here) each run may be off by a few rtol', so the two by twice that: at most 20 rtol'.
    Measured at rtol 1e-7: normalised errors 0.81 one-shot, 1.5 chunked (48 chunks); largest
    difference 57 rtol = 2.7 rtol'."""
    p, t_end, y0, ref, atol_factor = TESTSET["hires"]
    rtol = 1e-7
    atol = atol_factor * rtol
    case = (p, np.linspace(0.0, t_end, 11), np.array(y0), NO_D, 0.0)
    settings = Settings(method="radau5", rtol=rtol, atol=atol)
    whole, chunked = one_shot_and_chunked(monkeypatch, case, settings)
    assert whole.code == chunked.code == SUCCESSFUL
    assert normalised_error(whole.y_stop, ref, rtol, atol) <= 20.0
    assert normalised_error(chunked.y_stop, ref, rtol, atol) <= 20.0
    rtol_internal = radau5_internal_rtol(rtol)
    assert normalised_error(chunked.Y, whole.Y, rtol_internal, atol_factor * rtol_internal) <= 20.0


# --- linear algebra ---------------------------------------------------------------------------

def well_conditioned(rng, n, dtype):
    while True:
        A = rng.normal(size=(n, n))
        if dtype is complex:
            A = A + 1j * rng.normal(size=(n, n))
        if np.linalg.cond(A) < 1e3:
            return A


@pytest.mark.parametrize("dtype", [float, complex])
@pytest.mark.parametrize("n", [1, 2, 5, 12])
def test_lu_against_numpy(rng, n, dtype):
    for _ in range(5):
        A = well_conditioned(rng, n, dtype)
        b = rng.normal(size=n) + (1j * rng.normal(size=n) if dtype is complex else 0.0)
        LU, piv = A.copy(), np.empty(n, dtype=np.int64)
        assert lu_factor(LU, piv)
        x = b.copy()
        lu_solve(LU, piv, x)
        np.testing.assert_allclose(x, np.linalg.solve(A, b), rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("A", [[[2.0, 4.0], [1.0, 2.0]], [[0.0, 1.0, 2.0], [0.0, 3.0, 1.0], [0.0, 1.0, 5.0]],
                               np.zeros((3, 3))], ids=["rank-1", "zero-column", "zero"])
def test_lu_singular(A):
    """An exactly zero pivot (rank-deficient in exact arithmetic) is reported as False."""
    LU = np.array(A, dtype=float)
    assert not lu_factor(LU, np.empty(LU.shape[0], dtype=np.int64))


@pytest.mark.parametrize("a", [5.3, 3.0 - 4.0j, 0.7 + 2.0j])
@pytest.mark.parametrize("m", [4, 7])
def test_schur_solve_against_dense(rng, a, m):
    """(a I - J) x = b with J[m:, m:] = 0 (m = n: a plain LU), one row of J12 left zero so
    that only the others are visited, against the dense solve."""
    n = 7
    J = rng.normal(size=(n, n))
    J[m:, m:] = 0.0
    if m < n:
        J[1, m:] = 0.0
    JJ, rows = np.zeros((m, m)), np.empty(m, dtype=np.int64)
    n_rows = schur_product(J, m, JJ, rows) if m < n else 0
    if m < n:
        assert n_rows == m - 1 and 1 not in rows[:n_rows]
        np.testing.assert_allclose(JJ, J[:m, m:] @ J[m:, :m], rtol=1e-14, atol=1e-14)
    dtype = complex if isinstance(a, complex) else float
    LU, piv = np.empty((m, m), dtype=dtype), np.empty(m, dtype=np.int64)
    assert schur_factor(a, J, JJ, m, LU, piv)
    b = rng.normal(size=n) + (1j * rng.normal(size=n) if dtype is complex else 0.0)
    x = b.astype(dtype)
    schur_solve(a, J, m, rows, n_rows, LU, piv, x)
    np.testing.assert_allclose(x, np.linalg.solve(a * np.eye(n) - J, b), rtol=1e-10, atol=1e-12)


# --- tableaus ---------------------------------------------------------------------------------

def dopri5_fields(**changes):
    fields = {"c": DOPRI5.c, "a": DOPRI5.a, "b": DOPRI5.b, "e": DOPRI5.e, "order": 5, "error_order": 4}
    fields.update(changes)
    return fields


def test_dopri5_tableau_passes_and_has_order_5():
    ButcherTableau(**dopri5_fields())
    b, A, c = DOPRI5.b, DOPRI5.a, DOPRI5.c
    for k in range(5):  # the bushy-tree conditions sum b c^k = 1 / (k + 1), k <= 4
        assert b @ c**k == pytest.approx(1.0 / (k + 1), abs=1e-14)
    assert b @ A @ c == pytest.approx(1 / 6, abs=1e-14)
    assert b @ (c * (A @ c)) == pytest.approx(1 / 8, abs=1e-14)
    assert b @ A @ c**2 == pytest.approx(1 / 12, abs=1e-14)
    assert b @ A @ A @ c == pytest.approx(1 / 24, abs=1e-14)
    # the embedded order-4 solution: weights [b, 0] - e over the 7 stages (FSAL last)
    b4, c7 = np.r_[b, 0.0] - DOPRI5.e, np.r_[c, 1.0]
    for k in range(4):
        assert b4 @ c7**k == pytest.approx(1.0 / (k + 1), abs=1e-14)


@pytest.mark.parametrize(("changes", "match"), [
    ({"c": DOPRI5.c + np.r_[0.0, 1e-3, 0.0, 0.0, 0.0, 0.0]}, "row sums"),
    ({"b": DOPRI5.b + np.r_[1e-3, 0.0, 0.0, 0.0, 0.0, 0.0]}, "sum to 1"),
    ({"e": DOPRI5.e + np.r_[1e-3, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]}, "sum to 1"),
    ({"a": DOPRI5.a + np.eye(6) * 0.1}, "strictly lower"),
    ({"b": DOPRI5.b[:5]}, "shapes"),
], ids=["c", "b", "e", "a", "shape"])
def test_tableau_rejects_inconsistent(changes, match):
    with pytest.raises(ValueError, match=match):
        ButcherTableau(**dopri5_fields(**changes))


def test_dense_outputs_end_on_the_step():
    """Both continuous extensions reach the step's solution at s = 1: dopri5's P rows sum to
    [b, 0]; radau5's collocation polynomial y + Z^T P (s, s^2, s^3) reaches y + Z_3."""
    from rcsim.solvers import dopri5, radau5

    np.testing.assert_allclose(dopri5.P.sum(axis=1), np.r_[DOPRI5.b, 0.0], rtol=0, atol=1e-14)
    np.testing.assert_allclose(radau5.P.sum(axis=1), [0.0, 0.0, 1.0], rtol=0, atol=1e-14)


def test_radau5_constants_match_radau_iia():
    """radau5's nodes, eigenvalues and eigenbasis against the Radau IIA tableau of order 5
    (HNW II, Table IV.5.6): c = row sums of A, T^-1 A^-1 T = diag(mu, [[alpha, beta],
    [-beta, alpha]]) with alpha + i beta the conjugate of MU_COMPLEX."""
    from rcsim.solvers import radau5

    s6 = np.sqrt(6.0)
    A = np.array([[(88 - 7 * s6) / 360, (296 - 169 * s6) / 1800, (-2 + 3 * s6) / 225],
                  [(296 + 169 * s6) / 1800, (88 + 7 * s6) / 360, (-2 - 3 * s6) / 225],
                  [(16 - s6) / 36, (16 + s6) / 36, 1 / 9]])
    np.testing.assert_allclose(A.sum(axis=1), radau5.C, rtol=0, atol=1e-15)
    np.testing.assert_allclose(radau5.T @ radau5.TI, np.eye(3), rtol=0, atol=1e-14)
    alpha, beta = radau5.MU_COMPLEX.real, -radau5.MU_COMPLEX.imag
    block = [[radau5.MU_REAL, 0, 0], [0, alpha, beta], [0, -beta, alpha]]
    np.testing.assert_allclose(radau5.TI @ np.linalg.inv(A) @ radau5.T, block, rtol=0, atol=1e-12)


# --- stiffness detection and auto -------------------------------------------------------------

@pytest.mark.parametrize(("p", "y", "rho"), [
    (STIFF, Y0_LINEAR, 1000.0),
    # J = [[0, 1], [-1/eps, -3/eps]] at (2, 0): lambda^2 + 3e6 lambda + 1e6 = 0
    (problem(VDP, a=1e-6), np.array([2.0, 0.0]), 1.5e6 + np.sqrt(1.5e6**2 - 1e6)),
], ids=["linear", "vdpol"])
def test_spectral_radius(p, y, rho):
    estimate, used = BINDING.stiffness(0.0, y, NO_D, p, driver.STIFFNESS_ITERATIONS)
    assert estimate == pytest.approx(rho, rel=0.01)
    assert used == driver.STIFFNESS_ITERATIONS


def test_choose_method_rule():
    """radau5 when the stability bound rho T / 3.3 exceeds AUTO_RATIO x max(AUTO_MIN_STEPS,
    T / sample_dt) steps (the driver's documented rule, read with its constants)."""
    span = 10.0
    floor = driver.AUTO_RATIO * driver.AUTO_MIN_STEPS
    rho_limit = floor * driver.DOPRI5_STABILITY / span
    assert driver.choose_method(0.999 * rho_limit, span, 0.0)[0] == "dopri5"
    assert driver.choose_method(1.001 * rho_limit, span, 0.0)[0] == "radau5"
    assert driver.choose_method(100 * rho_limit, span, 0.0)[0] == "radau5"
    assert driver.choose_method(0.01 * rho_limit, span, 0.0)[0] == "dopri5"
    # a sampled loop takes >= T / sample_dt steps anyway: the bar rises with it
    sample_dt = span / (10 * driver.AUTO_MIN_STEPS)
    assert driver.choose_method(5 * rho_limit, span, sample_dt)[0] == "dopri5"
    assert driver.choose_method(11 * rho_limit, span, sample_dt)[0] == "radau5"
    method, reason = driver.choose_method(1000.0, span, 0.0)
    assert "1e+03" in reason and "3,030" in reason  # 1000 x 10 / 3.3 steps by stability


@pytest.mark.parametrize(("p", "expected"), [(STIFF, "radau5"), (NONSTIFF, "dopri5")],
                         ids=["stiff", "nonstiff"])
def test_auto_on_linear(p, expected):
    """Over 10 s the stiff system needs >= 3030 dopri5 steps by stability (> AUTO_RATIO x
    AUTO_MIN_STEPS): radau5; the non-stiff one (|lambda| ~ 3: ~10) stays with dopri5."""
    assert 1000.0 * 10.0 / driver.DOPRI5_STABILITY > driver.AUTO_RATIO * driver.AUTO_MIN_STEPS
    t_end = 10.0
    sol = solve(BINDING, p, np.array([0.0, t_end]), Y0_LINEAR, NO_D,
                Settings(method="auto", rtol=1e-8, atol=1e-8))
    assert sol.code == SUCCESSFUL and sol.method == expected
    assert "stiffness estimate" in sol.reason
    assert normalised_error(sol.Y[-1], scipy.linalg.expm(p.A * t_end) @ Y0_LINEAR, 1e-8, 1e-8) <= 15.0


def test_auto_hands_over_when_stiffness_grows():
    """y' = -k(t) (y - cos t) - sin t, y = cos t, with k = exp(b t) growing from 1 to 1e6 over
    10 s: non-stiff at t0 (auto starts dopri5), stiff later (Hairer's test fires, radau5
    continues). dopri5 alone would need >= integral(k) / 3.3 = (1e6 - 1) / (b 3.3) ~ 2.2e5
    steps; the hand-over costs a few thousand. Measured: switch at t = 6.03 (k = 4.1e3),
    1049 steps, 6764 evaluations, normalised error 0.54."""
    t_end, rtol = 10.0, 1e-6
    b = np.log(1e6) / t_end
    t_out = np.linspace(0.0, t_end, 21)
    sol = solve(BINDING, problem(RAMP, a=1.0, b=b), t_out, np.ones(1), NO_D,
                Settings(method="auto", rtol=rtol, atol=rtol))
    assert sol.code == SUCCESSFUL
    assert sol.method == "dopri5 -> radau5"
    assert sol.stats["stiffness_per_s"] == pytest.approx(1.0, rel=0.01)  # k(0) = 1
    assert 0.0 < sol.stats["switch_t"] < t_end
    assert normalised_error(sol.Y[:, 0], np.cos(t_out), rtol, rtol) <= 20.0
    assert sol.stats["naccept"] <= 0.05 * (1e6 - 1.0) / (b * 3.3)


# --- initial step -----------------------------------------------------------------------------

def hairer_initial_step(y0, f0, f1_of_h0, order, rtol, atol, h_max):
    """HNW I, II.4, p. 169, for a scalar problem written out by hand."""
    sc = atol + rtol * abs(y0)
    d0, d1 = abs(y0) / sc, abs(f0) / sc
    h0 = 0.01 * d0 / d1 if min(d0, d1) >= 1e-5 else 1e-6
    h0 = min(h0, h_max)
    d2 = abs(f1_of_h0(h0) - f0) / sc / h0
    big = max(d1, d2)
    h1 = max(1e-6, 1e-3 * h0) if big <= 1e-15 else (0.01 / big) ** (1.0 / (order + 1))
    return min(100 * h0, h1, h_max)


@pytest.mark.parametrize(("y0", "order", "rtol", "atol", "h_max", "expected"), [
    (1.0, 4, 1e-6, 1e-9, np.inf, (0.01 * 1.001e-6) ** 0.2),  # h1 = (0.01 sc)^(1/5) ~ 0.0251
    (1.0, 3, 1e-4, 1e-4, np.inf, (0.01 * 2e-4) ** 0.25),  # radau5's order-3 estimate
    (1.0, 4, 1e-6, 1e-9, 1e-3, 1e-3),  # max_step wins
    (1e-7, 4, 1.0, 1.0, np.inf, 1e-4),  # ||y0|| < 1e-5: h0 = 1e-6, h = 100 h0
])
def test_initial_step(y0, order, rtol, atol, h_max, expected):
    """y' = -y: h0 = 0.01 ||y0|| / ||f0|| = 0.01; one Euler step gives ||y''|| = 1 / sc with
    sc = atol + rtol |y0|; h = min(100 h0, (0.01 sc)^(1/(order+1)), h_max)."""
    p = problem(LINEAR, A=[[-1.0]])
    h, used = first_step(0.0, np.array([y0]), NO_D, p, order, rtol, atol, h_max)
    assert used == 1
    by_hand = hairer_initial_step(y0, -y0, lambda h0: -(y0 - h0 * y0), order, rtol, atol, h_max)
    assert h == pytest.approx(by_hand, rel=1e-12)
    assert h == pytest.approx(expected, rel=1e-3)


# --- outcomes ---------------------------------------------------------------------------------

@pytest.mark.parametrize("method", METHODS)
def test_max_steps(method):
    p, t_end, y0, _, _ = TESTSET["hires"]
    sol = solve(BINDING, p, np.linspace(0.0, t_end, 11), np.array(y0), NO_D,
                Settings(method=method, max_steps=5))
    assert sol.code == MAX_STEPS
    assert sol.stats["naccept"] + sol.stats["nreject"] == 5
    assert 0.0 < sol.t_stop < t_end / 10 and len(sol.t) == 1


@pytest.mark.parametrize("rtol", [1e-3, 1e-6])
@pytest.mark.parametrize("method", [*METHODS, "auto"])
def test_blowup_step_underflow(method, rtol):
    """y' = y^2, y(0) = 1 is 1 / (1 - t). With relative error control the steps shrink like
    (1 - t) and reach the floor 1e-14 max(1, |t|) while y ~ 1e13 is still finite, so both
    methods report STEP_UNDERFLOW (not NONFINITE) next to t = 1 (auto: dopri5, the problem
    is not stiff at t0), having filled the outputs before it."""
    t_out = np.array([0.0, 0.5, 2.0])
    sol = solve(BINDING, problem(BLOWUP), t_out, np.ones(1), NO_D,
                Settings(method=method, rtol=rtol, atol=rtol))
    assert sol.code == STEP_UNDERFLOW
    assert sol.method == ("dopri5" if method == "auto" else method)
    assert sol.t_stop == pytest.approx(1.0, abs=1e-3)
    assert np.isfinite(sol.y_stop[0]) and sol.y_stop[0] > 1e6
    assert len(sol.t) == 2
    assert sol.Y[1, 0] == pytest.approx(2.0, rel=100 * rtol)


def test_unknown_method():
    with pytest.raises(ValueError, match="unknown compiled method"):
        solve(BINDING, NONSTIFF, np.array([0.0, 1.0]), Y0_LINEAR, NO_D, Settings(method="rk4"))
