"""The ``rcsim`` command line: a thin layer over :mod:`rcsim.api`.

User errors (bad configs, parameter files, HDF5 files, arguments) end in one line on stderr
and exit code 2, with nothing written; :func:`_fail` is the one place that maps them.
"""

from __future__ import annotations

import gc
import signal
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from ..base.errors import InputError, OutputExistsError, OutputWriteError, RcsimError
from ..base.limits import MAX_RUNS
from .console import EXIT_FAILED, App, console, err_console, fail, interruptible, progress_bar, show_notices
from .frontier import frontier_command
from .margins import margins_command
from .rolls import rolls_command
from .sweep import sweep_command
from .tune import tune_command

if TYPE_CHECKING:
    from ..io.result import Result

# Each command imports what it needs when it runs: ``rcsim --help`` loads none of the numerical
# core, plotting or scipy (tests/test_startup.py).

app = App(
    name="rcsim",
    help="Adaptive (SDU) flight control of roll-coupled maneuvers: run, validate, plot, reproduce.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


@app.callback()
def _options(
    law_module: Annotated[list[Path] | None, typer.Option(
        "--law-module", metavar="PATH", show_default=False,
        help="a Python file that registers control laws (docs/writing-a-law.md); repeatable")] = None,
) -> None:
    """Adaptive (SDU) flight control of roll-coupled maneuvers: run, validate, plot, reproduce."""
    show_notices()
    for path in law_module or ():
        from .laws import load as load_law

        try:
            load_law(path)
        except InputError as exc:
            fail(exc)


def _evaluations(result: Result) -> str:
    """The run's right-hand-side evaluations in its main integrator calls; a sampled-data run
    integrates one held interval per call of a mapped function, whose calls CasADi does not
    count, and a call that failed reports no counts."""
    stats = result.stats
    if "sample_intervals" in stats:
        return "evaluations not counted (sampled-data run)"
    failed = int(stats.get("failed_calls", 0))
    return f"{int(stats.get('nfev', 0))} evaluations" + (
        f" (and {failed} failed call{'s' if failed > 1 else ''}, not counted)" if failed else "")


def print_summary(result: Result, out: Path | None = None) -> None:
    """The run summary: how it ended, final phi and alpha, peaks (degrees, deg/s)."""
    s = result.summary()
    from rich.table import Table

    table = Table(title=f"{result.name}: {result.status.value} ({result.status_detail})",
                  show_header=True, header_style="bold")
    table.add_column("quantity")
    table.add_column("value", justify="right")
    rows = [
        ("final phi", f"{s['phi_final_deg']:.3f} deg"),
        ("final alpha", f"{s['alpha_final_deg']:.3f} deg"),
        ("peak |beta|", f"{s['beta_peak_abs_deg']:.4g} deg"),
        ("peak p, q, r", f"{s['p_peak_degps']:.2f}, {s['q_peak_degps']:.2f}, {s['r_peak_degps']:.2f} deg/s"),
        ("peak delta_a, delta_r, delta_e",
         f"{s['delta_a_peak_deg']:.2f}, {s['delta_r_peak_deg']:.2f}, {s['delta_e_peak_deg']:.2f} deg"),
        ("solver", f"{result.attrs.get('solver_method', '?')}: {_evaluations(result)}, "
                   f"{1e3 * result.stats.get('integration_s', 0.0):.1f} ms"),
    ]
    if result.stats.get("build_s", 0.0) >= 0.1:  # the closed loop was compiled (or built) first
        rows.append(("closed loop built and compiled", f"{result.stats['build_s']:.2f} s, once"))
    for k, v in rows:
        table.add_row(k, v)
    console.print(table)
    if not result.success:
        console.print(f"note: {result.status.advice}", highlight=False)
    if out is not None:
        console.print(f"wrote {out}", highlight=False)


@app.command(epilog="Without --out the result goes to results/<config-stem>.h5; if that exists, it is kept "
             "and the result goes to the first free numbered sibling (results/<stem>-2.h5, -3, ...), so "
             "the same command can run again and loses nothing. --out PATH writes exactly PATH and "
             "refuses an existing one unless --force.")
def run(
    config: Annotated[Path, typer.Argument(help="YAML experiment config")],
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="output HDF5 (default results/<stem>.h5, or the first "
                                  "free results/<stem>-N.h5 if it exists)", show_default=False)
    ] = None,
    force: Annotated[bool, typer.Option(
        "--force", help="overwrite an existing output (without --out: results/<stem>.h5 itself)")] = False,
    profile: Annotated[Path | None, typer.Option(
        "--profile", help="a hardware profile laid over the config (profiles/realistic.yaml)",
        show_default=False)] = None,
) -> None:
    """Run one config and write its time histories to HDF5 (never over an existing result
    unless --out and --force name it)."""
    from ..api import default_output, load_case
    from ..io.result import Status
    from ..io.store import check_writable, write_result
    from ..sim.simulate import simulate

    target = out if out is not None else default_output(config)
    number = out is None and not force
    try:
        if profile is None:
            case = load_case(config)
        else:
            from ..io.config import load_config
            from ..io.profile import load_profile, profiled

            case = load_case(profiled(load_config(config), load_profile(profile)), str(config))
        check_writable(target, force or number)
    except RcsimError as exc:
        fail(exc)
    with interruptible(f"the run of {config}"):
        try:
            result = simulate(case)
        except MemoryError:
            fail(InputError(config, "solver.output_dt_s", f"out of memory for {len(case.t_out)} output "
                            "samples of the run; raise solver.output_dt_s or shorten duration_s"))
        try:
            written = write_result(result, target, force=force, number=number)
        except RcsimError as exc:
            fail(exc)
    print_summary(result, written)
    if written != target:
        console.print(f"note: {target} exists and was kept", highlight=False)
    if result.status is Status.FAILED:
        raise typer.Exit(code=EXIT_FAILED)


@app.command()
def validate(config: Annotated[Path, typer.Argument(help="YAML experiment config")]) -> None:
    """Check a config (and the aircraft data it names) without running it."""
    from ..api import load_case

    try:
        case = load_case(config)
    except RcsimError as exc:
        fail(exc)
    console.print(f"{config}: ok ({case.law}, {case.aircraft.label}, {case.config.duration_s:g} s, "
                  f"{case.config.plant} model)", highlight=False)


@app.command(epilog="Figures are named after the files drawn: <stem>_response.png (and <stem>_estimates.png) "
             "for a run file, <stem1>+<stem2>_response.png for an overlay, <stem>_lines.png or "
             "<stem>_heatmap*.png for a sweep file, <stem>_run0+<stem>_run3_response.png for its kept "
             "histories, <stem>_diagram.png for a rolls file. An existing figure is refused, before "
             "anything is drawn, unless --force.")
def plot(
    files: Annotated[list[Path], typer.Argument(
        help="rcsim HDF5 results (overlaid), one sweep file or rolls files (side by side)")],
    panels: Annotated[str | None, typer.Option(
        "--panels", help="comma list: a,b,c,d (rates, angles, attitude, deflections), w_a10, w_a13, u_s1, "
                         "w_norm, or the groups response, estimates")] = None,
    out: Annotated[Path, typer.Option("--out", "-o", help="output directory")] = Path("results/figures"),
    fmt: Annotated[str, typer.Option("--format", help="png, pdf or svg (every kind of file)")] = "png",
    histories: Annotated[str | None, typer.Option(
        "--histories", help="with a sweep file: draw the time histories it kept (--save-histories) of these "
        "runs, overlaid, instead of its metrics: run indices (0,3,5) or 'all'", show_default=False)] = None,
    force: Annotated[bool, typer.Option("--force", help="overwrite existing figures in --out")] = False,
) -> None:
    """Draw the paper's figure panels from stored results (never re-simulates); for a sweep
    file, metric-vs-parameter lines (1-D) or heatmaps (2-D and more), or with --histories the
    runs it kept; for rolls files, the bifurcation diagrams (several side by side). Figures are
    named after the files drawn, and never replace existing ones unless --force."""
    from ..analysis.rolls_store import is_rolls_file
    from ..io.store import check_writable, read_result
    from ..io.sweep_file import is_sweep_file, read_sweep
    from ..plotting.files import check_format, overlay_stem
    from ..plotting.rolls import plot_rolls
    from ..plotting.runs import plot_results
    from ..plotting.sweeps import plot_sweep
    from .options import parse_histories

    try:
        check_format(fmt)
        wanted = parse_histories(histories, "--histories")
        check_writable(out, kind="directory")
        sweep = len(files) == 1 and files[0].is_file() and is_sweep_file(files[0])
        if wanted is not None and not sweep:
            raise InputError("--histories", None, "only with one sweep file")
        if files and all(f.is_file() and is_rolls_file(f) for f in files):
            written = plot_rolls(files, out, fmt=fmt, force=force)
        elif sweep and wanted is not None:
            sf = read_sweep(files[0])
            runs = list(sf.histories) if wanted == "all" else wanted
            if not runs:
                raise InputError(files[0], "histories", "no run's time histories were kept (sweep with "
                                 "--save-histories)")
            results = [sf.history(i) for i in runs]
            stem = overlay_stem([f"{files[0].stem}_run{i}" for i in runs])
            written = plot_results(results, out, panels=panels, fmt=fmt, stem=stem, force=force)
        elif sweep:
            metrics = [m.strip() for m in panels.split(",")] if panels else None
            try:
                written = plot_sweep(files[0], out, fmt=fmt, metrics=metrics, force=force)
            except InputError as exc:  # plot_sweep's metrics are the --panels given here
                if exc.source != "metrics":
                    raise
                raise InputError("--panels", exc.key, exc.reason) from None
        else:
            results = [read_result(f) for f in files]
            stem = overlay_stem([f.stem for f in files])  # the files', not the runs' names: never shared
            written = plot_results(results, out, panels=panels, fmt=fmt, stem=stem, force=force)
    except RcsimError as exc:
        fail(exc)
    for p in written:
        console.print(f"wrote {p}", highlight=False)


def _check_expected_file(path: Path) -> None:
    """The expected-values file of ``reproduce --check``: UTF-8 JSON, a mapping with ``cases``."""
    import json

    from ..base.yamlio import read_text

    try:
        data = json.loads(read_text(path))
    except json.JSONDecodeError as exc:
        raise InputError(path, None, f"malformed JSON at line {exc.lineno}: {exc.msg}") from None
    if not isinstance(data, dict) or not isinstance(data.get("cases", {}), dict):
        raise InputError(path, "cases", "not an expected-values file (a JSON object with a 'cases' mapping)")


@app.command()
def reproduce(
    out: Annotated[Path | None, typer.Option(
        "--out", "-o", help="output directory (default results/reproduce; with --readings results/readings)",
        show_default=False)] = None,
    check: Annotated[bool, typer.Option(
        "--check", help="exit 1 if a key figure drifts from the expected values")] = False,
    update_expected: Annotated[bool, typer.Option(
        "--update-expected", help="rewrite the expected values from this run (a reviewed act)")] = False,
    expected: Annotated[Path | None, typer.Option(
        help="expected-values JSON (default: rcsim/data/expected.json)")] = None,
    configs: Annotated[Path | None, typer.Option(
        help="directory of the paper configs (default: the configs packaged with rcsim)")] = None,
    force: Annotated[bool, typer.Option(
        "--force", help="overwrite an earlier reproduction in --out")] = False,
    readings_search: Annotated[bool, typer.Option(
        "--readings", help="instead: the search over the inferred inputs (as rcsim readings)")] = False,
    full: Annotated[bool, typer.Option("--full", help="with --readings: the full grid")] = False,
) -> None:
    """Run every paper case, write results, fig1-fig7.png, report.md and report.json."""
    from ..experiments import reproduce as rp
    from ..io.lock import output_lock
    from ..io.store import check_writable

    if readings_search:
        if check or update_expected or expected is not None:
            fail(InputError("--readings", None,
                            "does not combine with --check, --update-expected or --expected"))
        readings(out=out or Path("results/readings"), full=full, workers=None, configs=configs, force=force)
        return
    if full:
        fail(InputError("--full", None, "needs --readings"))
    out = out or Path("results/reproduce")
    exp_path = expected or rp.expected_path()
    try:
        if check:
            _check_expected_file(exp_path)  # refused before the runs, not after them
        check_writable(out, kind="directory")
        with output_lock(out), progress_bar() as bar:
            task = bar.add_task("reproducing", total=len(rp.CASES))

            def step(name: str) -> None:
                bar.update(task, advance=1, description=f"case {name}")

            report, _, measured = rp.reproduce(out, configs, progress=step, force=force)
    except RcsimError as exc:
        fail(exc)
    counts = {v: sum(r.verdict == v for r in report.rows) for v in ("matches", "close", "differs")}
    console.print(f"{len(report.rows)} reported quantities: {counts['matches']} match, {counts['close']} "
                  f"close, {counts['differs']} differ; wrote {out / 'report.md'}, {out / 'report.json'}, "
                  f"fig1-fig7.png, fig1_rolls.png and results/", highlight=False)
    if update_expected:
        path = rp.write_expected(measured, exp_path)
        console.print(f"updated expected values: {path}", highlight=False)
    if check:
        try:
            drifts = rp.check_expected(measured, exp_path)
        except RcsimError as exc:
            fail(exc)
        if drifts:
            for d in drifts:
                err_console.print(f"drift: {d}", markup=False, highlight=False)
            err_console.print(f"reproduce --check: {len(drifts)} key figures drifted from {exp_path}",
                              markup=False, highlight=False)
            raise typer.Exit(code=1)
        console.print(f"reproduce --check: every key figure within tolerance of {exp_path}", highlight=False)


@app.command()
def readings(
    out: Annotated[Path, typer.Option("--out", "-o", help="output directory")] = Path("results/readings"),
    full: Annotated[bool, typer.Option(
        "--full", help="the full grid (default: the reduced grid CI runs)")] = False,
    workers: Annotated[int | None, typer.Option(
        "--workers", "-j", help="worker processes (default 2, or 1 on one core)", show_default=False)] = None,
    configs: Annotated[Path | None, typer.Option(
        help="directory of the paper configs (default: the configs packaged with rcsim)")] = None,
    force: Annotated[bool, typer.Option("--force", help="overwrite an earlier search in --out")] = False,
) -> None:
    """Search the inferred inputs of the paper's cases; score every reading against all the
    paper's numbers; write readings.md, readings.json, readings.csv and fig1_threshold.png
    (docs/readings.md)."""
    from ..experiments import readings as rd
    from ..io.lock import output_lock

    try:
        if workers is not None and workers < 1:  # before the output is checked and the bar shown
            raise InputError("--workers", None, f"must be at least 1, got {workers}")
        rd.check_output(out, force)
        with output_lock(out), progress_bar() as bar:
            task = bar.add_task("readings", total=None)

            def step(done: int, total: int) -> None:
                bar.update(task, completed=done, total=total, description=f"reading {done} of {total}")

            with interruptible("the readings search"):
                o = rd.run_search("full" if full else "reduced", workers, configs, progress=step)
                rd.write_outputs(o, out, force=True)
    except RcsimError as exc:
        fail(exc)
    a = o.analysis
    console.print(f"{len(o.scored)} readings ({o.grid} grid), {o.runs} runs in {o.wall_s:.1f} s",
                  highlight=False)
    for s, cands in a.statements.items():
        chance = o.chance.get(s)
        console.print(f"  {s}: explained by {len(cands)} readings"
                      + (f" (least broken: {len(cands[0].broken)} FC1 rows)" if cands else "")
                      + (f"; by chance a pseudo-target is explained by {chance.median:g}"
                         if chance and chance.counts else ""), highlight=False)
    console.print(f"  one reading explains all: {len(a.explains_all)} ({len(a.clear)} breaking nothing); "
                  f"current readings kept. Wrote {out / 'readings.md'}, readings.json, readings.csv"
                  + (f", {rd.FIG1_FIGURE}" if o.fig1 is not None else ""), highlight=False)


@app.command()
def campaign(
    file: Annotated[Path, typer.Argument(help="campaign file (YAML)")],
    out: Annotated[Path | None, typer.Option(
        "--out", "-o", help="output directory (default results/campaign_<name>)")] = None,
    resume: Annotated[bool, typer.Option("--resume", help="continue an interrupted campaign")] = False,
    force: Annotated[bool, typer.Option("--force", help="overwrite an earlier campaign in --out")] = False,
    workers: Annotated[int | None, typer.Option("--workers", "-j", help="parallel workers")] = None,
    executor: Annotated[str, typer.Option("--executor", help="local or dask")] = "local",
    scheduler: Annotated[str | None, typer.Option("--scheduler", help="dask scheduler address")] = None,
    max_runs: Annotated[int | None, typer.Option(
        "--max-runs", show_default=False,
        help=f"refuse campaigns of more runs (controllers x draws) than this (default {MAX_RUNS})")] = None,
    strict: Annotated[bool, typer.Option(
        "--strict", help="exit 3 if any run failed (default: exit 0, the failures counted)")] = False,
    profile: Annotated[Path | None, typer.Option(
        "--profile", help="a hardware profile laid over every controller (profiles/realistic.yaml)",
        show_default=False)] = None,
) -> None:
    """Run controllers on the same perturbed aircraft; report success rates and worst cases."""
    from ..experiments.campaign import load_campaign, run_campaign
    from ..experiments.executors import make_executor
    from .sweep import PlanningProgress, execute, parse_max_runs, profile_options

    planning = PlanningProgress()
    try:
        plan = load_campaign(file, max_runs=parse_max_runs(max_runs), progress=planning,
                             overrides=profile_options(profile))
        ex = make_executor(executor, workers=workers, scheduler=scheduler)
    except RcsimError as exc:
        planning.close()
        fail(exc)
    planning.close()
    target = out if out is not None else Path("results") / f"campaign_{plan.name}"
    try:
        summary = run_campaign(plan, target, ex, resume=resume, force=force,
                               execute=lambda p, path, e, r, f: execute(p, path, e, resume=r, force=f))
    except (RcsimError, OutputExistsError) as exc:
        fail(exc)
    from rich.table import Table

    table = Table(title=f"campaign {plan.name}: {plan.campaign.draws} parameter sets")
    for col in ("controller", "success rate", "completed", "left region", "failed"):
        table.add_column(col, justify="right" if col != "controller" else "left")
    for label, v in summary.items():
        st = v["status"]
        table.add_row(label, f"{100 * v['success_rate']:.1f} %", str(st["completed"]),
                      str(st["left_region"]), str(st["failed"]))
    console.print(table)
    console.print(f"wrote {target / 'report.md'}, report.json, success.png, metrics.png, campaign.h5",
                  highlight=False)
    if strict and any(v["status"]["failed"] for v in summary.values()):
        raise typer.Exit(code=EXIT_FAILED)


# the other commands, listed by ``rcsim --help`` after the ones above in this order
app.command("sweep")(sweep_command)
app.command("tune")(tune_command)
app.command("margins")(margins_command)
app.command("frontier")(frontier_command)
app.command("rolls")(rolls_command)


def main() -> None:
    """The console script: :data:`app`, with what only a whole process can handle: a file-size
    limit (``ulimit -f``) makes a write fail with ``EFBIG`` instead of killing the process with
    SIGXFSZ, and a standard output that cannot take the output (``> /dev/full``, a closed pipe)
    ends in one line on stderr and exit 4 instead of a traceback, wherever it happens.

    The process ends after it: the objects still alive are frozen (:func:`gc.freeze`), so the
    interpreter's final garbage collections skip them. Those walked every object the imports
    made (pydantic's schemas, typer's commands, CasADi's wrappers) to free memory the operating
    system frees anyway: a warm ``rcsim run`` spent 0.16-0.22 s after its command on the 2-core
    machine, 0.03 s frozen. Reference counting still frees them; only cyclic garbage is left to
    the OS, whose finalisers CPython does not promise to run at exit (the results are on disk
    by then, and ``atexit`` and :func:`weakref.finalize` cleanups still run)."""
    if hasattr(signal, "SIGXFSZ"):
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    try:
        app()
    except OutputWriteError as exc:
        try:
            fail(exc)
        except typer.Exit as done:
            raise SystemExit(done.exit_code) from None
    finally:
        gc.freeze()

