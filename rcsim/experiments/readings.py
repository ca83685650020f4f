"""``rcsim readings``: the search over the inferred inputs of the paper's cases (docs/readings.md).

What is searched is data (``rcsim/data/readings_search.yaml``, validated by
:mod:`rcsim.experiments.reproduction.readings_search`); how a reading is judged is the
reproduction's own scoring (:func:`rcsim.experiments.reproduction.scoring.score_measured`, the
function under :func:`~rcsim.experiments.reproduction.scoring.score`, with the tables'
tolerances), against every number the paper reports at once. Here:

1. resolve every case of the reproduction tables and validate every value of every quantity
   on every case it affects, before any run;
2. run the default (the current readings: exactly the cases of ``rcsim reproduce``);
3. run each other reading's affected cases (the others keep their default runs) in a process
   pool (:class:`~rcsim.experiments.executors.LocalExecutor`), and score the whole set;
4. analyse: per open statement, the readings that explain it and what they break; whether one
   reading explains them all; the best explanations merged into one reading, run and scored;
5. write ``readings.md``, ``readings.json`` and ``readings.csv`` (one line per reading)
   atomically into the output directory.

The current readings stay the defaults of the configs whatever the search finds: the report
states the evidence; changing a config is a reviewed act, never a side effect of the search.
"""

from __future__ import annotations

import csv
import datetime as _dt
import io
import json
import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from ..base.errors import InputError, RcsimError
from ..io.config import Config, load_config, packaged_configs_dir
from ..io.store import atomic_write, check_writable, code_provenance
from ..model.aircraft import Aircraft, resolve_aircraft
from ..sim.case import build_case
from ..sim.simulate import simulate
from .executors import LocalExecutor, available_cores
from .report import Row, load_paper
from .reproduction.readings_search import (
    ALPHA0_KEY,
    Analysis,
    Grid,
    Reading,
    SearchDef,
    affected_cases,
    analyse,
    case_overrides,
    combine,
    load_search,
    plan,
)
from .reproduction.scoring import measure, score_measured, tally
from .reproduction.tables import Tables, load_tables

OUTPUTS = ("readings.md", "readings.json", "readings.csv")


# --- running a reading -----------------------------------------------------------------------


def base_configs(tables: Tables | None = None, configs_dir: Path | None = None) -> dict[str, Config]:
    """Every case of the reproduction tables as its validated config (tables' overrides applied)."""
    tables = tables or load_tables()
    configs_dir = Path(configs_dir) if configs_dir is not None else packaged_configs_dir()
    out = {}
    for name, cd in tables.cases.items():
        path = configs_dir / cd.config
        cfg = load_config(path)
        if cd.overrides:
            cfg = cfg.with_updates(dict(cd.overrides), str(path))
        out[name] = cfg.model_copy(update={"name": name})
    return out


def _with_alpha0(aircraft: Aircraft, alpha0_deg: float) -> Aircraft:
    c = aircraft.coefficients._replace(alpha0=math.radians(alpha0_deg))
    return replace(
        aircraft, coefficients=c, provenance=aircraft.provenance + f"; alpha0 set to {alpha0_deg:g} deg"
    )


def resolve(cfg: Config, overrides: Mapping[str, Any], source: str):
    """The case of ``cfg`` with a reading's keys set (:data:`ALPHA0_KEY` changes the airframe)."""
    keys = {k: v for k, v in overrides.items() if k != ALPHA0_KEY}
    cfg = cfg.with_updates(keys, source) if keys else cfg
    aircraft = None
    if ALPHA0_KEY in overrides:
        value = overrides[ALPHA0_KEY]
        if not isinstance(value, int | float) or not math.isfinite(value):
            raise InputError(source, ALPHA0_KEY, f"must be a finite number of degrees, got {value!r}")
        aircraft = _with_alpha0(resolve_aircraft(cfg), float(value))
    return build_case(cfg, source, aircraft=aircraft)


Task = tuple[str, dict[str, tuple[Config, dict[str, Any]]]]
"""A reading's id and, per affected case, its config and the keys the reading sets."""


def run_task(task: Task) -> tuple[str, dict[str, dict], float]:
    """Simulate and measure a reading's affected cases (a worker's job: module level, picklable).
    A case that cannot be built or run is measured as ``{"status": "error: ..."}`` (its rows differ)."""
    rid, cases = task
    t0 = time.perf_counter()
    measured: dict[str, dict] = {}
    for name, (cfg, overrides) in cases.items():
        try:
            case = resolve(cfg, overrides, f"reading {rid}")
            measured.update(measure({name: simulate(case)}, {name: case.aircraft}))
        except RcsimError as exc:
            measured[name] = {"status": f"error: {exc}"}
    return rid, measured, time.perf_counter() - t0


def validate_grid(search: SearchDef, readings: Sequence[Reading], configs: Mapping[str, Config]) -> None:
    """Every value of every quantity in ``readings``, set on every case it affects: the first
    one a config refuses is a one-line :class:`InputError` before any run."""
    laws = {c: cfg.controller.law for c, cfg in configs.items()}
    checked: set[tuple[str, str]] = set()
    for r in readings:
        for q, v in r.values.items():
            mark = (q, json.dumps(v))
            if mark in checked:
                continue
            checked.add(mark)
            cases = affected_cases(search, q, laws)
            if not cases:
                raise InputError(
                    "readings_search.yaml", f"quantities.{q}", "affects no case of the reproduction"
                )
            key = search.quantities[q].key
            for c in cases:
                try:
                    resolve(configs[c], {key: v}, f"readings_search.yaml: quantities.{q} on case {c}")
                except InputError as exc:
                    raise InputError(
                        "readings_search.yaml",
                        f"quantities.{q}",
                        f"value {v!r} refused on case {c}: {exc.reason}",
                    ) from None


# --- the outcome -------------------------------------------------------------------------------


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

    @property
    def default(self) -> Scored:
        return next(iter(self.scored.values()))


def _path(row: Row) -> str:
    return f"{row.figure}.{row.quantity}"


def _score(
    reading: Reading,
    cases: Sequence[str],
    measured: Mapping[str, Mapping[str, Any]],
    default_measured: Mapping[str, Mapping[str, Any]],
    tables: Tables,
    paper: Mapping[str, Any],
    search: SearchDef,
    wall_s: float,
) -> Scored:
    rows = score_measured({**default_measured, **measured}, tables, paper, strict=False)
    wanted = {r for s in search.statements.values() for r in s.rows}
    values = {_path(r): r.rcsim for r in rows if _path(r) in wanted}
    status = {c: str(measured[c].get("status", "?")) for c in cases}
    return Scored(
        reading, tuple(cases), status, {_path(r): r.verdict for r in rows}, values, tally(rows), wall_s
    )


def default_workers() -> int:
    """Two worker processes where there are two cores or more (the runs are a few ms each)."""
    return max(1, min(2, available_cores()))


def run_search(
    grid: Grid = "reduced",
    workers: int | None = None,
    configs_dir: Path | None = None,
    progress: Callable[[int, int], None] | None = None,
    search: SearchDef | None = None,
    tables: Tables | None = None,
) -> Outcome:
    """Run and score every reading of ``grid`` (``reduced`` or ``full``), analyse, and run the
    combined reading. ``workers``: processes (1: inline; default :func:`default_workers`)."""
    if grid not in ("reduced", "full"):
        raise InputError("--grid", None, f"unknown grid {grid!r} (reduced or full)")
    t0 = time.perf_counter()
    tables = tables or load_tables()
    search = search or load_search()
    paper = load_paper()
    configs = base_configs(tables, configs_dir)
    laws = {c: cfg.controller.law for c, cfg in configs.items()}
    readings = plan(search, grid)
    validate_grid(search, readings, configs)
    workers = default_workers() if workers is None else workers
    total = len(readings)

    default = readings[0]
    rid, default_measured, wall = run_task((default.id, {c: (cfg, {}) for c, cfg in configs.items()}))
    scored = {
        default.id: _score(
            default, list(configs), default_measured, default_measured, tables, paper, search, wall
        )
    }
    runs = len(configs)
    if progress:
        progress(1, total)

    def tasks_of(rs: Sequence[Reading]) -> list[Task]:
        out = []
        for r in rs:
            ov = case_overrides(search, r, laws)
            out.append((r.id, {c: (configs[c], ov[c]) for c in configs if c in ov}))
        return out

    def execute(rs: Sequence[Reading]) -> None:
        nonlocal runs
        by_id = {r.id: r for r in rs}
        tasks = tasks_of(rs)
        runs += sum(len(t[1]) for t in tasks)
        with LocalExecutor(workers) as ex:
            for rid, measured, wall in ex.map_unordered(run_task, tasks):
                scored[rid] = _score(
                    by_id[rid], list(measured), measured, default_measured, tables, paper, search, wall
                )
                if progress:
                    progress(len(scored), total)

    execute(readings[1:])
    scored = {r.id: scored[r.id] for r in readings}  # plan order
    statements = {s: d.rows for s, d in search.statements.items()}
    verdicts = {rid: s.verdicts for rid, s in scored.items()}
    analysis = analyse(verdicts, default.id, statements, search.explained_by)
    combined = combine(analysis, {r.id: r for r in readings}, default.id)
    if combined is not None and combined.id not in scored:
        total += 1
        execute([combined])
        analysis = analyse(
            {rid: s.verdicts for rid, s in scored.items()}, default.id, statements, search.explained_by
        )
    meta = {
        **code_provenance(),
        "created": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
    }
    return Outcome(
        grid,
        search,
        scored,
        analysis,
        combined.id if combined else None,
        time.perf_counter() - t0,
        runs,
        workers,
        meta,
    )


# --- the report --------------------------------------------------------------------------------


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
                    "fixes": list(e.fixed),
                    "matches": e.matches,
                }
                for e in cands[:10]
            ],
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
            "matching row "
            f"(first: {o.scored[a.clear[0].reading].reading.label()}): that would be evidence for a change, "
            "which is not made here; it needs a review of the paper's text and a deliberate edit of "
            "the configs."
        )
    elif a.explains_all:
        e = a.explains_all[0]
        text += (
            f"{len(a.explains_all)} readings explain every open statement, but each breaks rows that match "
            f"now (the least: {o.scored[e.reading].reading.label()}, {len(e.broken)} rows)."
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
            text += (
                f" Statement {st} is explained without breaking a matching row by {len(free)} reading(s) "
                f"(best: {x.reading.label()}, {x.tally['matches']} matches); that explains one statement, "
                "not all, and is reported as a candidate, not adopted."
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
            *[f"{r} value" for r in rows],
            *[f"{r} verdict" for r in rows],
        ]
    )
    base = o.default.verdicts
    for x in o.scored.values():
        vals = [json.dumps(x.reading.values.get(q, o.search.quantities[q].current)) for q in qs]
        broken = sum(v == "matches" and x.verdicts.get(r) != "matches" for r, v in base.items())
        w.writerow(
            [
                x.reading.id,
                x.reading.origin,
                *vals,
                x.tally["matches"],
                x.tally["close"],
                x.tally["differs"],
                " ".join(_explained(o, x)),
                broken,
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
        "under the report's own tolerance; 'breaks' lists the rows that match at the current readings and no "
        "longer do.",
        "",
    ]
    for st, cands in a.statements.items():
        L += [f"## {_statement_text(o, st)}", ""]
        if a.default_explained[st]:
            L += ["Explained at the current readings already.", ""]
        L.append(
            f"{len(cands)} of {len(o.scored)} readings explain it. Over the grid, "
            + "; ".join(_range(o, r) for r in s.statements[st].rows)
            + "."
        )
        if cands:
            rows = s.statements[st].rows
            L += [
                "",
                "| reading | " + " | ".join(_short(r) for r in rows) + " | matches | breaks |",
                "|---|" + "---|" * len(rows) + "---|---|",
            ]
            for e in cands[:10]:
                x = o.scored[e.reading]
                broke = ", ".join(_short(b) for b in e.broken) or "nothing"
                L.append(
                    f"| {x.reading.label()} | "
                    + " | ".join(_fmt(x.values.get(r)) for r in rows)
                    + f" | {e.matches} | {len(e.broken)}: {broke} |"
                )
            if len(cands) > 10:
                L.append(f"| ... {len(cands) - 10} more in readings.json | | | |")
        else:
            best = min(o.scored.values(), key=lambda x: _distance(x, s.statements[st].rows))
            L.append(
                f" Nearest: {best.reading.label()} ("
                + ", ".join(
                    f"{_short(r)} = {_fmt(best.values.get(r))}, {best.verdicts.get(r)}"
                    for r in s.statements[st].rows
                )
                + ")."
            )
        L.append("")
    L += ["## One reading for all of them?", ""]
    if a.explains_all:
        for e in a.explains_all[:5]:
            L.append(
                f"- {o.scored[e.reading].reading.label()}: breaks {len(e.broken)} "
                f"({', '.join(_short(b) for b in e.broken) or 'nothing'}), {e.matches} matches"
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
        broke = [r for r, v in d.verdicts.items() if v == "matches" and x.verdicts.get(r) != "matches"]
        how = "a new reading, run" if x.reading.origin == "combined" else "a reading of the grid"
        L += [
            "",
            f"The best explanations merged into one reading ({x.reading.label()}; {how}) explain "
            f"{', '.join(_explained(o, x)) or 'none'}; {x.tally['matches']} matches, breaks {len(broke)}"
            f"{': ' + ', '.join(_short(b) for b in broke) if broke else ''}.",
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


def write_outputs(o: Outcome, out_dir: Path, force: bool = False) -> list[Path]:
    """readings.md, readings.json, readings.csv in ``out_dir``, each written atomically."""
    out_dir = Path(out_dir)
    texts = {"readings.md": to_markdown(o), "readings.json": to_json(o), "readings.csv": to_csv(o)}
    return [
        atomic_write(out_dir / name, lambda p, t=text: p.write_text(t), force=force)
        for name, text in texts.items()
    ]


def check_output(out_dir: Path, force: bool = False) -> None:
    """Before any run: ``out_dir`` is a writable directory (or can be made) and holds no earlier
    search unless ``force``."""
    out_dir = Path(out_dir)
    check_writable(out_dir, kind="directory")
    if not force and (out_dir / "readings.json").exists():
        raise InputError(out_dir, None, "already holds a readings search; pass --force to overwrite it")


def readings(
    out_dir: Path,
    grid: Grid = "reduced",
    workers: int | None = None,
    force: bool = False,
    configs_dir: Path | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> Outcome:
    """Check ``out_dir``, run the search, write the report: the API of ``rcsim readings``."""
    check_output(out_dir, force)
    o = run_search(grid, workers, configs_dir, progress)
    write_outputs(o, out_dir, force=True)
    return o


__all__ = [
    "OUTPUTS",
    "Outcome",
    "Scored",
    "base_configs",
    "check_output",
    "default_workers",
    "evidence",
    "readings",
    "resolve",
    "run_search",
    "run_task",
    "summary",
    "to_csv",
    "to_json",
    "to_markdown",
    "validate_grid",
    "write_outputs",
]
