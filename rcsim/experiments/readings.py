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

import json
import math
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from ..analysis.rolls import with_alpha0
from ..base.clock import utc_now_iso
from ..base.errors import InputError, RcsimError
from ..io.config import Config
from ..io.store import check_writable, code_provenance, write_bytes
from ..model.aircraft import COEFFICIENT_NAMES, Aircraft, resolve_aircraft
from ..sim.case import build_case
from ..sim.metrics import SETTLE_BANDS
from ..sim.simulate import simulate
from .executors import LocalExecutor, available_cores
from .report import Row, load_paper, lookup
from .reproduce import case_configs
from .reproduction.fig1_threshold import Threshold, curve
from .reproduction.readings_report import (
    FIG1_FIGURE,
    Outcome,
    Scored,
    evidence,
    summary,
    to_csv,
    to_json,
    to_markdown,
)
from .reproduction.readings_search import (
    AIRCRAFT_PREFIX,
    ALPHA0_KEY,
    MEASURE_PREFIX,
    SCALE_SUFFIX,
    Chance,
    Grid,
    Reading,
    SearchDef,
    affected_cases,
    analyse,
    case_overrides,
    chance,
    combine,
    explanation,
    load_search,
    plan,
)
from .reproduction.scoring import measure, score_measured, tally
from .reproduction.tables import Tables, load_tables

OUTPUTS = ("readings.md", "readings.json", "readings.csv", FIG1_FIGURE)


# --- running a reading -----------------------------------------------------------------------


def base_configs(tables: Tables | None = None, configs_dir: Path | None = None) -> dict[str, Config]:
    """Every case of the reproduction tables as its validated config (tables' overrides applied)."""
    return {name: cfg for name, (cfg, _) in case_configs(configs_dir, tables).items()}


def split_keys(overrides: Mapping[str, Any]) -> tuple[dict[str, Any], dict[str, Any], dict[str, Any]]:
    """A reading's keys for one case as (config keys, airframe changes, measurement options);
    the last two without their prefixes (:data:`AIRCRAFT_PREFIX`, :data:`MEASURE_PREFIX`)."""
    config, airframe, options = {}, {}, {}
    for k, v in overrides.items():
        if k.startswith(AIRCRAFT_PREFIX):
            airframe[k[len(AIRCRAFT_PREFIX) :]] = v
        elif k.startswith(MEASURE_PREFIX):
            options[k[len(MEASURE_PREFIX) :]] = v
        else:
            config[k] = v
    return config, airframe, options


def _number(value: Any, source: str, key: str, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise InputError(source, key, f"must be {what}, got {value!r}")
    return float(value)


def airframe(aircraft: Aircraft, changes: Mapping[str, Any], source: str) -> Aircraft:
    """``aircraft`` with a reading's airframe changes: ``alpha0_deg`` (deg) and
    ``<coefficient>_scale`` (a factor on that coefficient)."""
    scaled = {}
    for name, value in changes.items():
        key = AIRCRAFT_PREFIX + name
        if name == ALPHA0_KEY[len(AIRCRAFT_PREFIX) :]:
            aircraft = with_alpha0(
                aircraft, math.radians(_number(value, source, key, "a finite number of degrees"))
            )
        elif name.endswith(SCALE_SUFFIX) and name[: -len(SCALE_SUFFIX)] in COEFFICIENT_NAMES:
            coef = name[: -len(SCALE_SUFFIX)]
            scaled[coef] = getattr(aircraft.coefficients, coef) * _number(
                value, source, key, "a finite factor"
            )
        else:
            raise InputError(source, key, "unknown airframe key (alpha0_deg or <coefficient>_scale)")
    return aircraft.with_coefficients(**scaled)


def measure_options(options: Mapping[str, Any], source: str) -> dict[str, Any]:
    """A reading's measurement options, checked: ``settle_band``, a key of
    :data:`rcsim.sim.metrics.SETTLE_BANDS`."""
    for name, value in options.items():
        key = MEASURE_PREFIX + name
        if name != "settle_band":
            raise InputError(source, key, "unknown measurement option (settle_band)")
        if value not in SETTLE_BANDS:
            raise InputError(
                source, key, f"unknown settling band {value!r} (known: {', '.join(SETTLE_BANDS)})"
            )
    return dict(options)


def resolve(cfg: Config, overrides: Mapping[str, Any], source: str):
    """The case of ``cfg`` with a reading's config and airframe keys set (measurement options,
    :data:`MEASURE_PREFIX`, are checked and otherwise ignored here: :func:`run_task` applies them)."""
    keys, changes, options = split_keys(overrides)
    measure_options(options, source)
    cfg = cfg.with_updates(keys, source) if keys else cfg
    aircraft = airframe(resolve_aircraft(cfg), changes, source) if changes else None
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
            options = split_keys(overrides)[2]
            measured.update(measure({name: simulate(case)}, {name: case.aircraft}, **options))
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
    approximate = tuple(s.path for s in tables.expanded if s.qualitative)
    verdicts = {rid: s.verdicts for rid, s in scored.items()}
    analysis = analyse(verdicts, default.id, statements, search.explained_by, approximate)
    combined = combine(analysis, {r.id: r for r in readings}, default.id)
    if combined is not None and combined.id not in scored:
        total += 1
        execute([combined])
        analysis = analyse(
            {rid: s.verdicts for rid, s in scored.items()},
            default.id,
            statements,
            search.explained_by,
            approximate,
        )
    fig1 = threshold(search, grid, configs, tables, paper)
    meta = {
        **code_provenance(),
        "created": utc_now_iso(),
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
        approximate=approximate,
        chance=chances(search, tables, paper, scored, default.id, approximate),
        fig1=fig1,
    )


def threshold(
    search: SearchDef,
    grid: Grid,
    configs: Mapping[str, Config],
    tables: Tables,
    paper: Mapping[str, Any],
) -> Threshold | None:
    """The curves of Fig. 1 near its jump threshold (``fig1_threshold`` of the search table), on
    the given grid, with the paper's sideslip and the report's tolerance for it."""
    d = search.fig1_threshold
    if d is None:
        return None
    cfg = configs[d.case]
    if cfg.controller.law != "open_loop":
        raise InputError("readings_search.yaml", "fig1_threshold.case", f"{d.case} is not an open-loop case")
    aircraft = build_case(cfg, d.case).aircraft
    spec = next(s for s in tables.expanded if s.case == d.case and s.measure == "beta_min_deg")
    curves = {
        p: curve(cfg, p, axis.grid(grid).values(), d.durations_s, aircraft) for p, axis in d.curves.items()
    }
    return Threshold(curves, float(lookup(paper, spec.path)), tables.tolerance(spec))


def chances(
    search: SearchDef,
    tables: Tables,
    paper: Mapping[str, Any],
    scored: Mapping[str, Scored],
    default_id: str,
    approximate: Sequence[str] = (),
) -> dict[str, Chance]:
    """Per statement, :func:`~rcsim.experiments.reproduction.readings_search.chance` over the
    readings that rerun its rows' cases (the others repeat the default's values)."""
    specs = {s.path: s for s in tables.expanded}
    base = scored[default_id].verdicts
    free = {rid for rid, x in scored.items() if not explanation(rid, x.verdicts, base, approximate).broken}
    out = {}
    for name, st in search.statements.items():
        cases = {specs[r].case for r in st.rows}
        values = {
            rid: [x.values.get(r) for r in st.rows] for rid, x in scored.items() if cases & set(x.cases)
        }
        out[name] = chance(
            values,
            [lookup(paper, r) for r in st.rows],
            [tables.tolerance(specs[r]) for r in st.rows],
            free,
            search.explained_by,
        )
    return out


def write_outputs(o: Outcome, out_dir: Path, force: bool = False) -> list[Path]:
    """readings.md, readings.json, readings.csv in ``out_dir``, each written atomically, and
    fig1_threshold.png when the search has the Fig. 1 curves."""
    out_dir = Path(out_dir)
    texts = {"readings.md": to_markdown(o), "readings.json": to_json(o), "readings.csv": to_csv(o)}
    paths = [write_bytes(out_dir / name, text, force=force) for name, text in texts.items()]
    if o.fig1 is not None:
        from ..plotting.png import save_png
        from ..plotting.rolls import threshold_figure
        from ..plotting.runs import DPI

        fig = threshold_figure(list(o.fig1.curves.values()), o.fig1.paper_beta_deg)
        paths.append(save_png(fig, out_dir / FIG1_FIGURE, DPI))
    return paths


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
    "airframe",
    "base_configs",
    "chances",
    "check_output",
    "default_workers",
    "evidence",
    "measure_options",
    "readings",
    "resolve",
    "run_search",
    "run_task",
    "split_keys",
    "summary",
    "threshold",
    "to_csv",
    "to_json",
    "to_markdown",
    "validate_grid",
    "write_outputs",
]
