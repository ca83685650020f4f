"""Integrating a closed loop: SUNDIALS (CVODES, IDAS) through CasADi, with exact Jacobians.

:func:`integrate` runs a closed loop (:mod:`rcsim.sim.closedloop`) from ``y0`` over the output
times ``t_out`` and returns a :class:`Trajectory`: the states, the memory and every recorded
signal at each output time reached, how the run ended (:class:`Outcome`) and the solver's
statistics. What it does besides calling the integrator:

- **Outputs on the grid.** The integrator is built over a segment ``[t_a, t_a + h]`` (time
  scaled, :mod:`rcsim.sim.closedloop`) with the output times as its grid, so CVODES steps
  freely and interpolates there; one built integrator serves every run with the same number
  of output intervals.
- **Chunks.** Long runs go in chunks of at most :data:`CHUNK_INTERVALS` output intervals;
  ``between_chunks`` runs after each (progress, Ctrl-C).
- **The region.** After each chunk the margins (SPEC 2) are checked at every output time; at
  the first that is not positive the exit is located between the two output times by the
  Illinois method on fresh integrations from the last good one, to :data:`EXIT_TIME_TOL`.
  (CasADi's own integrator events, experimental in the pinned version, are not used: CVODES
  ignored them in a test with a known crossing.)
- **Failures.** An integrator error keeps the output rows reached before it (CasADi writes
  them into the caller's buffer) and reports SUNDIALS' flag with advice. A call first gets
  :data:`MAIN_STEP_BUDGET` steps per output interval: where that ends it, a margin crossed in
  that interval stops the run, and otherwise the chunk and the rest are integrated in full.
- **Sampled-data control** (zero-order hold): the merged grid of sample instants and output
  times is run as one CasADi ``mapaccum`` of "integrate one interval with the held command,
  then sample": no Python per sample.

``rtol`` and ``atol`` are SUNDIALS' ``reltol`` and ``abstol``: the local error of each step
is kept below ``rtol |y_i| + atol`` per component (docs/solvers.md). :data:`METHODS` is the one
table of integration methods: SUNDIALS' and CasADi's own integrators, and scipy's
``solve_ivp`` methods as cross-checks over the same compiled functions.
"""

from __future__ import annotations

import functools
import math
import re
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

import casadi as ca
import numpy as np

from ..base.buffers import Call, f64, signals_through_casadi
from ..solvers import METHODS, Method
from .closedloop import MARGINS, ClosedLoop

CHUNK_INTERVALS = 20_000
"""Output intervals per integrator call (a 10 s run at the default 5 ms is one call)."""
SAMPLED_CHUNK = 2_000
"""Sample intervals per ``mapaccum`` call of a sampled-data run."""
EXIT_TIME_TOL = 1e-10
"""How closely a region exit is located (s)."""


class Outcome(Enum):
    """How an integration ended; each carries its message and what to try (diffrax-style)."""

    SUCCESSFUL = ("completed", "")
    LEFT_REGION = ("left the model's region", "")
    LAW_MARGIN = ("the law's own margin was crossed", "")
    NONFINITE = ("the state became non-finite", "tighten solver.rtol/atol or shorten the run")
    MAX_STEPS = ("the integrator took solver.max_steps steps within one output interval",
                 "raise solver.max_steps; a discontinuous law (switching: sgn) needs "
                 "actuators.sample_rate_hz")
    STEP_FAILURE = ("the integrator could not take a step (error or convergence test failed repeatedly)",
                    "tighten solver.rtol/atol, or try solver.method: idas; a discontinuous law needs "
                    "actuators.sample_rate_hz")
    FAILED = ("the integrator failed", "try a tighter solver.rtol or another solver.method")

    @property
    def message(self) -> str:
        return self.value[0]

    @property
    def advice(self) -> str:
        return self.value[1]


_FLAGS = {"CV_TOO_MUCH_WORK": Outcome.MAX_STEPS, "IDA_TOO_MUCH_WORK": Outcome.MAX_STEPS,
          "CV_ERR_FAILURE": Outcome.STEP_FAILURE, "CV_CONV_FAILURE": Outcome.STEP_FAILURE,
          "IDA_ERR_FAIL": Outcome.STEP_FAILURE, "IDA_CONV_FAIL": Outcome.STEP_FAILURE}


@dataclass(frozen=True)
class Settings:
    """The solver settings :func:`integrate` reads (a :class:`rcsim.io.config.Solver` fits)."""

    method: str = "cvodes"
    rtol: float = 1e-8
    atol: float = 1e-10
    max_step_s: float | None = None
    max_steps: int = 50_000
    chunk_s: float | None = None
    """Integrate in chunks of at most this long (s): a region exit is found after the chunk it
    happens in, so a run with stop bounds ends soon after it crosses one (None: chunks of
    :data:`CHUNK_INTERVALS` output intervals, :data:`SAMPLED_CHUNK` sample intervals)."""
    sampled: str = "adams"
    """How CVODES integrates between the samples of a sampled-data controller: ``adams``
    (:data:`ADAMS`; a chunk where it fails is integrated again by BDF, and so is the rest of
    the run) or ``bdf`` (the method's own)."""


ADAMS = {"linear_multistep_method": "adams", "nonlinear_solver_iteration": "functional"}
"""CVODES as Adams-Moulton with functional iteration: no Jacobian and no linear solve. Between
the samples of a sampled-data controller the law's command is held (its fast z2 loops are
open), and what is integrated (plant, actuators, delay states, the law's own states) was not
stiff in any case measured, so each interval is about 3 times cheaper than BDF with Newton at
the same tolerances (BDF evaluates and factors the Jacobian at nearly every step of an
interval's restart) and no less accurate (docs/solvers.md)."""
ADAMS_MAX_STEPS = 500
"""Most Adams steps per sample interval before the chunk is handed to BDF (a stiff interval:
e.g. the Pade states of a short delay beside a long sample interval)."""


@dataclass
class Trajectory:
    """What :func:`integrate` returns.

    ``t`` (k,), ``Y`` (k, n), ``U`` (k, nu), ``O`` (k, n_outputs): the output times reached, the
    state, the memory and the outputs (:attr:`ClosedLoop.outputs`) there; if the run stopped
    early, the last row is the stop (``t[-1] = t_stop``). ``outcome``, ``detail`` (one line:
    what happened, when), ``exit`` (which margin, :data:`rcsim.sim.closedloop.MARGINS`, for a
    region exit), ``stats`` (counts and seconds).
    """

    outcome: Outcome
    t: np.ndarray
    Y: np.ndarray
    U: np.ndarray
    O: np.ndarray
    t_stop: float
    exit: str | None = None
    detail: str = ""
    stats: dict[str, Any] = field(default_factory=dict)


# --- building integrators --------------------------------------------------------------------


@functools.lru_cache(maxsize=64)
def segment_integrator(loop: ClosedLoop, method: str, options: tuple, k: int) -> ca.Function:
    """The integrator of ``loop`` over one segment with ``k`` equal output intervals
    (``tau = 1/k, 2/k, ..., 1``), built once per process and key."""
    grid = [i / k for i in range(1, k + 1)]
    return ca.integrator(f"seg{k}", METHODS[method].plugin, loop.functions.ode, 0.0, grid, dict(options))


_THREAD = threading.local()


def cached_call(fn: ca.Function) -> Call:
    """A :class:`~rcsim.base.buffers.Call` of ``fn`` kept for reuse by this thread (making a
    buffer costs about as much as evaluating a small function; a buffer is one evaluation's
    memory, so threads, e.g. dask's, never share one)."""
    calls = _THREAD.__dict__.setdefault("calls", {})
    call = calls.get(fn)
    if call is None:
        if len(calls) >= 64:
            calls.clear()
        call = calls[fn] = Call(fn)
    return call


@functools.lru_cache(maxsize=16)
def mapped(fn: ca.Function, k: int) -> ca.Function:
    """``fn(t, x, p, u)`` evaluated at ``k`` points ``(t_i, x_i, u_i)`` in one call, ``p``
    shared."""
    return fn.map(f"{fn.name()}_map{k}", "serial", k, [2], [])


@functools.lru_cache(maxsize=16)
def sampled_loop(loop: ClosedLoop, method: str, options: tuple, k: int) -> ca.Function:
    """``k`` sample intervals as one function: from ``(x, u)`` and per interval ``(t_a, h,
    is_sample, noise)``, integrate the interval with the held memory, then (where
    ``is_sample``) sample: ``-> (x, u)`` at every interval's end."""
    n, nu, nn = loop.n, loop.memory.n, 7
    seg = segment_integrator(loop, method, options, 1)
    x, u, p = ca.MX.sym("x", n), ca.MX.sym("u", nu), ca.MX.sym("p", loop.params.n)
    t_a, h, is_sample, noise = (ca.MX.sym("t_a"), ca.MX.sym("h"), ca.MX.sym("is_sample"),
                                ca.MX.sym("noise", nn))
    x_next = seg(x0=x, p=ca.vertcat(p, t_a, h), u=u)["xf"]
    u_new = loop.functions.sample(t_a + h, x_next, p, u, noise)
    u_next = ca.if_else(is_sample, u_new, u)
    step = ca.Function("interval", [x, u, p, t_a, h, is_sample, noise], [x_next, u_next])
    run = step.mapaccum("intervals", k, [0, 1], [0, 1])
    per = [ca.MX.sym("t_a", 1, k), ca.MX.sym("h", 1, k), ca.MX.sym("is_sample", 1, k),
           ca.MX.sym("noise", nn, k)]
    X, U = run(x, u, ca.repmat(p, 1, k), *per)
    return ca.Function("sampled", [x, u, p, *per], [X, U])


def _key(settings: Settings) -> tuple:
    return tuple(sorted(METHODS[settings.method].options(settings).items()))


def _budgeted(key: tuple, budget: int) -> tuple | None:
    """``key`` with its ``max_num_steps`` lowered to ``budget`` (None if it has none that high)."""
    options = dict(key)
    if options.get("max_num_steps", 0) <= budget:
        return None
    return tuple(sorted({**options, "max_num_steps": budget}.items()))


def _for_segment(key: tuple, h: float) -> tuple:
    """``key`` for a segment of ``h`` seconds. The loop is integrated in scaled time
    ``tau = (t - t_a) / h`` (:mod:`rcsim.sim.closedloop`), so ``solver.max_step_s`` (the key's
    ``max_step_size``, in seconds) is ``max_step_s / h`` in ``tau``; rounded down to 16
    significant bits, so that segments whose lengths differ by rounding share one integrator
    and no step is longer than ``max_step_s``. SUNDIALS' other options are not times."""
    options = dict(key)
    if "max_step_size" not in options:
        return key
    mantissa, exponent = math.frexp(options["max_step_size"] / h)
    return tuple(sorted({**options, "max_step_size": math.ldexp(math.floor(mantissa * 2**16), exponent - 16)}
                        .items()))


# --- evaluation -------------------------------------------------------------------------------


MAP_BLOCK = 256
"""Points per mapped call of ``outputs`` and ``margins``: building a CasADi map costs time in
proportion to its size (20 ms for 2,001 points), so long grids go through one map of this size
and one of the remainder."""


def _mapped_eval(fn: ca.Function, t: np.ndarray, Y: np.ndarray, p: np.ndarray, U: np.ndarray,
                 out: np.ndarray) -> np.ndarray:
    """``fn(t_i, Y_i, p, U_i)`` for every row ``i`` into the rows of ``out``."""
    k = len(t)
    t, Y, p, U = f64(t), f64(Y), f64(p), f64(U)
    for i in range(0, k, MAP_BLOCK):
        j = min(k, i + MAP_BLOCK)
        cached_call(mapped(fn, j - i))({0: t[i:j], 1: Y[i:j], 2: p, 3: U[i:j]}, {0: out[i:j]})
    return out


def _outputs(loop: ClosedLoop, t: np.ndarray, Y: np.ndarray, p: np.ndarray, U: np.ndarray) -> np.ndarray:
    """The outputs at ``t`` (k,) for states ``Y`` (k, n) and memory ``U`` (k, nu): (k, n_out)."""
    return _mapped_eval(loop.functions.outputs, t, Y, p, U, np.empty((len(t), loop.outputs.n)))


def _margins(loop: ClosedLoop, t: np.ndarray, Y: np.ndarray, p: np.ndarray, U: np.ndarray) -> np.ndarray:
    """The smallest margin at each of ``k`` points of finite states (NaN counts as outside:
    ``-inf``): (k,)."""
    return _smallest(_mapped_eval(loop.functions.margins, t, Y, p, U, np.empty((len(t), len(MARGINS)))))


def _smallest(m: np.ndarray) -> np.ndarray:
    low = np.min(m, axis=1)  # a law without a margin of its own has +inf there
    return np.where(np.isnan(low), -np.inf, low)


def _margin_rows(loop: ClosedLoop, O: np.ndarray) -> np.ndarray:
    """The smallest margin of each row of outputs ``O`` (rows of finite states)."""
    return _smallest(O[:, loop.outputs["margins"].slice])


def _flag(exc: RuntimeError) -> tuple[Outcome, str]:
    text = str(exc)
    found = re.search(r"returned \"?([A-Z_]+)\"?", text)
    flag = found.group(1) if found else ""
    return _FLAGS.get(flag, Outcome.FAILED), flag or text.strip().splitlines()[-1][:200]


# --- the region exit ---------------------------------------------------------------------------


REFINE_MAX_STEPS = 5_000
"""Most steps of a budgeted trial integration while an exit is located. A trial's full budget
is ``solver.max_steps``, the limit a run is judged by (a trial that needs more lies past where
the integrator gives up); the budgets below only make failing trials cheaper."""
REFINE_FIRST_STEPS = 1_000
"""The step budget of a trial before any has succeeded (a trial across a whole output interval
of a regular run takes a few to a few hundred steps)."""
REFINE_STEP_FACTOR = 10
"""Once a trial has succeeded, a later trial may take at most this many times the steps the
longest successful one took (at least :data:`REFINE_MIN_STEPS`, rounded up to a power of two)
before it counts as failed:
past a singularity (a law's estimate of ``B`` becoming singular) every failing trial otherwise
runs all :data:`REFINE_MAX_STEPS`, 0.2-0.3 s each against 1-5 ms for a successful one."""
REFINE_MIN_STEPS = 200
MAIN_STEP_BUDGET = 2_000
"""Most steps per output interval of a main integrator call before the budget ends it (the
shipped configs take at most a few hundred; ``solver.max_steps``, 50,000 by default, is the
limit a run is judged by). A call the budget ends is looked into: if a margin is crossed in
the interval where it ended, the run stops there, found by the same search from the same row
as the full budget's failure in that interval would run (an inversion law's estimate of B
turning singular: the full budget's 50,000 steps into the singularity took 2.5-4 s).
Otherwise the chunk is integrated again with the full budget, which repeats the budgeted
call's steps exactly and goes on, and so are the run's later chunks (an interval that needs
more steps than the budget is no singularity, and cutting and searching each chunk would cost
more than the budget saves)."""


def _trial(loop: ClosedLoop, settings: Settings, y: np.ndarray, p: np.ndarray, u: np.ndarray, t_a: float,
           h: float, max_steps: int) -> tuple[np.ndarray | None, int]:
    """The state ``h`` after ``(t_a, y)`` with the memory ``u`` held (None if it fails within
    ``max_steps`` steps, or ``solver.max_steps`` if that is lower), and the steps it took."""
    key = dict(_key(settings))
    key["max_num_steps"] = min(key.get("max_num_steps", max_steps), max_steps)
    seg = Call(segment_integrator(loop, settings.method, _for_segment(tuple(sorted(key.items())), h), 1))
    out = np.full(loop.n, np.nan)
    try:
        seg({0: f64(y), 2: np.concatenate([p, [t_a, h]]), 3: f64(u)}, {0: out})
    except RuntimeError:
        return None, max_steps
    steps = int(seg.stats().get("nsteps", 0))
    return (out, steps) if np.all(np.isfinite(out)) else (None, steps)


def _advance(loop: ClosedLoop, settings: Settings, y: np.ndarray, p: np.ndarray, u: np.ndarray, t_a: float,
             h: float) -> np.ndarray | None:
    """The state ``h`` after ``(t_a, y)`` with the memory ``u`` held (None if it fails)."""
    return _trial(loop, settings, y, p, u, t_a, h, settings.max_steps)[0]


def _locate_exit(loop: ClosedLoop, settings: Settings, y: np.ndarray, p: np.ndarray, u: np.ndarray,
                 t_a: float, h: float) -> tuple[float, np.ndarray, int]:
    """The first time in ``(t_a, t_a + h]`` at which a margin is not positive, by the Illinois
    method on ``g(s) = min margin(x(t_a + s))`` (a failed integration counts as outside).
    Returns ``(t, state there, index of the margin)``; the state is at or just past the edge.
    If the integration fails before any margin is crossed, ``(where it fails, the last state
    reached before, -1)``. Trials get a step budget (:data:`REFINE_FIRST_STEPS`, then
    :data:`REFINE_STEP_FACTOR`, at most :data:`REFINE_MAX_STEPS`); if the search then ends on a
    failed trial, that trial is repeated with the full budget, ``solver.max_steps``, and if it
    succeeds inside the region the search is redone with the full budget throughout (the budget
    never changes where an exit is found)."""
    margins = Call(loop.functions.margins)
    m = np.empty(len(MARGINS))

    def search(budgeted: bool) -> tuple[float, float, np.ndarray | None, np.ndarray | None]:
        most = [0]  # steps of the longest successful trial

        def g(s: float, full: bool = False) -> tuple[float, np.ndarray | None]:
            cap = settings.max_steps
            if budgeted and not full:
                # a power of two: few distinct integrators (each budget is one in segment_integrator's cache)
                grown = 1 << math.ceil(math.log2(max(REFINE_MIN_STEPS, REFINE_STEP_FACTOR * most[0])))
                cap = min(cap, min(REFINE_MAX_STEPS, grown) if most[0] else REFINE_FIRST_STEPS)
            x, steps = _trial(loop, settings, y, p, u, t_a, s, cap)
            if x is None:
                return -math.inf, None
            most[0] = max(most[0], steps)
            margins({0: np.array([t_a + s]), 1: x, 2: f64(p), 3: f64(u)}, {0: m})
            v = float(np.min(m))
            return (-math.inf if math.isnan(v) else v), x

        a, b, xa = 0.0, h, f64(y)
        margins({0: np.array([t_a]), 1: xa, 2: f64(p), 3: f64(u)}, {0: m})
        ga = float(np.min(m))
        gb, xb = g(b)
        side = 0
        while b - a > EXIT_TIME_TOL:
            if math.isfinite(gb) and ga - gb != 0.0:
                s = b - gb * (b - a) / (gb - ga)  # regula falsi, kept off the bracket's ends
                s = min(max(s, a + 1e-3 * (b - a)), b - 1e-3 * (b - a))
            else:
                s = 0.5 * (a + b)
            gs, xs = g(s)
            if gs > 0.0:
                a, ga, xa = s, gs, xs
                if side == -1:
                    gb *= 0.5
                side = -1
            else:
                b, gb, xb = s, gs, xs
                if side == 1:
                    ga *= 0.5
                side = 1
        if budgeted and xb is None:  # did the budget end it? the last failure with the full budget
            gb, xb = g(b, full=True)
            if gb > 0.0:
                return search(False)
        return a, b, xa, xb

    a, b, xa, xb = search(True)
    if xb is None:  # the integration fails here before any margin is crossed
        return t_a + a, xa, -1
    margins({0: np.array([t_a + b]), 1: xb, 2: f64(p), 3: f64(u)}, {0: m})
    return t_a + b, xb, int(np.argmin(np.where(np.isnan(m), -np.inf, m)))


def _crossed(loop: ClosedLoop, o: np.ndarray) -> tuple[str, Outcome] | None:
    """The margin a row of outputs ``o`` is outside (the smallest; NaN counts as outside) and
    the outcome it ends a run with; None if every margin is positive."""
    m = o[loop.outputs["margins"].slice]
    low = np.where(np.isnan(m), -np.inf, m)
    if np.min(low) > 0.0:
        return None
    which = MARGINS[int(np.argmin(low))]
    return which, Outcome.LAW_MARGIN if which == "law" else Outcome.LEFT_REGION


def _outside_at_start(loop: ClosedLoop, t0: float, y0: np.ndarray, u0: np.ndarray, o0: np.ndarray,
                      stats: dict) -> Trajectory | None:
    """A run whose initial state (outputs ``o0``) is outside the region (or past a stop bound,
    or the law's margin) stops where it starts, naming the margin; None if it is inside."""
    crossed = _crossed(loop, o0)
    if crossed is None:
        return None
    which, outcome = crossed
    return Trajectory(outcome, np.array([t0]), y0[None, :].copy(), u0[None, :].copy(), o0[None, :].copy(),
                      float(t0), which, f"the initial state is outside the region (t = {t0:.4g} s)", stats)


# --- continuous runs -----------------------------------------------------------------------------


def _stop_between(loop, settings, grid, X, U, j, p, stats,
                  failure=None) -> tuple[float, np.ndarray, np.ndarray, np.ndarray, Trajectory]:
    """Points ``< j`` of ``grid`` good, point ``j`` outside (or not reached: ``failure``, the
    SUNDIALS error): locate the stop in between; returns ``(t, y, u, outputs)`` there and a
    template trajectory with the outcome (its arrays are filled in by the caller)."""
    t_stop, y_stop, which = _locate_exit(loop, settings, X[j - 1], p, U[j - 1], grid[j - 1],
                                         grid[j] - grid[j - 1])
    u_stop = U[j - 1]
    o_stop = _outputs(loop, np.array([t_stop]), y_stop[None, :], p, u_stop[None, :])[0]
    empty = np.empty(0)
    if which >= 0 and np.all(np.isfinite(y_stop)):
        outcome = Outcome.LAW_MARGIN if MARGINS[which] == "law" else Outcome.LEFT_REGION
        traj = Trajectory(outcome, empty, empty, empty, empty, t_stop, MARGINS[which],
                          f"at t = {t_stop:.4g} s", stats)
    elif failure is not None:
        outcome, flag = failure
        traj = Trajectory(outcome, empty, empty, empty, empty, t_stop, None,
                          f"at t = {t_stop:.6g} s (SUNDIALS: {flag})", stats)
    else:
        traj = Trajectory(Outcome.NONFINITE, empty, empty, empty, empty, t_stop, None,
                          f"at t = {t_stop:.6g} s", stats)
    return t_stop, y_stop, u_stop, o_stop, traj


def _exit_result(loop, settings, t_out, Y, U, O, j, p, stats, failure=None) -> Trajectory:
    """Rows ``< j`` good, row ``j`` outside or not reached: end the trajectory at the stop."""
    return _ended(t_out, Y, U, O, j, _stop_between(loop, settings, t_out, Y, U, j, p, stats, failure))


def _ended(t_out, Y, U, O, j, stop) -> Trajectory:
    """The trajectory of rows ``< j`` and the stop (what :func:`_stop_between` returns)."""
    t_stop, y_stop, u_stop, o_stop, traj = stop
    traj.t = np.append(t_out[:j], t_stop)
    traj.Y, traj.U, traj.O = (np.vstack([Y[:j], y_stop]), np.vstack([U[:j], u_stop]),
                              np.vstack([O[:j], o_stop]))
    return traj


def _add_stats(stats: dict, call: Call) -> None:
    s = call.stats()
    # per call (CasADi's n_call_* counters add up over the function's life); CVODES evaluates
    # the exact Jacobian at every linear-solver setup, so njev = nlinsetups
    for ours, theirs in (("nsteps", "nsteps"), ("nfev", "nfevals"), ("njev", "nlinsetups"),
                         ("nniters", "nniters"), ("netfails", "netfails"), ("nncfails", "nncfails")):
        if theirs in s:
            stats[ours] = stats.get(ours, 0) + int(s[theirs])


def _chunk(settings, grid: np.ndarray, default: int, done: int = 0) -> int:
    """Intervals of ``grid`` per integrator call: ``default``, or fewer with ``chunk_s``; with
    ``chunk_s`` the first calls (``done`` of them made) take 1, 2, 4, ... intervals up to that:
    a run that leaves its stop bounds at once is found out at once, instead of after a whole
    chunk of a diverging integration (which is slow: a delayed AVSC leaving at t = 0.013 s
    took 1.1-2 s to integrate to t = 0.1 s, 0.03 s with this ramp)."""
    chunk_s = getattr(settings, "chunk_s", None)
    if chunk_s is None or len(grid) < 2:
        return default
    full = max(1, min(default, int(chunk_s / ((grid[-1] - grid[0]) / (len(grid) - 1)))))
    return min(full, 1 << min(done, 30))


def _continuous(loop, settings, t_out, y0, p, u0, between_chunks) -> Trajectory:
    m, n = len(t_out), loop.n
    Y = np.full((m, n), np.nan)
    Y[0] = y0
    U = np.tile(u0, (m, 1))
    O = np.empty((m, loop.outputs.n))
    stats: dict[str, Any] = {"chunks": 0}
    O[0] = _outputs(loop, t_out[:1], Y[:1], p, U[:1])[0]
    outside = _outside_at_start(loop, float(t_out[0]), Y[0], U[0], O[0], stats)
    if outside is not None:
        return outside
    key = _key(settings)
    budgeted = _budgeted(key, MAIN_STEP_BUDGET)  # None: the budget would not lower the limit
    i0, full = 0, budgeted is None
    while i0 < m - 1:
        i1 = min(m - 1, i0 + _chunk(settings, t_out, CHUNK_INTERVALS, stats["chunks"]))
        k = i1 - i0
        h = t_out[i1] - t_out[i0]
        seg = segment_integrator(loop, settings.method, _for_segment(key if full else budgeted, h), k)
        p_seg = np.concatenate([p, [t_out[i0], h]])
        failure, call = None, cached_call(seg)
        try:
            call({0: f64(Y[i0]), 2: p_seg, 3: f64(U[i0])}, {0: Y[i0 + 1:i1 + 1]})
        except RuntimeError as exc:
            failure = _flag(exc)
            stats["failed_calls"] = stats.get("failed_calls", 0) + 1  # CasADi counts none of its work
        _add_stats(stats, call)
        stats["chunks"] += 1
        good = np.isfinite(Y[i0 + 1:i1 + 1]).all(axis=1)
        last = i0 + (int(np.argmin(good)) if not good.all() else k)  # last row reached
        first = i0 + 1
        O[first:last + 1] = _outputs(loop, t_out[first:last + 1], Y[first:last + 1], p, U[first:last + 1])
        bad = np.flatnonzero(_margin_rows(loop, O[first:last + 1]) <= 0.0)
        if bad.size:
            return _exit_result(loop, settings, t_out, Y, U, O, first + int(bad[0]), p, stats)
        if failure is not None and failure[0] is Outcome.MAX_STEPS and not full:
            # the budget ended the call: a margin crossed in the interval ends the run there, as
            # it would after the full budget's failure there (the same search from the same row)
            stats["budget_ended"] = stats.get("budget_ended", 0) + 1
            stop = _stop_between(loop, settings, t_out, Y, U, last + 1, p, stats, failure)
            if stop[4].exit is not None and _margin_rows(loop, stop[3][None, :])[0] <= 0.0:
                return _ended(t_out, Y, U, O, last + 1, stop)
            # none crossed: the chunk again, and the rest, with the full budget (intervals that
            # need more steps than the budget would have every chunk cut and searched again)
            stats["chunks"] -= 1
            full, budgeted = True, None
            continue
        if failure is not None or last < i1:  # the integrator stopped after row `last`: where, and why?
            return _exit_result(loop, settings, t_out, Y, U, O, last + 1, p, stats, failure)
        i0, full = i1, budgeted is None
        if between_chunks is not None and i0 < m - 1:
            between_chunks()
    return Trajectory(Outcome.SUCCESSFUL, t_out, Y, U, O, float(t_out[-1]), None,
                      f"ran to t = {t_out[-1]:.4g} s", stats)


# --- sampled-data runs -------------------------------------------------------------------------


def merged_grid(t_out: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The sample instants ``k dt`` and the output times merged: ``(grid, is_sample,
    output_index)``; times within ``1e-9 dt`` of each other count as one."""
    t0, t1 = float(t_out[0]), float(t_out[-1])
    n_samples = int(math.floor((t1 - t0) / dt * (1 + 1e-12))) + 1
    samples = t0 + dt * np.arange(n_samples)
    grid = np.union1d(samples, t_out)
    keep = np.concatenate([[True], np.diff(grid) > 1e-9 * dt])
    grid = grid[keep]
    is_sample = np.zeros(len(grid), dtype=bool)
    is_sample[np.clip(np.searchsorted(grid, samples - 1e-9 * dt), 0, len(grid) - 1)] = True
    out_index = np.clip(np.searchsorted(grid, t_out - 1e-9 * dt), 0, len(grid) - 1)
    return grid, is_sample, out_index


def _sampled(loop, settings, t_out, y0, p, u0, dt, noise_sigma, seed, between_chunks) -> Trajectory:
    grid, is_sample, out_index = merged_grid(t_out, dt)
    n_int = len(grid) - 1
    noise = np.zeros((len(grid), 7))
    if loop.structure.hardware.noisy:
        rng = np.random.default_rng(seed)
        noise[is_sample] = noise_sigma * rng.standard_normal((int(is_sample.sum()), 7))
    X = np.full((len(grid), loop.n), np.nan)
    Um = np.zeros((len(grid), loop.memory.n))
    X[0] = y0
    Call(loop.functions.sample)({0: grid[0:1], 1: f64(y0), 2: f64(p), 3: f64(u0), 4: f64(noise[0])},
                                 {0: Um[0]})
    stats: dict[str, Any] = {"chunks": 0, "sample_intervals": n_int}
    # one integrator serves intervals of every length: a step bound in seconds holds in the
    # longest (and is tighter in the shorter, e.g. where an output time splits a sample interval)
    key = _for_segment(_key(settings), float(np.max(np.diff(grid))) if n_int else 1.0)
    adams = None  # the Adams key while it serves
    if getattr(settings, "sampled", "adams") == "adams" and settings.method == "cvodes":
        opts = dict(key)
        adams = tuple(sorted({**opts, **ADAMS,
                              "max_num_steps": min(opts.get("max_num_steps", ADAMS_MAX_STEPS),
                                                   ADAMS_MAX_STEPS)}.items()))
        stats["bdf_chunks"] = 0
    outside = _outside_at_start(loop, float(grid[0]), X[0], Um[0],
                                _outputs(loop, grid[:1], X[:1], p, Um[:1])[0], stats)
    if outside is not None:
        return outside
    stop, failure, last = None, None, 0  # first grid point outside; SUNDIALS' error; last point reached
    j0, single = 0, False  # single: one interval per call from here (a call failed; see below)
    while stop is None and failure is None and j0 < n_int:
        j1 = min(n_int, j0 + (1 if single else _chunk(settings, grid, SAMPLED_CHUNK, stats["chunks"])))
        k = j1 - j0
        args = {0: f64(X[j0]), 1: f64(Um[j0]), 2: f64(p), 3: f64(grid[j0:j1]),
                4: f64(np.diff(grid[j0:j1 + 1])), 5: is_sample[j0 + 1:j1 + 1].astype(float),
                6: f64(noise[j0 + 1:j1 + 1])}
        res = {0: X[j0 + 1:j1 + 1], 1: Um[j0 + 1:j1 + 1]}
        if adams is not None:
            try:
                Call(sampled_loop(loop, settings.method, adams, k))(args, res)
                if not np.all(np.isfinite(X[j1])):
                    raise RuntimeError("non-finite")
            except RuntimeError:
                adams = None  # this chunk, and the rest of the run, by BDF
        if adams is None:
            try:
                Call(sampled_loop(loop, settings.method, key, k))(args, res)
            except RuntimeError as exc:
                if k > 1:
                    # a failed call of the map returns none of its intervals: without this, the
                    # failure was located in the chunk's first interval (AVSC sampled at 1 kHz
                    # "left the region" at t = 0.001 s on |det G1|; CVODES gives up at 0.025 s);
                    # the chunk is done again one interval per call, up to the one that fails
                    X[j0 + 1:j1 + 1], single = np.nan, True
                    continue
                failure = _flag(exc)
        stats["chunks"] += 1
        if adams is None and "bdf_chunks" in stats:
            stats["bdf_chunks"] += 1
        good = np.all(np.isfinite(X[j0 + 1:j1 + 1]), axis=1)
        last = j0 + (int(np.argmin(good)) if not good.all() else k)
        bad = np.flatnonzero(_margins(loop, grid[j0 + 1:last + 1], X[j0 + 1:last + 1], p, Um[j0 + 1:last + 1])
                             <= 0.0)
        if bad.size:
            stop = j0 + 1 + int(bad[0])
        elif last < j1 and failure is None:
            stop = last + 1  # a non-finite state without an error: located like an exit
        j0 = j1
        if between_chunks is not None and stop is None and failure is None and j0 < n_int:
            between_chunks()
    if stop is None and failure is not None:
        stop = last + 1  # not reached: locate where the integrator gives up
    limit = stop - 1 if stop is not None else n_int
    rows = out_index[out_index <= limit]
    t, Y, U = grid[rows], X[rows], Um[rows]
    O = _outputs(loop, t, Y, p, U)
    if stop is None:
        return Trajectory(Outcome.SUCCESSFUL, t, Y, U, O, float(t[-1]), None, f"ran to t = {t[-1]:.4g} s",
                          stats)
    if failure is None and is_sample[stop] and np.all(np.isfinite(X[stop])) and _margins(
            loop, grid[stop:stop + 1], X[stop:stop + 1], p, Um[stop - 1:stop])[0] > 0.0:
        # inside with the memory held up to the sample, outside with the one it set (a command
        # past a deflection bound under a plain hold): the sample instant is the stop, with the
        # new memory (the search below integrates with the old one and would name another margin)
        o_stop = _outputs(loop, grid[stop:stop + 1], X[stop:stop + 1], p, Um[stop:stop + 1])[0]
        which, outcome = _crossed(loop, o_stop)  # outside: the row was found outside with this memory
        t_stop = float(grid[stop])
        return Trajectory(outcome, np.append(t, t_stop), np.vstack([Y, X[stop]]), np.vstack([U, Um[stop]]),
                          np.vstack([O, o_stop]), t_stop, which, f"at t = {t_stop:.4g} s", stats)
    t_stop, y_stop, u_stop, o_stop, traj = _stop_between(loop, settings, grid, X, Um, stop, p, stats, failure)
    traj.t, traj.Y = np.append(t, t_stop), np.vstack([Y, y_stop])
    traj.U, traj.O = np.vstack([U, u_stop]), np.vstack([O, o_stop])
    return traj


# --- scipy's methods, as cross-checks -------------------------------------------------------------


def _scipy(loop, settings, t_out, y0, p, u0) -> Trajectory:
    from scipy.integrate import solve_ivp

    ode = Call(loop.functions.ode)
    jac = Call(loop.functions.ode.jacobian())
    p_seg = np.concatenate([p, [0.0, 1.0]])
    xdot, J = np.empty(loop.n), np.empty((loop.n, loop.n))
    counts = {"nfev": 0, "njev": 0}
    u0 = f64(u0)
    outside = _outside_at_start(loop, float(t_out[0]), f64(y0), u0,
                                _outputs(loop, t_out[:1], f64(y0)[None, :], p, u0[None, :])[0], counts)
    if outside is not None:
        return outside
    sp = loop.functions.ode.jacobian().sparsity_out(1)

    def fun(t, y):
        counts["nfev"] += 1
        ode({0: np.array([t]), 1: f64(y), 3: p_seg, 4: u0}, {0: xdot})
        return xdot.copy()

    def jacobian(t, y):
        counts["njev"] += 1
        nz = np.empty(sp.nnz())
        jac({0: np.array([t]), 1: f64(y), 3: p_seg, 4: u0, 5: np.empty(loop.n)}, {1: nz})
        rows, cols = sp.get_triplet()
        J[:] = 0.0
        J[rows, cols] = nz
        return J.copy()

    margins = Call(loop.functions.margins)
    m = np.empty(len(MARGINS))

    def region(t, y):
        margins({0: np.array([t]), 1: f64(y), 2: f64(p), 3: u0}, {0: m})
        v = float(np.min(m))
        return -1.0 if math.isnan(v) else min(v, 1e300)

    region.terminal = True
    with_jac = {"jac": jacobian} if METHODS[settings.method].jacobian else {}  # explicit ones warn of a jac
    sol = solve_ivp(fun, (t_out[0], t_out[-1]), y0, method=settings.method, t_eval=t_out, events=[region],
                    rtol=settings.rtol, atol=settings.atol, **with_jac,
                    max_step=settings.max_step_s if settings.max_step_s is not None else np.inf)
    Y, t = sol.y.T, sol.t
    stats = {**counts, "nlu": int(sol.nlu)}  # solve_ivp does not report its steps
    U = np.tile(u0, (len(t), 1))
    if sol.status == 1:
        t_exit, y_exit = float(sol.t_events[0][0]), sol.y_events[0][0]
        margins({0: np.array([t_exit]), 1: f64(y_exit), 2: f64(p), 3: u0}, {0: m})
        which = int(np.argmin(np.where(np.isnan(m), -np.inf, m)))
        t, Y, U = np.append(t, t_exit), np.vstack([Y, y_exit]), np.vstack([U, u0])
        outcome = Outcome.LAW_MARGIN if MARGINS[which] == "law" else Outcome.LEFT_REGION
        return Trajectory(outcome, t, Y, U, _outputs(loop, t, Y, p, U), t_exit, MARGINS[which],
                          f"at t = {t_exit:.4g} s", stats)
    if sol.status == 0 and np.all(np.isfinite(Y)):
        return Trajectory(Outcome.SUCCESSFUL, t, Y, U, _outputs(loop, t, Y, p, U), float(t[-1]), None,
                          f"ran to t = {t[-1]:.4g} s", stats)
    good = np.all(np.isfinite(Y), axis=1)
    k = int(np.argmin(good)) if not good.all() else len(t)
    t, Y, U = t[:k], Y[:k], U[:k]
    return Trajectory(Outcome.NONFINITE if not good.all() else Outcome.STEP_FAILURE, t, Y, U,
                      _outputs(loop, t, Y, p, U), float(t[-1]) if k else 0.0, None,
                      f"after t = {t[-1] if k else 0.0:.4g} s ({sol.message})", stats)


# --- the entry point ---------------------------------------------------------------------------


def integrate(loop: ClosedLoop, p: np.ndarray, y0: np.ndarray, t_out: np.ndarray, settings: Settings,
              sample_dt: float = 0.0, noise_sigma: np.ndarray | None = None, seed: int = 0,
              between_chunks: Callable[[], None] | None = None) -> Trajectory:
    """Integrate ``loop`` with parameters ``p`` from ``y0`` over the equally spaced output
    times ``t_out`` (module docstring). ``sample_dt > 0``: a sampled-data controller (zero-order
    hold) with sample interval ``sample_dt`` and, if the loop is noisy, measurement errors of
    standard deviation ``noise_sigma`` (7,) drawn from ``numpy.random.default_rng(seed)``.
    ``stats['integration_s']`` is the wall time of the integration (compilation excluded)."""
    if settings.method not in METHODS:
        raise ValueError(f"unknown solver.method {settings.method!r} (known: {', '.join(METHODS)})")
    t_out, y0, p = f64(t_out), f64(y0), f64(p)
    u0 = np.zeros(loop.memory.n)
    start = time.perf_counter()
    with signals_through_casadi():
        if METHODS[settings.method].plugin is None:
            if sample_dt > 0.0:
                raise ValueError("sampled-data control needs a CasADi method (solver.method: cvodes or idas)")
            traj = _scipy(loop, settings, t_out, y0, p, u0)
        elif sample_dt > 0.0:
            traj = _sampled(loop, settings, t_out, y0, p, u0, sample_dt,
                            np.zeros(7) if noise_sigma is None else f64(noise_sigma), seed, between_chunks)
        else:
            traj = _continuous(loop, settings, t_out, y0, p, u0, between_chunks)
    traj.stats["integration_s"] = time.perf_counter() - start
    traj.stats["method"] = settings.method
    return traj


__all__ = ["CHUNK_INTERVALS", "EXIT_TIME_TOL", "METHODS", "Method", "Outcome", "Settings", "Trajectory",
           "integrate", "merged_grid", "segment_integrator"]
