"""Robustness campaigns: many perturbed aircraft, several controllers, the same draws.

A campaign file (YAML, validated) names the controllers (configs), how the aircraft's
coefficients scatter, optional sign flips of B's entries, and what counts as success::

    name: fc1_robustness
    seed: 20261214              # with the draw index, fixes every parameter set
    draws: 200
    controllers:                # label: config (relative to this file)
      adaptive: ../configs/fc1_adaptive_gamma2_1.yaml
      avsc: ../configs/fc1_avsc.yaml
      adaptive_inverse: ../configs/fc1_adaptive_inverse.yaml
    fixed: {duration_s: 10.0}   # config keys set for every controller
    scatter:
      default: {distribution: uniform, relative: 0.3}    # each coefficient x U(0.7, 1.3)
      coefficients:                                      # per-coefficient exceptions
        i1: {relative: 0.0}
    sign_flips: {entries: [l_dr, n_da], probability: 0.2, preserve_minor_signs: true}
    success: {tracking_tol_deg: 1.0, delta_limit_deg: 30.0}
    worst: 5                    # worst cases listed per controller

Draw ``i`` is a set of multiplicative factors, one per coefficient of
:data:`rcsim.model.aircraft.COEFFICIENT_NAMES`, drawn from ``numpy.random.default_rng([seed, i])``:
reproducible by index, independent of how many draws the campaign has. Distributions of a
factor with spread ``r``: ``uniform`` ``U(1 - r, 1 + r)``, ``normal`` ``1 + r N(0, 1)`` (may
change a sign for r > 0.3 or so), ``lognormal`` ``exp(r N(0, 1))`` (never does). Sign flips
then negate each listed entry of B with the given probability; with
``preserve_minor_signs`` a flip pattern that changes the sign of a leading minor of B is
redrawn (the SDU laws assume the signs are known). Each controller's plant gets its config's
``coefficient_overrides`` and, over them, factor x its own aircraft's coefficient (the config's
override where it has one: :func:`rcsim.model.aircraft.flown_aircraft`).

The runs go through the sweep engine (:mod:`rcsim.experiments.sweeps`): the same plan, executors,
journal and ``--resume``; the campaign file is a sweep file with axes ``controller`` x ``draw``
(``rcsim.read_sweep(path).to_xarray()`` reads it as labelled arrays).
:func:`summarize` turns its per-run statuses and metrics into success rates, metric
distributions and worst cases (with their parameter sets): ``report.md``, ``report.json``
and plots.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import Field, PositiveFloat, PositiveInt

from ..base.clock import utc_now_iso
from ..base.errors import CampaignError, ConfigError, OutputWriteError
from ..base.schema import Model, PlainName
from ..base.validation import path_argument, type_argument, validate
from ..base.yamlio import read_yaml
from ..io.config import Config, load_config
from ..io.lock import output_lock
from ..io.result import Status
from ..io.store import check_writable, code_provenance, write_bytes
from ..model.aircraft import COEFFICIENT_NAMES, Aircraft, flown_aircraft
from ..model.plant import B_ENTRIES
from ..plotting.sweeps import campaign_figures
from ..sim.metrics import METRICS
from .sweeps.engine import run_sweep
from .sweeps.plan import (
    MAX_RUNS,
    PROGRESS_EVERY,
    Axis,
    Plan,
    PlanProgress,
    apply_fixed,
    points_of,
    too_many_runs,
)
from .sweeps.records import RunRecord

FLIP_TRIES = 100
"""Attempts to draw a sign-flip pattern that keeps the minors' signs before giving up (none)."""


class Scatter(Model):
    distribution: Literal["uniform", "normal", "lognormal"] = "uniform"
    relative: float = Field(0.0, ge=0.0)


class ScatterSpec(Model):
    default: Scatter = Scatter()
    coefficients: dict[str, Scatter] = Field(default_factory=dict)


class SignFlips(Model):
    entries: list[Literal["l_da", "l_dr", "n_da", "n_dr", "mbar_de"]] = Field(default_factory=list)
    probability: float = Field(0.0, ge=0.0, le=1.0)
    preserve_minor_signs: bool = True


class Success(Model):
    tracking_tol_deg: PositiveFloat = 1.0
    delta_limit_deg: PositiveFloat = 30.0


class CampaignSpec(Model):
    """A campaign file, validated (unknown keys are errors)."""

    name: PlainName | None = None
    description: str = ""
    seed: int = Field(ge=0)
    draws: PositiveInt
    controllers: dict[str, str] = Field(min_length=1)
    fixed: dict[str, Any] = Field(default_factory=dict)
    scatter: ScatterSpec = ScatterSpec()
    sign_flips: SignFlips = SignFlips()
    success: Success = Success()
    worst: PositiveInt = 5


@dataclass(frozen=True)
class Draw:
    """One parameter set: a factor per coefficient, and which B entries were flipped."""

    index: int
    factors: dict[str, float]
    flipped: tuple[str, ...]

    def overrides(self, aircraft: Aircraft) -> dict[str, float]:
        """``coefficient_overrides`` for a plant built on ``aircraft``."""
        c = aircraft.coefficients._asdict()
        return {k: c[k] * f for k, f in self.factors.items() if f != 1.0}


def _minor_signs(values: Mapping[str, float]) -> tuple[float, float, float]:
    d1 = values["l_da"]
    d2 = values["l_da"] * values["n_dr"] - values["n_da"] * values["l_dr"]
    return (np.sign(d1), np.sign(d2), np.sign(d2 * values["mbar_de"]))


def draw(spec: CampaignSpec, index: int, reference: Aircraft) -> Draw:
    """Draw ``index`` of ``spec`` (reproducible: it depends only on ``seed`` and ``index``).

    ``reference`` is the aircraft whose minors' signs ``preserve_minor_signs`` keeps.
    """
    rng = np.random.default_rng([spec.seed, index])
    factors: dict[str, float] = {}
    for name in COEFFICIENT_NAMES:  # a fixed order: the stream of numbers is the same every time
        sc = spec.scatter.coefficients.get(name, spec.scatter.default)
        z = rng.standard_normal()
        u = rng.uniform(-1.0, 1.0)
        r = sc.relative
        factors[name] = {"uniform": 1.0 + r * u, "normal": 1.0 + r * z,
                         "lognormal": math.exp(r * z)}[sc.distribution]
    flips = spec.sign_flips
    flipped: tuple[str, ...] = ()
    if flips.entries and flips.probability > 0:
        c = reference.coefficients._asdict()
        target = _minor_signs(c)
        for _ in range(FLIP_TRIES):
            pattern = tuple(e for e in flips.entries if rng.uniform() < flips.probability)
            values = {k: c[k] * factors[k] * (-1.0 if k in pattern else 1.0) for k in B_ENTRIES}
            if not flips.preserve_minor_signs or _minor_signs(values) == target:
                flipped = pattern
                break
    for k in flipped:
        factors[k] = -factors[k]
    return Draw(index, factors, flipped)


@dataclass(frozen=True)
class CampaignPlan(Plan):
    """A sweep plan over ``controller`` x ``draw``; its fingerprint covers the campaign file."""

    campaign: CampaignSpec | None = None
    draws: tuple[Draw, ...] = field(default_factory=tuple)

    @property
    def fingerprint(self) -> str:
        blob = json.dumps({"plan": super().fingerprint, "campaign": self.spec_yaml}, sort_keys=True)
        return hashlib.sha256(blob.encode()).hexdigest()[:32]


def read_campaign_spec(path: str | Path) -> CampaignSpec:
    """The campaign file ``path`` read and validated (its scattered coefficients checked), not
    planned: what a frontier or the comparison protocol takes its criterion and draws from."""
    p = Path(path)
    spec = validate(CampaignSpec, read_yaml(p, CampaignError, what="a campaign file"), str(p), CampaignError)
    unknown = sorted(set(spec.scatter.coefficients) - set(COEFFICIENT_NAMES))
    if unknown:
        raise CampaignError(p, f"scatter.coefficients.{unknown[0]}", "unknown coefficient")
    return spec


def load_campaign(path: str | Path, max_runs: int | None = MAX_RUNS,
                  progress: PlanProgress | None = None,
                  overrides: Mapping[str, Any] | None = None) -> CampaignPlan:
    """Read, validate and plan a campaign: every run's config is built before anything runs.
    More than ``max_runs`` runs (controllers x draws; None: no limit) are refused before any
    is built; ``progress(done, total)`` follows the building; ``overrides`` (dotted keys, e.g. a
    hardware profile's: :func:`rcsim.io.profile.profile_overrides`) are set in every
    controller's config after the campaign's ``fixed`` keys."""
    p = path_argument(path, "path", "load_campaign")
    spec = read_campaign_spec(p)
    n_runs = len(spec.controllers) * spec.draws
    if max_runs is not None and n_runs > max_runs:
        raise CampaignError(p, "draws", too_many_runs(
            n_runs, max_runs, f"runs ({len(spec.controllers)} controllers x {spec.draws} draws)"))
    bases: dict[str, Config] = {}
    for label, rel in spec.controllers.items():
        cpath = (p.parent / rel).resolve()
        if not cpath.is_file():
            raise CampaignError(p, f"controllers.{label}", f"config not found: {cpath}")
        try:
            cfg = load_config(cpath)
        except ConfigError as exc:
            raise CampaignError(p, f"controllers.{label}", str(exc)) from None
        try:
            bases[label] = cfg.with_updates(dict(spec.fixed), str(p)) if spec.fixed else cfg
        except ConfigError as exc:  # the campaign's value, refused for this controller's config
            raise CampaignError(p, f"fixed.{exc.key}" if exc.key else "fixed",
                                f"{exc.reason} (with controllers.{label})") from None
        if overrides:
            bases[label] = apply_fixed(bases[label], overrides, "--profile", "", CampaignError)
    first = next(iter(bases.values()))
    reference = flown_aircraft(first)
    draws = tuple(draw(spec, i, reference) for i in range(spec.draws))
    name = spec.name or p.stem
    axes = (Axis("controller", tuple(bases), "list"), Axis("draw", tuple(range(spec.draws)), "list"))
    points = points_of(axes, "grid")
    aircraft = {label: flown_aircraft(cfg) for label, cfg in bases.items()}
    configs = []
    for i, pt in enumerate(points):
        base = bases[pt["controller"]]
        configs.append(base.with_updates(
            {"coefficient_overrides": {**base.coefficient_overrides,
                                       **draws[pt["draw"]].overrides(aircraft[pt["controller"]])},
             "name": f"{name}_{pt['controller']}_draw{pt['draw']}"}, str(p)))
        if progress is not None and (i + 1) % PROGRESS_EVERY == 0:
            progress(i + 1, n_runs)
    return CampaignPlan.build(name=name, description=spec.description, source=str(p), base_path=p, base=first,
                              spec=spec, mode="grid", axes=axes, points=points, configs=configs,
                              law="campaign", campaign=spec, draws=draws)


# --------------------------------------------------------------------------------- report

TRACKING = ("phi_err_peak_deg", "alpha_err_peak_deg", "beta_peak_abs_deg")
DEFLECTIONS = ("delta_a_peak_abs_deg", "delta_r_peak_abs_deg", "delta_e_peak_abs_deg")
REPORTED = (*TRACKING, *DEFLECTIONS, "p_peak_abs_degps", "effort_deg2s", "tv_delta_deg")


def succeeded(record: RunRecord, success: Success) -> bool:
    """Completed, tracked within the tolerance (peak tracking errors and peak |beta|), and
    kept every deflection within the limit."""
    if record.status is not Status.COMPLETED:
        return False
    m = record.metrics
    tracking = max(m[k] for k in TRACKING)
    deflection = max(m[k] for k in DEFLECTIONS)
    return bool(tracking <= success.tracking_tol_deg and deflection <= success.delta_limit_deg)


def _badness(record: RunRecord) -> float:
    """Ordering of worst cases: runs that did not complete first, then the largest tracking error."""
    if record.status is not Status.COMPLETED:
        return math.inf
    return max(record.metrics[k] for k in TRACKING)


def summarize(records: Sequence[RunRecord], labels: Sequence[str], n_draws: int, success: Success,
              draws: Sequence[Draw] | None = None, worst: int = 5) -> dict[str, Any]:
    """Per-controller success rate, status counts, metric quantiles and worst cases, from the
    stored per-run records (run ``i`` is controller ``i // n_draws``, draw ``i % n_draws``)."""
    out: dict[str, Any] = {}
    for ci, label in enumerate(labels):
        recs = [r for r in records if r.index // n_draws == ci]
        ok = [succeeded(r, success) for r in recs]
        stats = {}
        for k in REPORTED:
            v = np.array([r.metrics[k] for r in recs if r.status is Status.COMPLETED], dtype=float)
            v = v[np.isfinite(v)]
            stats[k] = ({"median": float(np.median(v)), "p90": float(np.percentile(v, 90)),
                         "max": float(np.max(v))} if v.size else None)
        order = sorted(recs, key=_badness, reverse=True)[:worst]
        worst_cases = []
        for r in order:
            d = r.index % n_draws
            entry = {"draw": d, "status": r.status.value, "detail": r.status_detail,
                     "max_tracking_error_deg": _badness(r) if math.isfinite(_badness(r)) else None}
            if draws is not None:
                entry["flipped"] = list(draws[d].flipped)
                entry["factors"] = {k: round(f, 6) for k, f in draws[d].factors.items() if f != 1.0}
            worst_cases.append(entry)
        out[label] = {
            "runs": len(recs),
            "succeeded": int(sum(ok)),
            "success_rate": float(np.mean(ok)) if recs else math.nan,
            "status": {s.value: sum(r.status is s for r in recs) for s in Status},
            "metrics": stats,
            "worst": worst_cases,
        }
    return out


def report_markdown(name: str, spec: CampaignSpec, summary: Mapping[str, Any]) -> str:
    s = spec.success
    lines = [f"# Campaign {name}", "", spec.description, "",
             f"{spec.draws} parameter sets (seed {spec.seed}); success = completed, peak tracking "
             f"errors of phi, alpha and peak abs(beta) <= {s.tracking_tol_deg:g} deg, every deflection "
             f"<= {s.delta_limit_deg:g} deg. Scatter: {spec.scatter.model_dump()}; sign flips: "
             f"{spec.sign_flips.model_dump()}.", "",
             "| controller | runs | success rate | completed | left region | failed |",
             "|---|---|---|---|---|---|"]
    for label, v in summary.items():
        st = v["status"]
        lines.append(f"| {label} | {v['runs']} | {100 * v['success_rate']:.1f} % | {st['completed']} | "
                     f"{st['left_region']} | {st['failed']} |")
    lines += ["", "## Metric distributions (completed runs: median / 90th percentile / max)", "",
              "| controller | " + " | ".join(REPORTED) + " |", "|---|" + "---|" * len(REPORTED)]
    for label, v in summary.items():
        cells = []
        for k in REPORTED:
            q = v["metrics"][k]
            cells.append("" if q is None else f"{q['median']:.3g} / {q['p90']:.3g} / {q['max']:.3g}")
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    lines += ["", "## Worst cases", ""]
    for label, v in summary.items():
        lines.append(f"### {label}")
        for w in v["worst"]:
            e = w["max_tracking_error_deg"]
            err = "" if e is None else f", max tracking error {e:.3g} deg"
            flips = f", flipped {', '.join(w.get('flipped', []))}" if w.get("flipped") else ""
            lines.append(f"- draw {w['draw']}: {w['status']}{err}{flips} ({w['detail']})")
        lines.append("")
    lines.append("Every draw is reproducible: `rcsim.experiments.campaign.draw(spec, index, aircraft)`; the "
                 "factors of the worst cases are in report.json.")
    return "\n".join(lines) + "\n"


def run_campaign(plan: CampaignPlan, out_dir: str | Path, executor=None, resume: bool = False,
                 force: bool = False, execute=None) -> dict[str, Any]:
    """Run ``plan`` into ``out_dir/campaign.h5`` (the sweep engine: journal, resume) and write
    ``report.md``, ``report.json``, ``success.png`` and ``metrics.png`` beside it.

    ``execute(plan, path, executor, resume, force)`` runs the sweep (default
    :func:`rcsim.experiments.sweeps.engine.run_sweep`; the CLI passes one with a progress bar).
    """
    type_argument(plan, CampaignPlan, "plan", "run_campaign", "a CampaignPlan (rcsim.load_campaign)")
    out_dir = path_argument(out_dir, "out_dir", "run_campaign")
    check_writable(out_dir, kind="directory")
    with output_lock(out_dir):  # one campaign per directory at a time (<out_dir>.lock beside it)
        return _run_locked(plan, out_dir, executor, resume, force, execute)


def _run_locked(plan: CampaignPlan, out_dir: Path, executor, resume: bool, force: bool,
                execute) -> dict[str, Any]:
    if not resume:
        check_writable(out_dir / "report.json", force)
    if execute is None:
        outcome = run_sweep(plan, out_dir / "campaign.h5", executor=executor, resume=resume, force=force)
    else:
        outcome = execute(plan, out_dir / "campaign.h5", executor, resume, force)
    started = time.time_ns()
    try:
        return _report(plan, outcome, out_dir)
    except OutputWriteError as exc:  # the runs are kept; this call's report files go
        for name in REPORT_FILES:
            with contextlib.suppress(OSError):
                if (out_dir / name).stat().st_mtime_ns >= started:
                    (out_dir / name).unlink()
        raise OutputWriteError(exc.path, f"{exc.reason.removesuffix('; nothing was written')}; the runs are "
                               f"kept in {out_dir / 'campaign.h5'} and --resume writes the report from "
                               "them") from None


REPORT_FILES = ("report.json", "report.md", "success.png", "metrics.png")
"""What a campaign writes beside its ``campaign.h5``."""


def _report(plan: CampaignPlan, outcome, out_dir: Path) -> dict[str, Any]:
    """The summary of a campaign's runs, written as :data:`REPORT_FILES`."""
    spec = plan.campaign
    labels = plan.axes[0].values
    summary = summarize(outcome.records, labels, spec.draws, spec.success, plan.draws, spec.worst)
    data = {"name": plan.name, "created": utc_now_iso(), **code_provenance(),
            "campaign": spec.model_dump(mode="json"), "summary": summary,
            "sweep_file": str(out_dir / "campaign.h5")}
    write_bytes(out_dir / "report.json", json.dumps(data, indent=1, default=_nan), force=True)
    write_bytes(out_dir / "report.md", report_markdown(plan.name, spec, summary), force=True)
    by = {label: [r for r in outcome.records if r.index // spec.draws == i] for i, label in enumerate(labels)}
    campaign_figures({label: 100 * float(np.mean([succeeded(r, spec.success) for r in rs]))
                      for label, rs in by.items()},
                     {label: _peaks(rs, TRACKING) for label, rs in by.items()},
                     {label: _peaks(rs, DEFLECTIONS) for label, rs in by.items()}, spec.draws, out_dir,
                     name=plan.name, tracking_label=_largest_of(TRACKING),
                     deflection_label=_largest_of(DEFLECTIONS),
                     tracking_tol_deg=spec.success.tracking_tol_deg,
                     delta_limit_deg=spec.success.delta_limit_deg)
    return summary


def _largest_of(keys: Sequence[str]) -> str:
    """What :func:`_peaks` of ``keys`` is, in words: 'largest of peak |phi - phi_ref|, ...'."""
    return "largest of " + ", ".join(METRICS[k] for k in keys)


def _peaks(records: Sequence[RunRecord], keys: Sequence[str]) -> np.ndarray:
    """The largest of ``keys`` in each run with a result."""
    return np.array([max(r.metrics[k] for k in keys) for r in records if np.isfinite(r.metrics[keys[0]])])


def _nan(v):
    return None if isinstance(v, float) and math.isnan(v) else str(v)


__all__ = ["CampaignPlan", "CampaignSpec", "Draw", "draw", "load_campaign", "read_campaign_spec", "succeeded",
           "summarize", "report_markdown", "run_campaign"]
