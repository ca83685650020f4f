"""``simulate(case) -> Result``: where the model, the law and the integrator meet.

One vector field (:func:`rcsim.sim.closedloop.rhs`), two families of integrators chosen by
``solver.method`` through :data:`METHODS`: rcsim's compiled solvers (:mod:`rcsim.solvers`:
``auto``, the default, ``radau5`` and ``dopri5``) and ``scipy.integrate.solve_ivp`` (``RK45``,
``DOP853``, ``Radau``, ``BDF``, ``LSODA``). All stop when the state leaves the model's region
(SPEC 2) and say why and when.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np
from scipy.integrate import solve_ivp

from ..io.result import COLUMNS, UNITS, Result, Status
from ..model.layout import N_PLANT, PLANT_ENTRIES
from ..solvers import RESULTS, Binding, Settings, Solution, solve
from ..solvers import results as codes
from ..solvers.driver import compile_once
from . import closedloop as cl
from .actuators import NOISE
from .case import Case


def binding(case: Case) -> Binding:
    """The compiled solvers bound to the case's closed loop."""
    f = case.functions
    return Binding(dopri5=f.advance_dopri5, radau5=f.advance_radau5, stiffness=f.stiffness)

_EXITS = {
    cl.LEFT_THETA: (Status.LEFT_REGION,
                    "|theta| reached region.theta_max_deg = {thmax:g} deg at t = {t:.4g} s"),
    cl.LEFT_DET: (Status.LEFT_REGION, "|det G1| fell to region.det_G1_min = {dmin:g} at t = {t:.4g} s"),
    cl.NONFINITE_STATE: (Status.FAILED, "the state became non-finite at t = {t:.4g} s"),
}
"""How a run that crossed its region's boundary (solver code ``EVENT``) is reported; a law's
own margin reports the law's :attr:`~rcsim.laws.Law.margin_message`."""


def _describe(code: int, kind: int, t: float, case: Case) -> tuple[Status, str]:
    """Status and one-line detail of a run that ended with solver ``code`` at ``t``."""
    fmt = {"t": t, "thmax": case.config.region.theta_max_deg, "dmin": case.det_G1_min}
    if code == codes.SUCCESSFUL:
        return Status.COMPLETED, f"ran to t = {t:.4g} s"
    if code == codes.EVENT and kind == cl.LAW_SINGULAR:
        return Status.FAILED, case.law_spec.margin_message.format(**fmt)
    if code == codes.EVENT:
        status, template = _EXITS[kind]
        return status, template.format(**fmt)
    outcome = RESULTS[code]
    detail = f"{outcome.message} at t = {t:.4g} s"
    return Status.FAILED, detail + (f" ({outcome.advice})" if outcome.advice else "")


def integrate(case: Case, notice: Callable[[str], None] | None = None) -> Solution:
    """The closed loop of ``case`` through rcsim's compiled solvers (``solver.method`` one of
    ``auto``, ``radau5``, ``dopri5``): the raw :class:`rcsim.solvers.Solution`."""
    s = case.solver
    a = case.actuator
    settings = Settings(
        method=s.method, rtol=s.rtol, atol=s.atol,
        max_step=s.max_step_s if s.max_step_s is not None else np.inf, max_steps=s.max_steps,
        sample_dt=a.dt if a.zoh else 0.0, n_coupled=case.layout.n_coupled,
    )
    return solve(binding(case), case.loop, case.t_out, case.y0, case.d0(), settings, notice=notice)


def _run_compiled(case: Case, notice: Callable[[str], None] | None) -> tuple:
    sol = integrate(case, notice)
    kind = case.functions.exit_kind(sol.y_stop, case.loop) if sol.code == codes.EVENT else -1
    stats = {"method": sol.method, "method_reason": sol.reason, **sol.stats}
    return sol.code, kind, sol.t, sol.Y, sol.D, sol.t_stop, sol.y_stop, sol.d_stop, stats


def _run_scipy(case: Case, notice: Callable[[str], None] | None) -> tuple:
    s = case.solver
    loop = case.loop
    d = case.d0()
    f = case.functions
    compile_s = compile_once(f.rhs, (0.0, case.y0, d, loop), notice)
    compile_s += compile_once(f.margin, (case.y0, loop), notice)

    def fun(t, y):
        return f.rhs(t, y, d, loop)

    def region_event(t, y):  # the compiled solvers' margin; finite for solve_ivp's root finder
        return min(f.margin(y, loop), 1e300)

    region_event.terminal = True
    sol = solve_ivp(
        fun, (case.t_out[0], case.t_out[-1]), case.y0, method=s.method, t_eval=case.t_out,
        events=[region_event], rtol=s.rtol, atol=s.atol,
        max_step=s.max_step_s if s.max_step_s is not None else np.inf,
    )
    Y, t = sol.y.T, sol.t
    stats = {"method": s.method, "method_reason": "requested (scipy.integrate.solve_ivp)",
             "nfev": int(sol.nfev),
             "njev": int(sol.njev), "nlu": int(sol.nlu), "naccept": int(sol.t.size), "nreject": 0,
             "compile_s": compile_s}
    kind = -1
    if sol.status == 1:
        code, t_stop, y_stop = codes.EVENT, float(sol.t_events[0][0]), sol.y_events[0][0]
        kind = f.exit_kind(y_stop, loop)
    elif sol.status == 0 and np.all(np.isfinite(Y)):
        code, t_stop, y_stop = codes.SUCCESSFUL, float(t[-1]), Y[-1]
    else:
        good = np.all(np.isfinite(Y), axis=1)
        n = int(np.argmin(good)) if not good.all() else len(t)
        t, Y = t[:n], Y[:n]
        code = codes.NONFINITE if not good.all() else codes.STEP_UNDERFLOW
        t_stop = float(t[-1]) if n else 0.0
        y_stop = Y[-1] if n else case.y0
    D = np.zeros((len(t), d.size))
    return code, kind, t, Y, D, t_stop, y_stop, d, stats


METHODS: dict[str, Callable] = {
    "auto": _run_compiled, "dopri5": _run_compiled, "radau5": _run_compiled,
    "RK45": _run_scipy, "DOP853": _run_scipy, "Radau": _run_scipy, "BDF": _run_scipy, "LSODA": _run_scipy,
}
"""``solver.method`` -> how it runs."""


def simulate(case: Case, notice: Callable[[str], None] | None = None) -> Result:
    """Integrate the closed loop of ``case`` and package the time histories.

    ``notice`` receives a one-line message if numba has to compile first (a fresh install).
    """
    code, kind, t, Y, M, t_stop, y_stop, m_last, stats = METHODS[case.solver.method](case, notice)
    if code != codes.SUCCESSFUL and t_stop > (t[-1] if len(t) else -1.0):
        # Keep the last state reached, so that a region exit shows where it happened.
        t = np.append(t, t_stop)
        Y = np.vstack([Y, y_stop[None, :]])
        M = np.vstack([M, m_last[None, :]])
    if code == codes.EVENT and not np.all(np.isfinite(y_stop)):
        kind = cl.NONFINITE_STATE
    status, detail = _describe(code, kind, t_stop, case)
    Y, M = np.ascontiguousarray(Y), np.ascontiguousarray(M)
    compiling = compile_once(case.functions.outputs, (t, Y, M, case.loop), notice)
    stats["compile_s"] = stats.get("compile_s", 0.0) + compiling
    start = time.perf_counter()
    signals, units, columns = _signals(case, t, Y, M)
    stats["outputs_s"] = time.perf_counter() - start  # the law re-evaluated at the output times
    return Result(
        name=case.name, status=status, status_detail=detail, t_stop=float(t_stop), signals=signals,
        config=case.config, attrs=_attrs(case, stats), stats=stats, units=units, columns=columns,
    )


def _signals(case: Case, t: np.ndarray, Y: np.ndarray, M: np.ndarray) -> tuple[dict, dict, dict]:
    """The result's signals, their units and the column names of the (N, k) ones: the plant
    states, the deflections (and the command, the measurement error), the Step-1 signals, and
    every block a law declares as a signal (a one-entry block as (N,), others (N, size))."""
    D, Dc, Z1, Z2, X2D = case.functions.outputs(t, Y, M, case.loop)
    lay = case.layout
    sig: dict[str, np.ndarray] = {"t": t}
    for i, name in enumerate(PLANT_ENTRIES):
        sig[name] = Y[:, lay["plant"].start + i].copy()
    for i, name in enumerate(("delta_a", "delta_r", "delta_e")):
        sig[name] = D[:, i].copy()
    if case.config.actuators.active:
        sig["delta_cmd"] = Dc
    if case.actuator.noisy:
        sig["noise"] = M[:, NOISE:NOISE + N_PLANT].copy()
    if "reference" in lay:
        ref = Y[:, lay["reference"].slice]
        sig["phi_ref"] = ref[:, 0].copy()
        sig["alpha_ref"] = ref[:, 3].copy()
        sig["beta_ref"] = np.zeros_like(t)
        sig["z1"], sig["z2"], sig["x2d"] = Z1, Z2, X2D
    units = {k: UNITS[k] for k in sig}
    columns = {k: COLUMNS[k] for k in sig if k in COLUMNS}
    for block in lay.blocks:
        if block.spec.signal:
            values = Y[:, block.slice]
            sig[block.name] = values[:, 0].copy() if block.size == 1 else values.copy()
            units[block.name] = block.units
            if block.size > 1:
                columns[block.name] = block.entries
    return sig, units, columns


def _attrs(case: Case, stats: dict) -> dict:
    ac = case.aircraft
    attrs = {
        "law": case.law,
        "plant": case.config.plant,
        "flight_condition": ac.name,
        "flight_condition_label": ac.label,
        "approximate": bool(ac.approximate),
        "provenance": ac.provenance,
        "solver_method": stats["method"],
        "solver_method_requested": case.solver.method,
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
