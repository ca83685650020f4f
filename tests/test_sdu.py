"""SDU decomposition (Eqs. 7-12, SPEC 5): identities for any n, the closed form, zero minors."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from rcsim import DecompositionError, flight_condition, sdu
from rcsim.model.plant import B_matrix
from rcsim.model.sdu import ldu, u_s1_closed_form

AIRCRAFT_B = {name: np.array(B_matrix(flight_condition(name).coefficients)) for name in ("fc1", "fc2")}


def check_identities(B, gamma):
    d = sdu(B, gamma)
    n = len(B)
    scale = np.max(np.abs(B))
    # S Ds Us == B, normalised by the size of the factors (rounding grows with their norms).
    factors = np.max(np.abs(d.S)) * np.max(np.abs(d.Ds)) * np.max(np.abs(d.Us)) * n
    np.testing.assert_allclose(d.S @ d.Ds @ d.Us, B, rtol=0, atol=1e-11 * max(scale, factors))
    np.testing.assert_array_equal(d.S, d.S.T)
    assert np.all(np.linalg.eigvalsh(d.S) > 0)
    np.testing.assert_array_equal(np.diag(d.Us), np.ones(n))
    np.testing.assert_array_equal(np.tril(d.Us, -1), np.zeros((n, n)))
    np.testing.assert_allclose(d.L @ d.Dstar @ d.U, B, rtol=0, atol=1e-11 * max(scale, factors))
    minors = [np.linalg.det(B[:k, :k]) for k in range(1, n + 1)]
    np.testing.assert_array_equal(d.minor_signs, np.sign(minors))
    np.testing.assert_allclose(np.abs(np.diag(d.Ds)), gamma)
    np.testing.assert_array_equal(np.sign(np.diag(d.Ds)), np.sign(np.diag(d.Dstar)))
    return d


@pytest.mark.parametrize("name", ["fc1", "fc2"])
@pytest.mark.parametrize("gamma", [(0.5, 0.5, 0.1), (1.0, 100.0, 0.2), (1.0, 1.0, 0.2), (50, 50, 50)])
def test_aircraft_B(name, gamma):
    B = AIRCRAFT_B[name]
    d = check_identities(B, np.array(gamma))
    assert d.Us[0, 1] == pytest.approx(u_s1_closed_form(B, gamma), rel=1e-12)
    # Eq. (12): the closed form of S for the aircraft's block structure.
    g1, g2, g3 = gamma
    b11, b21, b33 = B[0, 0], B[1, 0], B[2, 2]
    D2 = np.linalg.det(B[:2, :2])
    S12 = np.sign(b11) * b21 / g1
    S_paper = np.array([[abs(b11) / g1, S12, 0], [S12, (b21**2 / g1 + abs(D2) / g2) / abs(b11), 0],
                        [0, 0, abs(b33) / g3]])
    np.testing.assert_allclose(d.S, S_paper, rtol=1e-12, atol=1e-14)


def test_fc1_appendix_u_s1():
    """The paper's appendix u_s1 = 0.1665 is (l_dr - 0.01 n_da) / l_da: gamma2/gamma1 = 0.01."""
    B = AIRCRAFT_B["fc1"]
    assert u_s1_closed_form(B, (100.0, 1.0, 0.2)) == pytest.approx(0.1665, abs=5e-5)
    assert sdu(B, (100.0, 1.0, 0.2)).Us[0, 1] == pytest.approx(0.16650, abs=1e-5)


@st.composite
def well_conditioned(draw):
    n = draw(st.integers(1, 6))
    elems = st.floats(-2.0, 2.0, allow_nan=False)
    Lr = draw(arrays(float, (n, n), elements=elems))
    Ur = draw(arrays(float, (n, n), elements=elems))
    mags = draw(arrays(float, n, elements=st.floats(0.2, 5.0)))
    signs = draw(arrays(float, n, elements=st.sampled_from([-1.0, 1.0])))
    gamma = draw(arrays(float, n, elements=st.floats(0.01, 100.0)))
    L = np.tril(Lr, -1) + np.eye(n)
    U = np.triu(Ur, 1) + np.eye(n)
    return L @ np.diag(mags * signs) @ U, gamma


@settings(max_examples=300, deadline=None)
@given(well_conditioned())
def test_random_well_conditioned_matrices(case):
    """SPEC section 9's identities on 300 drawn matrices. Slow (about 3 s): hypothesis drawing
    the examples; the 300 decompositions and checks take 0.4 s of it."""
    B, gamma = case
    check_identities(B, gamma)


@settings(max_examples=200, deadline=None)
@given(arrays(float, 4, elements=st.floats(0.1, 50.0)).map(lambda a: a * [-1, 1, -1, -1]),
       arrays(float, 3, elements=st.floats(0.01, 100.0)))
def test_closed_form_u_s1_agrees_with_the_algorithm(b, gamma):
    B = np.array([[b[0], b[1], 0.0], [b[2], b[3], 0.0], [0.0, 0.0, -3.0]])
    if abs(np.linalg.det(B[:2, :2])) < 1e-3:
        return
    assert sdu(B, gamma).Us[0, 1] == pytest.approx(u_s1_closed_form(B, gamma), rel=1e-9, abs=1e-12)


@pytest.mark.parametrize("B", [
    [[0.0, 1.0], [1.0, 0.0]],  # Delta_1 = 0
    [[1.0, 2.0, 0.0], [2.0, 4.0, 0.0], [0.0, 0.0, 1.0]],  # Delta_2 = 0
    [[1.0, 0.0], [0.0, 1e-14]],  # Delta_2 within tolerance of zero
    [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0], [7.0, 8.0, 9.0]],  # Delta_3 = 0 (up to rounding)
])
def test_zero_leading_minor_raises(B):
    with pytest.raises(DecompositionError, match="leading principal minor"):
        ldu(np.array(B))
    with pytest.raises(DecompositionError):
        sdu(np.array(B), np.ones(len(B)))


@pytest.mark.parametrize("gamma", [(1.0, -1.0, 1.0), (1.0, 0.0, 1.0), (1.0, 1.0)])
def test_bad_gamma_raises(gamma):
    with pytest.raises(DecompositionError, match="gamma"):
        sdu(AIRCRAFT_B["fc1"], gamma)
