"""``rcsim rolls``: the steady rolls of an airframe in the aileron, into one HDF5 file (a thin
layer over :func:`rcsim.analysis.rolls.roll_diagrams`; registered in :mod:`rcsim.cli`)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from ..base.errors import InputError, RcsimError
from .console import console, err_console, fail

if TYPE_CHECKING:
    from ..model.aircraft import Aircraft


def resolve_aircraft(spec: str) -> Aircraft:
    """A built-in flight condition by name, or an aircraft parameter file by path."""
    from ..model.aircraft import BUILTIN, flight_condition, load_parameter_file

    if spec.lower() in BUILTIN:
        return flight_condition(spec)
    if Path(spec).is_file():
        return load_parameter_file(spec)
    raise InputError("AIRCRAFT", None, f"{spec!r} is neither a flight condition ({', '.join(BUILTIN)}) "
                     "nor an aircraft parameter file")


def parse_range_deg(text: str, option: str) -> tuple[float, float]:
    """``LO:HI`` in degrees -> (lo, hi) in rad, lo < hi, both finite."""
    parts = text.split(":")
    try:
        lo, hi = (float(v) for v in parts)
    except ValueError:
        raise InputError(option, None, f"malformed range {text!r} (expected LO:HI in degrees)") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise InputError(option, None, f"range {text!r} must have finite LO < HI")
    return math.radians(lo), math.radians(hi)


MAX_DIAGRAMS = 1000
"""Most elevator settings (one diagram each) of one ``rcsim rolls``."""


def parse_list_deg(text: str, option: str, limit: int = MAX_DIAGRAMS) -> list[float]:
    """One value, ``a,b,c`` or ``start:stop:lin:n`` in degrees -> rad; at most ``limit``."""
    from ..experiments.sweeps.values import TooManyValuesError, parse_values

    try:
        values, _ = parse_values(text, limit)
    except TooManyValuesError as exc:
        raise InputError(option, None, f"{exc.count} values, more than the limit of {exc.limit}") from None
    except ValueError as exc:
        raise InputError(option, None, str(exc)) from None
    if not all(math.isfinite(v) for v in values):
        raise InputError(option, None, f"values must be finite, got {text!r}")
    return [math.radians(v) for v in values]


def _summary(rolls, out: Path) -> None:
    title = f"steady rolls of {rolls.who} ({rolls.stats['points']} points, {rolls.stats['wall_s']:.2f} s)"
    from rich.table import Table  # when it prints: not at start-up (rcsim --help)

    table = Table(title=title, header_style="bold")
    for col in ("delta_e (deg)", "branches", "fold delta_a (deg)", "p at fold (deg/s)", "Hopf delta_a (deg)"):
        table.add_column(col, justify="right")
    for de in rolls.delta_e_values:
        ks = [k for k, b in enumerate(rolls.branches)
              if math.isclose(float(b["delta_e"][0]), de, rel_tol=1e-9, abs_tol=1e-12)]
        folds = sorted((f for f in rolls.folds if f.branch in ks), key=lambda f: f.mu)
        hopf = sorted(c.mu for c in rolls.changes if c.branch in ks and c.kind == "hopf")
        table.add_row(f"{math.degrees(de):g}", str(len(ks)),
                      ", ".join(f"{math.degrees(f.mu):.2f}" for f in folds) or "-",
                      ", ".join(f"{math.degrees(f['p']):.1f}" for f in folds) or "-",
                      ", ".join(f"{math.degrees(h):.2f}" for h in hopf) or "-")
    console.print(table)
    if rolls.stats.get("not_located"):
        console.print(f"note: {rolls.stats['not_located']} folds or stability changes could not be located "
                      "exactly (interpolated; see 'located' in the file)", highlight=False)
    console.print(f"wrote {out}", highlight=False)


def rolls_command(
    aircraft: Annotated[str, typer.Argument(help="flight condition (fc1, fc2) or aircraft parameter file")],
    delta_e_deg: Annotated[str, typer.Option(
        "--delta-e-deg", help="elevator (deg): one value, a,b,c or start:stop:lin:n (one diagram each)")],
    delta_r_deg: Annotated[float, typer.Option("--delta-r-deg", help="rudder (deg)")] = 0.0,
    delta_a_deg: Annotated[str, typer.Option("--delta-a-deg", help="aileron range LO:HI (deg)")] = "-40:40",
    alpha0_deg: Annotated[float | None, typer.Option(
        "--alpha0-deg", help="override the aircraft's alpha0 (deg; the published problem has 0)")] = None,
    out: Annotated[Path | None, typer.Option(
        "--out", "-o", help="output HDF5 (default results/rolls_<aircraft>.h5)")] = None,
    force: Annotated[bool, typer.Option("--force", help="overwrite an existing output")] = False,
    workers: Annotated[int, typer.Option("--workers", "-j", help="diagrams computed in parallel")] = 1,
) -> None:
    """Steady rolls (p, q, r, alpha, beta constant; gravity terms dropped) against the aileron:
    branches, folds and stability, one diagram per elevator setting (docs/rolls.md)."""
    from ..analysis.rolls import roll_diagrams, with_alpha0
    from ..analysis.rolls_store import write_rolls
    from ..analysis.trim import SteadyStateError
    from ..experiments.executors import make_executor
    from ..io.store import check_writable
    from ..model.aircraft import BUILTIN

    try:
        ac = resolve_aircraft(aircraft)
        if alpha0_deg is not None:
            if not math.isfinite(alpha0_deg):
                raise InputError("--alpha0-deg", None, "must be finite")
            ac = with_alpha0(ac, math.radians(alpha0_deg))
        des = parse_list_deg(delta_e_deg, "--delta-e-deg")
        lo, hi = parse_range_deg(delta_a_deg, "--delta-a-deg")
        if not math.isfinite(delta_r_deg):
            raise InputError("--delta-r-deg", None, "must be finite")
        stem = Path(aircraft).stem.lower() if aircraft.lower() not in BUILTIN else aircraft.lower()
        target = out if out is not None else Path("results") / f"rolls_{stem}.h5"
        check_writable(target, force)
        executor = make_executor("local", workers=workers) if workers != 1 else None  # -3: one line
    except RcsimError as exc:
        fail(exc)
    try:
        rolls = roll_diagrams(ac, des, executor=executor, delta_r=math.radians(delta_r_deg),
                              parameter_range=(lo, hi))
    except SteadyStateError as exc:
        err_console.print(f"error: {exc}", markup=False, highlight=False, soft_wrap=True)
        raise typer.Exit(code=1) from None
    except RcsimError as exc:
        fail(exc)
    try:
        write_rolls(rolls, target, force=force)
    except RcsimError as exc:
        fail(exc)
    _summary(rolls, target)
