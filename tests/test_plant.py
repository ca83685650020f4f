"""The aircraft model (SPEC 2, 4) and its data (SPEC 3)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import random_plant_states

from rcsim.model import plant
from rcsim.model.aircraft import derive_by_dynamic_pressure, flight_condition

FC1 = flight_condition("fc1")


def num(v) -> np.ndarray:
    """A model function's value (a CasADi matrix for numbers in) as a flat numpy array."""
    return np.ravel(np.array(v, dtype=float))



C = FC1.coefficients
NEGLECTED = dict(z_de=0.0, y_da=0.0, y_dr=0.0, l_alphada=0.0, n_alphada=0.0)


def test_fc1_data_match_the_published_coefficients():
    import yaml
    from conftest import DATA

    ref = yaml.safe_load((DATA / "fc1_parameters_published.yaml").read_text())
    for key, value in ref.items():
        got = C.V if key == "V_ftps" else getattr(C, key)
        assert got == value, key


@pytest.mark.parametrize("model", [plant.full_model, plant.design_model])
def test_trim_is_an_equilibrium(model):
    x = np.array([0.0, C.alpha0, 0.0, 0.0, 0.0, 0.0, 0.0])
    np.testing.assert_array_equal(num(model(x, np.zeros(3), C)), np.zeros(7))


def test_design_model_is_full_model_without_the_neglected_terms(rng):
    c0 = C._replace(**NEGLECTED)
    for x in random_plant_states(rng, 200, C.alpha0):
        delta = rng.uniform(-0.4, 0.4, 3)
        design = num(plant.design_model(x, delta, C))
        np.testing.assert_allclose(design, num(plant.full_model(x, delta, c0)), rtol=1e-13, atol=1e-13)
        # ... and the full model adds exactly G1f delta and the dalpha-dependence of G2 (Eq. 3).
        da, dr, de = delta
        dalpha = x[1] - C.alpha0
        extra = np.array([0.0, C.z_de * de, C.y_da * da + C.y_dr * dr,
                          C.l_alphada * dalpha * da, C.n_alphada * dalpha * da, 0.0, 0.0])
        np.testing.assert_allclose(num(plant.full_model(x, delta, C)) - design, extra, rtol=1e-10, atol=1e-13)


def test_pieces_reproduce_the_design_model(rng):
    """f10 + f11 lambda + G1 x2 and f2 w + B delta against Eq. (1) with the neglected terms zero."""
    c0 = C._replace(**NEGLECTED)
    for x in random_plant_states(rng, 200, C.alpha0):
        delta = rng.uniform(-0.4, 0.4, 3)
        x1, x2, theta = x[0:3], x[3:6], x[6]
        x1dot = (num(plant.f10(x1, theta, C)) + np.array(plant.f11(x1, C)) @ np.array(plant.lam(C))
                 + np.array(plant.G1(x1, theta, C)) @ x2)
        x2dot = num(plant.f2w(x, C)) + np.array(plant.B_matrix(C)) @ delta
        full = num(plant.full_model(x, delta, c0))
        np.testing.assert_allclose(x1dot, full[0:3], rtol=1e-13, atol=1e-13)
        np.testing.assert_allclose(x2dot, full[3:6], rtol=1e-13, atol=1e-13)
        # f2 w alone is the zero-input x2 derivative; B delta the input part at dalpha = 0.
        np.testing.assert_allclose(num(plant.f2w(x, C)), num(plant.full_model(x, np.zeros(3), c0))[3:6],
                                   atol=1e-13)
        xt = x.copy()
        xt[1] = C.alpha0
        Bd = num(plant.full_model(xt, delta, C))[3:6] - num(plant.full_model(xt, np.zeros(3), C))[3:6]
        np.testing.assert_allclose(np.array(plant.B_matrix(C)) @ delta, Bd, rtol=1e-12, atol=1e-13)


def test_f11_is_the_matrix_of_eq_5(rng):
    """f11 lambda = (0, dalpha z_alpha, beta y_beta): the lambda terms of Eq. (1)'s alpha' and beta'."""
    for x in random_plant_states(rng, 20, C.alpha0):
        F = np.array(plant.f11(x[0:3], C))
        np.testing.assert_array_equal(F, [[0.0, 0.0], [x[1] - C.alpha0, 0.0], [0.0, x[2]]])


def test_det_G1_formula_matches_the_determinant(rng):
    for x in random_plant_states(rng, 100, C.alpha0):
        G = np.array(plant.G1(x[0:3], x[6], C))
        assert float(plant.det_G1(x[0:3], x[6], C)) == pytest.approx(np.linalg.det(G), rel=1e-12, abs=1e-12)


# kq = (0.0023769 * 781.5^2) / (0.0012673 * 933.2^2) = 1.3153459; kr = kq * 933.2 / 781.5 = 1.5706728;
# rho ratio 0.0023769 / 0.0012673 = 1.8755622 (hand arithmetic, SPEC section 3).
KQ, KR, KRHO = 1.3153459146, 1.5706728183, 1.8755622189


def test_fc2_is_derived_from_fc1_by_the_scaling_rule():
    fc2 = flight_condition("fc2")
    c2 = fc2.coefficients
    assert fc2.approximate and "APPROXIMATION" in fc2.provenance and fc2.label == "FC2 (approximate)"
    assert c2.V == 781.5 and c2.gV == pytest.approx(32.174 / 781.5)
    assert c2.l_da == pytest.approx(-45.83 * KQ, rel=1e-9)  # control moment: qbar
    assert c2.n_beta == pytest.approx(5.67 * KQ, rel=1e-9)  # angle moment: qbar
    assert c2.l_p == pytest.approx(-3.933 * KR, rel=1e-9)  # rate term: qbar / V
    assert c2.m_alphadot == pytest.approx(-0.173 * KR, rel=1e-9)
    assert c2.z_alpha == pytest.approx(-1.0 * KR, rel=1e-9)  # force term: rho V (see fc2.yaml)
    assert c2.i1 == C.i1 and c2.i3 == C.i3  # inertia ratios unchanged
    # mbar_alpha = m_alpha + m_alphadot z_alpha, m_alpha = -22.95 - (-0.173)(-1.0) = -23.123.
    assert c2.mbar_alpha == pytest.approx(-23.123 * KQ + (-0.173 * KR) * (-1.0 * KR), rel=1e-9)
    # mbar_q = m_q + m_alphadot, m_q = -0.987 + 0.173 = -0.814.
    assert c2.mbar_q == pytest.approx(-0.814 * KR + (-0.173 * KR), rel=1e-9)


def test_fc2_literal_spec_rule_scales_force_terms_with_rho():
    lit = derive_by_dynamic_pressure(C, 0.0012673, 0.0023769, 933.2, 781.5, force_terms="rho")
    assert lit["z_alpha"] == pytest.approx(-1.0 * KRHO, rel=1e-9)
    assert lit["y_beta"] == pytest.approx(-0.196 * KRHO, rel=1e-9)
    assert lit["l_da"] == pytest.approx(-45.83 * KQ, rel=1e-9)


def test_force_terms_scale_like_their_definition():
    """y and z are force over (mass x speed), 1/s: rho V^2 S C / (2 m V) ~ rho V. Halving V at
    fixed rho must halve them, as it halves the rate terms (qbar / V ~ rho V)."""
    half = derive_by_dynamic_pressure(C, 1.0, 1.0, 2.0, 1.0)
    assert half["z_alpha"] == pytest.approx(0.5 * C.z_alpha)
    assert half["l_p"] == pytest.approx(0.5 * C.l_p)
    assert half["l_da"] == pytest.approx(0.25 * C.l_da)
