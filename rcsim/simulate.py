"""``simulate(case) -> Result``: where the model, the law and the integrator meet.

Two integrators, one vector field (:func:`rcsim.closedloop.rhs`): rcsim's compiled
Dormand-Prince 5(4) (``solver.method: dopri5``, the default) and ``scipy.integrate.solve_ivp``
(``RK45``, ``DOP853``, ``Radau``, ``BDF``, ``LSODA``). Both stop when the state leaves the
model's region (SPEC 2) and report why and when.
"""

from __future__ import annotations

import math
import time

import numpy as np
from scipy.integrate import solve_ivp

from . import integrate
from .actuators import MEM_SIZE, NOISE
from .case import Case
from .closedloop import outputs, region_margin, rhs
from .config import config_to_yaml
from .layout import N_PLANT, PLANT_ENTRIES
from .regressor import W_A_NAMES
from .result import Result, Status

_CODES = {
    integrate.COMPLETED: (Status.COMPLETED, "ran to t = {t:.4g} s"),
    integrate.LEFT_THETA: (
        Status.LEFT_REGION, "|theta| reached region.theta_max_deg = {thmax:g} deg at t = {t:.4g} s"),
    integrate.LEFT_DET: (
        Status.LEFT_REGION, "|det G1| fell to region.det_G1_min = {dmin:g} at t = {t:.4g} s"),
    integrate.NONFINITE: (Status.FAILED, "the state became non-finite at t = {t:.4g} s"),
    integrate.MAX_STEPS: (Status.FAILED, "solver.max_steps reached at t = {t:.4g} s"),
    integrate.STEP_UNDERFLOW: (Status.FAILED, "step size underflow at t = {t:.4g} s (the state diverges)"),
    integrate.LAW_SINGULAR: (
        Status.FAILED, "the law's estimate of B became singular (|det B_hat| below "
        "controller.det_B_rel_min of its initial value) at t = {t:.4g} s"),
}


def _run_dopri5(case: Case):
    s = case.solver
    max_step = s.max_step_s if s.max_step_s is not None else math.inf
    args = case.args
    code, Y, M, n_out, t_stop, y_stop, nfev, nacc, nrej = integrate.dopri5(
        case.t_out, case.y0, args, s.rtol, s.atol, max_step, s.max_steps,
        case.theta_max, case.det_G1_min,
    )
    return code, case.t_out[:n_out], Y[:n_out], t_stop, y_stop, (M[:n_out], args[-1].copy()), {
        "nfev": nfev, "naccept": nacc, "nreject": nrej}


def _run_scipy(case: Case):
    s = case.solver
    args = case.args

    def fun(t, y):
        return rhs(t, y, args)

    def region_event(t, y):  # the compiled integrator's margin; finite for solve_ivp's root finder
        return min(region_margin(y, args, case.theta_max, case.det_G1_min), 1e300)

    region_event.terminal = True
    sol = solve_ivp(
        fun, (case.t_out[0], case.t_out[-1]), case.y0, method=s.method, t_eval=case.t_out,
        events=[region_event], rtol=s.rtol, atol=s.atol,
        max_step=s.max_step_s if s.max_step_s is not None else np.inf,
    )
    Y = sol.y.T
    t = sol.t
    stats = {"nfev": int(sol.nfev), "naccept": int(sol.t.size), "nreject": 0}
    if sol.status == 1:
        t_stop, y_stop = float(sol.t_events[0][0]), sol.y_events[0][0]
        code = integrate.exit_code(y_stop, args, case.theta_max, case.det_G1_min)
    elif sol.status == 0 and np.all(np.isfinite(Y)):
        code, t_stop, y_stop = integrate.COMPLETED, float(t[-1]), Y[-1]
    else:
        good = np.all(np.isfinite(Y), axis=1)
        n = int(np.argmin(good)) if not good.all() else len(t)
        t, Y = t[:n], Y[:n]
        code = integrate.NONFINITE if not good.all() else integrate.STEP_UNDERFLOW
        t_stop = float(t[-1]) if n else 0.0
        y_stop = Y[-1] if n else case.y0
    return code, t, Y, t_stop, y_stop, (np.zeros((len(t), MEM_SIZE)), np.zeros(MEM_SIZE)), stats


def simulate(case: Case) -> Result:
    """Integrate the closed loop of ``case`` and package the time histories."""
    start = time.perf_counter()
    runner = _run_dopri5 if case.solver.method == "dopri5" else _run_scipy
    code, t, Y, t_stop, y_stop, (M, m_last), stats = runner(case)
    if code != integrate.COMPLETED and t_stop > (t[-1] if len(t) else -1.0):
        # Keep the last state reached, so that a region exit shows where it happened.
        t = np.append(t, t_stop)
        Y = np.vstack([Y, y_stop[None, :]])
        M = np.vstack([M, m_last[None, :]])
    if code != integrate.COMPLETED and not np.all(np.isfinite(y_stop)):
        code = integrate.NONFINITE
    wall = time.perf_counter() - start
    status, template = _CODES[code]
    detail = template.format(t=t_stop, thmax=case.config.region.theta_max_deg, dmin=case.det_G1_min)
    signals = _signals(case, t, Y, M)
    stats = {**stats, "wall_s": wall}
    return Result(
        name=case.name, status=status, status_detail=detail, t_stop=float(t_stop), signals=signals,
        config_yaml=config_to_yaml(case.config), attrs=_attrs(case), stats=stats,
    )


_BLOCK_SIGNALS = ("xs", "lambda_hat", "w_a_hat", "w_hat", "B_hat", "lambda2_hat")
"""Law-state blocks stored as signals of the same name (N, size)."""


def _signals(case: Case, t: np.ndarray, Y: np.ndarray, M: np.ndarray) -> dict[str, np.ndarray]:
    D, Dc, Z1, Z2, X2D = outputs(t, np.ascontiguousarray(Y), np.ascontiguousarray(M), case.args)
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
    for block in _BLOCK_SIGNALS:
        if block in lay:
            sig[block] = Y[:, lay[block].slice].copy()
    if "u_s1_hat" in lay:
        sig["u_s1_hat"] = Y[:, lay["u_s1_hat"].start].copy()
    return sig


def _attrs(case: Case) -> dict:
    ac = case.aircraft
    attrs = {
        "law": case.law,
        "plant": case.config.plant,
        "flight_condition": ac.name,
        "flight_condition_label": ac.label,
        "approximate": bool(ac.approximate),
        "provenance": ac.provenance,
        "solver_method": case.solver.method,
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
        if case.law == "adaptive":
            attrs["w_a_names"] = list(W_A_NAMES)
    return attrs
