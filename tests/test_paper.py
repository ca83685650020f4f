"""Paper-level behaviour on the full model (issue 3), and independence from the integrator.

These are behaviours the paper states (tracking, sideslip, peaks), with the bounds the issue
sets, not numbers copied from rcsim's own output.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import CONFIGS

import rcsim
from rcsim.experiments.report import load_paper

PAPER = load_paper()


@pytest.fixture(scope="module")
def fc1_avsc():
    return rcsim.run(CONFIGS / "fc1_avsc.yaml")


def test_fc1_avsc_tracks_the_commands(fc1_avsc):
    r = fc1_avsc
    assert r.status is rcsim.Status.COMPLETED
    deg = np.degrees
    assert np.max(np.abs(deg(r["phi"] - r["phi_ref"]))) <= 0.5
    assert np.max(np.abs(deg(r["alpha"] - r["alpha_ref"]))) <= 0.5
    late = r.t >= 7.0
    assert np.max(np.abs(deg(r["phi"][late]) - 360.0)) <= 1.0
    assert np.max(np.abs(deg(r["alpha"][late]) - 10.0)) <= 1.0


def test_fc1_avsc_peaks_are_the_papers(fc1_avsc):
    s = fc1_avsc.summary()
    fig2 = PAPER["fig2_avsc_fc1"]
    assert s["beta_peak_abs_deg"] < 0.05
    assert s["p_peak_degps"] == pytest.approx(fig2["rate_peak_degps"]["p"], rel=0.05)
    for k in ("a", "r", "e"):
        assert abs(s[f"delta_{k}_peak_deg"] - fig2["delta_peak_deg"][k]) <= 1.0, k


TIGHT = {"solver.rtol": 1e-11, "solver.atol": 1e-13}
TIGHTISH = {"solver.rtol": 1e-10, "solver.atol": 1e-12}


@pytest.mark.parametrize("config", ["fc1_avsc.yaml", "fc1_adaptive.yaml"])
def test_results_do_not_depend_on_the_tolerance(config):
    cfg = rcsim.load_config(CONFIGS / config)
    default = rcsim.run(cfg)
    tight = rcsim.run(cfg.with_updates(TIGHT))
    assert tight.stats["nfev"] > default.stats["nfev"]  # the tight run really is different
    for k in ("phi", "alpha", "beta"):
        assert np.max(np.abs(np.degrees(default[k] - tight[k]))) <= 1e-3, k


@pytest.mark.parametrize("config,method", [("fc1_adaptive.yaml", "DOP853"), ("fc1_avsc.yaml", "LSODA")])
def test_results_do_not_depend_on_the_integrator(config, method):
    """rcsim's compiled DOPRI5 against scipy's solve_ivp on the same vector field."""
    cfg = rcsim.load_config(CONFIGS / config).with_updates({"duration_s": 4.0})
    ours = rcsim.run(cfg)
    theirs = rcsim.run(cfg.with_updates({"solver.method": method, **TIGHTISH}))
    assert theirs.status is rcsim.Status.COMPLETED
    for k in ("phi", "alpha", "beta"):
        assert np.max(np.abs(np.degrees(ours[k] - theirs[k]))) <= 1e-3, k


def test_i3_is_over_Iz_not_Ix_as_the_nomenclature_prints():
    """The nomenclature prints i3 = (Iy - Ix)/Ix; Euler's equations in principal axes give
    Iz r' = (Ix - Iy) p q, i.e. i3 = (Iy - Ix)/Iz (docs/model.md, section 10.3). The three
    coefficients are functions of two inertia ratios, a = Iy/Ix and b = Iz/Ix, so i1 and i3 fix
    i2: with /Iz they give FC1's i2 = 0.949 within the rounding of its three printed digits, with
    the printed /Ix they give 0.841. And the plant's p q term of r' is -i3 p q (Eq. 1)."""
    import itertools

    from rcsim.analysis import rate_model

    c = rcsim.flight_condition("fc1").coefficients

    def i2_over_iz(i1: float, i3: float) -> float:  # b - a = i1, (a - 1)/b = i3
        a = (1 + i3 * i1) / (1 - i3)
        return (a + i1 - 1) / a

    def i2_printed(i1: float, i3: float) -> float:  # b - a = i1, a - 1 = i3
        a = 1 + i3
        return (a + i1 - 1) / a

    box = list(itertools.product((c.i1 - 5e-4, c.i1 + 5e-4), (c.i3 - 5e-4, c.i3 + 5e-4)))
    over_iz = [i2_over_iz(*v) for v in box]
    assert min(over_iz) <= c.i2 <= max(over_iz) and max(over_iz) - min(over_iz) < 1e-3
    assert all(abs(i2_printed(*v) - c.i2) > 0.1 for v in box)
    assert i2_printed(c.i1, c.i3) == pytest.approx(0.841, abs=5e-4)
    # the inertias these ratios give satisfy Euler's yaw equation with the plant's coefficient
    a = (1 + c.i3 * c.i1) / (1 - c.i3)
    ix, iy, iz = 1.0, a, a + c.i1
    assert (ix - iy) / iz == pytest.approx(-c.i3, rel=1e-12)
    p, q, delta = 2.0, 0.5, np.zeros(3)

    def rdot(p_: float, q_: float) -> float:  # y = (alpha, beta, p, r, q) at trim alpha
        return float(rate_model(np.array([c.alpha0, 0.0, p_, 0.0, q_]), delta, c)[3])

    bilinear = rdot(p, q) - rdot(p, 0.0) - rdot(0.0, q) + rdot(0.0, 0.0)
    assert bilinear == pytest.approx(-c.i3 * p * q, rel=1e-12)
