"""The ``rcsim tune`` command (registered on :data:`rcsim.cli.app`): the comparison protocol
for every law by default, the grid procedure where a tuning file or ``--grid`` asks for it
(docs/tuning.md).

Thin: read the protocol file, the tuning file or a config and ``--over`` (every error before any
run: one line on stderr, exit 2, nothing written), run the sweeps with a progress bar, print the
choices. ``rcsim tune CONFIG --over KEY=LOW:HIGH`` is the protocol of that one config;
``--grid`` with ``--over KEY=VALUES`` (the sweep grammar) is the grid procedure. ``--check``
reruns the shipped tuned configs against ``rcsim/data/tuned.json`` (exit 1 on a drift). No
feasible point for a law is exit 1 for the grid procedure (its sweep file is kept); the protocol
reports it and goes on.
"""

from __future__ import annotations

import shlex
import sys
from pathlib import Path
from typing import Annotated

import typer

from ..base.errors import InputError, OutputExistsError, RcsimError
from .console import console, err_console, fail
from .options import parse_overrides


def _command(target: Path, over: list[str], sets: list[str], out: Path | None,
             configs_dir: Path | None, grid: bool = False) -> str:
    parts = ["rcsim", "tune", str(target)] + (["--grid"] if grid else [])
    for o in over:
        parts += ["--over", o]
    for s in sets:
        parts += ["--set", s]
    if out is not None:
        parts += ["--out", str(out)]
    if configs_dir is not None:
        parts += ["--configs-dir", str(configs_dir)]
    return shlex.join(parts)


def _check(expected: Path | None, configs_dir: Path | None) -> None:
    from ..experiments.tuning.check import check_tuned, expected_tuned_path

    path = expected or expected_tuned_path()
    try:
        drifts = check_tuned(path, configs_dir)
    except RcsimError as exc:
        fail(exc)
    if drifts:
        for d in drifts:
            err_console.print(f"drift: {d}", markup=False, highlight=False)
        err_console.print(f"tune --check: {len(drifts)} figures drifted from {path}", markup=False,
                          highlight=False)
        raise typer.Exit(code=1)
    console.print(f"tune --check: every tuned config reproduces {path}", highlight=False)


def tune_command(
    target: Annotated[Path | None, typer.Argument(
        help="a protocol file (budget:, cap:), a grid tuning file (laws: ... free:), or a config with --over",
        show_default=False)] = None,
    over: Annotated[list[str] | None, typer.Option(
        "--over", help="with a config: a free gain and its log range KEY=LOW:HIGH (the protocol), or with "
        "--grid its values KEY=start:stop:lin|log:n or KEY=a,b,c (repeatable)")] = None,
    grid: Annotated[bool, typer.Option(
        "--grid", help="with a config: the grid procedure (issue 13) instead of the protocol")] = False,
    budget: Annotated[int | None, typer.Option(
        "--budget", help="with a config: Sobol points, a power of two (default 32)",
        show_default=False)] = None,
    seed: Annotated[int | None, typer.Option(
        "--seed", help="with a config: the Sobol scramble (default 0)", show_default=False)] = None,
    campaign: Annotated[Path | None, typer.Option(
        "--campaign", help="with a config: the campaign whose criterion and draws the protocol uses",
        show_default=False)] = None,
    draws: Annotated[int | None, typer.Option(
        "--draws", help="with a config: the campaign's first draws flown besides the nominal airframe "
        "(default 2 with --campaign, else 0)", show_default=False)] = None,
    cap: Annotated[float | None, typer.Option(
        "--cap", help="with a config: the actuator bandwidth (rad/s) the per-axis cap derives from "
        "(default 20.2, the F-16 model's)", show_default=False)] = None,
    cap_factor: Annotated[float | None, typer.Option(
        "--cap-factor", help="with a config: every crossover <= cap / factor (default 2)",
        show_default=False)] = None,
    no_frontiers: Annotated[bool, typer.Option(
        "--no-frontiers", help="with a config: skip the chosen points' hardware frontiers")] = False,
    set_: Annotated[list[str] | None, typer.Option(
        "--set", help="KEY=VALUE applied to every run, e.g. duration_s=5 (repeatable)")] = None,
    out: Annotated[Path | None, typer.Option(
        "--out", "-o", help="output directory (default results/tuning_<name>)")] = None,
    configs_dir: Annotated[Path | None, typer.Option(
        "--configs-dir", help="where the tuned configs go (default: the output directory; never inside the "
        "rcsim package, which configs/ links to)")] = None,
    force: Annotated[bool, typer.Option(
        "--force", help="overwrite earlier reports, tuned configs and sweep files")] = False,
    resume: Annotated[bool, typer.Option("--resume", help="continue interrupted sweeps")] = False,
    workers: Annotated[int | None, typer.Option("--workers", "-j", help="parallel workers")] = None,
    executor: Annotated[str, typer.Option("--executor", help="local or dask")] = "local",
    scheduler: Annotated[str | None, typer.Option("--scheduler", help="dask scheduler address")] = None,
    check: Annotated[bool, typer.Option(
        "--check", help="rerun the tuned configs listed in the expected file; exit 1 on a drift")] = False,
    update_expected: Annotated[bool, typer.Option(
        "--update-expected",
        help="after tuning, merge its tuned.json into the expected file (a reviewed act)")] = False,
    expected: Annotated[Path | None, typer.Option(
        "--expected", help="expected-values JSON (default rcsim/data/tuned.json)")] = None,
    profile: Annotated[Path | None, typer.Option(
        "--profile", help="a hardware profile laid over every run (profiles/realistic.yaml)",
        show_default=False)] = None,
) -> None:
    """Tune laws alike: the comparison protocol (a protocol file, or a config with --over KEY=LOW:HIGH), or
    the grid procedure (a tuning file, or --grid); write the chosen configs and a report."""
    from ..base.yamlio import read_yaml
    from ..experiments.executors import make_executor
    from ..experiments.tuning.engine import tune
    from ..experiments.tuning.plan import config_tuning, load_tuning, parse_over
    from ..experiments.tuning.report import same_as_tuned
    from ..experiments.tuning.select import NoFeasiblePointError
    from ..experiments.tuning.spec import TuningError
    from .sweep import execute, profile_options

    over, set_ = list(over or ()), list(set_ or ())
    if check:
        if target is not None or over or update_expected:
            fail(TuningError("--check", None, "takes no TARGET, --over or --update-expected"))
        _check(expected, configs_dir)
        return
    try:
        if target is None:
            raise TuningError("rcsim tune", None, "give a tuning file, or a config and --over KEY=VALUES "
                              "(or --check)")
        data = read_yaml(target, TuningError, what="a tuning file or a config")
        overrides = {**profile_options(profile), **parse_overrides(set_)}
        is_config = isinstance(data, dict) and "controller" in data
        protocol_options = {"--budget": budget, "--seed": seed, "--campaign": campaign, "--draws": draws,
                            "--cap": cap, "--cap-factor": cap_factor, "--no-frontiers": no_frontiers or None}
        given = [k for k, v in protocol_options.items() if v is not None]
        if given and (not is_config or grid):
            raise TuningError(given[0], None, "only with a config and the protocol" + (
                " (not with --grid)" if is_config else f"; {target} names its own procedure"))
        if grid and not is_config:
            raise TuningError("--grid", None, f"only with a config; {target} names its own procedure")
        if isinstance(data, dict) and "cap" in data and "budget" in data:
            _protocol(target, target, over, overrides, out, configs_dir, force, resume,
                      make_executor(executor, workers=workers, scheduler=scheduler),
                      update_expected, expected)
            return
        if is_config and not grid:
            from ..experiments.tuning.protocol import config_protocol, parse_ranges

            if not over:
                raise TuningError("--over", None, "give the free gains and their ranges: --over KEY=LOW:HIGH "
                                  "(repeatable)")
            n_draws = draws if draws is not None else (2 if campaign is not None else 0)
            spec = config_protocol(
                target, parse_ranges(parse_over(over)), budget=32 if budget is None else budget,
                seed=0 if seed is None else seed, campaign=campaign, draws=n_draws, cap_radps=cap,
                cap_factor=2.0 if cap_factor is None else cap_factor, frontiers=[] if no_frontiers else None)
            _protocol(spec, target, [], overrides, out, configs_dir, force, resume,
                      make_executor(executor, workers=workers, scheduler=scheduler),
                      update_expected, expected)
            return
        if isinstance(data, dict) and "laws" in data:
            if over:
                raise TuningError("--over", None, f"only with a config; {target} is a tuning file (its laws "
                                  "name their free gains)")
            spec, plans = load_tuning(target, overrides)
        elif isinstance(data, dict) and "controller" in data:
            spec, plans = config_tuning(target, parse_over(over), overrides)
        else:
            raise TuningError(target, None,
                              "neither a tuning file (laws: ...) nor a config (controller: ...)")
        ex = make_executor(executor, workers=workers, scheduler=scheduler)
    except (InputError, RcsimError) as exc:
        fail(exc)
    target_dir = out if out is not None else Path("results") / f"tuning_{spec.name or target.stem}"
    try:
        outcome = tune(spec, plans, target_dir, configs_dir=configs_dir, executor=ex, resume=resume,
                       force=force,
                       execute=lambda p, path, e, r, f: execute(p, path, e, resume=r, force=f),
                       command=_command(target, over, set_, out, configs_dir, grid), source=str(target))
    except NoFeasiblePointError as exc:
        err_console.print(f"error: {exc}", markup=False, highlight=False, soft_wrap=True)
        raise typer.Exit(code=1) from None
    except (RcsimError, OutputExistsError) as exc:
        fail(exc)
    J = spec.procedure().objective.label
    console.print(f"tuning {spec.name}: {spec.procedure().objective.definition}", highlight=False)
    for r in outcome.results:
        c = r.selection.chosen
        line = (f"  {r.label}: {_gains(c.point)}: {J} {c.objective:.4g} deg, "
                f"stiffness {c.values['stiffness_per_s']:.4g} 1/s")
        if r.matched is not None:
            m = r.matched
            if m.selection is None:
                line += f"; matched to {m.reference}: none in the band"
            elif same_as_tuned(r):
                line += f"; matched to {m.reference}: the same point"
            else:
                mc = m.selection.chosen
                line += (f"; matched to {m.reference}: {_gains(mc.point)}: {J} {mc.objective:.4g} deg, "
                         f"stiffness {mc.values['stiffness_per_s']:.4g} 1/s")
        console.print(line, highlight=False, markup=False)
    console.print(f"wrote {outcome.report_md}, report.json, tuned.json, landscape_*.png, sweep_*.h5 in "
                  f"{target_dir}", highlight=False)
    for p in outcome.configs.values():
        console.print(f"wrote {p}", highlight=False)
    if update_expected:
        _update_expected(outcome.tuned_json, expected)


def _update_expected(tuned_json: Path, expected: Path | None) -> None:
    """``--update-expected``: merge a tuning's ``tuned.json`` into the expected file."""
    from ..experiments.tuning.check import update_expected

    try:
        path = update_expected(tuned_json, expected)
    except RcsimError as exc:
        fail(exc)
    console.print(f"updated expected values: {path}", highlight=False)


def _protocol(protocol, target: Path, over: list[str], overrides: dict, out: Path | None,
              configs_dir: Path | None, force: bool, resume: bool, ex, update: bool,
              expected: Path | None) -> None:
    """``rcsim tune PROTOCOL`` or ``rcsim tune CONFIG --over KEY=LOW:HIGH``: the comparison
    protocol (:mod:`rcsim.experiments.tuning.protocol`) of a file or of a spec built from the
    config."""
    from ..experiments.tuning.protocol import run_protocol
    from ..experiments.tuning.spec import TuningError

    if over:
        fail(TuningError("--over", None, f"only with a config; {target} is a protocol file"))
    target_dir = out if out is not None else Path("results") / f"protocol_{target.stem}"
    try:
        outcomes = run_protocol(protocol, target_dir, overrides, executor=ex, force=force, resume=resume,
                                configs_dir=configs_dir, command=_typed())
    except (RcsimError, OutputExistsError) as exc:
        fail(exc)
    for label, o in outcomes.items():
        for what, idx in (("capped", o.chosen), ("uncapped", o.uncapped)):
            if idx is None:
                console.print(f"  {label} ({what}): {o.runs} runs, no feasible point", highlight=False)
                continue
            bw = ", ".join(f"{b:.4g}" for b in o.bandwidth[idx])
            console.print(f"  {label} ({what}): {o.runs} runs; {_gains(o.points[idx])}: robust J "
                          f"{o.objective[idx]:.4g} deg, crossovers (roll, yaw, pitch) {bw} rad/s"
                          + _frontier_text(o.extra.get(idx, {}).get("frontiers")),
                          highlight=False, markup=False)
    frontiers = " frontiers.h5," if (target_dir / "frontiers.h5").exists() else ""
    console.print(f"wrote {target_dir / 'report.md'}, report.json, tuned.json,{frontiers} sweep_*.h5 "
                  f"and the chosen configs in {configs_dir or target_dir}", highlight=False)
    if update:
        _update_expected(target_dir / "tuned.json", expected)


def _typed() -> str:
    """The command line as typed, when this process is the ``rcsim`` command (not a test's
    runner or another program calling the app)."""
    return shlex.join(["rcsim", *sys.argv[1:]]) if Path(sys.argv[0]).name == "rcsim" else ""


def _frontier_text(fr: dict | None) -> str:
    """The nominal frontiers of a chosen point, for the console (the report has them all)."""
    if not fr:
        return ""
    status = {e.get("status") for e in fr.values()} - {None}
    if status:
        return f"; frontiers: {', '.join(sorted(status))}"
    from ..experiments.tuning.protocol import FRONTIER_UNITS

    parts = []
    for q, e in fr.items():
        name, unit, scale = FRONTIER_UNITS[q]
        v = e["nominal"]
        parts.append(f"{name} {'-' if v is None else f'{scale * v:.4g}'} {unit}")
    return "; frontiers " + ", ".join(parts)


def _gains(point: dict) -> str:
    return ", ".join(f"{k.removeprefix('controller.')}={v:.4g}" if isinstance(v, float)
                     else f"{k.removeprefix('controller.')}={v}" for k, v in point.items())


__all__ = ["tune_command"]
