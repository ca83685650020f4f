"""The ``rcsim frontier`` command (registered on :data:`rcsim.cli.app`): by bisection through the
sweep engine, the lowest sample rate, largest delay and slowest actuator at which each law still
meets the campaign's success criterion, on the nominal airframe and on a campaign's draws.
Thin: the work is in :mod:`rcsim.experiments.frontier`."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ..base.errors import InputError, RcsimError
from .console import console, fail, interruptible
from .margins import figure_beside


def _fmt(v: float | None) -> str:
    return "-" if v is None else f"{v:.4g}"


def frontier_command(
    configs: Annotated[list[Path], typer.Argument(help="YAML configs, one per law (labelled by their stem)")],
    over: Annotated[list[str], typer.Option(
        "--over", help="sample_rate_hz, delay_s or actuator_bandwidth_radps (repeatable)")],
    out: Annotated[Path | None, typer.Option(
        "--out", "-o", help="output HDF5 (default results/frontier.h5); the figure beside it (.png)",
        show_default=False)] = None,
    campaign: Annotated[Path | None, typer.Option(
        "--campaign", help="a campaign file: its success criterion and draws", show_default=False)] = None,
    draws: Annotated[int, typer.Option("--draws", help="how many of the campaign's draws (from draw 0)")] = 4,
    profile: Annotated[Path | None, typer.Option(
        "--profile", help="a hardware profile laid over every config", show_default=False)] = None,
    duration: Annotated[float | None, typer.Option(
        "--duration", help="duration_s of every run (default: the campaign's fixed one, else the config's)",
        show_default=False)] = None,
    rtol: Annotated[float, typer.Option(
        "--rtol", help="resolution: stop when the bracket is within 1 + rtol (1e-12 to 1)")] = 0.05,
    workers: Annotated[int | None, typer.Option("--workers", "-j", help="parallel workers")] = None,
    force: Annotated[bool, typer.Option("--force", help="overwrite an existing output")] = False,
) -> None:
    """Hardware frontiers of one or more laws, side by side."""
    from ..experiments.campaign import read_campaign_spec
    from ..experiments.executors import LocalExecutor
    from ..experiments.frontier import MIN_RTOL, check_quantities, frontier_figure, frontiers, write_frontiers
    from ..io.config import load_config
    from ..io.profile import load_profile, profiled
    from ..io.store import check_writable

    target = out if out is not None else Path("results") / "frontier.h5"
    try:
        fig_path = figure_beside(target)
        check_quantities(over)
        if not MIN_RTOL <= rtol < 1.0:
            raise InputError("--rtol", None, f"must be within [{MIN_RTOL:g}, 1), got {rtol:g}"
                             + (" (finer is lost in the bisection's floating-point rounding)"
                                if 0.0 < rtol < MIN_RTOL else ""))
        if draws < 0:
            raise InputError("--draws", None, f"must be >= 0, got {draws}")
        spec = None
        if campaign is not None:
            spec = read_campaign_spec(campaign)
        prof = load_profile(profile) if profile is not None else None
        cfgs = {}
        for path in configs:
            cfg = profiled(load_config(path), prof)
            if spec is not None and spec.fixed:
                cfg = cfg.with_updates(dict(spec.fixed), str(campaign))
            if duration is not None:
                cfg = cfg.with_updates({"duration_s": duration}, "--duration")
            label = path.stem
            if label in cfgs:
                raise InputError(path, None, f"two configs named {label!r}")
            cfgs[label] = cfg
        check_writable(target, force)
        check_writable(fig_path, force)
        ex = LocalExecutor(workers)
    except RcsimError as exc:
        fail(exc)
    with interruptible("the frontiers"):
        report = frontiers(cfgs, over, campaign=spec, campaign_path=str(campaign) if campaign else None,
                           n_draws=draws if spec is not None else 0, rtol=rtol, executor=ex)
        try:
            written = write_frontiers(report, target, force=force)
            frontier_figure(report, fig_path)
        except RcsimError as exc:
            fail(exc)
    from rich.table import Table  # when it prints: not at start-up (rcsim --help)

    table = Table(title=f"frontiers ({report.wall_s:.1f} s, {sum(f.runs for f in report.frontiers)} runs)")
    for col in ("law", "quantity", "nominal", "first failing", "all draws", "first failing "):
        table.add_column(col)
    for f in report.frontiers:
        d = f.draws
        table.add_row(f.label, f.quantity, _fmt(f.nominal.value), _fmt(f.nominal.failing),
                      _fmt(d.value) if d else "", _fmt(d.failing) if d else "")
    console.print(table)
    console.print(f"wrote {written}, {fig_path}", highlight=False)


__all__ = ["frontier_command"]
