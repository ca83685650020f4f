"""The ``rcsim`` command line: a thin layer over :mod:`rcsim.api`.

User errors (bad configs, parameter files, HDF5 files, arguments) end in one line on stderr
and exit code 2, with nothing written; :func:`_fail` is the one place that maps them.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table

from .api import default_output, load_case
from .errors import InputError, OutputExistsError, RcsimError
from .result import Result
from .simulate import simulate
from .store import check_writable, write_result

app = typer.Typer(
    name="rcsim",
    help="Adaptive (SDU) flight control of roll-coupled maneuvers: run, validate, plot, reproduce.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)
console = Console(soft_wrap=True)
err_console = Console(stderr=True)

EXIT_INPUT = 2
"""Exit code for bad input of any kind."""


def _fail(exc: Exception) -> None:
    err_console.print(f"error: {exc}", markup=False, highlight=False, soft_wrap=True)
    raise typer.Exit(code=EXIT_INPUT)


def print_summary(result: Result, out: Path | None = None) -> None:
    """The run summary: how it ended, final phi and alpha, peaks (degrees, deg/s)."""
    s = result.summary()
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
        ("solver", f"{result.attrs.get('solver_method', '?')}: {int(result.stats.get('nfev', 0))} "
                   f"evaluations, {result.stats.get('wall_s', 0.0):.3f} s"),
    ]
    for k, v in rows:
        table.add_row(k, v)
    console.print(table)
    if out is not None:
        console.print(f"wrote {out}", highlight=False)


@app.command()
def run(
    config: Annotated[Path, typer.Argument(help="YAML experiment config")],
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="output HDF5 (default results/<stem>.h5)")
    ] = None,
    force: Annotated[bool, typer.Option("--force", help="overwrite an existing output")] = False,
) -> None:
    """Run one config and write its time histories to HDF5."""
    target = out if out is not None else default_output(config)
    try:
        case = load_case(config)
        check_writable(target, force)
    except (InputError, OutputExistsError, RcsimError) as exc:
        _fail(exc)
    result = simulate(case)
    write_result(result, target, force=force)
    print_summary(result, target)


@app.command()
def validate(config: Annotated[Path, typer.Argument(help="YAML experiment config")]) -> None:
    """Check a config (and the aircraft data it names) without running it."""
    try:
        case = load_case(config)
    except RcsimError as exc:
        _fail(exc)
    console.print(f"{config}: ok ({case.law}, {case.aircraft.label}, {case.config.duration_s:g} s, "
                  f"{case.config.plant} model)", highlight=False)


def main() -> None:  # pragma: no cover - console-script entry point
    app()
