"""Hardware frontiers (``rcsim frontier``): the lowest sample rate, the largest transport delay
and the slowest actuator at which a law still meets a campaign's success criterion
(:func:`rcsim.experiments.campaign.succeeded`), on the nominal airframe and on every one of a
fixed set of a campaign's draws.

Each frontier is a bisection on a log scale between an *easy* end (where the hardware is
ideal enough) and a *hard* end, assuming success is monotone in the quantity (faster sampling,
shorter delay and faster actuators never hurt): the hard end is checked first (a law that passes
there has its frontier beyond the bracket), then the bracket is halved until its ends are within
a factor ``1 + rtol``; the easy end is run only if no value inside passed (a law that fails
there has no frontier in the bracket). It is run last because it is the most expensive point of
a sample-rate bracket (a 10 s run at 20 kHz is 200,000 sample intervals). The frontier is the
last passing value, with the first failing one beside it.
On the draws a value passes only if every draw succeeds; the draws run one by one and stop at
the first failure.

Every run is the sweep engine's (:func:`rcsim.experiments.sweeps.engine.run_point`: exactly
what ``rcsim run`` and a sweep compute); the bisections, one per law and quantity, run in
parallel on the engine's executor (:mod:`rcsim.experiments.executors`).

The quantities (:data:`QUANTITIES`): ``sample_rate_hz`` (``actuators.sample_rate_hz``),
``delay_s`` (``actuators.delay_s``, the Pade approximant of docs/actuators.md) and
``actuator_bandwidth_radps``: a first-order actuator ``lag_s = 1 / bandwidth`` on every surface,
or, if the config has second-order actuators, their ``bandwidth_radps`` (damping kept).
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..base.errors import InputError
from ..io.config import Config, config_to_yaml
from ..io.store import code_provenance, write_hdf5
from ..model.aircraft import flown_aircraft
from .campaign import CampaignSpec, Draw, Success, draw, succeeded
from .sweeps.engine import run_point


@dataclass(frozen=True)
class Quantity:
    """A hardware quantity: its name, unit, which direction is easy (``high``: more is easier),
    the default bracket and how a config takes a value."""

    name: str
    unit: str
    easy: str
    bracket: tuple[float, float]
    apply: Callable[[Config, float], Config]
    label: str


def _sample(cfg: Config, v: float) -> Config:
    return cfg.with_updates({"actuators.sample_rate_hz": float(v)})


def _delay(cfg: Config, v: float) -> Config:
    return cfg.with_updates({"actuators.delay_s": float(v)})


def _bandwidth(cfg: Config, v: float) -> Config:
    if cfg.actuators.bandwidth_radps is not None:
        return cfg.with_updates({"actuators.bandwidth_radps": [float(v)] * 3})
    return cfg.with_updates({"actuators.lag_s": [1.0 / float(v)] * 3})


QUANTITIES: dict[str, Quantity] = {q.name: q for q in (
    Quantity("sample_rate_hz", "Hz", "high", (10.0, 20000.0), _sample, "lowest sample rate (Hz)"),
    # the easy end 10 us, not less: the Pade states' eigenvalues are 6.8 / tau, and at 1 us (7e6 1/s
    # beside a 6,700 1/s loop) CVODES at rtol 1e-8 accepted a wrong step after a restart (tuned
    # nominal VSC left its region at t = 2.0 s; at rtol 1e-10 it completes)
    Quantity("delay_s", "s", "low", (1e-5, 0.2), _delay, "largest transport delay (s)"),
    Quantity("actuator_bandwidth_radps", "rad/s", "high", (1.0, 1e5), _bandwidth, "slowest actuator (rad/s)"),
)}
"""The frontier quantities, by ``--over`` name."""
RTOL = 0.05
"""Default resolution: the bisection stops when its ends are within a factor 1.05."""
MIN_RTOL = 1e-12
"""The finest resolution ``rcsim frontier --rtol`` takes. The ends of a bracket are floats, two
neighbours of which differ by a factor 1 + 1.1e-16 to 1 + 2.2e-16 (the float epsilon), and
their geometric midpoint is rounded to within an ulp or two: a bracket cannot get narrower than
a few ulps, and with an ``rtol`` below about 2e-16 it never meets the resolution (:func:`bisect`
stops once the midpoint falls on an end). 1e-12 leaves some thousands of ulps of room; it is
already about 40 halvings of a bracket, each one run (or one per draw)."""


@dataclass(frozen=True)
class Bisection:
    """One frontier: ``value`` the last passing value (None: even the easy end fails),
    ``failing`` the first failing one (None: even the hard end passes), ``within`` whether the
    frontier lies inside the bracket, and every value tried with its outcome."""

    value: float | None
    failing: float | None
    tried: tuple[tuple[float, bool], ...]

    @property
    def within(self) -> bool:
        return self.value is not None and self.failing is not None


@dataclass(frozen=True)
class Frontier:
    """A law's frontier over one quantity: on the nominal airframe and on every draw."""

    label: str
    quantity: str
    nominal: Bisection
    draws: Bisection | None
    runs: int
    wall_s: float
    details: tuple[str, ...] = field(default_factory=tuple)


def bisect(passes: Callable[[float], bool], easy: float, hard: float, rtol: float = RTOL) -> Bisection:
    """The boundary between passing (towards ``easy``) and failing (towards ``hard``) values of
    a monotone predicate, on a log scale (module docstring). A resolution finer than the floats
    resolve (:data:`MIN_RTOL`) ends once the midpoint of the bracket is no longer strictly
    inside it: its ends are then neighbouring floats, the finest bracket there is."""
    tried: list[tuple[float, bool]] = []

    def check(v: float) -> bool:
        ok = bool(passes(v))
        tried.append((float(v), ok))
        return ok

    if check(hard):
        return Bisection(hard, None, tuple(tried))
    good, bad, proven = easy, hard, False  # the easy end is assumed to pass until checked
    while abs(math.log(bad / good)) > math.log1p(rtol):
        mid = math.sqrt(good * bad)
        if not min(good, bad) < mid < max(good, bad):  # the ends are neighbours: it cannot shrink
            break
        if check(mid):
            good, proven = mid, True
        else:
            bad = mid
    if not proven and not check(easy):
        return Bisection(None, easy, tuple(tried))
    return Bisection(good, bad, tuple(tried))


@dataclass(frozen=True)
class FrontierTask:
    """What one worker needs: a law's config, the quantity, the bracket, the airframes (their
    coefficient overrides), the success criterion."""

    label: str
    config: Config
    quantity: str
    bracket: tuple[float, float]
    draws: tuple[dict[str, float], ...]
    success: Success
    rtol: float


STOP_FACTOR = 2.0
"""Frontier runs stop once a deflection or a tracking error exceeds this many times the success
criterion's limit (``region.deflection_max_deg``, ``region.tracking_max_deg``): such a run has
failed the criterion already, so the verdict is the same, and a diverging run costs milliseconds
instead of the integrator grinding through its blow-up (measured: Fig. 2 at 1.07x its delay
margin, a 6,700 rad/s limit cycle, took 54 s and 7.6 million evaluations to 'complete')."""


CHUNK_S = 0.1
"""The frontier runs' integration chunks (s): the region (and the stop bounds) is checked after
each, at the cost of a restart of the integrator every 0.1 s."""


def stopped(cfg: Config, success: Success) -> Config:
    """``cfg`` with the stop bounds of :data:`STOP_FACTOR` (tighter ones of the config kept)."""
    reg = cfg.region
    d, e = STOP_FACTOR * success.delta_limit_deg, STOP_FACTOR * success.tracking_tol_deg
    return cfg.with_updates({"region.deflection_max_deg": min(d, reg.deflection_max_deg or math.inf),
                             "region.tracking_max_deg": min(e, reg.tracking_max_deg or math.inf),
                             "solver.chunk_s": cfg.solver.chunk_s or CHUNK_S})


def _passes(task: FrontierTask, cfg: Config, overrides: Sequence[dict[str, float]], value: float,
            details: list[str], count: list[int]) -> bool:
    q = QUANTITIES[task.quantity]
    cfg = stopped(cfg, task.success)
    for i, over in enumerate(overrides):
        run_cfg = q.apply(cfg.with_updates({"coefficient_overrides": {**cfg.coefficient_overrides, **over},
                                            "name": f"{task.label}_{task.quantity}_{value:.6g}_{i}"}), value)
        record = run_point(0, run_cfg)
        count[0] += 1
        if not succeeded(record, task.success):
            details.append(f"{task.quantity} = {value:.4g} {q.unit}: airframe {i}: {record.status.value} "
                           f"({record.status_detail[:120]})")
            return False
    return True


@contextlib.contextmanager
def _quiet_stderr():
    """CasADi writes every input of a failing integrator call to stderr. A call in a process's
    main thread holds that already (:class:`rcsim.base.buffers.Call`); in a worker thread (dask's
    threaded workers) it reaches the process's stderr, so a frontier task silences file
    descriptor 2 while it runs: its failing runs are expected, and their reason is kept in the
    run's status instead."""
    sys.stderr.flush()
    saved = os.dup(2)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 2)
            yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)


def run_task(task: FrontierTask) -> Frontier:
    """The frontier of one law over one quantity (the unit of work sent to an executor)."""
    with _quiet_stderr():
        return _run_task(task)


def _run_task(task: FrontierTask) -> Frontier:
    start = time.perf_counter()
    q = QUANTITIES[task.quantity]
    lo, hi = task.bracket
    easy, hard = (hi, lo) if q.easy == "high" else (lo, hi)
    details: list[str] = []
    count = [0]
    nominal = bisect(lambda v: _passes(task, task.config, [{}], v, details, count), easy, hard, task.rtol)
    draws = None
    if task.draws:
        # every draw must pass: not before the nominal frontier's easy side is reached
        draws = bisect(lambda v: _passes(task, task.config, task.draws, v, details, count), easy, hard,
                       task.rtol)
    return Frontier(task.label, task.quantity, nominal, draws, count[0], time.perf_counter() - start,
                    tuple(details[-6:]))


def run_tasks(tasks: Sequence[FrontierTask]) -> list[Frontier]:
    """:func:`run_task` for each (what an executor runs)."""
    return [run_task(t) for t in tasks]


def draws_of(spec: CampaignSpec | None, n: int, base: Config
             ) -> tuple[tuple[dict[str, float], ...], tuple[Draw, ...]]:
    """The coefficient overrides of the first ``n`` draws of ``spec`` for ``base``'s aircraft
    (:func:`rcsim.experiments.campaign.draw`: the same draws the campaign runs)."""
    if spec is None or n == 0:
        return (), ()
    aircraft = flown_aircraft(base)
    ds = tuple(draw(spec, i, aircraft) for i in range(n))
    return tuple(d.overrides(aircraft) for d in ds), ds


def warm(configs: Sequence[Config]) -> None:
    """Build and compile (or load) every closed-loop structure the frontier runs will use, in
    this process, before the workers fork (they inherit the loaded code)."""
    from ..sim.case import build_case
    from ..sim.simulate import compiled_loop

    seen = set()
    for cfg in configs:
        case = build_case(cfg, "<frontier warm-up>")
        if case.structure not in seen:
            seen.add(case.structure)
            compiled_loop(case)


@dataclass(frozen=True)
class FrontierReport:
    """Every frontier of a ``rcsim frontier`` call."""

    frontiers: tuple[Frontier, ...]
    labels: tuple[str, ...]
    quantities: tuple[str, ...]
    configs: dict[str, Config]
    success: Success
    n_draws: int
    campaign: str | None
    wall_s: float
    rtol: float


def check_quantities(quantities: Sequence[str]) -> None:
    """Every one of ``quantities`` a frontier quantity (:data:`QUANTITIES`), each once, else an
    :class:`~rcsim.base.errors.InputError` naming ``--over`` (a quantity twice would be bisected
    twice, and its frontiers cannot both be stored under ``/frontier/<quantity>/<law>``)."""
    seen: set[str] = set()
    for q in quantities:
        if q not in QUANTITIES:
            raise InputError("--over", None, f"unknown quantity {q!r} ({', '.join(QUANTITIES)})")
        if q in seen:
            raise InputError("--over", None, f"{q!r} given twice (each quantity once)")
        seen.add(q)


def frontiers(configs: dict[str, Config], quantities: Sequence[str], *, campaign: CampaignSpec | None = None,
              campaign_path: str | None = None, n_draws: int = 0, rtol: float = RTOL,
              brackets: dict[str, tuple[float, float]] | None = None, executor: Any = None) -> FrontierReport:
    """Every law's frontier over every quantity (module docstring); ``configs`` by label. The
    success criterion is the campaign's (default: :class:`~rcsim.experiments.campaign.Success`'s)."""
    from .executors import LocalExecutor

    start = time.perf_counter()
    check_quantities(quantities)
    success = campaign.success if campaign is not None else Success()
    tasks, warmups = [], []
    for label, cfg in configs.items():
        overrides, _ = draws_of(campaign, n_draws, cfg)
        for q in quantities:
            bracket = (brackets or {}).get(q, QUANTITIES[q].bracket)
            tasks.append(FrontierTask(label, cfg, q, bracket, overrides, success, rtol))
            warmups.append(QUANTITIES[q].apply(cfg, bracket[0]))
    warm(warmups)
    executor = executor if executor is not None else LocalExecutor()
    done: list[Frontier] = []
    # the most expensive first (sampled runs), so that the pool's last tasks are short
    order = sorted(tasks, key=lambda t: t.quantity != "sample_rate_hz")
    with executor:
        for batch in executor.map_unordered(run_tasks, ([t] for t in order)):
            done.extend(batch)
    key = {(t.label, t.quantity): i for i, t in enumerate(tasks)}
    done.sort(key=lambda f: key[(f.label, f.quantity)])
    return FrontierReport(tuple(done), tuple(configs), tuple(quantities), dict(configs), success, n_draws,
                          campaign_path, time.perf_counter() - start, rtol)


def _num(v: float | None) -> float:
    return math.nan if v is None else float(v)


def write_frontiers(report: FrontierReport, path: str | Path, force: bool = False) -> Path:
    """``rcsim-frontier/1`` HDF5, atomically: ``/frontier/<quantity>/<law>/`` with ``nominal``,
    ``nominal_failing``, ``draws``, ``draws_failing`` (NaN: none in the bracket, see the
    attribute ``status``), ``tried`` (k, 2: value, passed) and ``runs``, ``wall_s``; root
    attributes: the success criterion, the draws, the resolution, each law's config."""

    def fill(f) -> None:
        f.attrs["format"] = "rcsim-frontier/1"
        f.attrs["success"] = report.success.model_dump_json()
        f.attrs["draws"] = report.n_draws
        f.attrs["campaign"] = report.campaign or ""
        f.attrs["rtol"] = report.rtol
        f.attrs["wall_s"] = report.wall_s
        for k, v in code_provenance().items():
            f.attrs[k] = v
        cg = f.create_group("configs")
        for label, cfg in report.configs.items():
            cg.attrs[label] = config_to_yaml(cfg)
        g = f.create_group("frontier")
        for fr in report.frontiers:
            q = QUANTITIES[fr.quantity]
            h = g.require_group(fr.quantity).create_group(fr.label)
            h.attrs["unit"] = q.unit
            for name, b in (("nominal", fr.nominal), ("draws", fr.draws)):
                if b is None:
                    continue
                h[name] = _num(b.value)
                h[f"{name}_failing"] = _num(b.failing)
                status = ("within the bracket" if b.within else
                          "fails at the easy end" if b.value is None else "passes at the hard end")
                h[name].attrs["status"] = status
                h[f"{name}_tried"] = np.array(b.tried, dtype=float).reshape(-1, 2)
            h["runs"] = fr.runs
            h["wall_s"] = fr.wall_s
            h.attrs["details"] = "\n".join(fr.details)

    return write_hdf5(path, fill, force=force)


def frontier_figure(report: FrontierReport, path: str | Path) -> Path:
    """One panel per quantity, the laws side by side: the nominal frontier (filled) and the
    draws' (open), with the first failing value as a bar's end; an arrow where the frontier lies
    beyond the bracket."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from ..plotting.files import save_figure

    nq = len(report.quantities)
    fig = Figure(figsize=(4.4 * nq, 3.6))
    FigureCanvasAgg(fig)
    axes = fig.subplots(1, nq, squeeze=False)[0]
    by = {(f.label, f.quantity): f for f in report.frontiers}
    for ax, qn in zip(axes, report.quantities, strict=True):
        q = QUANTITIES[qn]
        for i, label in enumerate(report.labels):
            fr = by[(label, qn)]
            for off, b, style in ((-0.12, fr.nominal, "o"), (0.12, fr.draws, "s")):
                if b is None:
                    continue
                x = i + off
                if b.value is not None and b.failing is not None:
                    ax.plot([x, x], sorted([b.value, b.failing]), color="0.6", lw=3)
                    ax.plot([x], [b.value], style, color="C0" if off < 0 else "C1", ms=7)
                elif b.value is None:
                    ax.plot([x], [b.failing], "x", color="C3", ms=9)
                else:
                    ax.plot([x], [b.value], "^" if q.easy == "low" else "v", color="C2", ms=9)
        ax.set_yscale("log")
        ax.set_xticks(range(len(report.labels)))
        ax.set_xticklabels(report.labels, rotation=20, ha="right", fontsize=8)
        ax.set_ylabel(q.label)
        ax.set_title(qn, fontsize=9)
        ax.grid(True, which="both", axis="y", alpha=0.3)
    draws = f"; squares: all of {report.n_draws} campaign draws" if report.n_draws else ""
    fig.suptitle(f"Hardware frontiers: circles nominal airframe{draws}; x fails at the bracket's easy end, "
                 f"triangle passes at its hard end (success: tracking <= "
                 f"{report.success.tracking_tol_deg:g} deg, "
                 f"deflections <= {report.success.delta_limit_deg:g} deg)", fontsize=8, wrap=True)
    fig.tight_layout(rect=(0, 0, 1, 0.9))
    return save_figure(fig, path, dpi=110)


__all__ = ["Bisection", "Frontier", "FrontierReport", "FrontierTask", "MIN_RTOL", "QUANTITIES", "Quantity",
           "RTOL", "bisect", "check_quantities", "draws_of", "frontier_figure", "frontiers", "run_task",
           "run_tasks", "write_frontiers"]
