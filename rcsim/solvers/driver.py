"""The Python side of the compiled solvers: choose a method, run its kernel in chunks, count.

``solve(binding, p, t_out, y0, d0, settings)`` integrates a vector field whose kernels are
bound in a :class:`Binding` (:mod:`rcsim.sim.closedloop` binds the closed loop; the solver tests
bind the stiff test problems the same way). It returns a :class:`Solution`.

``method: auto`` estimates the stiffness at the start, the largest ``|lambda|`` of the
Jacobian (:func:`rcsim.solvers.common.spectral_radius`): dopri5's stability region reaches
``h |lambda| ~ 3.3`` on the negative real axis, so an explicit run needs at least
``|lambda| T / 3.3`` steps whatever the tolerance. If that exceeds :data:`AUTO_RATIO` times
the steps the run takes anyway (:data:`AUTO_MIN_STEPS`, or one per sample interval of a
sampled-data controller), radau5 runs; otherwise dopri5 runs with Hairer's stiffness test on
and hands over to radau5 if the run turns stiff. The choice and its reason are recorded.

The kernels run in chunks of :data:`CHUNK_STEPS` steps, so Python regains control (signals,
progress) every few tens of milliseconds.
"""

from __future__ import annotations

import math
import signal
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numba
import numpy as np

from .common import Options, start_state
from .results import BUDGET, STIFF

METHODS = ("auto", "dopri5", "radau5")
"""The compiled methods (``solver.method``)."""
DOPRI5_STABILITY = 3.3
"""Where dopri5's stability region crosses the negative real axis, ``h lambda ~ -3.3``."""
AUTO_RATIO = 2.0
AUTO_MIN_STEPS = 150
"""``auto`` runs radau5 when dopri5's stability bound ``|lambda| T / 3.3`` exceeds
``AUTO_RATIO * max(AUTO_MIN_STEPS, T / sample_dt)`` steps (calibrated in docs/solvers.md)."""
STIFFNESS_ITERATIONS = 30
CHUNK_STEPS = {"dopri5": 50_000, "radau5": 5_000}
"""Steps per kernel call (each chunk is ~10-100 ms of compiled work)."""
COMPILE_NOTICE_AFTER_S = 1.0


class Binding(NamedTuple):
    """The compiled kernels bound to one vector field, each taking the parameter record first:
    ``dopri5(p, t_out, Y, D, y, d, state, options)``, ``radau5(...)`` (same) and
    ``stiffness(t, y, d, p, iterations) -> (rho, evaluations)``."""

    dopri5: Callable
    radau5: Callable
    stiffness: Callable


@dataclass(frozen=True)
class Settings:
    """What :func:`solve` needs besides the problem: the method and the options of
    :class:`rcsim.solvers.common.Options` that the user sets."""

    method: str = "auto"
    rtol: float = 1e-9
    atol: float = 1e-11
    max_step: float = math.inf
    max_steps: int = 5_000_000
    sample_dt: float = 0.0
    n_coupled: int = 0
    jac_theta: float = 0.03


@dataclass(frozen=True)
class Solution:
    """The outcome of :func:`solve`.

    ``code``: a code of :mod:`rcsim.solvers.results`; ``t`` (k,), ``Y`` (k, n), ``D`` (k, nd):
    the output rows reached; ``t_stop``, ``y_stop``, ``d_stop``: where the run stopped;
    ``method``: what ran (``dopri5``, ``radau5`` or ``dopri5 -> radau5``); ``reason``: why;
    ``stats``: counts (``nfev``, ``njev``, ``nlu``, ``naccept``, ``nreject``, ``chunks``),
    the stiffness estimate ``stiffness_per_s`` (``auto`` only) and ``switch_t`` (a hand-over).
    """

    code: int
    t: np.ndarray
    Y: np.ndarray
    D: np.ndarray
    t_stop: float
    y_stop: np.ndarray
    d_stop: np.ndarray
    method: str
    reason: str
    stats: dict[str, Any] = field(default_factory=dict)


def choose_method(rho: float, span: float, sample_dt: float) -> tuple[str, str]:
    """``auto``'s rule (module docstring): ``(method, reason)``."""
    n_stab = rho * span / DOPRI5_STABILITY
    floor = max(AUTO_MIN_STEPS, span / sample_dt if sample_dt > 0.0 else 0.0)
    what = (f"stiffness estimate |lambda|max = {rho:.3g} 1/s: dopri5 would need >= {n_stab:,.0f} steps "
            f"by stability alone")
    if n_stab > AUTO_RATIO * floor:
        return "radau5", what
    return "dopri5", what + f" (not more than {AUTO_RATIO:g} x {floor:,.0f})"


_COMPILED: set[tuple] = set()


def compile_once(dispatcher: Any, args: tuple, notice: Callable[[str], None] | None = None) -> float:
    """Compile (or load from numba's cache) ``dispatcher`` for ``args``'s types if this
    process has not yet; print ``notice`` if that takes more than a second. Returns the
    seconds it took.

    Remembered by the arguments' Python types: rcsim's records are named tuples whose fields
    have fixed types and its arrays are C-contiguous float64, and ``numba.typeof`` of a whole
    record costs ~1 ms, too much to pay on every run of a sweep.
    """
    key = (id(dispatcher), tuple(map(type, args)))
    if key in _COMPILED:
        return 0.0
    sig = tuple(numba.typeof(a) for a in args)
    if any(tuple(s) == sig for s in dispatcher.signatures):
        _COMPILED.add(key)
        return 0.0
    timer = None
    if notice is not None:
        timer = threading.Timer(COMPILE_NOTICE_AFTER_S, notice,
                                ("compiling rcsim's closed loop with numba: once per installation or edit "
                                 "of rcsim, cached afterwards (20-90 s) ...",))
        timer.daemon = True
        timer.start()
    start = time.perf_counter()
    try:
        dispatcher.compile(sig)
    finally:
        if timer is not None:
            timer.cancel()
    _COMPILED.add(key)
    return time.perf_counter() - start


_DEFERRED = (signal.SIGINT, signal.SIGTERM)


@contextmanager
def signals_deferred() -> Iterator[None]:
    """Hold back Python's handlers of SIGINT and SIGTERM while a chunk of compiled code is
    called: a signal is recorded and its handler runs (Ctrl-C raising KeyboardInterrupt) as
    soon as the call returns. Calling a numba function runs Python code to type its record
    arguments, and a KeyboardInterrupt raised in there leaves numba's dispatcher with an
    exception set behind a returned result: a SystemError, or a segfault."""
    if threading.current_thread() is not threading.main_thread():
        yield  # signal handlers belong to the main thread
        return
    caught: list[int] = []
    previous = {s: signal.signal(s, lambda signum, frame: caught.append(signum)) for s in _DEFERRED}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
    if caught:
        handler = previous[caught[0]]
        if callable(handler):
            handler(caught[0], None)
        elif handler == signal.SIG_DFL:
            signal.raise_signal(caught[0])


def solve(binding: Binding, p: Any, t_out: np.ndarray, y0: np.ndarray, d0: np.ndarray, settings: Settings,
          between_chunks: Callable[[], None] | None = None,
          notice: Callable[[str], None] | None = None) -> Solution:
    """Integrate from ``t_out[0]`` to ``t_out[-1]`` (see the module docstring).

    ``between_chunks`` runs after every chunk (e.g. to report progress; an exception it raises
    ends the run). Compilation (:func:`compile_once`) is timed as ``stats['compile_s']``, not
    as part of the run.
    """
    if settings.method not in METHODS:
        raise ValueError(f"unknown compiled method {settings.method!r} (known: {', '.join(METHODS)})")
    t_out = np.ascontiguousarray(t_out, dtype=float)
    y = np.array(y0, dtype=float)
    d = np.array(d0, dtype=float)
    m, n = t_out.size, y.size
    Y = np.full((m, n), np.nan)
    D = np.zeros((m, d.size))
    span = float(t_out[-1] - t_out[0])
    stats: dict[str, Any] = {"compile_s": 0.0}
    method, reason = settings.method, "requested"
    if method == "auto":
        probe = (t_out[0], y, d, p, STIFFNESS_ITERATIONS)
        stats["compile_s"] += compile_once(binding.stiffness, probe, notice)
        rho, used = binding.stiffness(*probe)
        stats["stiffness_per_s"] = float(rho)
        stats["nfev_stiffness"] = int(used) + 1
        method, reason = choose_method(float(rho), span, settings.sample_dt)
    opts = Options(rtol=settings.rtol, atol=settings.atol, max_step=settings.max_step,
                   max_steps=settings.max_steps, t_end=float(t_out[-1]), sample_dt=settings.sample_dt,
                   t_sample0=float(t_out[0]), budget=CHUNK_STEPS[method],
                   stiff_switch=settings.method == "auto" and method == "dopri5",
                   n_coupled=settings.n_coupled, jac_theta=settings.jac_theta)
    st = start_state(float(t_out[0]))
    ran = method
    start = time.perf_counter()
    chunks = 0
    while True:
        kernel = binding.radau5 if method == "radau5" else binding.dopri5
        args = (p, t_out, Y, D, y, d, st, opts)
        compiling = compile_once(kernel, args, notice)
        stats["compile_s"] += compiling
        start += compiling
        with signals_deferred():
            code, st = kernel(*args)
        chunks += 1
        if code == BUDGET:
            if between_chunks is not None:
                between_chunks()
            continue
        if code == STIFF:
            stats["switch_t"] = float(st.t)
            method, ran = "radau5", "dopri5 -> radau5"
            reason += f"; stiffness detected at t = {st.t:.4g} s, continued with radau5"
            opts = opts._replace(stiff_switch=False, budget=CHUNK_STEPS["radau5"])
            continue
        break
    stats.update(wall_s=time.perf_counter() - start, chunks=chunks,
                 nfev=st.nfev + stats.pop("nfev_stiffness", 0), njev=st.njev, nlu=st.nlu, naccept=st.naccept,
                 nreject=st.nreject)
    k = st.n_out
    return Solution(code=int(code), t=t_out[:k].copy(), Y=Y[:k], D=D[:k], t_stop=float(st.t), y_stop=y,
                    d_stop=d, method=ran, reason=reason, stats=stats)


__all__ = ["AUTO_MIN_STEPS", "AUTO_RATIO", "Binding", "METHODS", "Settings", "Solution", "choose_method",
           "compile_once", "solve"]
