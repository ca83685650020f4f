"""The benchmark behind ``rcsim bench``: compiled runs and sweeps against a plain scipy loop.

For the FC1 AVSC and FC1 adaptive 10 s cases (``configs/fc1_avsc.yaml``,
``configs/fc1_adaptive.yaml``) it times

- a single run after warm-up: the median over ``repeats`` calls of :func:`rcsim.simulate`;
- gamma sweeps of each size in ``sizes`` through :func:`rcsim.sweep.run_sweep` on the local
  executor, end to end (planning, warm-up, pool start, journal, HDF5 file), over all three
  gamma_i on the most even grid of that size (:func:`sweep_shape`), each over
  :data:`GAMMA_RANGE`;
- the same runs through a plain loop of ``scipy.integrate.solve_ivp(method="RK45")`` over
  the project's own vector field ``rcsim.closedloop.rhs(t, y, case.args)`` with the config's
  rtol and atol. The plain loop takes seconds per stiff run, so only ``plain_runs`` runs are
  timed: for a single run, the base case; for a sweep, the runs at evenly spaced quantiles of
  the sweep's right-hand-side evaluation counts (``nfev`` of rcsim's integrator). The sweep's
  plain-loop time is then estimated as ``sum(nfev, all runs) * sum(plain seconds, sampled) /
  sum(nfev, sampled)``: the plain loop's cost per evaluation times the sweep's evaluations
  (both integrators are Dormand-Prince 5(4) with the same tolerances, so they take about as
  many steps on a given run).

Nothing here prints: :func:`run_benchmark` returns a :class:`BenchReport` and reports progress
through ``log``; the CLI draws the table.
"""

from __future__ import annotations

import math
import os
import statistics
import tempfile
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

from .case import Case, build_case
from .closedloop import rhs
from .config import load_config, packaged_configs_dir
from .errors import RcsimError
from .executors import LocalExecutor, available_cores
from .simulate import simulate
from .sweep import gamma_plan, run_sweep

CASES: dict[str, str] = {"FC1 AVSC": "fc1_avsc.yaml", "FC1 adaptive": "fc1_adaptive.yaml"}
"""Benchmark case label -> config file name."""
GAMMA_RANGE = "0.1:100:log:{n}"
"""Values of each swept gamma_i: n log-spaced points from 0.1 to 100 (the paper's range)."""

TARGETS = {
    "single FC1 adaptive run": 0.050,  # s, after warm-up
    "1,000-run FC1 AVSC gamma sweep": 60.0,  # s, end to end
    "sweep throughput vs the plain loop": 20.0,  # times
}
"""Issue 5's targets on the 2-core machine."""


@dataclass(frozen=True)
class BenchSettings:
    """What to run: config directory, sweep sizes, repetitions, plain-loop sample, workers."""

    configs: Path = field(default_factory=packaged_configs_dir)
    sizes: tuple[int, ...] = (100, 1000)
    repeats: int = 7
    plain_runs: int = 3
    workers: int | None = None
    overrides: Mapping[str, Any] = field(default_factory=dict)
    """Dotted config keys set in both cases (``--set``), e.g. tighter solver tolerances."""


@dataclass(frozen=True)
class BenchRow:
    """One line of the table: wall times in seconds (NaN where not applicable)."""

    case: str
    mode: str
    runs: int
    wall_s: float
    per_run_s: float
    median_run_s: float
    plain_per_run_s: float
    plain_total_s: float
    plain_measured: int

    @property
    def speedup(self) -> float:
        own = self.wall_s if self.runs > 1 else self.per_run_s
        return self.plain_total_s / own


@dataclass(frozen=True)
class BenchReport:
    """Rows plus formatted columns and notes for printing."""

    rows_data: tuple[BenchRow, ...]
    workers: int
    notes: tuple[str, ...]

    title = "rcsim benchmark (wall time; plain = scipy solve_ivp RK45 loop over rcsim.closedloop.rhs)"
    columns = ("case", "mode", "runs", "end to end", "per run", "median in-worker run",
               "plain per run", "plain total", "speed-up")

    @property
    def rows(self) -> list[tuple[str, ...]]:
        out = []
        for r in self.rows_data:
            single = r.runs == 1
            out.append((
                r.case, r.mode, f"{r.runs:,}",
                "" if single else _fmt_s(r.wall_s), _fmt_s(r.per_run_s),
                "" if single else _fmt_s(r.median_run_s),
                f"{_fmt_s(r.plain_per_run_s)} ({r.plain_measured} timed)",
                _fmt_s(r.plain_total_s) + ("" if single else " (est.)"),
                f"{r.speedup:.1f}x",
            ))
        return out


def _fmt_s(s: float) -> str:
    if not math.isfinite(s):
        return "-"
    return f"{s * 1e3:.1f} ms" if s < 1.0 else f"{s:.2f} s"


def plain_solve_ivp(case: Case) -> tuple[float, int]:
    """Wall time and evaluation count of one plain ``solve_ivp`` (RK45) run of ``case`` over
    ``closedloop.rhs``."""
    loop, d = case.loop, case.d0()

    def fun(t, y):
        return rhs(t, y, d, loop)

    start = time.perf_counter()
    sol = solve_ivp(fun, (case.t_out[0], case.t_out[-1]), case.y0, method="RK45", t_eval=case.t_out,
                    rtol=case.solver.rtol, atol=case.solver.atol)
    return time.perf_counter() - start, int(sol.nfev)


def time_single(case: Case, repeats: int) -> float:
    """Median wall time of ``simulate(case)`` after one warm-up call."""
    simulate(case)
    walls = []
    for _ in range(repeats):
        start = time.perf_counter()
        simulate(case)
        walls.append(time.perf_counter() - start)
    return statistics.median(walls)


def sweep_shape(size: int) -> tuple[int, int, int]:
    """The most even grid ``(n1, n2, n3)`` with ``n1 * n2 * n3 == size``, n1 >= n2 >= n3."""
    best = (size, 1, 1)
    for n3 in range(1, round(size ** (1 / 3)) + 2):
        if size % n3:
            continue
        rest = size // n3
        for n2 in range(n3, math.isqrt(rest) + 1):
            if rest % n2 == 0 and max(rest // n2, n2, n3) - n3 < max(best) - min(best):
                best = (rest // n2, n2, n3)
    return best


def sweep_gammas(size: int) -> dict[int, str]:
    """The gamma options of a benchmark sweep of ``size`` runs: all three gamma_i over
    :data:`GAMMA_RANGE` on the :func:`sweep_shape` grid (100 -> 5 x 5 x 4, 1000 -> 10 x 10 x 10)."""
    return {i: GAMMA_RANGE.format(n=n) for i, n in enumerate(sweep_shape(size), start=1)}


def _quantile_sample(costs: np.ndarray, k: int) -> list[int]:
    order = np.argsort(costs, kind="stable")
    picks = [order[min(len(order) - 1, int((j + 0.5) / k * len(order)))] for j in range(k)]
    return sorted({int(i) for i in picks})


def run_benchmark(settings: BenchSettings, log: Callable[[str], None] = lambda msg: None) -> BenchReport:
    """Time every case and size (see the module docstring)."""
    if settings.repeats < 1 or settings.plain_runs < 1 or any(n < 1 for n in settings.sizes):
        raise RcsimError("bench: --repeats, --plain-runs and --sizes must be at least 1")
    rows: list[BenchRow] = []
    workers = settings.workers or available_cores()
    load_before = _load_average()
    for label, fname in CASES.items():
        path = settings.configs / fname
        cfg = load_config(path)
        if settings.overrides:
            cfg = cfg.with_updates(dict(settings.overrides), "--set")
        case = build_case(cfg, str(path))
        log(f"{label}: single runs")
        single = time_single(case, settings.repeats)
        plain = [plain_solve_ivp(case)[0] for _ in range(settings.plain_runs)]
        plain_med = statistics.median(plain)
        rows.append(BenchRow(label, "single run", 1, math.nan, single, single, plain_med, plain_med,
                             len(plain)))
        for size in settings.sizes:
            log(f"{label}: {size:,}-run gamma sweep ({workers} workers)")
            with tempfile.TemporaryDirectory() as tmp:
                start = time.perf_counter()
                plan = gamma_plan(path, sweep_gammas(size), name=f"bench_{size}",
                                  overrides=settings.overrides)
                outcome = run_sweep(plan, Path(tmp) / "bench.h5", executor=LocalExecutor(workers))
                wall = time.perf_counter() - start
            nfev = np.array([r.nfev for r in outcome.records], dtype=float)
            sample = _quantile_sample(nfev, settings.plain_runs)
            log(f"{label}: {len(sample)} plain solve_ivp runs of the {size:,}-run sweep")
            plain_s = [plain_solve_ivp(build_case(plan.configs[i]))[0] for i in sample]
            # Plain-loop seconds per evaluation of rcsim's integrator on the sampled runs, times
            # all the evaluations of the sweep (both take about as many steps on a given run).
            plain_total = float(nfev.sum() * sum(plain_s) / nfev[sample].sum())
            rows.append(BenchRow(label, f"gamma sweep {sweep_label(size)}", size, wall, wall / size,
                                 float(np.median([r.wall_s for r in outcome.records])), plain_total / size,
                                 plain_total, len(sample)))
    notes = _notes(rows, workers, settings.overrides)
    notes.append(f"1-minute load average before / after: {load_before} / {_load_average()} "
                 f"({available_cores()} cores; a high 'before' means other jobs shared the machine)")
    return BenchReport(tuple(rows), workers, tuple(notes))


def _load_average() -> str:
    try:
        return f"{os.getloadavg()[0]:.2f}"
    except OSError:  # pragma: no cover - not on every platform
        return "?"


def sweep_label(size: int) -> str:
    """``10x10x10`` for a benchmark sweep of ``size`` runs."""
    return "x".join(str(n) for n in sweep_shape(size))


def _notes(rows: list[BenchRow], workers: int, overrides: Mapping[str, Any]) -> list[str]:
    tol = ", ".join(f"{k}={v}" for k, v in overrides.items()) or "as shipped"
    notes = [
        f"configs {tol}; {workers} worker processes; gamma_i swept over {GAMMA_RANGE.format(n='n')} "
        "(log-spaced); 'per run' = end to end / runs; "
        "'median in-worker run' = build + simulate + metrics of one run.",
        "plain loop: single rows time the base case; sweep rows time runs at quantiles of the sweep's "
        "evaluation counts and extrapolate (est.): plain seconds per evaluation x the sweep's evaluations.",
        "speed-up = plain total / rcsim (end to end for sweeps, per run for single runs).",
    ]
    by = {(r.case, r.mode.split(" ")[0], r.runs): r for r in rows}
    checks = []
    single_ad = by.get(("FC1 adaptive", "single", 1))
    if single_ad is not None:
        checks.append(("single FC1 adaptive run", single_ad.per_run_s, "s"))
    sweep_1000 = by.get(("FC1 AVSC", "gamma", 1000))
    if sweep_1000 is not None:
        checks.append(("1,000-run FC1 AVSC gamma sweep", sweep_1000.wall_s, "s"))
    sweeps = [r for r in rows if r.runs > 1]
    if sweeps:
        checks.append(("sweep throughput vs the plain loop", min(r.speedup for r in sweeps), "x"))
    for name, value, unit in checks:
        target = TARGETS[name]
        ok = value >= target if unit == "x" else value <= target
        shown = f"{value:.1f}x (the lowest of any sweep)" if unit == "x" else _fmt_s(value)
        limit = f">= {target:.0f}x" if unit == "x" else f"< {_fmt_s(target)}"
        notes.append(f"target {name}: {shown}, target {limit}: {'met' if ok else 'MISSED'}")
    return notes


__all__ = ["BenchReport", "BenchRow", "BenchSettings", "CASES", "plain_solve_ivp", "run_benchmark",
           "sweep_gammas", "time_single"]
