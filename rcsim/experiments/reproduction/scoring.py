"""Scoring: results (or their measurements) against the paper, with the tables' tolerances.

Pure: no simulation, no files written. :func:`score` takes results keyed by case name and
returns one :class:`~rcsim.experiments.report.Row` (with its verdict) per reported quantity
whose case is among them, so a set of results run with other overrides (another gamma, say)
can be scored against every number the paper reports, e.g. ``score({"fig4": result})`` for
the Fig. 4 and appendix rows. :func:`readings`, :func:`notes` and :func:`premise_failures` fill
the report's prose from measured values and the paper's, and check its premises.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ...io.result import Result
from ...sim.metrics import SETTLE_BAND, measurements, signal_at_deg
from ..report import VERDICTS, Row, Tolerance, load_paper, lookup
from .tables import LikeDef, NoteDef, SignalAt, SpecDef, Tables, load_tables
from .templates import Expr, TemplateError, render, resolve

NOT_RUN = "n/a"
"""What a note shows for a value of a case that was not scored (partial scoring only)."""


def measure(results: Mapping[str, Result], aircraft: Mapping[str, Any] | None = None,
            settle_band: str = SETTLE_BAND) -> dict[str, dict]:
    """:func:`rcsim.sim.metrics.measurements` of every result, by case name."""
    aircraft = aircraft or {}
    return {name: measurements(r, aircraft.get(name), settle_band) for name, r in results.items()}


def _scope(measured: Mapping[str, Mapping[str, Any]], paper: Mapping[str, Any],
           case: str | None = None, **extra: Any) -> dict[str, Any]:
    own = dict(measured.get(case, {})) if case is not None else {}
    return {**own, "cases": measured, "paper": paper, **extra}


def build_row(spec: SpecDef, tolerance: Tolerance, paper: Mapping[str, Any],
              measured: Mapping[str, Mapping[str, Any]], missing: str | None = None,
              tolerances: Mapping[str, Tolerance] | None = None,
              assigned: tuple[float, str] | None = None) -> Row:
    """Measure and judge one reported quantity; ``measured[spec.case]`` must be there (a
    measurement it lacks is a ``differs`` row without a value). ``tolerances``: the tables'
    (a ``like`` claim needs them); ``assigned``: an ``assign`` spec's entry and its name
    (:func:`assignments`)."""
    value_paper = lookup(paper, spec.path)
    scope = _scope(measured, paper, spec.case, limits=spec.limits)
    if spec.assign:
        scope["assigned"] = {"name": assigned[1] if assigned else missing or NOT_RUN}
    figure, _, quantity = spec.path.partition(".")
    if spec.claim is not None:
        ok = all(_holds(e, scope) for e in spec.conditions())
        if spec.claim.like is not None:
            failing = _unlike(spec.claim.like, measured, spec.case, tolerances or {})
            scope["like"] = {"failing": ", ".join(failing) or "none"}
            ok = ok and (not failing) == (spec.claim.like.expect == "alike")
        text = render(spec.claim.shows, scope, missing)
        return Row(figure, quantity, value_paper, text, None, tolerance.verdict(value_paper, ok),
                   tolerance.describe(), spec.case, spec.qualitative, render(spec.note, scope, missing))
    note = render(spec.note, scope, missing)
    if spec.assign:
        value = None if assigned is None else assigned[0]
    else:
        value = measured[spec.case].get(spec.measure)  # absent (a run without it): differs
    value = None if value is None else float(value)
    diff = value - float(value_paper) if value is not None and isinstance(value_paper, int | float) else None
    verdict = tolerance.verdict(float(value_paper), value)
    return Row(figure, quantity, value_paper, value, diff, verdict, tolerance.describe(), spec.case,
               spec.qualitative, note)


def _unlike(like: LikeDef, measured: Mapping[str, Mapping[str, Any]], case: str,
            tolerances: Mapping[str, Tolerance]) -> list[str]:
    """The measurements of ``case`` that do not reach ``like.verdict`` against ``like.case``'s
    (a missing one never does)."""
    allowed = ("matches",) if like.verdict == "matches" else ("matches", "close")
    own, other = measured.get(case, {}), measured.get(like.case, {})
    out = []
    for tol, m in like.pairs():
        a, b = own.get(m), other.get(m)
        if a is None or b is None or tolerances[tol].verdict(float(b), float(a)) not in allowed:
            out.append(m)
    return out


def _holds(expr: Expr, scope: Mapping[str, Any]) -> bool:
    try:
        v = expr.evaluate(scope)
    except TemplateError:
        return False
    return bool(v) and not (isinstance(v, float) and math.isnan(v))


def assignments(specs: Sequence[SpecDef], paper: Mapping[str, Any],
                measured: Mapping[str, Mapping[str, Any]]) -> dict[str, tuple[float, str]]:
    """The ``assign`` specs' values: per (case, measure), the paper's values matched one to one
    to the measured list's entries, minimizing the total absolute difference (each entry used
    at most once); path -> (entry, its name). Specs whose case was not measured are left out."""
    from scipy.optimize import linear_sum_assignment

    groups: dict[tuple[str, str], list[SpecDef]] = {}
    for s in specs:
        if s.assign and s.case in measured:
            groups.setdefault((s.case, s.measure), []).append(s)
    out = {}
    for (case, name), group in groups.items():
        entries = measured[case].get(name)
        names = measured[case].get(f"{name}_names")
        if entries is None or names is None or len(entries) < len(group):
            continue
        want = np.array([float(lookup(paper, s.path)) for s in group])
        got = np.asarray(entries, float)
        rows, cols = linear_sum_assignment(np.abs(want[:, None] - got[None, :]))
        out.update({group[i].path: (float(got[j]), str(names[j])) for i, j in zip(rows, cols, strict=True)})
    return out


def build_rows(specs: Sequence[SpecDef], tolerances: Mapping[str, Tolerance], paper: Mapping[str, Any],
               measured: Mapping[str, Mapping[str, Any]], missing: str | None = None) -> list[Row]:
    """The rows of the specs whose case was measured (in spec order)."""
    assigned = assignments(specs, paper, measured)
    return [build_row(s, tolerances[s.tolerance], paper, measured, missing, tolerances, assigned.get(s.path))
            for s in specs if s.case in measured]


def _tolerances(tables: Tables) -> dict[str, Tolerance]:
    return {name: t.tolerance() for name, t in tables.tolerances.items()}


def score_measured(measured: Mapping[str, Mapping[str, Any]], tables: Tables | None = None,
                   paper: Mapping[str, Any] | None = None, strict: bool = True) -> list[Row]:
    """Rows for every spec whose case is in ``measured``. ``strict``: a note that names a value
    of a case not in ``measured`` is an error (else it shows :data:`NOT_RUN`)."""
    tables = tables or load_tables()
    paper = paper if paper is not None else load_paper()
    return build_rows(tables.expanded, _tolerances(tables), paper, measured, None if strict else NOT_RUN)


def score(results: Mapping[str, Result], tables: Tables | None = None,
          paper: Mapping[str, Any] | None = None) -> list[Row]:
    """Score results keyed by case name against the paper: one row per reported quantity whose
    case is among them, each with its verdict under the tables' tolerance. Results may come
    from other overrides than the tables' (that is what a search over readings does); notes
    that name values of cases not given show :data:`NOT_RUN`."""
    return score_measured(measure(results), tables, paper, strict=False)


def tally(rows: Sequence[Row]) -> dict[str, int]:
    """Rows per verdict."""
    return {v: sum(r.verdict == v for r in rows) for v in VERDICTS}


def matched_tree(rows: Sequence[Row]) -> dict[str, Any]:
    """``{figure: {quantity parts...: bool}}``: whether each row matches, for ``matched.*``."""
    tree: dict[str, Any] = {}
    for r in rows:
        node = tree.setdefault(r.figure, {})
        *parents, leaf = r.quantity.split(".")
        for p in parents:
            node = node.setdefault(p, {})
        node[leaf] = r.verdict == "matches"
    return tree


# --- titles --------------------------------------------------------------------------------

def case_titles(measured: Mapping[str, Mapping[str, Any]], tables: Tables | None = None) -> dict[str, str]:
    """Every measured case's title, filled from its measurements."""
    tables = tables or load_tables()
    return {name: render(tables.cases[name].title, m) for name, m in measured.items() if name in tables.cases}


def figure_titles(measured: Mapping[str, Mapping[str, Any]], tables: Tables | None = None,
                  paper: Mapping[str, Any] | None = None,
                  names: Sequence[str] | None = None) -> dict[str, str]:
    """The titles of the figures ``names`` (default: all), filled from the measurements."""
    tables = tables or load_tables()
    paper = paper if paper is not None else load_paper()
    names = list(tables.figures) if names is None else names
    return {name: render(tables.figures[name].title, _scope(measured, paper)) for name in names}


# --- the gamma readings --------------------------------------------------------------------

@dataclass(frozen=True)
class Readings:
    """The readings section: a row per reading, the ranked candidates and the prose."""

    title: str
    paper: str
    text: str
    rows: list[dict[str, Any]]
    columns: dict[str, str]
    failed: list[str] = field(default_factory=list)


def _reading_scope(measured, tables: Tables, paper) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    rd = tables.readings
    tols = _tolerances(tables)
    groups = {g: [s for s in tables.expanded if s.path.partition(".")[0] == g] for g in rd.scored}
    ns: dict[str, Any] = {}
    for rid, r in rd.readings.items():
        m = measured[r.case]
        entry: dict[str, Any] = {**m, "case": r.case, "label": render(r.label, m),
                                 "matched": {}, "scored": {}}
        for g, specs in groups.items():
            # each spec of the group judged on this reading's case, as if it were the spec's case
            rows = build_rows(specs, tols, paper, {**measured, **{s.case: m for s in specs}}, NOT_RUN)
            entry["matched"][g] = sum(row.verdict == "matches" for row in rows)
            entry["scored"][g] = len(rows)
        ns[rid] = entry
    ranked = sorted((ns[c] for c in rd.candidates), key=lambda e: -e["matched"][rd.rank_by])
    return ns, ranked


def readings(measured: Mapping[str, Mapping[str, Any]], tables: Tables | None = None,
             paper: Mapping[str, Any] | None = None) -> Readings:
    """Score each reading's case on the ``scored`` groups; rank the candidates; fill the text."""
    tables = tables or load_tables()
    paper = paper if paper is not None else load_paper()
    rd = tables.readings
    ns, ranked = _reading_scope(measured, tables, paper)
    scope = {"readings": ns, "ranked": ranked, "paper": paper, "cases": measured}
    failed = _failures(rd.when, scope)
    rows = []
    for rid, e in ns.items():
        rows.append({"reading": e["label"], "id": rid, "case": e["case"], "gamma": e.get("gamma"),
                     **{k: e.get(k) for k in ("beta_peak_abs_deg", "delta_a_peak_deg", "delta_r_peak_deg",
                                              "delta_e_peak_deg", "p_peak_degps", "u_s1_true", "w_a_largest",
                                              "w_a_largest_name")},
                     "matched": {g: f"{e['matched'][g]} of {e['scored'][g]}" for g in rd.scored}})
    text = render(rd.text, scope) + _flag(failed)
    return Readings(title=render(rd.title, scope), paper=render(rd.paper, scope), text=text, rows=rows,
                    columns=dict(rd.scored), failed=failed)


# --- notes and their premises --------------------------------------------------------------

def _failures(when: Sequence[str], scope: Mapping[str, Any]) -> list[str]:
    out = []
    for text in when:
        expr = Expr.parse(text)
        if _holds(expr, scope):
            continue
        shown = []
        for ref in expr.references():
            try:
                shown.append(f"{ref} = {resolve(ref, scope):.6g}")
            except (TemplateError, TypeError, ValueError):
                shown.append(f"{ref} = {NOT_RUN}")
        out.append(f"{expr} ({', '.join(shown)})" if shown else str(expr))
    return out


def _flag(failed: Sequence[str]) -> str:
    return f" [premise no longer holds: {'; '.join(failed)}]" if failed else ""


def _values(note: NoteDef, scope: Mapping[str, Any], results: Mapping[str, Result] | None) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for name, v in note.values.items():
        if isinstance(v, SignalAt):
            if results is None:
                continue  # needs the signals; premises never use these (check_tables)
            t = Expr.parse(v.t_s).evaluate(scope) if isinstance(v.t_s, str) else v.t_s
            out[name] = signal_at_deg(results[v.case], v.signal_at, float(t))
        else:
            out[name] = Expr.parse(v).evaluate(scope)
    return out


def _note_scope(note: NoteDef, measured, paper, matched, analysis, results) -> dict[str, Any]:
    scope = {"cases": measured, "paper": paper, "matched": matched, "analysis": analysis or {}}
    scope["values"] = _values(note, scope, results)
    return scope


def notes(results: Mapping[str, Result], measured: Mapping[str, Mapping[str, Any]], rows: Sequence[Row],
          tables: Tables | None = None, paper: Mapping[str, Any] | None = None,
          analysis: Mapping[str, str] | None = None) -> list[str]:
    """The notes on the differences, filled in; a note whose premise fails says so."""
    tables = tables or load_tables()
    paper = paper if paper is not None else load_paper()
    matched = matched_tree(rows)
    out = []
    for note in tables.notes:
        scope = _note_scope(note, measured, paper, matched, analysis, results)
        out.append(render(note.text, scope) + _flag(_failures(note.when, scope)))
    return out


def premise_failures(measured: Mapping[str, Mapping[str, Any]], tables: Tables | None = None,
                     paper: Mapping[str, Any] | None = None) -> list[str]:
    """Every premise of the notes and of the readings text that does not hold, one line each."""
    tables = tables or load_tables()
    paper = paper if paper is not None else load_paper()
    matched = matched_tree(score_measured(measured, tables, paper))
    out = []
    for i, note in enumerate(tables.notes):
        scope = _note_scope(note, measured, paper, matched, None, None)
        out += [f"notes.{i}: {f}" for f in _failures(note.when, scope)]
    out += [f"readings: {f}" for f in readings(measured, tables, paper).failed]
    return out


# --- the report ----------------------------------------------------------------------------

def build_report(results: Mapping[str, Result], measured: Mapping[str, Mapping[str, Any]],
                 analysis: Mapping[str, str] | None = None, meta: Mapping[str, Any] | None = None,
                 tables: Tables | None = None, paper: Mapping[str, Any] | None = None):
    """The :class:`~rcsim.experiments.report.Report` of a full reproduction (every case run):
    rows, the readings section, the notes, the case table and the flight-condition provenance."""
    from ..report import Report

    tables = tables or load_tables()
    paper = paper if paper is not None else load_paper()
    missing = sorted(set(tables.cases) - set(measured))
    if missing:
        raise ValueError(f"a report needs every case; not run: {', '.join(missing)}")
    rows = score_measured(measured, tables, paper)
    rd = readings(measured, tables, paper)
    titles = case_titles(measured, tables)
    provenance = {}
    for r in results.values():
        label = r.attrs.get("flight_condition_label")
        if label is not None and "provenance" in r.attrs:
            provenance.setdefault(str(label), str(r.attrs["provenance"]))
    case_table = [{"case": name, "config": c.config, "overrides": dict(c.overrides), "title": titles[name],
                   "status": measured[name]["status"]} for name, c in tables.cases.items()]
    return Report(
        rows=rows, provenance=provenance, readings=rd.rows, reading_verdict=rd.text,
        cases={k: dict(m) for k, m in measured.items()}, meta=dict(meta or {}),
        notes=notes(results, measured, rows, tables, paper, analysis),
        readings_title=rd.title, readings_paper=rd.paper, readings_columns=rd.columns, case_table=case_table,
    )


__all__ = ["NOT_RUN", "Readings", "assignments", "build_report", "build_row", "build_rows", "case_titles",
           "figure_titles", "matched_tree", "measure", "notes", "premise_failures", "readings", "score",
           "score_measured", "tally"]
