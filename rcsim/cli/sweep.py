"""The ``rcsim sweep`` command (registered on :data:`rcsim.cli.app`).

Thin: parse options, plan (every error before any run: one line on stderr, exit 2, nothing
written), run with a progress bar, print a summary. The work is in :mod:`rcsim.experiments.sweeps`.
The speed benchmark is a script, ``benchmarks/bench.py``.
"""

from __future__ import annotations

import signal
import time
from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from ..base.errors import InputError, OutputExistsError, OutputWriteError, RcsimError
from ..base.limits import MAX_RUNS
from .console import (
    EXIT_FAILED,
    EXIT_INTERRUPTED,
    EXIT_TERMINATED,
    EXIT_WRITE,
    Terminated,
    console,
    err_console,
    fail,
)
from .options import parse_histories, parse_overrides

if TYPE_CHECKING:
    from rich.progress import Progress

    from ..experiments.sweeps.engine import SweepOutcome, SweepProgress
    from ..experiments.sweeps.plan import Plan

MAX_FAILURES_SHOWN = 5

class ExecutorName(StrEnum):
    """Choices of ``--executor``."""

    local = "local"
    dask = "dask"


class _ProgressBar:
    """A rich bar (runs done, failures, ETA), shown only on a terminal."""

    def __init__(self, title: str) -> None:
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        self._bar = Progress(
            TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
            TextColumn("{task.fields[failures]}"), TimeElapsedColumn(), TextColumn("ETA"),
            TimeRemainingColumn(), console=console, disable=not console.is_terminal,
        )
        self._title = title
        self._task = None

    def __call__(self, p: SweepProgress) -> None:
        failures = f"{p.failed} failed, {p.left_region} left region"
        if self._task is None:
            self._bar.start()
            self._task = self._bar.add_task(self._title, total=p.total, completed=p.done, failures=failures)
        self._bar.update(self._task, completed=p.done, failures=failures)

    def close(self) -> None:
        self._bar.stop()


def _print_outcome(plan: Plan, outcome: SweepOutcome) -> None:
    from ..io.result import Status

    if outcome.already_complete:
        console.print(f"{outcome.path}: already complete ({plan.n_runs} runs); nothing to do",
                      highlight=False)
        return
    counts = ", ".join(f"{outcome.count(s)} {s.value.replace('_', ' ')}" for s in Status)
    resumed = f"; {outcome.resumed} from the journal" if outcome.resumed else ""
    console.print(f"wrote {outcome.path}: {plan.n_runs} runs ({counts}{resumed}) in {outcome.wall_s:.1f} s",
                  highlight=False)
    bad = [r for r in outcome.records if r.status is not Status.COMPLETED]
    for r in bad[:MAX_FAILURES_SHOWN]:
        console.print(f"  run {r.index} ({plan.describe(r.index)}): {r.status.value}: {r.status_detail}",
                      highlight=False, markup=False)
    if len(bad) > MAX_FAILURES_SHOWN:
        console.print(f"  ... and {len(bad) - MAX_FAILURES_SHOWN} more (see runs/status in the file)",
                      highlight=False)


def sweep_command(
    target: Annotated[str, typer.Argument(
        help="the word 'gamma' (then BASE_CONFIG) or a sweep spec (YAML)", metavar="gamma|SPEC.yaml")],
    base_config: Annotated[Path | None, typer.Argument(help="with 'gamma': the base config")] = None,
    gamma1: Annotated[str | None, typer.Option(
        "--gamma1", help="gamma1 values: start:stop:lin|log:n, a,b,c, or one value")] = None,
    gamma2: Annotated[str | None, typer.Option("--gamma2", help="gamma2 values (as --gamma1)")] = None,
    gamma3: Annotated[str | None, typer.Option("--gamma3", help="gamma3 values (as --gamma1)")] = None,
    out: Annotated[Path | None, typer.Option(
        "--out", "-o", help="output HDF5 (default results/sweep_<name>.h5)")] = None,
    resume: Annotated[bool, typer.Option("--resume", help="continue an interrupted sweep")] = False,
    force: Annotated[bool, typer.Option(
        "--force", help="overwrite the output / discard an interrupted sweep's journal")] = False,
    workers: Annotated[int | None, typer.Option(
        "--workers", "-j", help="parallel workers (default: every core)")] = None,
    executor: Annotated[ExecutorName, typer.Option("--executor", help="where runs execute")] =
        ExecutorName.local,
    scheduler: Annotated[str | None, typer.Option(
        "--scheduler", help="dask scheduler address (default: a local dask cluster)")] = None,
    save_histories: Annotated[str | None, typer.Option(
        "--save-histories", help="run indices whose time histories to keep (0,3,5) or 'all'")] = None,
    set_: Annotated[list[str] | None, typer.Option(
        "--set", help="KEY=VALUE applied to every run, e.g. solver.rtol=1e-9 (repeatable)")] = None,
    max_runs: Annotated[int | None, typer.Option(
        "--max-runs", help=f"refuse plans of more runs than this (default {MAX_RUNS})", show_default=False)]
        = None,
    strict: Annotated[bool, typer.Option(
        "--strict", help="exit 3 if any run failed (default: exit 0, the failures listed)")] = False,
    profile: Annotated[Path | None, typer.Option(
        "--profile", help="a hardware profile laid over every run (profiles/realistic.yaml)",
        show_default=False)] = None,
) -> None:
    """Run a parameter sweep into one HDF5 file: a gamma sweep or any keys of a sweep spec."""
    from ..experiments.executors import make_executor
    from ..experiments.sweeps.plan import default_sweep_output, gamma_plan, load_spec
    from ..io.result import Status

    gammas = {1: gamma1, 2: gamma2, 3: gamma3}
    planning = PlanningProgress()
    try:
        limit = parse_max_runs(max_runs)
        histories = parse_histories(save_histories)
        overrides = {**profile_options(profile), **parse_overrides(set_)}
        if target == "gamma":
            if base_config is None:
                raise RcsimError("rcsim sweep gamma: BASE_CONFIG is required")
            plan = gamma_plan(base_config, gammas, save_histories=histories, overrides=overrides,
                              max_runs=limit, progress=planning)
        else:
            given = [f"--gamma{i}" for i, v in gammas.items() if v is not None]
            if given:
                raise RcsimError(f"{given[0]}: only with 'rcsim sweep gamma BASE_CONFIG'")
            if base_config is not None:
                raise RcsimError(f"{base_config}: unexpected argument (a sweep spec names its base config)")
            plan = load_spec(target, save_histories=histories, overrides=overrides, max_runs=limit,
                             progress=planning)
        ex = make_executor(executor.value, workers=workers, scheduler=scheduler)
    except RcsimError as exc:
        planning.close()
        if save_histories is not None and getattr(exc, "key", None) == "save_histories":
            fail(InputError("--save-histories", None, exc.reason))  # the option, not the file, is at fault
        fail(exc)
    planning.close()
    target_path = out if out is not None else default_sweep_output(plan)
    outcome = execute(plan, target_path, ex, resume=resume, force=force)
    _print_outcome(plan, outcome)
    if strict and outcome.count(Status.FAILED):
        raise typer.Exit(code=EXIT_FAILED)


def profile_options(path: Path | None) -> dict:
    """``--profile``: the profile's actuator keys as overrides (applied before ``--set``'s)."""
    if path is None:
        return {}
    from ..io.profile import load_profile, profile_overrides

    return profile_overrides(load_profile(path)[0])


def parse_max_runs(value: int | None) -> int:
    """``--max-runs``: at least 1; not given: :data:`MAX_RUNS`."""
    if value is None:
        return MAX_RUNS
    if value < 1:
        raise InputError("--max-runs", None, f"must be at least 1, got {value}")
    return value


class PlanningProgress:
    """Shown only if planning takes more than a second: a transient bar on a terminal, else
    one line on stderr."""

    DELAY_S = 1.0

    def __init__(self) -> None:
        self._start = time.monotonic()
        self._bar: Progress | None = None
        self._task = None
        self._said = False

    def __call__(self, done: int, total: int) -> None:
        if time.monotonic() - self._start < self.DELAY_S or done >= total:
            return
        if not err_console.is_terminal:
            if not self._said:
                err_console.print(f"planning {total} runs ...", highlight=False)
                self._said = True
            return
        if self._bar is None:
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

            self._bar = Progress(TextColumn("planning"), BarColumn(), MofNCompleteColumn(),
                                 TimeElapsedColumn(), console=err_console, transient=True)
            self._bar.start()
            self._task = self._bar.add_task("planning", total=total)
        self._bar.update(self._task, completed=done)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.stop()
            self._bar = None


def execute(plan: Plan, target_path: Path, ex, resume: bool, force: bool) -> SweepOutcome:
    """Run ``plan`` with a progress bar; bad input ends in :func:`fail`, Ctrl-C (exit 130) and
    SIGTERM (exit 143) with the finished runs safe in the journal. Shared by ``sweep`` and
    ``campaign``."""
    from ..experiments.sweeps.engine import run_sweep
    from ..experiments.sweeps.journal import partial_dir

    bar = _ProgressBar(plan.name)

    def on_term(signum, frame):
        raise Terminated()

    previous = signal.signal(signal.SIGTERM, on_term)
    try:
        outcome = run_sweep(plan, target_path, executor=ex, resume=resume, force=force, progress=bar)
    except (RcsimError, OutputExistsError) as exc:
        bar.close()
        journal = partial_dir(target_path)
        if isinstance(exc, OutputWriteError) and (journal / "journal.jsonl").is_file():
            fail(f"{exc}; the finished runs are kept in {journal}: rerun with --resume to continue",
                 EXIT_WRITE)
        fail(exc)
    except KeyboardInterrupt as exc:
        bar.close()
        terminated = isinstance(exc, Terminated)
        journal = partial_dir(target_path)
        kept = (f"the finished runs are in {journal}; rerun with --resume to continue" if journal.exists()
                else "nothing was written")
        err_console.print(f"{'terminated' if terminated else 'interrupted'}: {kept}", highlight=False,
                          markup=False, soft_wrap=True)
        raise typer.Exit(code=EXIT_TERMINATED if terminated else EXIT_INTERRUPTED) from None
    finally:
        signal.signal(signal.SIGTERM, previous)
    bar.close()
    return outcome


__all__ = ["sweep_command"]
