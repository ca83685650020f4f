"""The benchmark behind ``rcsim bench``: rcsim against the best plain loop a user would write.

**Single runs** (every paper case with a figure). rcsim runs each case as shipped
(``solver.method: auto``, rtol 1e-9). The alternatives are plain loops over rcsim's own
compiled vector field ``rcsim.sim.closedloop.rhs``: ``scipy.integrate.solve_ivp`` with ``LSODA``,
``Radau`` and ``BDF``, ``scipy.integrate.odeint`` (ODEPACK's LSODA), and SUNDIALS CVODE (BDF)
through scikit-sundae when it is installed. Each is run over a ladder of tolerances
(:data:`LADDER`, ``atol = rtol / 100``) and its error measured against a tight reference,
scipy's ``DOP853`` at rtol 1e-12, atol 1e-14: the largest deviation over the output samples of
phi, alpha, beta and the three deflections (rad; the deflections by re-evaluating the law along
the trajectory). Each alternative is timed at the fastest rung whose error is no worse than
rcsim's; the speed-up (issue 9's target) is against the fastest scipy loop, and the
one against CVODE (a C integrator that calls the Python vector field) is shown beside it. Times are
medians over ``repeats`` calls after a warm-up, integration only (rcsim: the compiled solver,
the same work a plain loop does); the full ``rcsim.simulate`` (integration, output
re-evaluation, packaging) is shown beside it.

**Work-precision** (``--work-precision FILE.png``): error against time over the whole ladder,
one line per method, for FC1 AVSC and FC1 adaptive, in the manner of the SciML benchmarks.

**Sweeps, campaigns, reproduce**: a gamma sweep of each size in ``sizes`` through
:func:`rcsim.experiments.sweeps.engine.run_sweep` on the local executor, end to end (planning, pool start,
journal, HDF5 file), over all three gamma_i on the most even grid of that size; the
robustness campaign; ``rcsim reproduce``. The per-run overhead is what a run costs in Python
beyond its compiled work (integration and output re-evaluation), measured serially in this
process over the runs of a 100-run sweep.

**Cold start**: the first run in a fresh process with an empty numba cache (compile time), and
in a second one that loads the cache.

Nothing here prints: :func:`run_benchmark` returns a :class:`BenchReport` and reports progress
through ``log``; the CLI draws the tables.
"""

from __future__ import annotations

import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy.integrate import odeint, solve_ivp

from ..base.errors import RcsimError
from ..io.config import Config, load_config, packaged_configs_dir
from ..sim.case import Case, build_case
from ..sim.metrics import metrics
from ..sim.simulate import integrate, simulate
from .executors import LocalExecutor, available_cores
from .sweeps.engine import run_sweep
from .sweeps.plan import gamma_plan

CASES: dict[str, str] = {
    "FC1 open loop (Fig. 1)": "fc1_open_loop.yaml",
    "FC1 AVSC (Fig. 2)": "fc1_avsc.yaml",
    "FC2 AVSC (Fig. 3)": "fc2_avsc.yaml",
    "FC1 adaptive (Figs. 4-5)": "fc1_adaptive.yaml",
    "FC1 adaptive, gamma2 = 1": "fc1_adaptive_gamma2_1.yaml",
    "FC2 adaptive (Figs. 6-7)": "fc2_adaptive.yaml",
    "FC2 adaptive, gamma2 = 1": "fc2_adaptive_gamma2_1.yaml",
}
"""Benchmark case label -> shipped config."""
WORK_PRECISION_CASES = ("FC1 AVSC (Fig. 2)", "FC1 adaptive (Figs. 4-5)")
LADDER = (1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10)
"""rtol values every method is run at (atol = rtol / 100)."""
RCSIM_LADDER = ("auto", "radau5", "dopri5")
SCIPY_LOOPS = ("LSODA", "Radau", "BDF", "odeint")
"""The plain scipy loops the target compares with (CVODE is shown beside them)."""
ACCURACY = 1e-6
"""rad: the accuracy every compared run must reach (issue 9)."""
REFERENCE = {"method": "DOP853", "rtol": 1e-12, "atol": 1e-14}
GAMMA_RANGE = "0.1:100:log:{n}"
CAMPAIGN = "fc1_robustness.yaml"
TARGETS = {
    "single run FC1 AVSC": ("<=", 0.005, "s"),
    "single run FC2 AVSC": ("<=", 0.005, "s"),
    "single run FC1 adaptive": ("<=", 0.010, "s"),
    "speed-up over the fastest plain scipy loop (every case)": (">=", 10.0, "x"),
    "1,000-run FC1 AVSC gamma sweep": ("<=", 5.0, "s"),
    "robustness campaign (400 runs)": ("<=", 2.0, "s"),
    "rcsim reproduce (warm)": ("<=", 2.0, "s"),
    "per-run overhead": ("<=", 0.0005, "s"),
}
"""Issue 9's targets on the 2-core machine."""


@dataclass(frozen=True)
class BenchSettings:
    """What to run."""

    configs: Path = field(default_factory=packaged_configs_dir)
    sizes: tuple[int, ...] = (100, 1000)
    repeats: int = 5
    workers: int | None = None
    cases: tuple[str, ...] = tuple(CASES)
    ladder: tuple[float, ...] = LADDER
    sweeps: bool = True
    cold_start: bool = True
    work_precision: bool = False
    overrides: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Point:
    """One method at one tolerance: wall seconds (median), error (rad), evaluations."""

    method: str
    rtol: float
    wall_s: float
    error: float
    nfev: int


@dataclass(frozen=True)
class SingleRow:
    """rcsim and the best alternative on one case."""

    case: str
    rcsim: Point
    rcsim_simulate_s: float
    rcsim_method: str
    alternatives: dict[str, Point | None]
    """Fastest rung of each alternative at no worse accuracy (None: no rung reached it)."""

    @property
    def best(self) -> Point | None:
        """The fastest plain scipy loop (the target's comparison)."""
        ok = [p for m, p in self.alternatives.items() if p is not None and m in SCIPY_LOOPS]
        return min(ok, key=lambda p: p.wall_s) if ok else None

    @property
    def speedup(self) -> float:
        best = self.best
        return best.wall_s / self.rcsim.wall_s if best is not None else math.inf

    @property
    def cvode(self) -> Point | None:
        """SUNDIALS CVODE through scikit-sundae, when installed (Python callbacks, C integrator)."""
        return self.alternatives.get("CVODE")


@dataclass(frozen=True)
class BenchReport:
    """Everything measured, with the rows the CLI prints."""

    singles: tuple[SingleRow, ...]
    curves: dict[str, list[Point]]
    """``"<case>|<method>"`` -> the ladder's points (work-precision data)."""
    timings: dict[str, float]
    """Named end-to-end timings (s) and per-run overhead."""
    workers: int
    notes: tuple[str, ...]

    single_columns = ("case", "rcsim", "error", "simulate()", "fastest scipy loop", "its error", "speed-up",
                      "CVODE", "vs CVODE")

    @property
    def single_rows(self) -> list[tuple[str, ...]]:
        out = []
        for r in self.singles:
            best = r.best
            out.append(
                (
                    r.case,
                    f"{_fmt_s(r.rcsim.wall_s)} ({r.rcsim_method}, {r.rcsim.nfev:,} ev.)",
                    f"{r.rcsim.error:.1e}",
                    _fmt_s(r.rcsim_simulate_s),
                    f"{best.method} rtol {best.rtol:g}: {_fmt_s(best.wall_s)}" if best else "none reached it",
                    f"{best.error:.1e}" if best else "-",
                    f"{r.speedup:.0f}x" if best else "-",
                    f"rtol {r.cvode.rtol:g}: {_fmt_s(r.cvode.wall_s)}" if r.cvode else "-",
                    f"{r.cvode.wall_s / r.rcsim.wall_s:.1f}x" if r.cvode else "-",
                )
            )
        return out


def _fmt_s(s: float) -> str:
    if not math.isfinite(s):
        return "-"
    if s < 1e-3:
        return f"{s * 1e6:.0f} us"
    return f"{s * 1e3:.1f} ms" if s < 1.0 else f"{s:.2f} s"


def _median_time(fn: Callable[[], Any], repeats: int) -> tuple[float, Any]:
    out = fn()  # warm-up (and the value returned)
    walls = []
    for _ in range(repeats):
        start = time.perf_counter()
        out = fn()
        walls.append(time.perf_counter() - start)
    return statistics.median(walls), out


def _error(case: Case, t: np.ndarray, Y: np.ndarray, ref: np.ndarray) -> float:
    """Largest deviation (rad) of phi, alpha, beta and the deflections from the reference."""
    n = min(len(t), len(ref))
    if n < len(ref):
        return math.inf  # stopped early
    with np.errstate(over="ignore", invalid="ignore"):  # a loop that diverged: inf, not a warning
        dev = np.abs(_observed(case, t[:n], Y[:n]) - ref[:n])
    return float(np.max(dev)) if np.all(np.isfinite(dev)) else math.inf


def _observed(case: Case, t: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """(m, 6): phi, alpha, beta, delta_a, delta_r, delta_e along a trajectory ``Y``."""
    Y = np.ascontiguousarray(Y)
    D = case.functions.outputs(t, Y, np.zeros((len(t), case.d0().size)), case.loop)[0]
    return np.column_stack([Y[:, :3], D])


def _plain(method: str, case: Case, rtol: float, atol: float) -> tuple[np.ndarray, np.ndarray, int]:
    """One plain loop over the compiled ``closedloop.rhs``: ``(t, Y, evaluations)``. A loop
    that struggles at a loose tolerance is a point of the benchmark (its error says how it did),
    so the solvers' numerical warnings are silenced here."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        with np.errstate(all="ignore"):
            return _plain_loop(method, case, rtol, atol)


def _plain_loop(method: str, case: Case, rtol: float, atol: float) -> tuple[np.ndarray, np.ndarray, int]:
    loop, d, rhs = case.loop, case.d0(), case.functions.rhs
    span = (case.t_out[0], case.t_out[-1])
    count = [0]

    def fun(t, y):
        count[0] += 1
        return rhs(t, y, d, loop)

    if method == "odeint":
        Y = odeint(fun, case.y0, case.t_out, rtol=rtol, atol=atol, tfirst=True, mxstep=10**7)
        return case.t_out, Y, count[0]
    if method == "CVODE":
        from sksundae.cvode import CVODE

        def rhsfn(t, y, yp):
            yp[:] = rhs(t, y, d, loop)

        sol = CVODE(rhsfn, rtol=rtol, atol=atol, method="BDF", max_num_steps=10**7).solve(case.t_out, case.y0)
        return np.asarray(sol.t), np.asarray(sol.y), int(getattr(sol, "nfev", 0) or 0)
    sol = solve_ivp(fun, span, case.y0, method=method, t_eval=case.t_out, rtol=rtol, atol=atol)
    return sol.t, sol.y.T, int(sol.nfev)


def plain_methods() -> tuple[str, ...]:
    """The plain loops available here (CVODE only with scikit-sundae installed)."""
    try:
        import sksundae  # noqa: F401
    except ImportError:
        return ("LSODA", "Radau", "BDF", "odeint")
    return ("LSODA", "Radau", "BDF", "odeint", "CVODE")


def reference(case: Case) -> np.ndarray:
    """The tight reference trajectory's observed signals (:data:`REFERENCE`)."""
    t, Y, _ = _plain(REFERENCE["method"], case, REFERENCE["rtol"], REFERENCE["atol"])
    return _observed(case, t, Y)


def _with_solver(cfg: Config, method: str, rtol: float) -> Config:
    return cfg.with_updates({"solver.method": method, "solver.rtol": rtol, "solver.atol": rtol / 100})


def bench_case(
    label: str, cfg: Config, settings: BenchSettings, log: Callable[[str], None], curve: bool
) -> tuple[SingleRow, dict[str, list[Point]]]:
    """rcsim as shipped, and every alternative over the ladder, on one case."""
    case = build_case(cfg, label)
    log(f"{label}: reference ({REFERENCE['method']} at rtol {REFERENCE['rtol']:g})")
    ref = reference(case)
    wall, sol = _median_time(lambda: integrate(case), settings.repeats)
    own = Point(
        case.solver.method, case.solver.rtol, wall, _error(case, sol.t, sol.Y, ref), int(sol.stats["nfev"])
    )
    sim_wall, _ = _median_time(lambda: simulate(case), settings.repeats)
    curves: dict[str, list[Point]] = {}
    if curve:
        for method in RCSIM_LADDER:
            pts = []
            for rtol in settings.ladder:
                c = build_case(_with_solver(cfg, method, rtol), label)
                w, s = _median_time(lambda c=c: integrate(c), settings.repeats)
                pts.append(Point(f"rcsim {method}", rtol, w, _error(c, s.t, s.Y, ref), int(s.stats["nfev"])))
            curves[f"{label}|rcsim {method}"] = pts
    bound = own.error  # no worse accuracy than rcsim as shipped
    alternatives: dict[str, Point | None] = {}
    for method in plain_methods():
        log(f"{label}: plain {method} over rtol {settings.ladder[0]:g}..{settings.ladder[-1]:g}")
        pts = []
        for rtol in settings.ladder:
            # An untimed first call finds the error; only rungs that could qualify are timed.
            t, Y, nfev = _plain(method, case, rtol, rtol / 100)
            err = _error(case, t, Y, ref)
            if curve or err <= bound:
                w, _ = _median_time(
                    lambda m=method, r=rtol: _plain(m, case, r, r / 100), max(1, settings.repeats // 2)
                )
                pts.append(Point(method, rtol, w, err, nfev))
            if not curve and err <= bound:
                break  # tighter rungs are only slower
        if curve:
            curves[f"{label}|{method}"] = pts
        ok = [p for p in pts if p.error <= bound]
        alternatives[method] = min(ok, key=lambda p: p.wall_s) if ok else None
    return SingleRow(label, own, sim_wall, sol.method, alternatives), curves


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


def sweep_label(size: int) -> str:
    """``10x10x10`` for a benchmark sweep of ``size`` runs."""
    return "x".join(str(n) for n in sweep_shape(size))


def per_run_overhead(configs: list[Config]) -> tuple[float, float, float]:
    """Serially, in this process: ``(median wall per run, median compiled work per run,
    median overhead per run)`` (s), a run being ``simulate(build_case(cfg))`` plus its metrics,
    as a sweep worker does it; compiled work = integration + output re-evaluation."""
    walls, compiled = [], []
    for cfg in configs:
        start = time.perf_counter()
        result = simulate(build_case(cfg, "<bench>"))
        metrics(result, cfg.targets.phi_star_deg, cfg.targets.alpha_star_deg)
        walls.append(time.perf_counter() - start)
        compiled.append(result.stats["wall_s"] + result.stats["outputs_s"])
    over = [w - c for w, c in zip(walls, compiled, strict=True)]
    return statistics.median(walls), statistics.median(compiled), statistics.median(over)


def cold_start(config: Path) -> tuple[float, float]:
    """``(first run's compile seconds with an empty numba cache, with that cache filled)``, each
    in a fresh process."""
    code = (
        "import json, sys, rcsim; r = rcsim.run(sys.argv[1]); "
        "print(json.dumps({'compile_s': r.stats['compile_s']}))"
    )
    out = []
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        for _ in range(2):
            res = subprocess.run(
                [sys.executable, "-P", "-c", code, str(config)],
                capture_output=True,
                text=True,
                env=env,
                timeout=1800,
                check=True,
            )
            out.append(float(__import__("json").loads(res.stdout.strip().splitlines()[-1])["compile_s"]))
    return out[0], out[1]


def run_benchmark(settings: BenchSettings, log: Callable[[str], None] = lambda msg: None) -> BenchReport:
    """Everything in the module docstring that ``settings`` asks for."""
    if settings.repeats < 1 or any(n < 1 for n in settings.sizes):
        raise RcsimError("bench: --repeats and --sizes must be at least 1")
    unknown = [c for c in settings.cases if c not in CASES]
    if unknown:
        raise RcsimError(f"bench: unknown case {unknown[0]!r} (known: {', '.join(CASES)})")
    workers = settings.workers or available_cores()
    load_before = _load_average()
    singles, curves, timings = [], {}, {}
    for label in settings.cases:
        cfg = load_config(settings.configs / CASES[label])
        if settings.overrides:
            cfg = cfg.with_updates(dict(settings.overrides), "--set")
        row, c = bench_case(
            label, cfg, settings, log, settings.work_precision and label in WORK_PRECISION_CASES
        )
        singles.append(row)
        curves.update(c)
    if settings.sweeps:
        avsc = settings.configs / "fc1_avsc.yaml"
        for size in settings.sizes:
            log(f"FC1 AVSC: {size:,}-run gamma sweep ({workers} workers)")
            with tempfile.TemporaryDirectory() as tmp:
                start = time.perf_counter()
                plan = gamma_plan(
                    avsc, sweep_gammas(size), name=f"bench_{size}", overrides=settings.overrides
                )
                run_sweep(plan, Path(tmp) / "bench.h5", executor=LocalExecutor(workers))
                timings[f"{size:,}-run FC1 AVSC gamma sweep {sweep_label(size)}"] = (
                    time.perf_counter() - start
                )
        log("per-run overhead (serial, 100 runs)")
        plan = gamma_plan(avsc, sweep_gammas(100), name="bench_overhead", overrides=settings.overrides)
        wall, compiled, over = per_run_overhead(list(plan.configs))
        timings.update(
            {"per-run wall (serial)": wall, "per-run compiled work": compiled, "per-run overhead": over}
        )
        timings.update(_campaign_and_reproduce(settings, workers, log))
    if settings.cold_start:
        log("cold start: empty numba cache in a fresh process (compiling takes a while)")
        first, cached = cold_start(settings.configs / "fc1_avsc.yaml")
        timings.update(
            {"cold start: compile (empty cache)": first, "cold start: load (cache filled)": cached}
        )
    notes = _notes(singles, timings, workers, settings)
    notes.append(
        f"1-minute load average before / after: {load_before} / {_load_average()} "
        f"({available_cores()} cores; a high 'before' means other jobs shared the machine)"
    )
    return BenchReport(tuple(singles), curves, timings, workers, tuple(notes))


def _campaign_and_reproduce(
    settings: BenchSettings, workers: int, log: Callable[[str], None]
) -> dict[str, float]:
    from .campaign import load_campaign, run_campaign
    from .reproduce import reproduce

    out: dict[str, float] = {}
    campaign = settings.configs.resolve().parents[2] / "campaigns" / CAMPAIGN
    if campaign.is_file():
        log(f"campaign {CAMPAIGN}")
        with tempfile.TemporaryDirectory() as tmp:
            start = time.perf_counter()
            run_campaign(load_campaign(campaign), Path(tmp) / "c", executor=LocalExecutor(workers))
            out["robustness campaign (400 runs)"] = time.perf_counter() - start
    log("rcsim reproduce")
    with tempfile.TemporaryDirectory() as tmp:
        reproduce(Path(tmp) / "warm-up")  # the first call loads every compiled function
        start = time.perf_counter()
        reproduce(Path(tmp) / "r")
        out["rcsim reproduce (warm)"] = time.perf_counter() - start
    return out


def _load_average() -> str:
    try:
        return f"{os.getloadavg()[0]:.2f}"
    except OSError:  # pragma: no cover - not on every platform
        return "?"


def _notes(
    singles: list[SingleRow], timings: Mapping[str, float], workers: int, settings: BenchSettings
) -> list[str]:
    tol = ", ".join(f"{k}={v}" for k, v in settings.overrides.items()) or "as shipped"
    notes = [
        f"configs {tol}; rcsim = the compiled solver's integration (median of {settings.repeats}); "
        "simulate() adds the output re-evaluation and packaging.",
        "error = max |deviation| of phi, alpha, beta, delta_a, delta_r, delta_e (rad) from "
        f"{REFERENCE['method']} at rtol {REFERENCE['rtol']:g}, atol {REFERENCE['atol']:g}; plain loops over "
        f"rcsim.sim.closedloop.rhs at rtol {settings.ladder[0]:g}..{settings.ladder[-1]:g} "
        "(atol = rtol/100), "
        "each timed at its fastest rung with an error no worse than rcsim's; speed-up = fastest scipy "
        "loop (LSODA, Radau, BDF, odeint) / rcsim; CVODE (scikit-sundae) beside it.",
    ]
    worst = max((r.rcsim.error for r in singles), default=0.0)
    if worst > ACCURACY:
        notes.append(f"rcsim's own error reached {worst:.1e} rad, above the {ACCURACY:g} rad the targets ask")
    for name, value in timings.items():
        if name not in TARGETS:
            notes.append(f"{name}: {_fmt_s(value)}")
    checks: list[tuple[str, float]] = []
    by = {r.case: r for r in singles}
    for key, label in (
        ("single run FC1 AVSC", "FC1 AVSC (Fig. 2)"),
        ("single run FC2 AVSC", "FC2 AVSC (Fig. 3)"),
        ("single run FC1 adaptive", "FC1 adaptive (Figs. 4-5)"),
    ):
        if label in by:
            checks.append((key, by[label].rcsim_simulate_s))
    if singles:
        worst = min(r.speedup for r in singles)
        checks.append(("speed-up over the fastest plain scipy loop (every case)", worst))
    for key in TARGETS:
        for name, value in timings.items():
            if name == key or (key.startswith("1,000-run") and name.startswith("1,000-run")):
                checks.append((key, value))
    for key, value in checks:
        op, target, unit = TARGETS[key]
        ok = value >= target if op == ">=" else value <= target
        shown = f"{value:.1f}x" if unit == "x" else _fmt_s(value)
        limit = f"{op} {target:g}x" if unit == "x" else f"{op} {_fmt_s(target)}"
        notes.append(f"target {key}: {shown}, target {limit}: {'met' if ok else 'MISSED'}")
    return notes


__all__ = [
    "ACCURACY",
    "BenchReport",
    "BenchSettings",
    "CASES",
    "LADDER",
    "Point",
    "SingleRow",
    "bench_case",
    "cold_start",
    "per_run_overhead",
    "plain_methods",
    "reference",
    "run_benchmark",
    "sweep_gammas",
    "sweep_label",
    "sweep_shape",
]
