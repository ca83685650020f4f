"""SPEC 9, check (b): along the design model, dV_a/dt = -C1 |z1|^2 - C2 |z2|^2 at every instant."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import CONFIGS
from laws_helpers import along_field, dissipation, lyapunov_V, rhs
from scipy.integrate import cumulative_trapezoid
from test_regressor import random_closed_loop_states

import rcsim
from rcsim.model.plant import lam

RTOL = 1e-10


@pytest.fixture(scope="module")
def design_run():
    cfg = rcsim.load_config(CONFIGS / "fc1_adaptive.yaml").with_updates({
        "plant": "design", "solver.rtol": RTOL, "solver.atol": 1e-12, "solver.output_dt_s": 0.001,
    })
    case = rcsim.build_case(cfg)
    return case, rcsim.simulate(case)


def V_from_signals(res, case):
    """V_a from the stored signals alone (z1, z2, estimates) and the stored true values."""
    s, a = res.signals, res.attrs
    S_inv = np.linalg.inv(a["S"])
    lt = np.array(lam(case.aircraft.coefficients)) - s["lambda_hat"]
    wt = a["w_a_true"] - s["w_a_hat"]
    ut = a["u_s1_true"] - s["u_s1_hat"]
    pr = case.params
    return 0.5 * (np.sum(s["z1"] ** 2, 1) + np.sum(lt**2 / pr["Gamma1_inv"], 1)
                  + np.einsum("ni,ij,nj->n", s["z2"], S_inv, s["z2"])
                  + np.sum(wt**2 / pr["Gamma_a_inv"], 1) + ut**2 / pr["Gamma_s_inv"][0])


def test_V_decreases_at_the_rate_of_the_dissipation_along_the_stored_trajectory(design_run):
    case, res = design_run
    assert res.status is rcsim.Status.COMPLETED
    pr = case.params
    V = V_from_signals(res, case)
    D = pr["C1"][0] * np.sum(res["z1"] ** 2, 1) + pr["C2"][0] * np.sum(res["z2"] ** 2, 1)
    t = res.t
    # Integral form: V(t) - V(0) = -int_0^t D; the error is the solver's (relative to V) plus the
    # trapezoid rule's on a 1 ms grid (D is smooth on that scale).
    lost = cumulative_trapezoid(D, t, initial=0.0)
    assert lost[-1] > 1.0  # the check is not vacuous: V really falls
    assert np.max(np.abs(V - V[0] + lost)) <= 10 * RTOL * V[0] + 1e-6 * lost[-1]
    # Pointwise derivative of the stored series.
    dV = np.gradient(V, t)
    assert np.max(np.abs(dV + D)[1:-1]) <= 1e-3 * np.max(D) + 10 * RTOL * V[0]
    # V never increases (beyond the solver's noise).
    assert np.max(np.diff(V)) <= 10 * RTOL * V[0]


def test_dV_dt_identity_at_random_states(rng):
    """dV_a/dt by the chain rule at arbitrary states: the quadratic parameter terms exactly,
    the z1, z2 terms by finite differences along the closed-loop vector field."""
    cfg = rcsim.load_config(CONFIGS / "fc1_adaptive.yaml").with_updates({"plant": "design"})
    case = rcsim.build_case(cfg)
    a, pr = case.analysis, case.params
    lam_true = np.array(lam(case.aircraft.coefficients))

    def V_z(y):
        from laws_helpers import step1_at

        z1, _, z2 = step1_at(y, case)
        return 0.5 * (z1 @ z1 + z2 @ a.sdu.S_inv @ z2)

    worst = 0.0
    lam_, wa, us1 = (case.layout[b].slice for b in ("lambda_hat", "w_a_hat", "u_s1_hat"))
    for y in random_closed_loop_states(case, rng, 200):
        F = rhs(y, case)
        lt, wt, ut = lam_true - y[lam_], a.w_a - y[wa], a.u_s1 - y[us1][0]
        dV = (along_field(V_z, y, case, h=1e-5)
              - lt @ (F[lam_] / pr["Gamma1_inv"])
              - wt @ (F[wa] / pr["Gamma_a_inv"]) - ut * F[us1][0] / pr["Gamma_s_inv"][0])
        D = dissipation(y, case)
        worst = max(worst, abs(dV + D) / D)
    assert worst <= 1e-6, worst


def test_V_is_the_same_from_signals_and_from_states(design_run):
    """The HDF5-level V (signals) equals V evaluated from the integrator's states."""
    case, res = design_run
    from rcsim.sim.integrate import integrate
    from rcsim.sim.simulate import compiled_loop

    traj = integrate(compiled_loop(case), case.p, case.y0, case.t_out, case.solver)
    n = 50
    V_states = np.array([lyapunov_V(y, case) for y in traj.Y[:n]])
    np.testing.assert_allclose(V_from_signals(res, case)[:n], V_states, rtol=1e-12)


def _chain_rule_check(case, rng, V_z, param_terms, expected_extra=lambda y: 0.0, n=150):
    """Worst relative error of dV/dt + C1|z1|^2 + C2|z2|^2 - extra(y) at random states, with the
    z-part of V differentiated along the vector field and the parameter parts exactly."""
    worst = 0.0
    for y in random_closed_loop_states(case, rng, n):
        F = rhs(y, case)
        dV = along_field(V_z, y, case, h=1e-5) + sum(term(y, F) for term in param_terms)
        D = dissipation(y, case)
        worst = max(worst, abs(dV + D - expected_extra(y)) / D)
    return worst


def test_avsc_with_the_true_nominal_parameters_has_the_exact_lyapunov_derivative(rng):
    """Eq. (29) with w_a* = w_a and u_s1* = u_s1 (Delta w_a = Delta u_s1 = 0, Eq. 30) on the
    design model: V2 = V1 + z2' S^-1 z2 / 2 has V2' = -C1|z1|^2 - C2|z2|^2 - z2' K sat(z2)."""
    from laws_helpers import step1_at

    cfg = rcsim.load_config(CONFIGS / "fc1_avsc.yaml").with_updates({
        "plant": "design", "controller.nominal": {"flight_condition": "fc1"}})
    case = rcsim.build_case(cfg)
    pr, S_inv = case.params, case.analysis.sdu.S_inv
    assert case.structure.law_structure == ("sat", True)
    assert pr["u_s1_star"][0] == pytest.approx(case.analysis.u_s1)
    lam_true = np.array(lam(case.aircraft.coefficients))
    lam_ = case.layout["lambda_hat"].slice

    def V_z(y):
        z1, _, z2 = step1_at(y, case)
        return 0.5 * (z1 @ z1 + z2 @ S_inv @ z2)

    def lam_term(y, F):
        return -(lam_true - y[lam_]) @ (F[lam_] / pr["Gamma1_inv"])

    def sliding(y):  # -z2' K sat(z2 / eps), sat written out here: elementwise clip(z2 / eps, -1, 1)
        z2 = step1_at(y, case)[2]
        return -z2 @ (pr["K"] * np.clip(z2 / pr["eps"][0], -1.0, 1.0))

    assert _chain_rule_check(case, rng, V_z, [lam_term], sliding) <= 1e-6


def test_adaptive_inverse_has_the_lyapunov_derivative_of_docs_baselines(rng):
    """docs/baselines.md: on the design model, V = V1 + (|z2|^2 + w~'Gw w~ + b~'GB b~
    + l2~'Gl2 l2~)/2 has V' = -C1|z1|^2 - C2|z2|^2 (while B_hat is invertible)."""
    from laws_helpers import step1_at

    cfg = rcsim.load_config(CONFIGS / "fc1_adaptive_inverse.yaml").with_updates({"plant": "design"})
    case = rcsim.build_case(cfg)
    pr, lay = case.params, case.layout
    c = case.aircraft.coefficients
    from rcsim.model.plant import w_vectors

    w_true = np.concatenate([np.array(v) for v in w_vectors(c)])
    b_true = np.array([c.l_da, c.l_dr, c.n_da, c.n_dr, c.mbar_de])
    lam_true = np.array(lam(c))
    s_lam, s_w, s_b, s_l2 = (lay[b].slice for b in ("lambda_hat", "w_hat", "B_hat", "lambda2_hat"))

    def V_z(y):
        z1, _, z2 = step1_at(y, case)
        return 0.5 * (z1 @ z1 + z2 @ z2)

    terms = [
        lambda y, F: -(lam_true - y[s_lam]) @ (F[s_lam] / pr["Gamma1_inv"]),
        lambda y, F: -(w_true - y[s_w]) @ (F[s_w] / pr["Gamma_w_inv"]),
        lambda y, F: -(b_true - y[s_b]) @ (F[s_b] / pr["Gamma_B_inv"]),
        lambda y, F: -(lam_true - y[s_l2]) @ (F[s_l2] / pr["Gamma_lam2_inv"]),
    ]
    assert _chain_rule_check(case, rng, V_z, terms) <= 1e-6
