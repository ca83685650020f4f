"""Baseline laws (issue 6): each reduces to the ideal it should, and fails where the paper
says the SDU laws do not."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import CONFIGS

import rcsim
from rcsim.model.plant import B_matrix

DEG = np.degrees
TIGHT = {"solver.rtol": 1e-10, "solver.atol": 1e-12}
FLIP = {"coefficient_overrides": {"n_dr": 6.51}}  # rudder yaw power reversed: Delta_2 changes sign


def _run(name, **updates):
    return rcsim.run(rcsim.load_config(CONFIGS / f"{name}.yaml").with_updates(updates))


def _track_err(r):
    return max(np.max(np.abs(DEG(r[k] - r[f"{k}_ref"]))) for k in ("phi", "alpha", "beta"))


def test_backstepping_known_tracks_the_design_model_exactly():
    r = _run("fc1_backstepping_known", plant="design", **TIGHT)
    assert r.status is rcsim.Status.COMPLETED
    assert _track_err(r) < 1e-6
    assert np.max(np.abs(r["z1"])) < 1e-9 and np.max(np.abs(r["z2"])) < 1e-8
    # the same law on the full model does not track exactly (the neglected terms act on it)
    assert _track_err(_run("fc1_backstepping_known")) > 1e-3


def test_adaptive_inverse_with_perfect_estimates_is_backstepping_known():
    known = _run("fc1_backstepping_known", plant="design", **TIGHT)
    inv = _run("fc1_adaptive_inverse", plant="design",
               **{"controller.initial_w": {"flight_condition": "fc1"}, "controller.C1": 4.0,
                  "controller.C2": 4.0, **TIGHT})
    assert inv.status is rcsim.Status.COMPLETED
    for k in ("phi", "alpha", "beta", "p", "q", "r", "delta_a", "delta_r", "delta_e"):
        # two integrations of the same trajectory: errors normalised by atol + rtol |y|
        np.testing.assert_allclose(inv[k], known[k], rtol=1e-8, atol=1e-10, err_msg=k)
    # nothing to learn: the estimates stay where they started
    c = rcsim.flight_condition("fc1").coefficients
    np.testing.assert_allclose(inv["B_hat"][-1], [c.l_da, c.l_dr, c.n_da, c.n_dr, c.mbar_de], rtol=1e-9)


def test_adaptive_inverse_from_a_nominal_start_learns_and_tracks():
    r = _run("fc1_adaptive_inverse")
    assert r.status is rcsim.Status.COMPLETED and _track_err(r) < 15.0
    assert np.ptp(r["w_hat"], axis=0).max() > 0  # it adapts


def _dB_norm(over):
    B = np.array(B_matrix(rcsim.flight_condition("fc1").coefficients))
    Bp = np.array(B_matrix(rcsim.flight_condition("fc1").with_coefficients(**over).coefficients))
    return np.linalg.norm((Bp - B) @ np.linalg.inv(B), 2)


def test_nominal_vsc_works_while_the_input_uncertainty_is_small_and_fails_beyond():
    small = {"n_dr": 0.7 * -6.51}
    assert _dB_norm(small) < 1.0 < _dB_norm(FLIP["coefficient_overrides"])
    nominal = _run("fc1_vsc_nominal")
    ok = _run("fc1_vsc_nominal", coefficient_overrides=small)
    # the sliding term absorbs the mismatch: tracking as good as with B* = B (the residual
    # error of ~1.5 deg is the sat boundary layer's, present in both)
    assert ok.status is rcsim.Status.COMPLETED and _track_err(ok) < 1.05 * _track_err(nominal)
    bad = _run("fc1_vsc_nominal", **FLIP)
    assert bad.status is not rcsim.Status.COMPLETED


def test_sdu_laws_survive_the_input_matrix_perturbation_that_breaks_inversion():
    """The paper's claim: the SDU laws need only the minors' signs: three shipped configs
    flown, the two SDU laws for their full 10 s."""
    for name in ("fc1_adaptive_gamma2_1", "fc1_avsc"):
        r = _run(name, **FLIP)
        assert r.status is rcsim.Status.COMPLETED and _track_err(r) < 1.0, name
    inv = _run("fc1_adaptive_inverse", **FLIP)
    assert inv.status is rcsim.Status.FAILED and "singular" in inv.status_detail


@pytest.mark.parametrize("bad,key", [
    ({"controller.initial_B": {"flight_condition": "fc1", "scale": 0.0}}, "controller.initial_B"),
    ({"controller.Gamma_w": -1.0}, "controller.Gamma_w"),
])
def test_baseline_config_errors(bad, key):
    cfg = rcsim.load_config(CONFIGS / "fc1_adaptive_inverse.yaml")
    with pytest.raises(rcsim.ConfigError, match=key.replace(".", r"\.")):
        rcsim.load_case(cfg.with_updates(bad))


def test_demo_pair():
    """The README's reversed-rudder demo: the SDU adaptive law tracks, the adaptive inversion
    fails at |det B_hat| with the rudder at its limit: the demo as shipped."""
    sdu_law = _run("demo_sdu_adaptive")
    inv = _run("demo_sdu_adaptive_inverse")
    assert sdu_law.status is rcsim.Status.COMPLETED and _track_err(sdu_law) < 1.0
    assert inv.status is rcsim.Status.FAILED and inv.t_stop < 2.0
    assert np.max(np.abs(DEG(inv["delta_r"]))) == pytest.approx(30.0)  # saturated at the limit
