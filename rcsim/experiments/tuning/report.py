"""The words and tables of a tuning: the report (markdown and JSON), a tuned config's header
comment and description. Pure functions of the outcome (no runs, no files)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ...base.dotted import get_dotted
from .outcome import LawResult
from .select import PREFER_DIGITS, STIFFNESS, Procedure, Selection
from .spec import TuningSpec


def finite(v: Any) -> float | None:
    """``v`` as a float, None if it is not finite (JSON has no NaN)."""
    return float(v) if isinstance(v, int | float) and math.isfinite(v) else None


def fmt(v: Any) -> str:
    if v is None:
        return "-"
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def gains_text(point: Mapping[str, Any]) -> str:
    """``K = 5623, Gamma_s = 1`` (the ``controller.`` prefix dropped)."""
    return ", ".join(f"{k.removeprefix('controller.')} = {fmt(v)}" for k, v in point.items())


def procedure_text(procedure: Procedure) -> str:
    """The procedure in one sentence."""
    cons = "; ".join(c.full_text for c in procedure.constraints)
    prefer = ", then ".join(procedure.prefer) or "the objective"
    return (f"minimise {procedure.objective.definition} subject to: the run completed; {cons}. Points within "
            f"{100 * procedure.near_optimal:g} % of the best feasible objective are equally good; among them "
            f"the smallest {prefer} (to {PREFER_DIGITS} significant digits) is chosen")


def same_as_tuned(res: LawResult) -> bool:
    """Whether the matched choice is the tuned point itself (then no second config is written)."""
    mt = res.matched
    return (mt is not None and mt.selection is not None and res.law.matched is None
            and mt.selection.chosen.index == res.selection.chosen.index)


def _band_text(res: LawResult) -> str:
    mt = res.matched
    lo, hi = mt.band
    return (f"{STIFFNESS} within a factor {mt.factor:g} of {mt.reference}'s {mt.reference_stiffness:.4g} 1/s "
            f"({lo:.4g} to {hi:.4g} 1/s)")


def tuned_description(res: LawResult, kind: str, sel: Selection) -> str:
    """The tuning file's description of the law (else the base config's), what was chosen, how."""
    base = res.law.spec.description or res.law.base.description or res.law.base_path.stem
    word = "chosen" if kind == "tuned" else f"at {res.matched.reference}'s z2-loop bandwidth"
    return f"{base} ({word}: {gains_text(sel.chosen.point)}; rcsim tune, docs/tuning.md)"


def _wrap(text: str, width: int = 100) -> list[str]:
    lines, cur = [], ""
    for w in text.split(" "):
        if cur and len(cur) + 1 + len(w) > width:
            lines.append(cur)
            cur = "  " + w
        else:
            cur = f"{cur} {w}" if cur else w
    return [*lines, cur]


def fixed_text(res: LawResult) -> str:
    """The structural keys held at the base config's values."""
    return ", ".join(f"{k} {v}" for k, v in res.law.fixed_structure().items()) or "(none)"


def _margins(sel: Selection) -> str:
    return "; ".join(f"{label} {fmt(v)} (margin {fmt(m)})" for label, _, v, m in sel.chosen.constraints)


def config_header(res: LawResult, kind: str, sel: Selection, procedure: Procedure, stamp: Mapping[str, Any],
                  source: str) -> list[str]:
    """The comment lines above a tuned config: what was tuned how, the choice, the command, the date."""
    law, c = res.law, sel.chosen
    what = "free gains" if kind == "tuned" else "matched"
    lines = [f"Tuned by rcsim tune from {law.base_path.name} ({what}: {', '.join(c.point)}) on the nominal "
             "airframe of the base config; docs/tuning.md.",
             f"Procedure{f' ({source})' if source else ''}: {procedure_text(procedure)}."]
    if kind == "matched":
        lines.append(f"Matched z2-loop bandwidth: also {_band_text(res)}.")
    lines += [f"Chosen: {gains_text(c.point)}: {procedure.objective.label} = {fmt(c.objective)} deg; "
              f"{_margins(sel)}; {STIFFNESS} {fmt(c.values[STIFFNESS])} 1/s.",
              f"Held at the base config's values: {fixed_text(res)}."]
    wrapped = [line for text in lines for line in _wrap(text)]
    return [*wrapped, f"Command: {stamp.get('command') or '(the Python API)'}",  # one line: copy and paste it
            f"Date: {stamp['created']}; rcsim {stamp['rcsim_version']}, {_commit(stamp)}."]


def _objective(procedure: Procedure, values: Mapping[str, float]) -> float:
    return float(procedure.objective.of({q: np.array([v]) for q, v in values.items()})[0])


def shipped(res: LawResult, procedure: Procedure) -> dict[str, Any]:
    """The base config's own gains and their numbers (the untuned law)."""
    r = res.shipped
    values = {**r.metrics, STIFFNESS: r.stiffness_per_s}
    dump = res.law.base.model_dump(mode="json")
    return {"gains": {a.key: get_dotted(dump, a.key, None) for a in res.law.free}, "status": r.status.value,
            "objective": finite(_objective(procedure, values)),
            "values": {k: finite(v) for k, v in values.items()}}


def _matched_data(res: LawResult, written: Mapping[str, Path]) -> dict[str, Any]:
    mt, law = res.matched, res.law
    return {"reference": mt.reference, "reference_stiffness_per_s": finite(mt.reference_stiffness),
            "factor": mt.factor, "band_per_s": [finite(b) for b in mt.band], "sweep_file": str(mt.sweep_path),
            "vary": dict(law.match.vary) if law.match else {}, "same_as_tuned": same_as_tuned(res),
            "selection": None if mt.selection is None else mt.selection.to_dict(), "reason": mt.reason,
            "config": str(written.get(f"{res.label}:matched", ""))}


def report_data(spec: TuningSpec, procedure: Procedure, results: Mapping[str, LawResult],
                written: Mapping[str, Path], stamp: Mapping[str, Any], source: str) -> dict[str, Any]:
    """``report.json``: the procedure, and per law the grid, the choice, the runner-up, the
    shipped gains' numbers, the matched choice, the files."""
    laws: dict[str, Any] = {}
    for label, res in results.items():
        law = res.law
        laws[label] = {
            "base": str(law.base_path), "sweep_file": str(res.sweep_path),
            "free": {a.key: {"values": list(a.values), "spacing": a.spacing} for a in law.free},
            "held": law.fixed_structure(), "shipped": shipped(res, procedure), **res.selection.to_dict(),
            "tuned_config": str(written.get(f"{label}:tuned", "")),
            **({"matched": _matched_data(res, written)} if res.matched is not None else {}),
        }
    constraints = [{"constraint": c.full_text, "why": c.why} for c in procedure.constraints]
    return {"format": "rcsim-tuning/1", "name": spec.name, "description": spec.description, "source": source,
            **stamp, "fixed": dict(spec.fixed),
            "procedure": {**procedure.model_dump(mode="json"), "text": procedure_text(procedure),
                          "constraints_text": constraints},
            "laws": laws}


def _grid(res: LawResult) -> str:
    return ", ".join(f"{a.label} {fmt(a.values[0])}..{fmt(a.values[-1])} ({len(a.values)} {a.spacing})"
                     for a in res.law.free)


def _row(*cells: str) -> str:
    """A markdown table row; a ``|`` inside a cell is escaped."""
    return "| " + " | ".join(str(c).replace("|", "\\|") for c in cells) + " |"


def _results_table(procedure: Procedure, results: Mapping[str, LawResult]) -> list[str]:
    J = procedure.objective.label
    head = ("law", "free gains (grid)", "shipped gains", f"{J} shipped (deg)", "chosen gains", f"{J} (deg)",
            "constraints at the choice (margin)", f"{STIFFNESS} (1/s)", f"runner-up ({J})",
            "feasible / points")
    lines = [_row(*head), _row(*["---"] * len(head))]
    for label, res in results.items():
        sel, sh, ru = res.selection, shipped(res, procedure), res.selection.runner_up
        runner = "-" if ru is None else f"{gains_text(ru.point)} ({fmt(ru.objective)})"
        lines.append(_row(label, _grid(res), gains_text(sh["gains"]), fmt(sh["objective"]),
                          gains_text(sel.chosen.point), fmt(sel.chosen.objective), _margins(sel),
                          fmt(sel.chosen.values[STIFFNESS]), runner, f"{sel.n_feasible} / {sel.n_points}"))
    return lines


def _matched_table(procedure: Procedure, results: Mapping[str, LawResult]) -> list[str]:
    J = procedure.objective.label
    head = ("law", "reference", f"reference {STIFFNESS} (1/s)", "band (1/s)", "also swept", "chosen gains",
            f"{J} (deg)", f"{STIFFNESS} (1/s)", f"unmatched (tuned) {STIFFNESS} (1/s)")
    lines = ["", "## At matched z2-loop bandwidth", "",
             f"The same procedure with one more constraint: `{STIFFNESS}` (the largest abs(eigenvalue) of "
             "the closed loop's Jacobian at t = 0: the z2 loop's bandwidth) within a factor of the reference "
             "law's chosen point's. Keys swept only for this choice are listed.", "",
             _row(*head), _row(*["---"] * len(head))]
    for label, res in results.items():
        mt = res.matched
        if mt is None:
            continue
        lo, hi = mt.band
        also = ", ".join(f"{k.removeprefix('controller.')} {v}" for k, v in res.law.match.vary.items()) or "-"
        if mt.selection is None:
            chosen, objv, stiff = f"none: {mt.reason}", "", ""
        else:
            c = mt.selection.chosen
            chosen = gains_text(c.point) + (" (the tuned point)" if same_as_tuned(res) else "")
            objv, stiff = fmt(c.objective), fmt(c.values[STIFFNESS])
        lines.append(_row(label, mt.reference, fmt(mt.reference_stiffness), f"{lo:.4g} to {hi:.4g}", also,
                          chosen, objv, stiff, fmt(res.selection.chosen.values[STIFFNESS])))
    return lines


def _law_section(procedure: Procedure, res: LawResult, written: Mapping[str, Path]) -> list[str]:
    sel, J, label = res.selection, procedure.objective.label, res.label
    ru = sel.runner_up
    runner = "none" if ru is None else f"{gains_text(ru.point)}: {J} = {fmt(ru.objective)} deg"
    lines = ["", f"## {label}", "",
             f"- base: `{res.law.base_path.name}`; sweep file: `{res.sweep_path}`",
             f"- held: {fixed_text(res)}",
             f"- {sel.n_points} points, {sel.n_completed} completed, {sel.n_feasible} feasible, "
             f"{sel.n_near_optimal} within {100 * procedure.near_optimal:g} % of the best feasible "
             f"{J} ({fmt(sel.best_objective)} deg)",
             f"- chosen: {gains_text(sel.chosen.point)}: {J} = {fmt(sel.chosen.objective)} deg; "
             f"{_margins(sel)}; "
             f"{STIFFNESS} {fmt(sel.chosen.values[STIFFNESS])} 1/s; effort "
             f"{fmt(sel.chosen.values['effort_deg2s'])} deg^2 s",
             f"- runner-up: {runner}",
             f"- tuned config: `{written.get(f'{label}:tuned', '')}`"]
    if f"{label}:matched" in written:
        lines.append(f"- matched config: `{written[f'{label}:matched']}`")
    return [*lines, "", f"![landscape of {label}](landscape_{label}.png)"]


def report_markdown(spec: TuningSpec, procedure: Procedure, results: Mapping[str, LawResult],
                    written: Mapping[str, Path], stamp: Mapping[str, Any], source: str) -> str:
    """``report.md``: the procedure, the results table, the matched table, a section per law."""
    fixed = f" (fixed: {dict(spec.fixed)})" if spec.fixed else ""
    lines = [f"# Tuning {spec.name or ''}", "", spec.description, "",
             f"Command: `{stamp.get('command') or '(the Python API)'}`; {stamp['created']}; rcsim "
             f"{stamp['rcsim_version']}, {_commit(stamp)}; tuning file: "
             f"{source or '-'}.", "",
             "## Procedure (the same for every law)", "",
             "Each law's free gains are swept on the grid below through the sweep engine, one run per point "
             f"on the base config's airframe{fixed}; {procedure_text(procedure)}. The constraints:", ""]
    lines += [f"- `{c.full_text}`: {c.why or '(no reason given)'}" for c in procedure.constraints]
    lines += ["", "Everything else in each base config (the structural design: C1, C2, K0, Gamma1, the SDU "
              "gamma, the boundary layer) keeps its shipped value (listed per law below).", "",
              "## Results", ""]
    lines += _results_table(procedure, results)
    if any(r.matched is not None for r in results.values()):
        lines += _matched_table(procedure, results)
    for res in results.values():
        lines += _law_section(procedure, res, written)
    return "\n".join(lines) + "\n"


__all__ = ["config_header", "finite", "fixed_text", "gains_text", "procedure_text", "report_data",
           "report_markdown", "same_as_tuned", "shipped", "tuned_description"]


def _commit(stamp: dict[str, Any]) -> str:
    """"git <commit>[ (dirty)]" from a source checkout, "an installed copy" otherwise."""
    if "git_commit" not in stamp:
        return "an installed copy"
    dirty = " (uncommitted changes)" if stamp.get("git_dirty") else ""
    return f"git {str(stamp['git_commit'])[:12]}{dirty}"
