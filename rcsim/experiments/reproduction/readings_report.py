"""The readings search's outcome and its report (``readings.md``, ``readings.json``,
``readings.csv``): pure, no runs and no files. The runs are :mod:`rcsim.experiments.readings`;
what is searched and the analysis are :mod:`.readings_search` (docs/readings.md)."""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from .fig1_threshold import Threshold, describe
from .readings_search import Analysis, Chance, Reading, SearchDef, explanation

FIG1_FIGURE = "fig1_threshold.png"
"""The figure of Fig. 1 near its jump threshold, beside the report."""


@dataclass
class Scored:
    """One reading, run and scored."""

    reading: Reading
    cases: tuple[str, ...]
    """The cases it reran (the default: all)."""
    status: dict[str, str]
    """Status of each rerun case."""
    verdicts: dict[str, str]
    """Row path -> verdict, every row of the report."""
    values: dict[str, Any]
    """Row path -> rcsim's value, for the statements' rows."""
    tally: dict[str, int]
    wall_s: float


@dataclass
class Outcome:
    """The whole search: every scored reading, the analysis, timing."""

    grid: str
    search: SearchDef
    scored: dict[str, Scored]
    analysis: Analysis
    combined: str | None
    wall_s: float
    runs: int
    workers: int
    meta: dict[str, Any]
    """The code that ran it (:func:`rcsim.io.store.code_provenance`) and when."""
    approximate: tuple[str, ...] = ()
    """The rows of approximate data (FC2): their breaks are reported apart from the others."""
    chance: dict[str, Chance] = field(default_factory=dict)
    """Per statement, how many readings would explain it by chance."""
    fig1: Threshold | None = None
    """Fig. 1 near its jump threshold (the search table's ``fig1_threshold``)."""

    @property
    def default(self) -> Scored:
        return next(iter(self.scored.values()))


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    return "n/a" if v is None else str(v)


def _short(path: str) -> str:
    return path.replace("_adaptive_fc1", "").replace("_avsc_fc1", "").replace("_open_loop_fc1", "")


def _statement_text(o: Outcome, s: str) -> str:
    d = o.search.statements[s]
    vals = ", ".join(_fmt(o.default.values.get(r)) for r in d.rows)
    return d.text.format(value=vals)


def summary(o: Outcome) -> dict[str, Any]:
    """The findings as plain data (readings.json's ``findings``)."""
    a = o.analysis
    per = {}
    for s, cands in a.statements.items():
        per[s] = {
            "text": _statement_text(o, s),
            "rows": list(o.search.statements[s].rows),
            "explained_at_current_readings": a.default_explained[s],
            "explained_by": len(cands),
            "best": [
                {
                    "reading": e.reading,
                    "label": o.scored[e.reading].reading.label(),
                    "values": {r: o.scored[e.reading].values.get(r) for r in o.search.statements[s].rows},
                    "breaks": list(e.broken),
                    "breaks_approximate_data": list(e.broken_approx),
                    "fixes": list(e.fixed),
                    "matches": e.matches,
                }
                for e in cands[:10]
            ],
        }
        if s in o.chance:
            c = o.chance[s]
            per[s]["chance"] = {
                "readings": c.n,
                "explained": c.explained,
                "pseudo_targets": len(c.counts),
                "median_explained": c.median,
                "share_at_least_as_often": c.at_least,
                "share_explained_without_breaks": c.free_share,
            }
    most = max(o.scored.values(), key=lambda x: (_explained_count(o, x), x.tally["matches"]))
    return {
        "statements": per,
        "explains_all": [e.reading for e in a.explains_all],
        "explains_all_breaking_nothing": [e.reading for e in a.clear],
        "most_statements": {
            "reading": most.reading.id,
            "label": most.reading.label(),
            "statements": _explained(o, most),
        },
        "combined": o.combined,
        "default_kept": True,
        "evidence": evidence(o),
    }


def _explained(o: Outcome, x: Scored) -> list[str]:
    return [
        s
        for s, d in o.search.statements.items()
        if all(x.verdicts.get(r) in o.search.explained_by for r in d.rows)
    ]


def _explained_count(o: Outcome, x: Scored) -> int:
    return len(_explained(o, x))


def evidence(o: Outcome) -> str:
    """Why the current readings stay the defaults (one paragraph, from the measured outcome)."""
    a, d = o.analysis, o.default
    n = len(o.scored)
    open_ = [s for s, ok in a.default_explained.items() if not ok]
    better = [x for x in o.scored.values() if x.tally["matches"] > d.tally["matches"]]
    text = (
        f"The current readings stay the default. At them {d.tally['matches']} of {sum(d.tally.values())} "
        f"reported quantities match; {len(open_)} of the {len(a.statements)} open statements are not "
        "explained. "
    )
    if a.clear:
        text += (
            f"{len(a.clear)} of the {n} readings explain every open statement without breaking a "
            "matching FC1 row "
            f"(first: {o.scored[a.clear[0].reading].reading.label()}): that would be evidence for a change, "
            "which is not made here; it needs a review of the paper's text and a deliberate edit of "
            "the configs."
        )
    elif a.explains_all:
        e = a.explains_all[0]
        text += (
            f"{len(a.explains_all)} readings explain every open statement, but each breaks rows that match "
            f"now (the least: {o.scored[e.reading].reading.label()}, {len(e.broken)} FC1 rows)."
        )
    else:
        text += f"No reading of the {n} explains every open statement."
    if better:
        top = max(better, key=lambda x: x.tally["matches"])
        text += (
            f" {len(better)} readings match more quantities than the current ones "
            f"(at most {top.tally['matches']}: "
            f"{top.reading.label()})."
        )
    else:
        text += " None matches more reported quantities than the current readings."
    for st, cands in a.statements.items():
        free = [e for e in cands if not e.broken]
        if free and not a.default_explained[st]:
            x = o.scored[free[0].reading]
            c = o.chance.get(st)
            luck = (
                f"; by chance {_pct(c.free_share)} of the targets the grid itself produces have such an "
                "explanation (below)"
                if c and c.counts
                else ""
            )
            text += (
                f" Statement {st} is explained without breaking a matching FC1 row by {len(free)} reading(s) "
                f"(best: {x.reading.label()}, {x.tally['matches']} matches){luck}; that explains one "
                "statement, not all, and is reported as a candidate, not adopted."
            )
    return text


def to_json(o: Outcome) -> str:
    data = {
        "meta": {
            **o.meta,
            "grid": o.grid,
            "readings": len(o.scored),
            "runs": o.runs,
            "workers": o.workers,
            "wall_s": round(o.wall_s, 2),
        },
        "explained_by": list(o.search.explained_by),
        "quantities": {q: d.model_dump(mode="json") for q, d in o.search.quantities.items()},
        "findings": summary(o),
        "fig1_threshold": None
        if o.fig1 is None
        else {
            "paper_beta_deg": o.fig1.paper_beta_deg,
            "tolerance": o.fig1.tolerance.describe(),
            "curves": {p: [dataclasses.asdict(r) for r in c.runs] for p, c in o.fig1.curves.items()},
        },
        "readings": [
            {
                "id": x.reading.id,
                "origin": x.reading.origin,
                "values": x.reading.values,
                "label": x.reading.label(),
                "cases": list(x.cases),
                "status": x.status,
                "tally": x.tally,
                "statement_values": x.values,
                "verdicts": x.verdicts,
                "explains": _explained(o, x),
                "wall_s": round(x.wall_s, 4),
            }
            for x in o.scored.values()
        ],
    }
    return json.dumps(data, indent=1, default=_json_default) + "\n"


def _json_default(v: Any) -> Any:
    if hasattr(v, "item"):
        return v.item()
    if isinstance(v, tuple):
        return list(v)
    return str(v)


def to_csv(o: Outcome) -> str:
    """One line per reading: its values, tally, the statements' row values and verdicts."""
    qs = list(o.search.quantities)
    rows = [r for s in o.search.statements.values() for r in s.rows]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(
        [
            "id",
            "origin",
            *qs,
            "matches",
            "close",
            "differs",
            "explains",
            "broken",
            "broken_approximate_data",
            *[f"{r} value" for r in rows],
            *[f"{r} verdict" for r in rows],
        ]
    )
    base = o.default.verdicts
    for x in o.scored.values():
        vals = [json.dumps(x.reading.values.get(q, o.search.quantities[q].current)) for q in qs]
        e = explanation(x.reading.id, x.verdicts, base, o.approximate)
        w.writerow(
            [
                x.reading.id,
                x.reading.origin,
                *vals,
                x.tally["matches"],
                x.tally["close"],
                x.tally["differs"],
                " ".join(_explained(o, x)),
                len(e.broken),
                len(e.broken_approx),
                *[_fmt(x.values.get(r)) for r in rows],
                *[x.verdicts.get(r) for r in rows],
            ]
        )
    return buf.getvalue()


def to_markdown(o: Outcome) -> str:
    a, d, s = o.analysis, o.default, o.search
    L: list[str] = [f"# Readings search ({o.grid} grid)", ""]
    L.append(
        f"{len(o.scored)} readings, {o.runs} runs, {o.wall_s:.1f} s with {o.workers} worker(s); "
        f"rcsim {o.meta['rcsim_version']}, {_code(o.meta)}, {o.meta['created']}. "
        "Procedure and grids: docs/readings.md."
    )
    L += ["", "## Verdict", "", evidence(o), ""]
    L += [
        "## The inferred quantities",
        "",
        "| quantity | key | current | grid | affects | why this range |",
        "|---|---|---|---|---|---|",
    ]
    for q, qd in s.quantities.items():
        aff = ", ".join([*(f"law {x}" for x in qd.laws), *qd.cases])
        grid = ", ".join(json.dumps(v) for v in qd.grid("full" if o.grid == "full" else "reduced"))
        L.append(
            f"| {q} | `{qd.key}` | {json.dumps(qd.current)} | {grid} | {aff} | {' '.join(qd.why.split())} |"
        )
    L += [
        "",
        f"A statement is explained when every one of its rows has the verdict {' or '.join(s.explained_by)} "
        "under the report's own tolerance; 'breaks' lists the FC1 rows that match at the current readings "
        "and no longer do, and the FC2 rows (approximate data, compared qualitatively) that do so are listed "
        "apart and cost nothing. 'By chance': each reading that reruns the statement's cases lends its own "
        "values as a pseudo-target, judged with the same tolerances as the paper's; how many readings "
        "explain such a target is what a search of this grid finds for a statement whatever its value.",
        "",
    ]
    for st, cands in a.statements.items():
        L += [f"## {_statement_text(o, st)}", ""]
        if a.default_explained[st]:
            L += ["Explained at the current readings already.", ""]
        head = (
            f"{len(cands)} of {len(o.scored)} readings explain it. Over the grid, "
            + "; ".join(_range(o, r) for r in s.statements[st].rows)
            + "."
        )
        if not cands:
            best = min(o.scored.values(), key=lambda x: _distance(x, s.statements[st].rows))
            head += (
                f" Nearest: {best.reading.label()} ("
                + ", ".join(
                    f"{_short(r)} = {_fmt(best.values.get(r))}, {best.verdicts.get(r)}"
                    for r in s.statements[st].rows
                )
                + ")."
            )
        L.append(head)
        if st in o.chance:
            L += ["", _chance_text(o.chance[st])]
        if cands:
            rows = s.statements[st].rows
            L += [
                "",
                "| reading | "
                + " | ".join(_short(r) for r in rows)
                + " | matches | breaks (FC1) | FC2 rows no longer matching (approximate data) |",
                "|---|" + "---|" * len(rows) + "---|---|---|",
            ]
            for e in cands[:10]:
                x = o.scored[e.reading]
                broke = ", ".join(_short(b) for b in e.broken) or "nothing"
                approx = ", ".join(_short(b) for b in e.broken_approx) or "none"
                L.append(
                    f"| {x.reading.label()} | "
                    + " | ".join(_fmt(x.values.get(r)) for r in rows)
                    + f" | {e.matches} | {len(e.broken)}: {broke} | {len(e.broken_approx)}: {approx} |"
                )
            if len(cands) > 10:
                L.append(f"| ... {len(cands) - 10} more in readings.json | | | | |")
        L.append("")
    if o.fig1 is not None:
        curves = list(o.fig1.curves.values())
        over = " and ".join(c.name for c in curves)
        durations = " and ".join(f"{d:g} s" for d in curves[0].durations)
        L += [
            "## Fig. 1 near its jump threshold",
            "",
            f"{FIG1_FIGURE}: the open loop of Fig. 1 rerun over {over}, each for {durations}, over the "
            f"steady rolls ({' '.join(o.search.fig1_threshold.why.split())}).",
            "",
            describe(o.fig1),
            "",
        ]
    L += ["## One reading for all of them?", ""]
    if a.explains_all:
        for e in a.explains_all[:5]:
            L.append(
                f"- {o.scored[e.reading].reading.label()}: breaks {len(e.broken)} FC1 rows "
                f"({', '.join(_short(b) for b in e.broken) or 'nothing'}), FC2 rows {len(e.broken_approx)}, "
                f"{e.matches} matches"
            )
    else:
        most = max(o.scored.values(), key=lambda x: (_explained_count(o, x), x.tally["matches"]))
        L.append(
            f"No reading explains all {len(a.statements)} open statements. The most any reading explains is "
            f"{_explained_count(o, most)} ({most.reading.label()}: "
            f"{', '.join(_explained(o, most)) or 'none'})."
        )
    if o.combined:
        x = o.scored[o.combined]
        e = explanation(x.reading.id, x.verdicts, d.verdicts, o.approximate)
        how = "a new reading, run" if x.reading.origin == "combined" else "a reading of the grid"
        L += [
            "",
            f"The best explanations merged into one reading ({x.reading.label()}; {how}) explain "
            f"{', '.join(_explained(o, x)) or 'none'}; {x.tally['matches']} matches, "
            f"breaks {len(e.broken)} FC1 rows"
            f"{': ' + ', '.join(_short(b) for b in e.broken) if e.broken else ''}"
            f" and {len(e.broken_approx)} FC2 rows"
            f"{': ' + ', '.join(_short(b) for b in e.broken_approx) if e.broken_approx else ''}.",
        ]
    L += [
        "",
        "## Tally of every reading",
        "",
        "| reading | origin | matches | close | differs | explains |",
        "|---|---|---|---|---|---|",
    ]
    for x in sorted(o.scored.values(), key=lambda x: -x.tally["matches"])[:25]:
        L.append(
            f"| {x.reading.label()} | {x.reading.origin} | {x.tally['matches']} | {x.tally['close']} | "
            f"{x.tally['differs']} | {', '.join(_explained(o, x)) or '-'} |"
        )
    if len(o.scored) > 25:
        L.append(f"\nThe other {len(o.scored) - 25} readings: readings.csv.")
    failed = {
        x.reading.id: {c: st for c, st in x.status.items() if st != "completed"} for x in o.scored.values()
    }
    failed = {k: v for k, v in failed.items() if v}
    if failed:
        by: dict[str, int] = {}
        for v in failed.values():
            for c, st in v.items():
                by[f"{c} {st.split(':')[0]}"] = by.get(f"{c} {st.split(':')[0]}", 0) + 1
        L += [
            "",
            f"Runs that did not complete: {sum(len(v) for v in failed.values())} in {len(failed)} readings "
            f"({', '.join(f'{k}: {n}' for k, n in sorted(by.items()))}); their rows are judged as they are "
            "(a run that left the model's region is measured up to where it stopped; see readings.json).",
        ]
    return "\n".join(L) + "\n"


def _pct(share: float) -> str:
    return "n/a" if not math.isfinite(share) else f"{100 * share:.0f} %"


def _chance_text(c: Chance) -> str:
    """One paragraph: how many readings explain the statement, against how many would by chance."""
    if not c.counts:
        return f"By chance: none of the {c.n} readings that rerun its cases gives a value to permute."
    return (
        f"By chance: {c.n} readings rerun its cases. With the target permuted over them (each reading's "
        f"own values in turn, {len(c.counts)} pseudo-targets), a median of {c.median:g} readings explain a "
        f"pseudo-target, {_pct(c.at_least)} of the pseudo-targets are explained at least as often as the "
        f"paper's value ({c.explained} readings), and {_pct(c.free_share)} are explained by a reading that "
        "breaks no FC1 row."
    )


def _code(meta: Mapping[str, Any]) -> str:
    """``git <commit>[ (uncommitted changes)]`` from a source checkout, else an installed copy."""
    if "git_commit" not in meta:
        return "an installed copy"
    return f"git {str(meta['git_commit'])[:12]}" + (" (uncommitted changes)" if meta.get("git_dirty") else "")


def _range(o: Outcome, row: str) -> str:
    """The values of a row over every reading: the extremes and the readings that give them."""
    vals = [
        (x.values[row], x)
        for x in o.scored.values()
        if isinstance(x.values.get(row), int | float) and math.isfinite(x.values[row])
    ]
    if not vals:
        return f"{_short(row)}: no value"
    lo, hi = min(vals, key=lambda t: t[0]), max(vals, key=lambda t: t[0])
    return (
        f"{_short(row)} runs from {_fmt(lo[0])} ({lo[1].reading.label()}) to {_fmt(hi[0])} "
        f"({hi[1].reading.label()})"
    )


def _distance(x: Scored, rows: Sequence[str]) -> float:
    rank = {"matches": 0, "close": 1, "differs": 2}
    return sum(rank.get(x.verdicts.get(r, "differs"), 2) for r in rows)
