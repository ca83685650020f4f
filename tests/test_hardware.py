"""Issue 17, the core additions: a transport delay (Pade), second-order actuators and the loop
opened at the actuator inputs and measured outputs, checked against identities and closed forms."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
from conftest import CONFIGS
from scipy.interpolate import pade as scipy_pade

import rcsim
from rcsim.base.buffers import Call
from rcsim.model.layout import PLANT_ENTRIES
from rcsim.sim import actuators
from rcsim.sim.actuators import Hardware, pade_response
from rcsim.sim.case import build_case
from rcsim.sim.linear import jacobian, linearise, operating_points
from rcsim.sim.simulate import compiled_loop


def _case(name="fc1_avsc.yaml", **act):
    cfg = rcsim.load_config(CONFIGS / name)
    return build_case(cfg.with_updates({"actuators": act}) if act else cfg)


@pytest.mark.parametrize("order", [1, 2, 3, 4, 6])
def test_pade_is_the_pade_approximant_of_the_delay(order):
    # an independent construction: scipy's Pade approximant from the Taylor series of exp(-s)
    taylor = [(-1.0) ** k / math.factorial(k) for k in range(2 * order + 1)]
    num, den = scipy_pade(taylor, order)
    x = np.array([0.1, 0.5, 1.0, 2.0, math.pi, 5.0])
    expected = num(1j * x) / den(1j * x)
    got = pade_response(order, x)
    np.testing.assert_allclose(got, expected, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(np.abs(got), 1.0, atol=1e-12)  # all-pass: no gain error at any frequency


def test_the_default_pade_order_meets_its_stated_phase_error():
    # docs/actuators.md and io/config.py state: order 4, phase error 0.05 deg at w tau = pi, 0.31 deg
    # at 1.25 pi; the delay margin puts w_c tau = PM <= pi at the crossover
    from rcsim.io.config import DEFAULT_PADE_ORDER

    x = np.array([math.pi, 1.25 * math.pi])
    err = np.degrees(np.abs(np.angle(pade_response(DEFAULT_PADE_ORDER, x) * np.exp(1j * x))))
    assert err[0] < 0.06 and err[1] < 0.32
    order3 = np.degrees(abs(np.angle(pade_response(3, x[:1]) * np.exp(1j * x[:1]))))[0]
    assert order3 > 1.0  # order 3 is not enough


def _rhs(case, t, x):
    loop = case.loop
    out = np.empty(loop.n)
    Call(loop.functions.ode)({0: np.array([t]), 1: x, 3: np.concatenate([case.p, [0.0, 1.0]]),
                              4: np.zeros(loop.memory.n)}, {0: out})
    return out


def test_a_zero_delay_gives_the_undelayed_loop():
    plain, delayed = _case(), _case(delay_s=0.0)
    assert delayed.structure.hardware.delay_order == 4 and delayed.loop.n == plain.loop.n + 12
    ts, X, _ = operating_points(plain, [0.0, 0.7, 2.0])
    rng = np.random.default_rng(1)
    for t, x in zip(ts, X, strict=True):
        xd = np.concatenate([x, rng.normal(size=12)])  # whatever the Pade states hold
        f, fd = _rhs(plain, t, x), _rhs(delayed, t, xd)
        np.testing.assert_allclose(fd[:plain.loop.n], f, rtol=1e-13, atol=1e-13)
        w = np.geomspace(1.0, 1e5, 7)
        Ld, L0 = linearise(delayed, t, xd).response(w), linearise(plain, t, x).response(w)
        np.testing.assert_allclose(Ld, L0, rtol=1e-9, atol=1e-12)


def test_the_delay_in_the_loop_is_the_pade_of_its_value():
    tau = 2e-4
    plain, delayed = _case(), _case(delay_s=tau)
    x = plain.y0
    xd = np.concatenate([x, np.zeros(12)])
    w = np.geomspace(10.0, 3e4, 9)
    L0, Ld = linearise(plain, 0.0, x).response(w), linearise(delayed, 0.0, xd).response(w)
    # the delay sits at the break point, the same in every channel: L_delayed = L * P(j w tau)
    np.testing.assert_allclose(Ld, L0 * pade_response(4, w * tau)[:, None, None], rtol=1e-8, atol=1e-12)


@pytest.mark.parametrize("act,H", [
    ({"lag_s": [0.0495, 0.0495, 0.0495]}, lambda s: 1.0 / (0.0495 * s + 1.0)),
    ({"bandwidth_radps": [40.0, 40.0, 40.0], "damping": [0.6, 0.6, 0.6]},
     lambda s: 1600.0 / (s * s + 2 * 0.6 * 40.0 * s + 1600.0)),
])
def test_actuators_enter_the_loop_as_their_transfer_function(act, H):
    plain, fitted = _case("fc1_adaptive_gamma2_1.yaml"), _case("fc1_adaptive_gamma2_1.yaml", **act)
    x = plain.y0
    extra = fitted.loop.n - plain.loop.n
    w = np.geomspace(0.1, 1e4, 11)
    L0 = linearise(plain, 0.0, x).response(w)
    La = linearise(fitted, 0.0, np.concatenate([x, np.zeros(extra)])).response(w)
    np.testing.assert_allclose(La, L0 * H(1j * w)[:, None, None], rtol=1e-8, atol=1e-12)


@pytest.mark.parametrize("zeta", [0.3, 0.7, 1.0, 2.0])
def test_second_order_step_response_matches_its_closed_form(zeta):
    omega = 25.0
    hw = Hardware(second_order=True)
    pos, rate = ca.SX.sym("pos", 3), ca.SX.sym("rate", 3)
    a = np.ones(actuators.PARAMS[0].size)
    a[actuators.OMEGA], a[actuators.ZETA] = omega, zeta
    cmd = ca.DM([1.0, -0.5, 0.25])
    delta, rates = actuators.actuate(hw, cmd, None, {"actuator": pos, "actuator_rate": rate}, ca.DM(a))
    x = ca.vertcat(pos, rate)
    t = np.linspace(0.0, 1.0, 201)
    ode = {"x": x, "ode": ca.vertcat(rates["actuator"], rates["actuator_rate"])}
    F = ca.integrator("act", "cvodes", ode, 0.0, t[1:], {"reltol": 1e-12, "abstol": 1e-14})
    X = np.hstack([np.zeros((6, 1)), np.array(F(x0=np.zeros(6))["xf"])])
    if zeta < 1.0:
        wd = omega * math.sqrt(1 - zeta ** 2)
        c = zeta / math.sqrt(1 - zeta ** 2)
        unit = 1 - np.exp(-zeta * omega * t) * (np.cos(wd * t) + c * np.sin(wd * t))
    elif zeta == 1.0:
        unit = 1 - (1 + omega * t) * np.exp(-omega * t)
    else:
        r1, r2 = -omega * (zeta - math.sqrt(zeta ** 2 - 1)), -omega * (zeta + math.sqrt(zeta ** 2 - 1))
        unit = 1 + (r2 * np.exp(r1 * t) - r1 * np.exp(r2 * t)) / (r1 - r2)
    np.testing.assert_allclose(X[:3].T, np.outer(unit, [1.0, -0.5, 0.25]), atol=1e-9)


def test_second_order_actuators_keep_their_rate_and_position_limits():
    pos, rate = [8.0, 3.0, 6.0], [30.0, 20.0, 10.0]
    cfg = rcsim.load_config(CONFIGS / "fc1_avsc.yaml").with_updates({
        "actuators": {"bandwidth_radps": [60.0, 60.0, 60.0], "damping": [0.7, 0.7, 0.7],
                      "position_limit_deg": pos, "rate_limit_degps": rate},
        "duration_s": 2.0, "solver.rtol": 1e-9, "solver.atol": 1e-11})
    r = rcsim.run(cfg)
    D = np.degrees(np.stack([r["delta_a"], r["delta_r"], r["delta_e"]], axis=1))
    assert np.all(np.abs(D) <= np.array(pos) * (1 + 1e-12))
    rates = np.abs(np.diff(D, axis=0)) / np.diff(r.t)[:, None]
    assert np.all(rates <= np.array(rate) * (1 + 1e-6))
    assert np.max(rates[:, 0]) > 0.9 * rate[0]  # the limit is reached, not merely respected


@pytest.mark.parametrize("name,act,times", [
    ("fc1_avsc.yaml", {}, [0.0, 1.3]),
    ("fc1_adaptive.yaml", {"delay_s": 1e-3}, [0.0, 1.3]),
    # the 6,000 1/s loop of vsc_nominal leaves the region on these actuators at t = 0.279 s and
    # the inversion fails its own margin on its hardware at t = 0.204 s: states before that
    ("fc1_vsc_nominal_tuned.yaml", {"bandwidth_radps": [50.0, 60.0, 70.0], "damping": [0.7, 0.8, 0.9]},
     [0.0, 0.15]),
    ("fc1_adaptive_inverse_matched.yaml", {"lag_s": [0.05, 0.05, 0.05], "delay_s": 2e-3}, [0.0, 0.15]),
])
@pytest.mark.parametrize("at", ["input", "output"])
def test_the_opened_loop_closes_to_the_jacobian(name, act, times, at):
    case = _case(name, **act)
    ts, X, _ = operating_points(case, times)
    assert list(ts) == times  # every instant reached: none is skipped unnoticed
    for t, x in zip(ts, X, strict=True):
        lin = linearise(case, t, x, at)
        J = jacobian(compiled_loop(case), case.p, t, x)
        np.testing.assert_allclose(lin.closed, J, rtol=1e-12, atol=1e-9 * np.max(np.abs(J)))


def test_a_sampled_controllers_linear_analysis_is_its_continuous_time_loops():
    """The linear analysis of a sampled controller is that of its loop without the sample-and-
    hold (docs/realism.md): the same opened loop, stiffness and trim as the continuous config at
    the same state. Under the hold the command is memory, and the analysis evaluated it as 0: at
    t = 0.5 s (aileron command -394 deg, limited to -8) the opened loop had an aileron loop that
    crossed over at 2,020 rad/s instead of none, the stiffness was 4.9 1/s instead of 6,707 (no
    law feedback), and the trim was no equilibrium (|f| = 0.043, alpha 1.5 deg)."""
    from rcsim.experiments.margins import loop_margins
    from rcsim.sim.linear import stiffness

    cont = rcsim.load_config(CONFIGS / "fc1_avsc.yaml").with_updates(
        {"duration_s": 3.0, "actuators.position_limit_deg": [8.0, 30.0, 25.0]})
    samp = cont.with_updates({"actuators.sample_rate_hz": 20000.0})
    cs, cc = build_case(samp), build_case(cont)
    (t,), X, _ = operating_points(cs, [0.5])
    for at in ("input", "output"):
        ls, lc = linearise(cs, t, X[0], at), linearise(cc, t, X[0], at)
        for a, b in ((ls.A, lc.A), (ls.B, lc.B), (ls.C, lc.C), (ls.D, lc.D)):
            np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12 * max(1.0, np.max(np.abs(b))))
    assert stiffness(cs) == pytest.approx(stiffness(cc), rel=1e-12) and stiffness(cc) > 6000.0
    free = cont.with_updates({"actuators.position_limit_deg": None})  # the maneuver ends at its targets
    trims = [loop_margins(c, at=(), trim=True).points[-1]
             for c in (free.with_updates({"actuators.sample_rate_hz": 20000.0}), free)]
    assert all("not an equilibrium" not in p.detail for p in trims)
    # each from its own run's final state (theta and the law's estimates are held at it): the
    # trimmed alpha, beta, p, q, r agree (the old sampled trim's alpha was 1.5 deg, not 10)
    trimmed = [PLANT_ENTRIES.index(n) for n in ("alpha", "beta", "p", "q", "r")]
    np.testing.assert_allclose(trims[0].x[trimmed], trims[1].x[trimmed], rtol=1e-6, atol=1e-8)


@pytest.mark.parametrize("bad,reason", [
    ({"bandwidth_radps": [40.0, 40.0, 40.0]}, "needs damping"),
    ({"bandwidth_radps": [40.0, 40.0, 40.0], "damping": [0.7, 0.7, 0.7], "lag_s": [0.05, 0.05, 0.05]},
     "not both"),
    ({"delay_s": -1e-3}, "greater than or equal"),
    ({"delay_s": 1e-3, "delay_pade_order": 0}, "greater than or equal"),
])
def test_hardware_config_errors(bad, reason):
    with pytest.raises(rcsim.ConfigError, match=reason):
        rcsim.load_config(CONFIGS / "fc1_avsc.yaml").with_updates({"actuators": bad})
