"""Running a tuning: every law's sweep through the sweep engine, the selection, the matched
choice, then the tuned configs, the report and the figures.

:func:`tune` does it all; the pieces it joins are pure (:func:`landscape_of`,
:func:`rcsim.experiments.tuning.select.select`, :mod:`.report`) apart from the sweeps and the
writes at the end. Nothing but the sweep files is written before every law has been chosen.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ...base.clock import utc_now_iso
from ...base.errors import SweepError
from ...io.result import Status
from ...io.store import check_writable, code_provenance, write_bytes
from ...plotting.tuning import GridAxis, Panel, landscape_figure
from ..sweeps.engine import SweepOutcome, run_point, run_sweep
from ..sweeps.journal import Journal
from ..sweeps.plan import Plan
from ..sweeps.records import RunRecord
from . import report
from .check import EXPECTED_ATOL, EXPECTED_RTOL
from .configs import config_text, outside_package, write_config
from .outcome import LawResult, Matched, TuningOutcome
from .plan import LawPlan, expand
from .select import STIFFNESS, Landscape, NoFeasiblePointError, Procedure, band, select
from .spec import TuningSpec

CHECKED = ("phi_err_peak_deg", "alpha_err_peak_deg", "beta_peak_abs_deg", "delta_a_peak_abs_deg",
           "delta_r_peak_abs_deg", "delta_e_peak_abs_deg", "phi_err_rms_deg", "alpha_err_rms_deg",
           "effort_deg2s", "tv_delta_deg", STIFFNESS)
"""What ``tuned.json`` records of each tuned config and ``--check`` compares (the objective's and
constraints' quantities and a few more; not the sample-quantised times and switch rates)."""

Execute = Callable[[Plan, Path, Any, bool, bool], SweepOutcome]


def landscape_of(plan: Plan, records: Sequence[RunRecord]) -> Landscape:
    """The landscape of a finished sweep: its points, every metric and the stiffness."""
    names = [a.key for a in plan.axes]
    metrics = {q: [r.metrics[q] for r in records] for q in records[0].metrics} if records else {}
    metrics[STIFFNESS] = [r.stiffness_per_s for r in records]
    return Landscape.from_columns(names, plan.shape, {k: [p[k] for p in plan.points] for k in names}, metrics,
                                  [r.status is Status.COMPLETED for r in records])


def _values(record: RunRecord) -> dict[str, float]:
    return {**record.metrics, STIFFNESS: record.stiffness_per_s}


def _default_execute(plan: Plan, path: Path, executor: Any, resume: bool, force: bool) -> SweepOutcome:
    return run_sweep(plan, path, executor=executor, resume=resume, force=force)


def tuned_paths(law: LawPlan, where: Path) -> dict[str, Path]:
    """Where the law's tuned (and matched) configs go: ``<stem>_tuned.yaml`` (and
    ``<stem>_matched.yaml``) in ``where`` (the output directory, or ``--configs-dir``)."""
    out = {"tuned": where / f"{law.base_path.stem}_tuned.yaml"}
    if law.match is not None:
        out["matched"] = where / f"{law.base_path.stem}_matched.yaml"
    return out


def _match(law: LawPlan, procedure: Procedure, reference: LawResult, primary: tuple[Path, Landscape],
           sweep: Callable[[Plan, Path], SweepOutcome], out_dir: Path) -> Matched:
    m = law.match
    assert m is not None
    s_ref = reference.selection.chosen.values[STIFFNESS]
    if law.matched is not None:
        path = out_dir / f"sweep_{law.label}_matched.h5"
        land = landscape_of(law.matched, sweep(law.matched, path).records)
    else:
        path, land = primary
    if not math.isfinite(s_ref):
        return Matched(m.reference, s_ref, m.factor, path, land, None,
                       f"the reference {m.reference} has no stiffness estimate (its stiffness_per_s is NaN)")
    try:
        sel = select(land, procedure, extra=(band(s_ref, m.factor),), what=f"{law.label} (matched)")
    except NoFeasiblePointError as exc:
        return Matched(m.reference, s_ref, m.factor, path, land, None, str(exc))
    return Matched(m.reference, s_ref, m.factor, path, land, sel)


def _updates(law: LawPlan, point: dict[str, Any]) -> dict[str, Any]:
    """The keys a tuned config sets: the tuning's ``fixed`` ones, then the chosen gains."""
    return {**dict(law.fixed), **{k: expand(law.base, k, v) for k, v in point.items()}}


def _axes(plan: Plan) -> tuple[GridAxis, ...]:
    return tuple(GridAxis(a.label, np.asarray(a.values), a.spacing == "log") for a in plan.axes)


def _keep(plan: Plan, among: Sequence[int]) -> tuple[int, ...]:
    varied = [i for i in among if len(plan.axes[i].values) > 1]
    varied = varied or list(among[:1])
    return tuple(sorted(sorted(varied, key=lambda i: -len(plan.axes[i].values))[:2]))


def panels_of(result: LawResult, procedure: Procedure) -> list[Panel]:
    """The landscape panels of one law: its free gains (chosen, runner-up and a matched point
    on them starred), and for a match over extra keys the objective along those keys at the
    matched point."""
    law, sel = result.law, result.selection
    J = procedure.objective.of(result.landscape.values)
    marks = {"chosen": sel.chosen.index}
    if sel.runner_up is not None:
        marks["runner-up"] = sel.runner_up.index
    mt = result.matched
    if mt is not None and mt.selection is not None and law.matched is None:
        marks["matched"] = mt.selection.chosen.index
    panels = [Panel(title=f"{law.label}: {law.base_path.name}", axes=_axes(law.plan), shape=law.plan.shape,
                    objective=J, feasible=sel.feasible, keep=_keep(law.plan, range(len(law.plan.axes))),
                    at=sel.chosen.index, objective_label=f"{procedure.objective.label} (deg)",
                    stiffness=result.landscape.values[STIFFNESS], marks=marks)]
    if mt is not None and law.matched is not None and mt.selection is not None:
        n_free = len(law.free)
        plan = law.matched
        Jm = procedure.objective.of(mt.landscape.values)
        panels.append(Panel(
            title=f"{law.label}, matched to {mt.reference}", axes=_axes(plan), shape=plan.shape, objective=Jm,
            feasible=mt.selection.feasible, keep=_keep(plan, range(n_free, len(plan.axes))),
            at=mt.selection.chosen.index, objective_label=f"{procedure.objective.label} (deg)",
            stiffness=mt.landscape.values[STIFFNESS], marks={"matched": mt.selection.chosen.index},
            infeasible_label="infeasible or outside the band"))
    return panels


def tune(spec: TuningSpec, laws: Sequence[LawPlan], out_dir: str | Path, *,
         configs_dir: str | Path | None = None, executor: Any = None, resume: bool = False,
         force: bool = False, execute: Execute | None = None, command: str = "", source: str = ""
         ) -> TuningOutcome:
    """Tune every law of ``laws`` (planned from ``spec``) into ``out_dir``: ``sweep_<law>.h5``
    (and ``sweep_<law>_matched.h5``), ``report.md``, ``report.json``, ``tuned.json``,
    ``landscape_<law>.png``, ``landscapes.png``; tuned configs in ``out_dir`` (or in
    ``configs_dir``). Neither may lie inside the rcsim package (whose ``data/configs`` a
    checkout's ``configs/`` links to): tuning never rewrites the shipped configs; a tuned config
    is shipped by copying it there, a reviewed act.

    Refuses before running anything to overwrite a report, a sweep file or a tuned config, or to
    discard an interrupted sweep's journal, without ``force`` (``resume`` continues the sweeps and
    rewrites the reports). A law without a feasible point
    is a :class:`~rcsim.experiments.tuning.select.NoFeasiblePointError`, raised after the sweeps.
    """
    out_dir = Path(out_dir)
    cdir = Path(configs_dir) if configs_dir is not None else out_dir
    outside_package(out_dir, cdir)
    targets = {law.label: tuned_paths(law, cdir) for law in laws}
    if not (resume or force):
        sweeps = [out_dir / f"sweep_{law.label}.h5" for law in laws]
        sweeps += [out_dir / f"sweep_{law.label}_matched.h5" for law in laws if law.matched is not None]
        for p in sweeps:
            if Journal(p).exists():
                raise SweepError(p, None, f"an interrupted sweep's journal is in {Journal(p).dir}; "
                                 "pass --resume to continue it or --force to start over")
        for p in (out_dir / "report.json", out_dir / "report.md", out_dir / "tuned.json", *sweeps,
                  *(p for t in targets.values() for p in t.values())):
            check_writable(p, force)
    run = execute or _default_execute
    procedure = spec.procedure()

    def sweep(plan: Plan, path: Path) -> SweepOutcome:
        return run(plan, path, executor, resume, force)

    results: dict[str, LawResult] = {}
    for law in laws:
        path = out_dir / f"sweep_{law.label}.h5"
        outcome = sweep(law.plan, path)
        land = landscape_of(law.plan, outcome.records)
        sel = select(land, procedure, what=law.label)
        shipped = run_point(-1, law.base.with_updates({"name": f"{law.base_path.stem}_shipped"}))
        matched = None
        if law.match is not None:
            matched = _match(law, procedure, results[law.match.reference], (path, land), sweep, out_dir)
        results[law.label] = LawResult(law, path, land, sel, shipped, matched)

    created = utc_now_iso()
    stamp = {"created": created, **code_provenance(), "command": command}
    written: dict[str, Path] = {}
    tuned: dict[str, Any] = {}
    for label, res in results.items():
        choices = [("tuned", res.selection, None)]
        if res.matched is not None and res.matched.selection is not None and not report.same_as_tuned(res):
            choices.append(("matched", res.matched.selection, res.matched))
        for kind, sel, mt in choices:
            plan = res.law.plan if mt is None or res.law.matched is None else res.law.matched
            target = targets[label][kind]
            text = config_text(res.law.base_path, _updates(res.law, sel.chosen.point),
                               report.tuned_description(res, kind, sel),
                               report.config_header(res, kind, sel, procedure, stamp, source), target.parent)
            write_config(target, text, plan.configs[sel.chosen.index], force=True)
            written[f"{label}:{kind}"] = target
            tuned[target.name] = {"law": label, "kind": kind, "base": res.law.base_path.name,
                                  "gains": sel.chosen.point, "objective": sel.chosen.objective,
                                  "metrics": {k: report.finite(sel.chosen.values[k]) for k in CHECKED}}
    figures = []
    all_panels = []
    for label, res in results.items():
        panels = panels_of(res, procedure)
        all_panels += panels
        figures.append(landscape_figure(panels, out_dir / f"landscape_{label}.png"))
    title = f"tuning {spec.name or ''}: {procedure.objective.definition} (x: infeasible)"
    figures.append(landscape_figure(all_panels, out_dir / "landscapes.png", ncols=3, suptitle=title))
    data = report.report_data(spec, procedure, results, written, stamp, source)
    tuned_data = {"rtol": EXPECTED_RTOL, "atol": EXPECTED_ATOL, **stamp, "configs": tuned}
    rj = write_bytes(out_dir / "report.json", json.dumps(data, indent=1) + "\n", force=True)
    tj = write_bytes(out_dir / "tuned.json", json.dumps(tuned_data, indent=1) + "\n", force=True)
    md = write_bytes(out_dir / "report.md",
                     report.report_markdown(spec, procedure, results, written, stamp, source), force=True)
    return TuningOutcome(tuple(results.values()), md, rj, tj, written, tuple(figures))


__all__ = ["CHECKED", "EXPECTED_ATOL", "EXPECTED_RTOL", "LawResult", "Matched", "TuningOutcome",
           "landscape_of", "panels_of", "tune", "tuned_paths"]
