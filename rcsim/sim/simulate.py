"""``simulate(case) -> Result``: where the closed loop, its compiled code and the integrator meet.

The case's closed loop (:mod:`rcsim.sim.closedloop`, built once per structure) is compiled
(:mod:`rcsim.sim.codegen`, cached on disk) and integrated (:mod:`rcsim.sim.integrate`); every
signal it declares is recorded at the output times, with its role, and the run's status says
how and when it ended (SPEC 2: a run that leaves the model's region stops there and says why).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable

from ..base.validation import type_argument
from ..io.result import Result, Status
from . import codegen
from .case import Case
from .closedloop import ClosedLoop
from .integrate import Outcome, Trajectory, integrate

_EXITS = {
    "theta": (Status.LEFT_REGION, "|theta| reached region.theta_max_deg = {thmax:g} deg at t = {t:.4g} s"),
    "det_G1": (Status.LEFT_REGION, "|det G1| fell to region.det_G1_min = {dmin:g} at t = {t:.4g} s"),
    "deflection": (Status.LEFT_REGION,
                   "a deflection reached region.deflection_max_deg = {dmax:g} deg at t = {t:.4g} s"),
    "tracking": (Status.LEFT_REGION,
                 "a tracking error reached region.tracking_max_deg = {emax:g} deg at t = {t:.4g} s"),
}
"""How a run that left its region is reported, by the margin it crossed; a law's own margin
reports the law's :attr:`~rcsim.laws.Law.margin_message`."""


def compiled_loop(case: Case) -> ClosedLoop:
    """The case's closed loop, compiled per ``solver.jit`` (once per process and structure)."""
    return codegen.compiled(case.loop, case.solver.jit)


def compile_ahead(cases: Iterable[Case], jobs: int | None = None) -> None:
    """Compile the closed loops of ``cases`` that the on-disk cache lacks, up to ``jobs``
    compilers at once (:func:`rcsim.sim.codegen.compile_ahead`), before any of them runs."""
    by_mode: dict[str, list[ClosedLoop]] = {}
    for case in cases:
        by_mode.setdefault(case.solver.jit, []).append(case.loop)
    for mode, loops in by_mode.items():
        codegen.compile_ahead(loops, mode, jobs)


def describe(traj: Trajectory, case: Case) -> tuple[Status, str]:
    """Status and one-line detail of a run (:class:`~rcsim.sim.integrate.Trajectory`)."""
    t = traj.t_stop
    reg = case.config.region
    fmt = {"t": t, "thmax": reg.theta_max_deg, "dmin": reg.det_G1_min, "dmax": reg.deflection_max_deg,
           "emax": reg.tracking_max_deg}
    at_start = "the initial state is outside the region: " if len(traj.t) == 1 else ""  # a stop at t0
    if traj.outcome is Outcome.SUCCESSFUL:
        return Status.COMPLETED, traj.detail
    if traj.outcome is Outcome.LAW_MARGIN:
        return Status.FAILED, at_start + case.law_spec.margin_message.format(**fmt)
    if traj.outcome is Outcome.LEFT_REGION and traj.exit in _EXITS:
        status, template = _EXITS[traj.exit]
        return status, at_start + template.format(**fmt)
    advice = f" ({traj.outcome.advice})" if traj.outcome.advice else ""
    return Status.FAILED, f"{traj.outcome.message} {traj.detail}{advice}"


def simulate(case: Case, between_chunks: Callable[[], None] | None = None) -> Result:
    """Integrate the closed loop of ``case`` and package the time histories.

    ``between_chunks`` runs between the integrator's chunks of a long run. A first run that
    compiles the closed loop logs one line to the ``rcsim.compile`` logger (the CLI prints it).
    """
    type_argument(case, Case, "case", "simulate",
                  "a Case (rcsim.build_case(config) or rcsim.load_case(path))")
    start = time.perf_counter()
    loop = compiled_loop(case)
    build_s = time.perf_counter() - start
    seed = case.config.actuators.noise.seed if case.config.actuators.noise is not None else 0
    traj = integrate(loop, case.p, case.y0, case.t_out, case.solver, case.sample_dt, case.noise_sigma, seed,
                     between_chunks)
    status, detail = describe(traj, case)
    signals, units, columns = {"t": traj.t}, {"t": "s"}, {}
    for spec in loop.signals:
        values = traj.O[:, loop.outputs[spec.name].slice]
        signals[spec.name] = values[:, 0].copy() if spec.scalar else values.copy()
        units[spec.name] = spec.units
        if not spec.scalar:
            columns[spec.name] = spec.entries
    stats = {**traj.stats, "build_s": build_s, "wall_s": time.perf_counter() - start}
    return Result(
        name=case.name, status=status, status_detail=detail, t_stop=float(traj.t_stop), signals=signals,
        config=case.config, attrs=_attrs(case, loop), stats=stats, units=units, columns=columns,
        specs={s.name: s for s in loop.signals}, true_values=dict(case.true_values),
    )


def _attrs(case: Case, loop: ClosedLoop) -> dict:
    ac = case.aircraft
    attrs = {
        "law": case.law,
        "plant": case.config.plant,
        "flight_condition": ac.name,
        "flight_condition_label": ac.label,
        "approximate": bool(ac.approximate),
        "provenance": ac.provenance,
        "solver_method": case.solver.method,
        "compiled": loop is not case.loop,
        "phi_star_deg": case.config.targets.phi_star_deg,
        "alpha_star_deg": case.config.targets.alpha_star_deg,
    }
    if case.config.actuators.active:
        attrs["actuators"] = case.config.actuators.model_dump_json()
    if case.analysis is not None:
        a = case.analysis
        attrs.update({
            "gamma": a.sdu.gamma, "S": a.sdu.S, "Ds": a.sdu.Ds, "Us": a.sdu.Us, "L": a.sdu.L,
            "Dstar": a.sdu.Dstar, "U": a.sdu.U, "minors": a.sdu.minors,
            "w_a_true": a.w_a, "u_s1_true": a.u_s1,
        })
    attrs.update(case.law_attrs)
    return attrs


__all__ = ["compile_ahead", "compiled_loop", "describe", "simulate"]
