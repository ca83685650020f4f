"""The comparison protocol (issue 17, docs/tuning.md): every law searched alike, robustly, under
a per-axis bandwidth cap, so that "matched" means matched on every axis.

A protocol file (YAML, validated)::

    name: fc1_protocol
    seed: 17                      # the Sobol sequence's scramble: the same points every time
    budget: 32                    # Sobol points per law (a power of two), the same for every law
    campaign: fc1_robustness.yaml # its success criterion and the draws of the robust objective
    draws: 2                      # the campaign's first draws (plus the nominal airframe)
    quantile: 1.0                 # the robust objective: this quantile over the airframes (1: worst)
    cap: {actuator_radps: 20.2, factor: 1.0}   # per-axis cap: every crossover <= actuator / factor
    match: {factor: 2.0, pairs: {vsc_nominal: avsc, adaptive_inverse: adaptive}}
    fixed: {duration_s: 10.0}
    laws:
      avsc:
        base: ../configs/fc1_avsc.yaml
        ranges: {controller.C2: [1, 100], controller.gamma: [0.1, 100]}   # log ranges
        why: "..."                # the ranges' justification (the law's docs)

For each law: ``budget`` points of a scrambled Sobol sequence (``scipy.stats.qmc.Sobol``, one
dimension per range, mapped to the log ranges; a list-valued key takes the value in every
entry), each flown on the nominal airframe and on the campaign's first ``draws`` draws, through
the sweep engine (one sweep file per law): ``budget x (1 + draws)`` runs for every law. Then,
per point (every quantity from those runs: the two selections below cost no further run):

- **per-axis bandwidth**: the highest loop-at-a-time gain crossover of each actuator channel
  (roll: delta_a, yaw: delta_r, pitch: delta_e) of the loop opened at the actuator inputs at
  t = 0 (:mod:`rcsim.experiments.margins`; above it ``|L| < 1``); the point is over the cap if
  any axis's bandwidth exceeds ``actuator_radps / factor``;
- **robust objective**: the ``quantile`` over the airframes of J = max(peak |phi - phi_ref|,
  peak |alpha - alpha_ref|, peak |beta|) (the campaign's measure);
- **feasible**: under the cap, and on every airframe the run completed, every deflection within
  the campaign's limit, and ``tv_delta_deg`` within the tuning's 80 deg (docs/tuning.md).

The chosen point minimises the robust objective among the feasible; points within 1 % of it are
equally good and the one with the lowest largest crossover is chosen (the gentlest). The same
choice without the cap is reported beside it (``uncapped``). A matched pair (``match.pairs``:
law -> reference) is a feasible point of the law and a feasible point of the reference whose
per-axis bandwidths are each within ``match.factor`` of each other, the pair with the best worse
robust objective of the two (:func:`matched_pair`; capped, and uncapped). The reference's point
of the pair is in general not its chosen one: the report names both points. The runs stop early
once a deflection exceeds twice the campaign's limit (:func:`rcsim.experiments.frontier.stopped`,
its tracking bound removed so that J is measured): such a point is infeasible either way.
"""

from __future__ import annotations

import contextlib
import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import Field, field_validator, model_validator

from ...base.clock import utc_now_iso
from ...base.errors import ConfigError, OutputWriteError
from ...base.schema import Model, PlainName
from ...base.validation import validate
from ...base.yamlio import read_yaml
from ...io.config import Config
from ...io.result import Status
from ...io.store import check_writable, code_provenance, write_bytes
from ..campaign import DEFLECTIONS, TRACKING, CampaignSpec, Success, draw, read_campaign_spec, succeeded
from ..frontier import MIN_RTOL, QUANTITIES, stopped
from ..frontier import RTOL as FRONTIER_RTOL  # the frontiers' default resolution
from ..sweeps.engine import run_sweep
from ..sweeps.plan import Axis, Plan, apply_fixed, points_of
from .plan import expand, load_base
from .report import gains_text
from .spec import TuningError

AXES = ("roll", "yaw", "pitch")
"""The axes, by actuator channel: delta_a, delta_r, delta_e."""
ACTUATOR_RADPS = 20.2
"""The default actuator bandwidth of a config's protocol: the F-16 model's first-order actuator
(Stevens & Lewis 2003; profiles/realistic.yaml, campaigns/fc1_protocol.yaml)."""
TV_MAX = 80.0
"""The tuning's activity bound (docs/tuning.md): twice the 41 deg of travel the maneuver needs."""
NEAR = 0.01


class Cap(Model):
    actuator_radps: float = Field(gt=0)
    factor: float = Field(1.0, gt=0)

    @property
    def radps(self) -> float:
        return self.actuator_radps / self.factor


class MatchSpec(Model):
    factor: float = Field(2.0, gt=1.0)
    pairs: dict[str, str] = Field(default_factory=dict)


class LawRanges(Model):
    base: str
    ranges: dict[str, list[float]] = Field(min_length=1)
    why: str = ""

    @field_validator("ranges")
    @classmethod
    def _log_ranges(cls, v: dict[str, list[float]]) -> dict[str, list[float]]:
        for key, pair in v.items():
            if len(pair) != 2:
                raise ValueError(f"{key}: a range is [low, high], got {pair}")
            lo, hi = pair
            if not 0 < lo < hi:
                raise ValueError(f"{key}: a log range needs 0 < low < high, got [{lo:g}, {hi:g}]")
        return v


class ProtocolSpec(Model):
    """A protocol file, validated."""

    name: PlainName | None = None
    description: str = ""
    seed: int = Field(0, ge=0)
    budget: int = Field(32, ge=2)
    campaign: str | None = Field(None, description="its success criterion and draws (none: the nominal "
                                 "airframe and the default criterion)")
    draws: int = Field(2, ge=0)
    quantile: float = Field(1.0, gt=0.0, le=1.0)
    cap: Cap
    match: MatchSpec = MatchSpec()
    fixed: dict[str, Any] = Field(default_factory=dict)
    realistic: str | None = Field(None, description="a hardware profile (relative to this file) under which "
                                  "the chosen points are flown again on the same airframes")
    frontiers: list[str] = Field(default_factory=lambda: list(QUANTITIES), description="the hardware "
                                 "frontiers found for each chosen point ([] : none)")
    frontier_rtol: float = Field(FRONTIER_RTOL, ge=MIN_RTOL, lt=1.0, description="the frontiers' resolution: "
                                 "a bisection stops when its ends are within a factor 1 + frontier_rtol")
    laws: dict[str, LawRanges] = Field(min_length=1)

    @field_validator("frontiers")
    @classmethod
    def _quantities(cls, v: list[str]) -> list[str]:
        for q in v:
            if q not in QUANTITIES:
                raise ValueError(f"unknown frontier quantity {q!r} ({', '.join(QUANTITIES)})")
        if len(set(v)) < len(v):
            raise ValueError(f"a frontier quantity given twice: {v} (each once)")
        return v

    @model_validator(mode="after")
    def _draws_need_a_campaign(self) -> ProtocolSpec:
        if self.campaign is None and self.draws:
            raise ValueError("draws: the draws are a campaign's; name the campaign (or draws: 0)")
        return self

    @field_validator("budget")
    @classmethod
    def _power_of_two(cls, v: int) -> int:
        if v & (v - 1):
            raise ValueError(f"a Sobol sample is balanced for a power of two points, got {v}")
        return v


def sobol_points(ranges: dict[str, list[float]], n: int, seed: int) -> list[dict[str, float]]:
    """``n`` scrambled Sobol points in the log ranges (one dimension per key, in order)."""
    from scipy.stats import qmc

    keys = list(ranges)
    u = qmc.Sobol(len(keys), scramble=True, seed=seed).random_base2(int(math.log2(n)))
    lo = np.log([ranges[k][0] for k in keys])
    hi = np.log([ranges[k][1] for k in keys])
    return [{k: float(v) for k, v in zip(keys, np.exp(lo + row * (hi - lo)), strict=True)} for row in u]


def crossovers(cfg: Config) -> tuple[float, float, float]:
    """Each axis's loop-at-a-time bandwidth (rad/s) at t = 0: its highest gain crossover
    (:attr:`rcsim.sim.margins.Classical.bandwidth_radps`; NaN where the loop has none)."""
    from ...sim.case import build_case
    from ...sim.linear import linearise
    from ..margins import loops_of

    case = build_case(cfg, "<protocol>")
    lo = loops_of(linearise(case, 0.0, case.y0), per_decade=20)
    return tuple(float(c.bandwidth_radps) for c in lo.classical)  # type: ignore[return-value]


@dataclass
class LawOutcome:
    """One law under the protocol: its points, their per-axis crossovers and robust objective,
    the feasible mask, the chosen index (None: nothing feasible), the runs it took."""

    label: str
    base: Config
    points: list[dict[str, float]]
    bandwidth: np.ndarray  # (n, 3)
    objective: np.ndarray  # (n,)
    feasible: np.ndarray
    success: np.ndarray  # (n,): fraction of the airframes on which the campaign criterion holds
    chosen: int | None
    runs: int
    sweep: Path
    uncapped_ok: np.ndarray | None = None
    uncapped: int | None = None
    matched: tuple[int, int] | None = None
    """The best matched pair (this law's point, the reference's), under the cap."""
    matched_to: str | None = None
    matched_uncapped: tuple[int, int] | None = None
    extra: dict = field(default_factory=dict)
    """Per chosen point: its margins and realistic-hardware success (:func:`evaluate_chosen`)."""

    def gains(self, i: int) -> dict[str, Any]:
        """Point ``i`` as config values (a scalar over a list-valued key fills every entry)."""
        return {k: expand(self.base, k, v) for k, v in self.points[i].items()}

    def config(self, i: int) -> Config:
        """The base config at point ``i``."""
        return self.base.with_updates(self.gains(i))


def _airframes(campaign: CampaignSpec | None, draws: int, aircraft) -> list[dict[str, float]]:
    """The nominal airframe (no overrides), then the first ``draws`` draws of ``campaign``."""
    if campaign is None:
        return [{}]
    return [{}] + [draw(campaign, i, aircraft).overrides(aircraft) for i in range(draws)]


def _choose(objective: np.ndarray, ok: np.ndarray, bandwidth: np.ndarray) -> int | None:
    idx = np.flatnonzero(ok)
    if not idx.size:
        return None
    best = float(np.min(objective[idx]))
    near = [i for i in idx if objective[i] <= best + NEAR * abs(best)]
    return int(min(near, key=lambda i: (float(np.nanmax(bandwidth[i])), float(objective[i]), i)))


def matched_pair(bw: np.ndarray, J: np.ndarray, ok: np.ndarray, bw_ref: np.ndarray, J_ref: np.ndarray,
                 ok_ref: np.ndarray, factor: float) -> tuple[int, int] | None:
    """The best matched pair ``(i, j)``: point ``i`` of a law and ``j`` of its reference, both
    feasible, every axis's crossover ratio within ``[1/factor, factor]``, minimising the worse
    of the two robust objectives (then the law's). None if no pair matches."""
    best, pair = None, None
    for i in np.flatnonzero(ok):
        for j in np.flatnonzero(ok_ref):
            ratio = bw[i] / bw_ref[j]
            if not np.all(np.isfinite(ratio)) or np.any(ratio > factor) or np.any(ratio < 1.0 / factor):
                continue
            key = (max(J[i], J_ref[j]), J[i], i, j)
            if best is None or key < best:
                best, pair = key, (int(i), int(j))
    return pair


def _configs(base: Config, point: dict[str, float], airframes: list[dict[str, float]], name: str,
             success: Success, source: str) -> list[Config]:
    cfg = base.with_updates({k: expand(base, k, v) for k, v in point.items()}, source)
    cfg = stopped(cfg, success).with_updates({"region.tracking_max_deg": None})  # J itself is ranked
    return [cfg.with_updates({"coefficient_overrides": {**cfg.coefficient_overrides, **over},
                              "name": f"{name}_air{j}"}, source) for j, over in enumerate(airframes)]


def check_range(base: Config, key: str, pair: list[float], source: str | Path, where: str) -> None:
    """Both ends of a range are values ``base`` takes at ``key`` (a list-valued key in every
    entry), else a :class:`~rcsim.experiments.tuning.spec.TuningError` at ``source``/``where``."""
    for v in pair:
        try:
            base.with_updates({key: expand(base, key, v)}, str(source))
        except ConfigError as exc:
            reason = "unknown config key" if exc.reason == "unknown key" else f"value {v:g}: {exc.reason}"
            raise TuningError(source, where, reason) from None


def load_protocol(path: str | Path) -> ProtocolSpec:
    """A protocol file, validated (one :class:`~rcsim.experiments.tuning.spec.TuningError`
    naming the file and key otherwise)."""
    p = Path(path)
    return validate(ProtocolSpec, read_yaml(p, TuningError, what="a protocol file"), str(p), TuningError)


def parse_ranges(over: dict[str, str]) -> dict[str, list[float]]:
    """``--over KEY=LOW:HIGH`` texts (:func:`rcsim.experiments.tuning.plan.parse_over`) -> log
    ranges; any other form (a grid's ``start:stop:log:n`` or a list of values) is an error naming
    the option: the protocol searches ranges, a grid is the grid procedure's (``--grid``)."""
    out = {}
    for key, text in over.items():
        parts = text.split(":")
        try:
            lo, hi = (float(x) for x in parts) if len(parts) == 2 else (None, None)
        except ValueError:
            lo = hi = None
        if lo is None or hi is None or not 0 < lo < hi:
            raise TuningError("--over", key, "the protocol searches a log range LOW:HIGH with 0 < LOW < "
                              f"HIGH, got {text!r} (a grid of values is the grid procedure: add --grid)")
        out[key] = [lo, hi]
    return out


def config_protocol(config: str | Path, ranges: dict[str, list[float]], *, budget: int = 32, seed: int = 0,
                    campaign: str | Path | None = None, draws: int = 0, cap_radps: float | None = None,
                    cap_factor: float = 2.0, frontiers: list[str] | None = None) -> ProtocolSpec:
    """The protocol of one config (``rcsim tune CONFIG --over KEY=LOW:HIGH``): its law alone over
    ``ranges``, ``budget`` Sobol points, on the nominal airframe and the first ``draws`` draws of
    ``campaign``, under the cap ``cap_radps / cap_factor`` (default actuator: the F-16 model's
    20.2 rad/s, as the shipped protocol). Paths are made absolute."""
    from ...io.config import load_config

    p = Path(config)
    cfg = load_config(p)  # a bad config is the config's error, not the protocol's
    for key, pair in ranges.items():
        check_range(cfg, key, pair, "--over", key)
    label = p.stem.replace("-", "_")
    data: dict[str, Any] = {
        "name": f"tune_{p.stem}", "description": f"the comparison protocol on {p.name}", "seed": seed,
        "budget": budget, "draws": draws,
        "cap": {"actuator_radps": ACTUATOR_RADPS if cap_radps is None else cap_radps, "factor": cap_factor},
        "campaign": None if campaign is None else str(Path(campaign).resolve()),
        "laws": {label: {"base": str(p.resolve()), "ranges": ranges}}}
    if frontiers is not None:
        data["frontiers"] = frontiers
    return validate(ProtocolSpec, data, "rcsim tune", TuningError)


def run_protocol(protocol: str | Path | ProtocolSpec, out_dir: str | Path,
                 overrides: dict[str, Any] | None = None, executor=None, force: bool = False,
                 resume: bool = False, configs_dir: str | Path | None = None, command: str = ""
                 ) -> dict[str, LawOutcome]:
    """Run a protocol (a file, or a spec whose paths are absolute) into ``out_dir`` (module
    docstring): ``sweep_<law>.h5``, ``frontiers.h5``, ``report.md``, ``report.json``,
    ``tuned.json`` (what each chosen config reproduces on the nominal airframe, for ``rcsim tune
    --check``) and ``<base>_protocol*.yaml`` per chosen point, in ``configs_dir`` (default
    ``out_dir``; neither inside the rcsim package). ``overrides`` (dotted keys: ``--set``,
    ``--profile``) apply to every run; ``command`` is written into the chosen configs' headers."""
    from .configs import outside_package

    if isinstance(protocol, ProtocolSpec):
        # a spec's paths are absolute (config_protocol); errors name the (first) law's config
        spec, p = protocol, Path(next(iter(protocol.laws.values())).base)
    else:
        p = Path(protocol)
        spec = load_protocol(p)
    campaign, cpath = None, None
    if spec.campaign is not None:
        cpath = (p.parent / spec.campaign).resolve()
        if not cpath.is_file():
            raise TuningError(p, "campaign", f"campaign file not found: {cpath}")
        campaign = read_campaign_spec(cpath)
    success = campaign.success if campaign is not None else Success()
    for law, ref in spec.match.pairs.items():
        for name in (law, ref):
            if name not in spec.laws:
                raise TuningError(p, "match.pairs", f"unknown law {name!r} (known: {', '.join(spec.laws)})")
    out_dir = Path(out_dir)
    cdir = Path(configs_dir) if configs_dir is not None else out_dir
    outside_package(out_dir, cdir)
    if resume and not force:
        _same_protocol(out_dir / "report.json", spec)
    if not (force or resume):
        for f in ("report.md", "report.json", "tuned.json", "frontiers.h5"):
            check_writable(out_dir / f, force)
        for law in spec.laws.values():  # every chosen config it may write, before the work
            for kind in KINDS:
                check_writable(cdir / f"{(p.parent / law.base).resolve().stem}_{kind}.yaml", force)
    check_writable(cdir, True, kind="directory")
    plans = {}
    for label, law in spec.laws.items():
        base_path = (p.parent / law.base).resolve()
        base = load_base(str(p), label, base_path, spec.fixed, overrides)
        for key, pair in law.ranges.items():
            check_range(base, key, pair, p, f"laws.{label}.ranges.{key}")
        from ...model.aircraft import flown_aircraft

        aircraft = flown_aircraft(base)
        airframes = _airframes(campaign, spec.draws, aircraft)
        points = sobol_points(law.ranges, spec.budget, spec.seed)
        configs = []
        for i, pt in enumerate(points):
            try:
                name = f"{spec.name or p.stem}_{label}_pt{i}"
                configs += _configs(base, pt, airframes, name, success, str(p))
            except ConfigError as exc:
                raise TuningError(p, f"laws.{label} (point {i})", f"{exc.key}: {exc.reason}") from None
        axes = (Axis("point", tuple(range(len(points))), "list"),
                Axis("airframe", tuple(range(len(airframes))), "list"))
        plan = Plan.build(name=f"{spec.name or p.stem}_{label}", description=f"protocol: {label}",
                          source=str(p),
                          base_path=base_path, base=base, spec=spec, mode="grid", axes=axes,
                          points=points_of(axes, "grid"), configs=configs)
        plans[label] = (plan, base, points, len(airframes), base_path)

    outcomes: dict[str, LawOutcome] = {}
    for label, (plan, base, points, n_air, _) in plans.items():
        sweep = out_dir / f"sweep_{label}.h5"
        records = run_sweep(plan, sweep, executor=executor, resume=resume, force=force).records
        n = len(points)
        J = np.full((n, n_air), np.nan)
        ok = np.ones(n, dtype=bool)
        good = np.zeros((n, n_air))
        for r in records:
            i, j = divmod(r.index, n_air)
            m = r.metrics
            completed = r.status is Status.COMPLETED
            J[i, j] = max(m[k] for k in TRACKING) if completed else math.inf
            good[i, j] = succeeded(r, success)
            if not (completed and max(m[k] for k in DEFLECTIONS) <= success.delta_limit_deg
                    and m["tv_delta_deg"] <= TV_MAX):
                ok[i] = False
        robust = np.quantile(np.nan_to_num(J, nan=math.inf, posinf=1e300), spec.quantile, axis=1)
        bw = np.array([crossovers(base.with_updates({k: expand(base, k, v) for k, v in pt.items()}))
                       for pt in points])
        under = np.all(np.nan_to_num(bw, nan=0.0) <= spec.cap.radps, axis=1)
        feasible = ok & under & np.isfinite(robust) & (robust < 1e300)
        unc = ok & np.isfinite(robust) & (robust < 1e300)
        outcomes[label] = LawOutcome(label, base, points, bw, robust, feasible, good.mean(axis=1),
                                     _choose(robust, feasible, bw), len(records), sweep, unc,
                                     _choose(robust, unc, bw))

    for law, ref in spec.match.pairs.items():
        o, r = outcomes[law], outcomes[ref]
        o.matched_to = ref
        for mask_o, mask_r, attr in ((o.feasible, r.feasible, "matched"), (o.uncapped_ok, r.uncapped_ok,
                                                                             "matched_uncapped")):
            setattr(o, attr, matched_pair(o.bandwidth, o.objective, mask_o, r.bandwidth, r.objective, mask_r,
                                          spec.match.factor))

    evaluate_chosen(outcomes, spec, p, campaign, overrides)
    report = chosen_frontiers(outcomes, spec, campaign, cpath, executor)
    started = time.time_ns()
    try:
        _write_outputs(outcomes, spec, report, plans, out_dir, cdir, overrides, p, command)
    except OutputWriteError as exc:  # the sweeps are kept; this call's other files go
        for path in (*(out_dir / f for f in ("frontiers.h5", "report.md", "report.json", "tuned.json")),
                     *(cdir / f"{stem}_{kind}.yaml" for stem in {b.stem for *_, b in plans.values()}
                       for kind in KINDS)):
            with contextlib.suppress(OSError):
                if path.stat().st_mtime_ns >= started:
                    path.unlink()
        reason = exc.reason.removesuffix("; nothing was written")
        raise OutputWriteError(exc.path, f"{reason}; the sweeps are kept in {out_dir}/sweep_*.h5 and "
                               "--resume writes the rest from them") from None
    return outcomes


def _write_outputs(outcomes: dict[str, LawOutcome], spec: ProtocolSpec, report, plans: dict, out_dir: Path,
                   cdir: Path, overrides: dict[str, Any] | None, p: Path, command: str) -> None:
    """:func:`run_protocol`'s files after the sweeps: frontiers.h5, the chosen configs,
    report.json, report.md and tuned.json."""
    from .check import EXPECTED_ATOL, EXPECTED_RTOL, measure
    from .configs import config_text, write_config

    if report is not None:
        from ..frontier import write_frontiers

        write_frontiers(report, out_dir / "frontiers.h5", force=True)
    else:  # no frontiers asked: an earlier run's file (--force, --resume) would misdescribe this one
        (out_dir / "frontiers.h5").unlink(missing_ok=True)
    stamp = {"created": utc_now_iso(), **code_provenance()}
    written = {}
    expected: dict[str, Any] = {}
    for label, o in outcomes.items():
        for kind, idx in zip(KINDS, (o.chosen, o.matched and o.matched[0], o.uncapped,
                                     o.matched_uncapped and o.matched_uncapped[0]), strict=True):
            if idx is None:
                continue
            _, _, _, _, base_path = plans[label]
            target = cdir / f"{base_path.stem}_{kind}.yaml"
            gains = o.gains(idx)
            text = config_text(base_path, {**spec.fixed, **(overrides or {}), **gains},
                               f"{o.label} chosen by the comparison protocol ({kind}) from {base_path.name}: "
                               f"{gains_text(o.points[idx])}", _header(spec, o, idx, kind, p, stamp, command),
                               cdir)
            write_config(target, text, o.config(idx), force=True)
            written[f"{label}:{kind}"] = str(target)
            expected[target.name] = {"law": label, "kind": kind, "base": base_path.name,
                                     "gains": o.points[idx],
                                     "metrics": {k: _plain(v) for k, v in measure(target).items()}}
    data = {"name": spec.name or p.stem, **stamp, "protocol": spec.model_dump(mode="json"),
            "cap_radps": spec.cap.radps, "written": written,
            "laws": {label: _law_json(o, spec) for label, o in outcomes.items()}}
    write_bytes(out_dir / "report.json", json.dumps(data, indent=1, default=_plain) + "\n", force=True)
    write_bytes(out_dir / "report.md", report_markdown(spec, outcomes, p), force=True)
    tuned = {"rtol": EXPECTED_RTOL, "atol": EXPECTED_ATOL, **stamp, "command": command, "configs": expected}
    write_bytes(out_dir / "tuned.json", json.dumps(tuned, indent=1, default=_plain) + "\n", force=True)


KINDS = ("protocol", "protocol_matched", "protocol_uncapped", "protocol_uncapped_matched")
"""The chosen configs a protocol writes per law: ``<base>_<kind>.yaml``."""


def _same_protocol(report: Path, spec: ProtocolSpec) -> None:
    """``--resume`` continues this protocol's own runs: an output directory whose report is of
    another protocol (other laws, ranges, budget, seed, ...) is refused, not overwritten."""
    if not report.exists():
        return
    try:
        held = json.loads(report.read_text())["protocol"]
    except (OSError, ValueError, KeyError, TypeError):
        raise TuningError(report, None, "not a protocol's report; pass --force to overwrite it") from None
    if held != json.loads(json.dumps(spec.model_dump(mode="json"))):
        raise TuningError(report, "protocol", "holds another protocol's results (--resume continues the "
                          "same one); pass --force to overwrite them")


CHOICES = ("capped", "uncapped")
"""The chosen points whose frontiers the protocol finds: under the cap and without it."""


def _choices(o: LawOutcome) -> dict[str, int]:
    return {what: idx for what, idx in zip(CHOICES, (o.chosen, o.uncapped), strict=True) if idx is not None}


def chosen_frontiers(outcomes: dict[str, LawOutcome], spec: ProtocolSpec, campaign: CampaignSpec | None,
                     campaign_path: Path | None, executor=None):
    """The hardware frontiers (:func:`rcsim.experiments.frontier.frontiers`: ``spec.frontiers``
    on the nominal airframe and on the protocol's draws) of every law's chosen points, capped and
    uncapped, labelled ``<law>_<choice>`` (one search where both choices are the same point);
    stored in ``o.extra[i]["frontiers"]``. None if ``spec.frontiers`` is empty or no point is
    searched.

    A point that meets the success criterion on none of the airframes with ideal hardware (the
    protocol's own runs) is not searched: under the frontiers' assumption that worse hardware
    never helps, it fails at every value (its entries say ``"fails with ideal hardware"``)."""
    from ..frontier import frontiers

    if not spec.frontiers:
        return None
    configs, where = {}, {}
    for o in outcomes.values():
        for what, idx in _choices(o).items():
            if o.success[idx] == 0.0:
                o.extra.setdefault(idx, {})["frontiers"] = {
                    q: {"nominal": None, "nominal_failing": None, "draws": None, "draws_failing": None,
                        "status": "fails with ideal hardware"} for q in spec.frontiers}
                continue
            where.setdefault((o.label, idx), f"{o.label}_{what}")
            configs[where[(o.label, idx)]] = o.config(idx)
    if not configs:
        return None
    report = frontiers(configs, spec.frontiers, campaign=campaign,
                       campaign_path=None if campaign_path is None else str(campaign_path),
                       n_draws=spec.draws, rtol=spec.frontier_rtol, executor=executor)
    found = {(f.label, f.quantity): f for f in report.frontiers}
    for (label, idx), name in where.items():
        entries = {}
        for q in spec.frontiers:
            f = found[(name, q)]
            entries[q] = {"nominal": f.nominal.value, "nominal_failing": f.nominal.failing,
                          "draws": None if f.draws is None else f.draws.value,
                          "draws_failing": None if f.draws is None else f.draws.failing}
        outcomes[label].extra.setdefault(idx, {})["frontiers"] = entries
    return report


def _header(spec: ProtocolSpec, o: LawOutcome, idx: int, kind: str, path: Path, stamp: dict,
            command: str) -> list[str]:
    """The comment lines above a chosen config: the protocol, the choice, the command, the date."""
    from .report import _commit, _wrap

    cap = "without the cap" if "uncapped" in kind else f"under the per-axis cap {spec.cap.radps:.4g} rad/s"
    text = (f"Chosen by the comparison protocol ({path.name}, docs/tuning.md) {cap}"
            + (f", matched to {o.matched_to} on every axis" if kind.endswith("matched") else "")
            + f": point {idx} of {spec.budget} Sobol points (seed {spec.seed}); robust J = "
            f"{o.objective[idx]:.4g} deg, the worst of {1 + spec.draws} airframes; per-axis crossovers "
            f"(roll, yaw, pitch) {', '.join(f'{b:.4g}' for b in o.bandwidth[idx])} rad/s.")
    return [*_wrap(text), f"Command: {command or '(the Python API)'}",
            f"Date: {stamp['created']}; rcsim {stamp['rcsim_version']}, {_commit(stamp)}."]


def _plain(v):
    if isinstance(v, float | np.floating):
        return None if not math.isfinite(float(v)) else float(v)
    return str(v)


def evaluate_chosen(outcomes: dict[str, LawOutcome], spec: ProtocolSpec, path: Path,
                    campaign: CampaignSpec | None,
                    overrides: dict[str, Any] | None) -> None:
    """Per chosen point (capped, uncapped, matched): its margins at t = 0 (per-axis phase and
    delay margins, the same-delay margin, the disk margin) and, with ``realistic``, how many of
    the airframes it succeeds on under that profile (runs through the engine's ``run_point``)."""
    from ...io.profile import load_profile, profile_overrides
    from ...model.aircraft import flown_aircraft
    from ...sim.case import build_case
    from ...sim.linear import linearise
    from ..margins import loops_of
    from ..sweeps.engine import run_point

    success = campaign.success if campaign is not None else Success()
    prof = None
    if spec.realistic is not None:
        ppath = (path.parent / spec.realistic).resolve()
        prof = profile_overrides(load_profile(ppath)[0])
    for o in outcomes.values():
        o.extra = {}
        wanted = {o.chosen, o.uncapped, *(m[0] for m in (o.matched, o.matched_uncapped) if m is not None)}
        for i in sorted(x for x in wanted if x is not None):
            cfg = o.config(i)
            case = build_case(cfg, "<protocol>")
            lo = loops_of(linearise(case, 0.0, case.y0), per_decade=20)
            classical = lo.classical
            info: dict[str, Any] = {
                "phase_margin_deg": dict(zip(AXES, (c.phase_margin_deg for c in classical), strict=True)),
                "delay_margin_s": dict(zip(AXES, (c.delay_margin_s for c in classical), strict=True)),
                "same_delay_margin_s": lo.uniform_delay_s, "disk_alpha": lo.disk.alpha,
                "disk_gain_margin_db": lo.disk.gain_margin_db,
                "disk_phase_margin_deg": lo.disk.phase_margin_deg}
            if prof is not None:
                real = apply_fixed(cfg, prof, "realistic", "", TuningError)
                aircraft = flown_aircraft(real)
                airframes = _airframes(campaign, spec.draws, aircraft)
                ok = 0
                for j, over in enumerate(airframes):
                    overrides = {**real.coefficient_overrides, **over}
                    run = stopped(real.with_updates({"coefficient_overrides": overrides,
                                                     "name": f"{o.label}_pt{i}_realistic{j}"}),
                                  success)
                    ok += succeeded(run_point(0, run), success)
                info["realistic_success"] = f"{ok} of {len(airframes)}"
            o.extra[i] = info


def _point_json(o: LawOutcome, i: int | None) -> dict | None:
    if i is None:
        return None
    return {"index": i, "gains": o.points[i], "robust_objective_deg": float(o.objective[i]),
            "bandwidth_radps": dict(zip(AXES, map(float, o.bandwidth[i]), strict=True)),
            "success_fraction": float(o.success[i]), **getattr(o, "extra", {}).get(i, {})}


def _law_json(o: LawOutcome, spec: ProtocolSpec) -> dict:
    return {"runs": o.runs, "points": len(o.points), "feasible": int(o.feasible.sum()),
            "under_cap": int(np.all(np.nan_to_num(o.bandwidth, nan=0.0) <= spec.cap.radps, axis=1).sum()),
            "chosen": _point_json(o, o.chosen), "matched_to": o.matched_to,
            "matched": None if o.matched is None else {"law": _point_json(o, o.matched[0]), "reference_index":
                                                        o.matched[1]},
            "uncapped": _point_json(o, o.uncapped),
            "matched_uncapped": None if o.matched_uncapped is None else {
                "law": _point_json(o, o.matched_uncapped[0]), "reference_index": o.matched_uncapped[1]},
            "ranges": {k: list(v) for k, v in spec.laws[o.label].ranges.items()},
            "why": spec.laws[o.label].why}


def _point_cells(o, i: int) -> str:
    """Point ``i`` of a law's outcome ``o`` as report cells: gains, robust J, per-axis
    crossovers, airframes succeeding."""
    gains = ", ".join(f"{k.removeprefix('controller.')} {v:.4g}" for k, v in o.points[i].items())
    bw = " / ".join(f"{b:.4g}" for b in o.bandwidth[i])
    return f"{gains} | {o.objective[i]:.4g} | {bw} | {100 * o.success[i]:.0f} %"


FRONTIER_UNITS = {"sample_rate_hz": ("lowest sample rate", "Hz", 1.0),
                  "delay_s": ("largest delay", "ms", 1e3),
                  "actuator_bandwidth_radps": ("slowest actuator", "rad/s", 1.0)}
"""How the report and the console show each frontier quantity: its name, unit and scale."""


def _frontier_cell(entry: dict, keys: tuple[str, str], scale: float) -> str:
    """One frontier as a cell: the last passing value, or where it lies beyond the bracket."""
    value, failing = entry[keys[0]], entry[keys[1]]
    if "status" in entry:
        return entry["status"]
    if value is None:
        return "fails even at the easy end"
    if failing is None:
        return "passes even at the hard end"
    return f"{scale * value:.4g}"


def frontier_lines(spec: ProtocolSpec, outcomes: dict[str, LawOutcome]) -> list[str]:
    """The report's table of the chosen points' hardware frontiers (nominal airframe / every
    draw): the lowest sample rate (Hz), the largest delay (ms), the slowest actuator (rad/s)."""
    units = {q: (f"{name} ({unit})", scale) for q, (name, unit, scale) in FRONTIER_UNITS.items()}
    which = "nominal / every draw" if spec.draws else "nominal airframe"
    lines = ["", f"## The chosen points' hardware frontiers ({which}; `rcsim frontier`, in frontiers.h5)", "",
             "| law | choice | " + " | ".join(units[q][0] for q in spec.frontiers) + " |",
             "|---|---|" + "---|" * len(spec.frontiers)]
    for label, o in outcomes.items():
        for what, idx in _choices(o).items():
            fr = o.extra.get(idx, {}).get("frontiers")
            if fr is None:
                continue
            cells = []
            for q in spec.frontiers:
                cell = _frontier_cell(fr[q], ("nominal", "nominal_failing"), units[q][1])
                if spec.draws and "status" not in fr[q]:
                    cell += " / " + _frontier_cell(fr[q], ("draws", "draws_failing"), units[q][1])
                cells.append(cell)
            lines.append(f"| {label} | {what} | " + " | ".join(cells) + " |")
    lines.append("")
    lines.append("Bisection brackets: " + "; ".join(
        f"{q} {QUANTITIES[q].bracket[0]:g}-{QUANTITIES[q].bracket[1]:g} {QUANTITIES[q].unit}"
        for q in spec.frontiers) + ".")
    return lines


def report_markdown(spec: ProtocolSpec, outcomes: dict[str, LawOutcome], path: Path) -> str:
    """The protocol's report: the procedure, then per law the runs, the choice, its per-axis
    bandwidths and success, and the matched pairs' per-axis ratios."""
    lines = [f"# Comparison protocol {spec.name or path.stem}", "", spec.description, "",
             f"Every law: {spec.budget} scrambled Sobol points (seed {spec.seed}) over its log ranges, "
             f"each flown on the nominal airframe"
             + (f" and the first {spec.draws} draws of {spec.campaign}" if spec.draws else "") + ": "
             f"{spec.budget * (1 + spec.draws)} runs per law. Robust objective: "
             + ("the worst" if spec.quantile == 1.0 else f"the {spec.quantile:g} quantile") +
             " of J over the airframes. Per-axis cap: every loop-at-a-time crossover <= "
             f"{spec.cap.radps:.4g} rad/s "
             f"(actuator {spec.cap.actuator_radps:g} rad/s / {spec.cap.factor:g}). Matched: every axis "
             f"within a "
             f"factor {spec.match.factor:g}.", "",
             "| law | runs | feasible / points | under the cap | chosen gains | robust J (deg) | roll / "
             "yaw / pitch "
             "crossover (rad/s) | airframes succeeding |", "|---|---|---|---|---|---|---|---|"]
    for label, o in outcomes.items():
        under = int(np.all(np.nan_to_num(o.bandwidth, nan=0.0) <= spec.cap.radps, axis=1).sum())
        if o.chosen is None:
            lines.append(f"| {label} | {o.runs} | 0 / {len(o.points)} | {under} | none feasible | | | |")
            continue
        lines.append(f"| {label} | {o.runs} | {int(o.feasible.sum())} / {len(o.points)} | {under} | "
                     f"{_point_cells(o, o.chosen)} |")
    lines += ["", "## Without the cap (the same runs)", "",
              "| law | feasible / points | chosen gains | robust J (deg) | roll / yaw / pitch crossover "
              "(rad/s) | "
              "airframes succeeding |", "|---|---|---|---|---|---|"]
    for label, o in outcomes.items():
        if o.uncapped is None:
            lines.append(f"| {label} | 0 / {len(o.points)} | none feasible | | | |")
            continue
        lines.append(f"| {label} | {int(o.uncapped_ok.sum())} / {len(o.points)} | "
                     f"{_point_cells(o, o.uncapped)} |")
    lines += ["", "## The chosen points' margins at t = 0 and under realistic hardware", "",
              "| law | choice | PM roll / yaw / pitch (deg) | delay margin roll / yaw / pitch (ms) "
              "| same delay (ms) | disk alpha (GM dB, PM deg) | realistic hardware: airframes succeeding |",
              "|---|---|---|---|---|---|---|"]
    for label, o in outcomes.items():
        for what, idx in (("capped", o.chosen), ("uncapped", o.uncapped)):
            info = o.extra.get(idx) if idx is not None else None
            if info is None:
                continue
            pm = " / ".join(f"{info['phase_margin_deg'][a]:.3g}" for a in AXES)
            dm = " / ".join(f"{1e3 * info['delay_margin_s'][a]:.3g}" for a in AXES)
            lines.append(f"| {label} | {what} | {pm} | {dm} | {1e3 * info['same_delay_margin_s']:.3g} | "
                         f"{info['disk_alpha']:.3g} ({info['disk_gain_margin_db']:.3g}, "
                         f"{info['disk_phase_margin_deg']:.3g}) | "
                         f"{info.get('realistic_success', 'not run')} |")
    if spec.frontiers:
        lines += frontier_lines(spec, outcomes)
    if spec.match.pairs:
        lines += ["", "## Matched pairs", ""]
    for label, o in outcomes.items():
        if o.matched_to is None:
            continue
        r = outcomes[o.matched_to]
        for what, pair in (("capped", o.matched), ("uncapped", o.matched_uncapped)):
            if pair is None:
                lines.append(f"- {label} with {o.matched_to} ({what}): no feasible pair within the "
                             f"factor on every "
                             "axis")
                continue
            idx, ref_idx = pair
            ratio = o.bandwidth[idx] / r.bandwidth[ref_idx]
            lines.append(f"- {label} point {idx} with {o.matched_to} point {ref_idx} ({what}): robust J "
                         f"{o.objective[idx]:.4g} vs {r.objective[ref_idx]:.4g} deg, airframes succeeding "
                         f"{100 * o.success[idx]:.0f} vs {100 * r.success[ref_idx]:.0f} %; crossovers "
                         f"(roll, yaw, "
                         f"pitch) {' / '.join(f'{b:.4g}' for b in o.bandwidth[idx])} vs "
                         f"{' / '.join(f'{b:.4g}' for b in r.bandwidth[ref_idx])} rad/s, ratios "
                         f"{', '.join(f'{x:.3g}' for x in ratio)}")
    lines += ["", "## Ranges", ""]
    for label, law in spec.laws.items():
        rng = ", ".join(f"{k.removeprefix('controller.')} [{lo:g}, {hi:g}]"
                        for k, (lo, hi) in law.ranges.items())
        lines.append(f"- **{label}**: {rng}. {law.why}")
    return "\n".join(lines) + "\n"


__all__ = ["AXES", "FRONTIER_UNITS", "Cap", "LawOutcome", "ProtocolSpec", "chosen_frontiers",
           "config_protocol",
           "crossovers", "load_protocol", "parse_ranges", "report_markdown", "run_protocol", "sobol_points"]
