"""SPEC 9, check (a): psi_a w_a_true == S^-1 (f2 w - d/dt x2d) along the design model.

d/dt x2d is taken by central finite differences (with Richardson extrapolation) along the
closed-loop vector field, so this checks the analytic chain rule of Eq. (22), the xs term
SPEC 9 adds to it, and the 42-entry layout of w_a, against the definition of x2d (Eq. 15).
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import CONFIGS, random_plant_states
from laws_helpers import along_field, psi_at, step1_at

import rcsim
from rcsim.model.layout import N_PLANT
from rcsim.model.plant import f2w
from rcsim.model.regressor import S11_Z_ALPHA, S12_Y_BETA, W_A_NAMES


def random_closed_loop_states(case, rng, n):
    c = case.aircraft.coefficients
    lay = case.layout
    Y = np.zeros((n, lay.n))
    Y[:, :N_PLANT] = random_plant_states(rng, n, c.alpha0)
    Y[:, lay["reference"].slice] = rng.uniform(-1.0, 1.0, (n, 6)) + [3.0, 0.0, 0.0, c.alpha0, 0.0, 0.0]
    Y[:, lay["xs"].slice] = rng.uniform(-0.5, 0.5, (n, 3))
    Y[:, lay["lambda_hat"].slice] = rng.uniform(-3.0, 3.0, (n, 2))
    for name in ("w_a_hat", "w_hat", "lambda2_hat"):
        if name in lay:
            Y[:, lay[name].slice] = rng.normal(0.0, 5.0, (n, lay[name].size))
    if "u_s1_hat" in lay:
        Y[:, lay["u_s1_hat"].start] = rng.normal(size=n)
    if "B_hat" in lay:
        B_fc1 = np.array([c.l_da, c.l_dr, c.n_da, c.n_dr, c.mbar_de])
        Y[:, lay["B_hat"].slice] = B_fc1 * rng.uniform(0.5, 1.5, (n, 5))
    return Y


@pytest.mark.parametrize("config", ["fc1_adaptive.yaml", "fc1_adaptive_gamma2_1.yaml", "fc2_adaptive.yaml"])
def test_regressor_identity(config, rng):
    cfg = rcsim.load_config(CONFIGS / config).with_updates({"plant": "design"})
    case = rcsim.build_case(cfg)
    S_inv = case.analysis.sdu.S_inv
    c = case.aircraft.coefficients
    worst = 0.0
    for y in random_closed_loop_states(case, rng, 300):
        x2d_dot = along_field(lambda yy: step1_at(yy, case)[1], y, case, h=1e-4)
        expected = S_inv @ (f2w(y[:N_PLANT], c).full().ravel() - x2d_dot)
        got = psi_at(y, case) @ case.analysis.w_a
        scale = np.max(np.abs(S_inv @ f2w(y[:N_PLANT], c).full().ravel())) + np.max(np.abs(S_inv @ x2d_dot))
        worst = max(worst, np.max(np.abs(got - expected)) / scale)
    assert worst <= 1e-6, worst


def test_w_a_layout_names_and_true_values():
    case = rcsim.build_case(rcsim.load_config(CONFIGS / "fc1_adaptive.yaml"))
    s = case.analysis.sdu.S_inv
    c = case.aircraft.coefficients
    w = case.analysis.w_a
    assert len(W_A_NAMES) == len(w) == 42 == len(set(W_A_NAMES))
    assert w[S11_Z_ALPHA] == pytest.approx(s[0, 0] * c.z_alpha)  # the paper's w_a10
    assert w[S12_Y_BETA] == pytest.approx(s[0, 1] * c.y_beta)  # the paper's w_a13
    assert w[W_A_NAMES.index("s11*l_betaalpha")] == pytest.approx(s[0, 0] * c.l_betaalpha)
    assert w[W_A_NAMES.index("s33*-m_alphadot")] == pytest.approx(-s[2, 2] * c.m_alphadot)
    assert w[W_A_NAMES.index("s22")] == pytest.approx(s[1, 1])


def test_appendix_largest_entry_needs_gamma1_over_gamma2_100():
    """The appendix's -1493.4 is s11 * l_betaalpha with gamma = (100, 1, .): SPEC section 3."""
    cfg = rcsim.load_config(CONFIGS / "fc1_adaptive.yaml")
    cfg = cfg.with_updates({"controller.gamma": [100.0, 1.0, 0.2]})
    w = rcsim.build_case(cfg).analysis.w_a
    assert w[np.argmax(np.abs(w))] == pytest.approx(-1493.4, abs=0.05)
    assert W_A_NAMES[int(np.argmax(np.abs(w)))] == "s11*l_betaalpha"
