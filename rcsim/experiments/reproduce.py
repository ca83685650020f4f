"""``rcsim reproduce``: every case of the paper (docs/model.md, section 10), its figures and the
report. This module is the orchestration only:

- what is run, drawn, measured and judged is data: ``rcsim/data/reproduction.yaml``, loaded and
  validated by :mod:`rcsim.experiments.reproduction.tables` (:data:`CASES`, :data:`SPECS`);
- the measurements are :func:`rcsim.sim.metrics.measurements`;
- rows, verdicts, readings and the prose are :mod:`rcsim.experiments.reproduction.scoring`
  (pure, callable on any results: :func:`~rcsim.experiments.reproduction.scoring.score`);
- here: validate every case up front, simulate, draw the figures in worker processes meanwhile
  (:mod:`rcsim.experiments.reproduction.render`), write the HDF5 results, report.md and
  report.json, and compare with the expected values.

``--check`` compares the key figures of every case with ``rcsim/data/expected.json`` (what
rcsim produced when the cases were last verified, with tolerances) and checks the premises of
the report's prose; a drift fails loudly. Updating that file is a deliberate act:
``rcsim reproduce --update-expected``.
"""

from __future__ import annotations

import contextlib
import json
import math
import time
from collections.abc import Callable, Mapping, Sequence
from importlib import resources
from pathlib import Path
from typing import Any

from ..api import load_case
from ..base.clock import utc_now_iso
from ..base.errors import InputError
from ..io.config import Config, load_config, packaged_configs_dir
from ..io.result import Result, Status
from ..io.store import check_writable, code_provenance, write_bytes, write_result
from ..sim.case import Case
from ..sim.simulate import compile_ahead, simulate
from .report import Report, load_paper
from .reproduction.render import (
    DEFAULT_WORKERS,
    FigureTask,
    Workers,
    draw_figures,
    steady_rolls_note,
    wait_all,
)
from .reproduction.scoring import build_report, figure_titles, measure, premise_failures
from .reproduction.tables import Tables, load_tables
from .reproduction.templates import Expr, render

KEY_FIGURES = ("phi_final_deg", "alpha_final_deg", "beta_peak_abs_deg", "p_peak_degps", "q_peak_degps",
               "r_peak_degps", "delta_a_peak_deg", "delta_r_peak_deg", "delta_e_peak_deg",
               "phi_err_peak_deg", "alpha_err_peak_deg")
EXPECTED_RTOL, EXPECTED_ATOL = 1e-4, 1e-5
"""Drift tolerance of --check: |now - expected| <= atol + rtol |expected| (deg, deg/s).
Far below any scientific change, far above rounding differences between machines."""


def __getattr__(name: str) -> Any:
    """``CASES`` (name -> case definition) and ``SPECS`` (every reported quantity's spec), from
    the packaged tables."""
    if name == "CASES":
        return load_tables().cases
    if name == "SPECS":
        return list(load_tables().expanded)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def default_configs_dir() -> Path:
    """The paper's configs as packaged with rcsim (``rcsim/data/configs``; the repository's
    ``configs/`` is a link to it), so ``rcsim reproduce`` runs from any directory."""
    return packaged_configs_dir()


def expected_path() -> Path:
    return Path(str(resources.files("rcsim").joinpath("data", "expected.json")))


def case_configs(configs_dir: Path | None = None,
                 tables: Tables | None = None) -> dict[str, tuple[Config, Path]]:
    """Every case of the tables as its validated config (the tables' overrides applied, named
    after the case), with the file it came from."""
    tables = tables or load_tables()
    configs_dir = Path(configs_dir) if configs_dir is not None else default_configs_dir()
    out = {}
    for name, cd in tables.cases.items():
        path = configs_dir / cd.config
        cfg = load_config(path)
        if cd.overrides:
            cfg = cfg.with_updates(dict(cd.overrides), str(path))
        out[name] = (cfg.model_copy(update={"name": name}), path)
    return out


def load_cases(configs_dir: Path | None = None, tables: Tables | None = None) -> dict[str, Case]:
    """Every case of the tables, validated and resolved (config, overrides, name) before any runs."""
    configs = case_configs(configs_dir, tables)
    return {name: load_case(cfg, str(path)) for name, (cfg, path) in configs.items()}


def run_cases(configs_dir: Path, out_dir: Path, progress: Callable[[str], None] | None = None,
              force: bool = False) -> dict[str, Result]:
    """Validate every case up front, then run and store them (``out_dir/results/<case>.h5``)."""
    results = {}
    for name, case in load_cases(configs_dir).items():
        if progress:
            progress(name)
        results[name] = simulate(case)
        write_result(results[name], Path(out_dir) / "results" / f"{name}.h5", force=force)
    return results


def case_label(case: str, measured: Mapping[str, Any], tables: Tables | None = None) -> str:
    """A case's readable name in figure legends: its title from the tables, rendered with its
    measurements ('adaptive law, FC1, printed gamma (1, 1, 50)'), not its id."""
    return render((tables or load_tables()).cases[case].title, measured)


def figure_tasks(results: Mapping[str, Result], measured: Mapping[str, Mapping[str, Any]], out_dir: Path,
                 tables: Tables | None = None, paper: Mapping[str, Any] | None = None,
                 names: Sequence[str] | None = None) -> list[FigureTask]:
    """One task per figure ``names`` of the tables (default: all), ``out_dir/<figure>.png``."""
    tables = tables or load_tables()
    names = list(tables.figures) if names is None else names
    titles = figure_titles(measured, tables, paper, names)
    tasks = []
    for name in names:
        f = tables.figures[name]
        labels = tuple(case_label(c, measured[c], tables) for c in f.cases)
        tasks.append(FigureTask(path=Path(out_dir) / f"{name}.png", panels=f.panel_keys(), title=titles[name],
                                results=tuple(results[c] for c in f.cases), labels=labels))
    return tasks


def layout_groups(tables: Tables | None = None) -> list[list[str]]:
    """The figures grouped by layout (panels, number of cases), in order of first appearance:
    a worker draws a group on one reused figure."""
    groups: dict[tuple, list[str]] = {}
    for name, f in (tables or load_tables()).figures.items():
        groups.setdefault((f.panel_keys(), len(f.cases)), []).append(name)
    return list(groups.values())


def _meta(results: Mapping[str, Result]) -> dict[str, Any]:
    return {**code_provenance(),
            "created": utc_now_iso(),
            "cases": ", ".join(f"{k} ({v.status.value})" for k, v in results.items())}


def reproduce(out_dir: Path, configs_dir: Path | None = None, progress: Callable[[str], None] | None = None,
              force: bool = False, workers: int | None = None,
              ) -> tuple[Report, dict[str, Result], dict[str, dict]]:
    """Run every case, write results, figures, report.md and report.json into ``out_dir``.

    ``workers``: processes drawing the figures meanwhile (default
    :data:`~rcsim.experiments.reproduction.render.DEFAULT_WORKERS`; 1 draws them in this process).
    Returns the report, the results and their measurements, by case.
    """
    out_dir = Path(out_dir)
    if (out_dir / "report.json").exists() and not force:
        raise InputError(out_dir, None, "already holds a reproduction; pass --force to overwrite it")
    tables, paper = load_tables(), load_paper()
    cases = load_cases(configs_dir, tables)
    if not force:  # every file it writes, before anything runs
        for path in outputs(out_dir, cases, tables):
            check_writable(path, force)
    compile_ahead(cases.values())  # a fresh machine's compiles, two at once, before the first run
    existed, started = out_dir.exists(), time.time_ns()
    try:
        return _reproduce_into(out_dir, cases, tables, paper, progress, workers)
    except BaseException:  # a write that cannot finish, Ctrl-C: no partial reproduction is left
        for path in outputs(out_dir, cases, tables):
            with contextlib.suppress(OSError):
                if path.stat().st_mtime_ns >= started:  # this call's (with --force, older ones stay)
                    path.unlink()
        for directory in ((out_dir / "results", out_dir) if not existed else (out_dir / "results",)):
            with contextlib.suppress(OSError):
                directory.rmdir()  # only if empty
        raise


def _reproduce_into(out_dir: Path, cases: Mapping[str, Case], tables: Tables, paper: Mapping[str, Any],
                    progress: Callable[[str], None] | None, workers: int | None
                    ) -> tuple[Report, dict[str, Result], dict[str, dict]]:
    """:func:`reproduce`'s runs and writes, its checks done."""
    rolls = tables.steady_rolls
    aircraft = {name: case.aircraft for name, case in cases.items()}
    waiting = layout_groups(tables)
    with Workers(DEFAULT_WORKERS if workers is None else workers) as pool:
        results: dict[str, Result] = {}
        measured: dict[str, dict] = {}
        rolls_note, figures = None, []
        for name, case in cases.items():
            if progress:
                progress(name)
            results[name] = simulate(case)
            # written at once: a write that cannot finish (a full disk) ends the reproduction here,
            # before the next simulation and before any figure is drawn
            write_result(results[name], out_dir / "results" / f"{name}.h5", force=True)
            measured.update(measure({name: results[name]}, aircraft))
            if name == rolls.case:  # the longest task: start it as soon as its run is there
                beta = float(Expr.parse(rolls.paper_beta_deg).evaluate({"paper": paper}))
                rolls_path = out_dir / f"{rolls.figure}.png"
                rolls_note = pool.submit(steady_rolls_note, results[name], rolls_path, beta)
            ready = [g for g in waiting if all(c in results for f in g for c in tables.figures[f].cases)]
            for group in ready:  # every case of these figures has run: draw them meanwhile
                waiting.remove(group)
                tasks = figure_tasks(results, measured, out_dir, tables, paper, group)
                figures.append(pool.submit(draw_figures, tasks))
        analysis = {"steady_rolls": rolls_note.result()}
        wait_all(figures)
    report = build_report(results, measured, analysis, _meta(results), tables, paper)
    write_bytes(out_dir / "report.md", report.to_markdown(), force=True)
    write_bytes(out_dir / "report.json", report.to_json(), force=True)
    return report, results, measured


def outputs(out_dir: Path, cases: Mapping[str, Any], tables: Tables) -> list[Path]:
    """Every file :func:`reproduce` writes into ``out_dir``: the runs, the figures, the report."""
    return ([out_dir / "results" / f"{name}.h5" for name in cases]
            + [out_dir / f"{name}.png" for name in tables.figures]
            + [out_dir / f"{tables.steady_rolls.figure}.png", out_dir / "report.md", out_dir / "report.json"])


def key_figures(measured: Mapping[str, Mapping[str, Any]]) -> dict[str, dict[str, float]]:
    return {case: {k: float(m[k]) for k in KEY_FIGURES if k in m and math.isfinite(m[k])}
            for case, m in measured.items()}


def check_expected(measured: Mapping[str, Mapping[str, Any]], path: Path) -> list[str]:
    """Drifts of the key figures from the expected file, and premises of the report's prose
    that no longer hold, as one line each (empty: no drift)."""
    try:
        expected = json.loads(Path(path).read_text())
    except FileNotFoundError:
        raise InputError(path, None, "expected-values file not found") from None
    except json.JSONDecodeError as exc:
        raise InputError(path, None, f"malformed JSON: {exc.msg}") from None
    rtol, atol = expected.get("rtol", EXPECTED_RTOL), expected.get("atol", EXPECTED_ATOL)
    now = key_figures(measured)
    drifts = []
    for case, figs in expected.get("cases", {}).items():
        if case not in now:
            drifts.append(f"{case}: case missing from this reproduction")
            continue
        for k, v in figs.items():
            got = now[case].get(k)
            if got is None or not abs(got - v) <= atol + rtol * abs(v):
                drifts.append(f"{case}.{k}: expected {v:.6g}, got {got if got is None else f'{got:.6g}'}")
    for case in sorted(set(now) - set(expected.get("cases", {}))):
        drifts.append(f"{case}: no expected values (run --update-expected after review)")
    if set(load_tables().cases) <= set(measured):
        drifts += [f"premise no longer holds: {p}" for p in premise_failures(measured)]
    return drifts


def write_expected(measured: Mapping[str, Mapping[str, Any]], path: Path) -> Path:
    data = {"rtol": EXPECTED_RTOL, "atol": EXPECTED_ATOL, **code_provenance(),
            "updated": utc_now_iso(),
            "cases": key_figures(measured)}
    return write_bytes(path, json.dumps(data, indent=1) + "\n", force=True)


__all__ = ["KEY_FIGURES", "check_expected", "expected_path", "figure_tasks", "key_figures", "layout_groups",
           "load_cases", "reproduce", "run_cases", "write_expected", "Status"]  # and CASES, SPECS
