"""The ``rcsim margins`` command (registered on :data:`rcsim.cli.app`): the loop opened at the
actuator inputs (and with ``--outputs`` at the measured outputs), linearised at instants of the
run and at its trim; every margin stored in HDF5 and drawn in one figure. Thin: the work is in
:mod:`rcsim.experiments.margins`."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ..base.errors import InputError, RcsimError
from .console import console, fail, interruptible

FIGURE_SUFFIXES = (".png", ".pdf", ".svg")
"""The suffixes of figures (:data:`rcsim.plotting.files.FORMATS`) that an HDF5 ``--out`` of a
command drawing its figure beside it (``margins``, ``frontier``) may not have."""


def figure_beside(target: Path) -> Path:
    """The figure drawn beside the HDF5 output ``target``: ``target`` with the suffix ``.png``.

    Refused, before any work, with an :class:`~rcsim.base.errors.InputError` naming ``--out``:
    a ``target`` that names no file (``.``, ``/``), and one whose name ends in a figure's suffix
    (:data:`FIGURE_SUFFIXES`, in any case). With ``.png`` the figure's path is the HDF5's own
    and the figure would replace the result just written (``.PNG`` and the like too, on a
    case-insensitive file system); with ``.pdf`` or ``.svg`` the HDF5 would go under a
    figure's name, and the figure is a PNG beside it anyway."""
    if not target.name:
        raise InputError("--out", None, f"{str(target)!r} names no file (e.g. DIR/NAME.h5)")
    fig, h5 = target.with_suffix(".png"), target.with_suffix(".h5")
    if fig.name.lower() == target.name.lower():
        raise InputError("--out", None, f"{target}: the figure drawn beside the HDF5 output would be {fig} "
                                        f"and overwrite it; name the HDF5 (e.g. --out {h5})")
    if target.name.lower().endswith(FIGURE_SUFFIXES):
        raise InputError("--out", None, f"{target} names a figure, but --out is the HDF5 output (its figure "
                                        f"goes beside it as {fig.name}); name the HDF5 (e.g. --out {h5})")
    return fig


def margins_command(
    config: Annotated[Path, typer.Argument(help="YAML experiment config")],
    at: Annotated[list[float] | None, typer.Option(
        "--at", help="an instant of the run (s) to linearise at (repeatable; default 0 without --trim)"
    )] = None,
    trim: Annotated[bool, typer.Option(
        "--trim", help="also at the closed loop's equilibrium at the end of the maneuver")] = False,
    outputs: Annotated[bool, typer.Option(
        "--outputs", help="also open the loop at the measured outputs (the seven plant states)")] = False,
    out: Annotated[Path | None, typer.Option(
        "--out", "-o", help="output HDF5 (default results/margins_<stem>.h5); the figure beside it (.png)",
        show_default=False)] = None,
    profile: Annotated[Path | None, typer.Option(
        "--profile", help="a hardware profile laid over the config (profiles/realistic.yaml)",
        show_default=False)] = None,
    figure: Annotated[bool, typer.Option("--figure/--no-figure", help="draw the frequency responses")] = True,
    force: Annotated[bool, typer.Option("--force", help="overwrite an existing output")] = False,
) -> None:
    """Loop margins: per actuator channel the gain, phase and delay margins and the crossover,
    the same-delay margin, and the multiloop disk margin, at instants of the run and its trim."""
    from ..api import load_case
    from ..experiments.margins import margins, summary_rows, write_margins
    from ..io.config import load_config
    from ..io.profile import load_profile, profiled
    from ..io.store import check_writable

    times = list(at or ())
    if not times and not trim:
        times = [0.0]
    target = out if out is not None else Path("results") / f"margins_{config.stem}.h5"
    try:
        fig_path = figure_beside(target)
        for t in times:
            if not t >= 0.0:
                raise InputError("--at", None, f"an instant must be >= 0 s, got {t:g}")
        cfg = load_config(config)
        if profile is not None:
            cfg = profiled(cfg, load_profile(profile))
        bad = [t for t in times if t > cfg.duration_s]
        if bad:
            raise InputError("--at", None, f"{bad[0]:g} s is past the run's duration_s {cfg.duration_s:g} s")
        case = load_case(cfg, str(config))
        check_writable(target, force)
        if figure:
            check_writable(fig_path, force)
    except RcsimError as exc:
        fail(exc)
    with interruptible(f"the margins of {config}"):
        report = margins(case, times, trim=trim, outputs=outputs)
        try:
            written = write_margins(report, target, force=force)
            if figure and report.points:
                from ..plotting.margins import margins_figure

                margins_figure(report, fig_path)
        except RcsimError as exc:
            fail(exc)
    from rich.table import Table  # when it prints: not at start-up (rcsim --help)

    table = Table(title=f"{case.name}: loop opened at the actuator inputs")
    for col in ("point", "channel", "GM (dB)", "PM (deg)", "DM (ms)", "w (rad/s)"):
        table.add_column(col, justify="left" if col in ("point", "channel") else "right")
    for row in summary_rows(report):
        table.add_row(*row)
    console.print(table)
    for note in report.notes:
        console.print(f"note: {note}", highlight=False)
    console.print(f"wrote {written}" + (f", {fig_path}" if figure and report.points else ""), highlight=False)


__all__ = ["FIGURE_SUFFIXES", "figure_beside", "margins_command"]
