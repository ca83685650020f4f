"""The ``rcsim tune`` command (registered on :data:`rcsim.cli.app`): one tuning procedure for
every law (docs/tuning.md).

Thin: read the tuning file (or a config and ``--over``), plan every sweep (every error before
any run: one line on stderr, exit 2, nothing written), run them with a progress bar, print the
choices. ``--check`` reruns the shipped tuned configs against ``rcsim/data/tuned.json`` (exit 1
on a drift). No feasible point for a law is exit 1 (its sweep file is kept).
"""

from __future__ import annotations

import shlex
from pathlib import Path
from typing import Annotated

import typer

from ..base.errors import InputError, OutputExistsError, RcsimError
from ..base.yamlio import read_yaml
from .console import console, err_console, fail
from .options import parse_overrides


def _command(target: Path, over: list[str], sets: list[str], out: Path | None,
             configs_dir: Path | None) -> str:
    parts = ["rcsim", "tune", str(target)]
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
        help="a tuning file (with laws:), or one config together with --over", show_default=False)] = None,
    over: Annotated[list[str] | None, typer.Option(
        "--over", help="with a config: a free gain and its values, KEY=start:stop:lin|log:n or KEY=a,b,c "
        "(repeatable)")] = None,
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
        help="after tuning, write its tuned.json as the expected file (a reviewed act)")] = False,
    expected: Annotated[Path | None, typer.Option(
        "--expected", help="expected-values JSON (default rcsim/data/tuned.json)")] = None,
    profile: Annotated[Path | None, typer.Option(
        "--profile", help="a hardware profile laid over every run (profiles/realistic.yaml)",
        show_default=False)] = None,
) -> None:
    """Tune every law's free gains by one procedure; write tuned configs and a report."""
    from ..experiments.executors import make_executor
    from ..experiments.tuning.check import update_expected as write_expected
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
        if isinstance(data, dict) and "cap" in data and "budget" in data:
            _protocol(target, over, overrides, out, force, resume, make_executor(executor, workers=workers,
                                                                                 scheduler=scheduler))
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
                       command=_command(target, over, set_, out, configs_dir), source=str(target))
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
        try:
            path = write_expected(outcome.tuned_json, expected)
        except RcsimError as exc:
            fail(exc)
        console.print(f"updated expected values: {path}", highlight=False)


def _protocol(target: Path, over: list[str], overrides: dict, out: Path | None, force: bool, resume: bool,
              ex) -> None:
    """``rcsim tune PROTOCOL``: the comparison protocol (:mod:`rcsim.experiments.tuning.protocol`)."""
    from ..experiments.tuning.protocol import run_protocol
    from ..experiments.tuning.spec import TuningError

    if over:
        fail(TuningError("--over", None, f"only with a config; {target} is a protocol file"))
    target_dir = out if out is not None else Path("results") / f"protocol_{target.stem}"
    try:
        outcomes = run_protocol(target, target_dir, overrides, executor=ex, force=force, resume=resume)
    except (RcsimError, OutputExistsError) as exc:
        fail(exc)
    for label, o in outcomes.items():
        if o.chosen is None:
            console.print(f"  {label}: {o.runs} runs, no feasible point", highlight=False)
            continue
        bw = ", ".join(f"{b:.4g}" for b in o.bandwidth[o.chosen])
        console.print(f"  {label}: {o.runs} runs; {_gains(o.points[o.chosen])}: robust J "
                      f"{o.objective[o.chosen]:.4g} deg, crossovers (roll, yaw, pitch) {bw} rad/s",
                      highlight=False, markup=False)
    console.print(f"wrote {target_dir / 'report.md'}, report.json, sweep_*.h5, *_protocol.yaml",
                  highlight=False)


def _gains(point: dict) -> str:
    return ", ".join(f"{k.removeprefix('controller.')}={v:.4g}" if isinstance(v, float)
                     else f"{k.removeprefix('controller.')}={v}" for k, v in point.items())


__all__ = ["tune_command"]
