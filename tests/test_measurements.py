"""The report's measurements (rcsim.sim.metrics.measurements): the signal functions on
synthetic signals with known answers, and the named set on real runs."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import CONFIGS

import rcsim
from rcsim.model.regressor import S11_Z_ALPHA, S12_Y_BETA
from rcsim.sim import metrics as mt


def test_settle_time():
    t = np.arange(6.0)
    assert mt.settle_time(t, np.array([3.0, 0.5, 2.0, 0.5, 0.2, 0.1]), band=1.0) == 3.0
    assert mt.settle_time(t, np.zeros(6), band=1.0) == 0.0
    assert np.isnan(mt.settle_time(t, np.array([0.0, 0, 0, 0, 0, 2.0]), band=1.0))
    # the band is closed: |err| = 1 is inside
    assert mt.settle_time(t, np.array([-1.5, -1.0, 0.0, 0.0, 0.0, 0.0]), band=1.0) == 1.0


def _filter_time(fraction: float, lam: float) -> float:
    """When the triple-pole command filter's step response, 1 - exp(-x)(1 + x + x^2/2) with
    x = lam t, enters a band of ``fraction`` of its step for good (it is monotonic)."""
    from scipy.optimize import brentq

    return brentq(lambda x: np.exp(-x) * (1 + x + x * x / 2) - fraction, 1.0, 40.0) / lam


def test_settling_bands_on_the_command_filters_closed_form():
    """A response that is exactly the command (phi 0 -> 360 deg, alpha 1.5 -> 10 deg through the
    triple pole at -1.5): every band's time is the filter's own, from the closed form; the
    relative bands are 2 % and 5 % of each step, the absolute one 1 deg for both."""
    lam, dt = 1.5, 0.005
    t = np.arange(0.0, 10.0 + dt / 2, dt)
    x = lam * t
    shape = 1 - np.exp(-x) * (1 + x + x * x / 2)
    sig = {"phi": np.radians(360.0 * shape), "alpha": np.radians(1.5 + 8.5 * shape)}
    sig |= {"phi_ref": sig["phi"], "alpha_ref": sig["alpha"]}
    for key, fraction in (("2pct", 0.02), ("5pct", 0.05)):
        widths, t_resp, t_ref = mt.settling(t, sig, (360.0, 10.0), mt.SETTLE_BANDS[key])
        assert widths == pytest.approx((fraction * 360.0, fraction * 8.5), rel=1e-12)
        assert t_resp == t_ref
        assert 0.0 < t_ref - _filter_time(fraction, lam) <= dt  # the first sample inside for good
    widths, _, t_ref = mt.settling(t, sig, (360.0, 10.0), mt.SETTLE_BANDS["1deg"])
    assert widths == (1.0, 1.0)  # 1/360 of the roll step decides, not 1/8.5 of alpha's
    assert 0.0 < t_ref - _filter_time(1.0 / 360.0, lam) <= dt
    late = sig | {"alpha": sig["alpha"] + np.radians(0.5) * (t > 7.0)}  # alpha leaves 2 % after 7 s
    assert np.isnan(mt.settling(t, late, (360.0, 10.0), mt.SETTLE_BANDS["2pct"])[1])


def test_persistence_of_a_decaying_and_a_steady_error():
    """An error decaying as exp(-t/tau) keeps exp(-2/tau) of its RMS over two seconds, whatever
    the window; a constant error all of it (a steady-state error)."""
    t = np.arange(0.0, 10.0 + 1e-9, 0.005)
    for tau in (0.5, 1.0, 4.0):
        assert mt.persistence(t, np.exp(-t / tau)) == pytest.approx(np.exp(-2.0 / tau), rel=1e-9)
    assert mt.persistence(t, np.full(t.size, 0.67)) == pytest.approx(1.0)
    assert np.isnan(mt.persistence(t[t < 2.5], np.ones(int(np.sum(t < 2.5)))))  # too short


def test_extrema_count():
    t = np.linspace(0.0, 4 * np.pi, 4001)
    assert mt.extrema_count(np.sin(t)) == 4  # pi/2, 3pi/2, 5pi/2, 7pi/2
    assert mt.extrema_count(np.ones(10)) == 0
    assert mt.extrema_count(np.array([0.0, 1.0, 1.0, 1.0, 0.0])) == 1  # a plateau is one extremum


def test_total_variation_over_peak():
    t = np.linspace(0.0, 1.0, 1001)
    assert mt.tv_over_peak(np.sin(np.pi * t)) == pytest.approx(2.0)  # out and back
    assert mt.tv_over_peak(np.sin(5 * np.pi * t)) == pytest.approx(10.0, rel=1e-3)
    assert mt.tv_over_peak(np.zeros(5)) == 0.0


def test_quasi_static_elevator_by_hand():
    """FC1: mbar_alpha = -22.95, mbar_de = -28.37, alpha0 = 1.5 deg; for alpha = 10 deg,
    -(-22.95)(8.5 deg)/(-28.37) = -6.876 deg (hand arithmetic)."""
    got = mt.quasi_static_elevator_deg(-22.95, -28.37, np.radians(1.5), np.radians(10.0))
    assert got == pytest.approx(-22.95 * 8.5 / 28.37, rel=1e-12)
    assert got == pytest.approx(-6.876, abs=5e-4)


@pytest.fixture(scope="module")
def runs():
    out = {}
    for name in ("fc1_adaptive_gamma2_1", "fc1_open_loop", "fc1_avsc"):
        cfg = rcsim.load_config(CONFIGS / f"{name}.yaml").with_updates({"duration_s": 2.0})
        out[name] = rcsim.run(cfg)
    return out


def test_measurements_are_the_named_set(runs):
    adaptive = mt.measurements(runs["fc1_adaptive_gamma2_1"])
    assert set(adaptive) == set(mt.MEASUREMENTS)  # an adaptive closed loop has every one
    open_loop = mt.measurements(runs["fc1_open_loop"])
    assert set(open_loop) < set(mt.MEASUREMENTS)
    assert not {"t_settle_s", "gamma", "u_s1_true", "est_w_a10_final"} & set(open_loop)
    avsc = mt.measurements(runs["fc1_avsc"])
    assert "t_settle_s" in avsc and "est_u_s1_final" not in avsc


def test_measurements_reuse_the_summary_and_the_metrics(runs):
    r = runs["fc1_avsc"]
    m = mt.measurements(r)
    for k, v in {**r.summary(), **mt.metrics(r)}.items():
        assert m[k] == v or (np.isnan(m[k]) and np.isnan(v)), k


def test_measurements_from_signals(runs):
    r = runs["fc1_adaptive_gamma2_1"]
    m = mt.measurements(r)
    deg = np.degrees
    assert m["beta_min_deg"] == pytest.approx(deg(np.min(r["beta"])))
    assert r.t[0] <= m["t_beta_min_s"] <= r.t[-1]
    assert m["gamma"] == [1.0, 1.0, 0.2] and m["gamma12_ratio"] == 1.0
    w = np.asarray(r.attrs["w_a_true"])
    assert abs(m["w_a_largest"]) == np.max(np.abs(w))
    assert m["est_w_a10_true"] == w[S11_Z_ALPHA] and m["est_w_a13_true"] == w[S12_Y_BETA]
    assert m["est_w_a10_final"] == r["w_a_hat"][-1, S11_Z_ALPHA]
    assert m["est_u_s1_final"] == r["u_s1_hat"][-1] and m["est_u_s1_true"] == m["u_s1_true"]
    assert m["est_w_norm_true"] == pytest.approx(np.linalg.norm(w))
    assert m["lambda_r"] == 1.5 and m["phi_star_deg"] == 360.0 and m["band_deg"] == mt.TARGET_BAND_DEG
    assert m["settle_band"] == mt.SETTLE_BANDS[mt.SETTLE_BAND].label
    assert m["t_settle_ref_s"] == pytest.approx(m[f"t_settle_ref_{mt.SETTLE_BAND}_s"], nan_ok=True)
    five = mt.measurements(r, settle_band="5pct")
    assert five["t_settle_ref_s"] == pytest.approx(m["t_settle_ref_5pct_s"], nan_ok=True)
    assert five["settle_band_phi_deg"] == pytest.approx(18.0)  # 5 % of the 360 deg roll
    with pytest.raises(ValueError, match="unknown settling band"):
        mt.measurements(r, settle_band="3pct")
    assert mt.signal_at_deg(r, "phi", r.t[10]) == pytest.approx(deg(r["phi"][10]))


def test_measurements_of_a_stored_result(runs, tmp_path):
    """Targets, generator pole and aircraft come back from the stored config."""
    r = runs["fc1_avsc"]
    stored = rcsim.read_result(rcsim.write_result(r, tmp_path / "r.h5"))
    a, b = mt.measurements(r), mt.measurements(stored)
    assert a.keys() == b.keys()
    for k in a:
        if isinstance(a[k], float):
            assert a[k] == pytest.approx(b[k], rel=1e-12, nan_ok=True), k
        else:
            assert a[k] == b[k], k
