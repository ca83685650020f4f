"""Actuator realism (issue 6): limits hold, ZOH is piecewise constant, noise is seeded."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import CONFIGS

import rcsim
from rcsim.sim.metrics import metrics

DEG = np.degrees


def _avsc(**actuators):
    return rcsim.load_config(CONFIGS / "fc1_avsc.yaml").with_updates({"actuators": actuators})


def _deflections(r):
    return DEG(np.stack([r["delta_a"], r["delta_r"], r["delta_e"]], axis=1))


def test_paper_cases_are_untouched_by_default():
    cfg = rcsim.load_config(CONFIGS / "fc1_avsc.yaml")
    assert not cfg.actuators.active
    assert "delta_cmd" not in rcsim.run(cfg.with_updates({"duration_s": 0.5})).signals


def test_position_and_rate_limits_are_never_exceeded():
    pos, rate = [8.0, 3.0, 6.0], [30.0, 20.0, 10.0]
    # Saturations make the vector field non-smooth: the stored samples respect the rate limit to
    # the integration error, so this test integrates tightly (docs/actuators.md).
    cfg = _avsc(position_limit_deg=pos, rate_limit_degps=rate, lag_s=[0.02, 0.02, 0.02])
    r = rcsim.run(cfg.with_updates({"solver.rtol": 1e-9, "solver.atol": 1e-11}))
    D = _deflections(r)
    assert np.all(np.abs(D) <= np.array(pos) * (1 + 1e-12))
    rates = np.abs(np.diff(D, axis=0)) / np.diff(r.t)[:, None]
    assert np.all(rates <= np.array(rate) * (1 + 1e-6))
    # the limits are active (the unconstrained law wants more)
    assert np.max(np.abs(D[:, 0])) == pytest.approx(8.0) and np.max(np.abs(DEG(r["delta_cmd"][:, 0]))) > 8.0


def test_rate_limit_of_a_sampled_controller_without_lag():
    fs, rate = 5000.0, [30.0, 20.0, 10.0]
    r = rcsim.run(_avsc(sample_rate_hz=fs, rate_limit_degps=rate).with_updates({"duration_s": 2.0}))
    D = _deflections(r)
    steps = np.abs(np.diff(D, axis=0))
    assert np.all(steps <= np.array(rate) / fs * np.ceil(np.diff(r.t)[:, None] * fs - 1e-9) * (1 + 1e-9))


def test_zoh_output_is_piecewise_constant_at_the_stated_rate():
    fs = 5000.0  # the Fig. 2 z2 loop (~5700/s) needs more than ~3 kHz
    cfg = _avsc(sample_rate_hz=fs).with_updates({"solver.output_dt_s": 1 / (4 * fs), "duration_s": 0.5})
    r = rcsim.run(cfg)
    assert r.status is rcsim.Status.COMPLETED
    D = _deflections(r)
    k = np.floor(r.t * fs + 1e-6).astype(int)  # the sample interval of each output time
    for j in np.unique(k):
        block = D[k == j]
        assert np.all(block == block[0]), j
    changes = np.flatnonzero(np.any(np.diff(D, axis=0) != 0, axis=1)) + 1
    np.testing.assert_allclose(r.t[changes] * fs, np.round(r.t[changes] * fs), atol=1e-6)
    assert len(changes) >= 0.9 * fs * 0.5  # it does change at (nearly) every sample


def test_a_sample_that_commands_past_a_deflection_bound_stops_the_run_at_that_sample():
    """Under a plain hold (no actuator dynamics) the deflection is the held command, which jumps
    only at the samples: a region.deflection_max_deg exit is a sample instant, and the stop row
    holds the command that sample set. The exit search integrated the last interval with the
    command held before the sample, found every trial inside and ended the run at the sample
    with the old command (4.3 deg under a 5 deg bound it had 'reached'), or, with a tighter
    theta bound, named theta (0.0008 deg of it against 0.005)."""
    cfg = _avsc(sample_rate_hz=200.0).with_updates({"duration_s": 0.05, "region.deflection_max_deg": 5.0})
    r = rcsim.run(cfg)
    assert r.status is rcsim.Status.LEFT_REGION and "deflection" in r.status_detail
    assert r.t_stop == pytest.approx(0.015, abs=1e-12)  # the 4th sample
    D = _deflections(r)
    assert np.max(np.abs(D[:-1])) < 5.0 < np.max(np.abs(D[-1]))
    free = rcsim.run(cfg.with_updates({"region.deflection_max_deg": 90.0}))
    at = int(np.argmin(np.abs(free.t - r.t_stop)))
    np.testing.assert_allclose(D[-1], _deflections(free)[at], rtol=1e-4)  # the new command: -44 deg aileron
    theta_too = rcsim.run(cfg.with_updates({"region.theta_max_deg": 0.005}))
    assert "deflection" in theta_too.status_detail and theta_too.t_stop == r.t_stop


def test_sgn_law_chatters_under_zoh_and_sat_does_less():
    fs = 5000.0
    sgn = rcsim.run(_avsc(sample_rate_hz=fs).with_updates({"controller.switching": "sgn", "duration_s": 3.0}))
    sat = rcsim.run(_avsc(sample_rate_hz=fs).with_updates({"duration_s": 3.0}))
    ms, ma = metrics(sgn), metrics(sat)
    assert sgn.status is rcsim.Status.COMPLETED
    assert ms["switch_rate_hz"] > 10 * ma["switch_rate_hz"] and ms["tv_delta_deg"] > ma["tv_delta_deg"]


def test_noise_is_reproducible_by_seed():
    def run(seed):
        noise = {"angles_deg": 0.01, "rates_degps": 0.05, "seed": seed}
        return rcsim.run(_avsc(sample_rate_hz=5000.0, noise=noise).with_updates({"duration_s": 0.5}))

    a, b, c = run(1), run(1), run(2)
    np.testing.assert_array_equal(a["phi"], b["phi"])
    np.testing.assert_array_equal(a["noise"], b["noise"])
    assert not np.array_equal(a["noise"], c["noise"])
    # the recorded error has the stated spread
    assert np.std(DEG(a["noise"][:, 0])) == pytest.approx(0.01, rel=0.2)


@pytest.mark.parametrize("bad,reason", [
    ({"rate_limit_degps": [10.0, 10.0, 10.0]}, "needs lag_s"),
    ({"noise": {"angles_deg": 0.1}}, "needs sample_rate_hz"),
    ({"lag_s": [0.0, 0.1, 0.1]}, "greater than 0"),
])
def test_actuator_config_errors(bad, reason):
    with pytest.raises(rcsim.ConfigError, match=reason):
        _avsc(**bad)
