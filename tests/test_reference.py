"""The third-order command generators (SPEC 6)."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from rcsim.model.reference import command_analytic, command_rhs


def _vec(v) -> np.ndarray:
    """A CasADi value (the pure model functions return DM on numbers) as a flat numpy array."""
    return np.asarray(ca.DM(v).full()).ravel()


@pytest.mark.parametrize("y0,y_star", [(0.0, 2 * np.pi), (np.radians(1.5), np.radians(10.0)), (1.0, -3.0)])
def test_generator_matches_its_closed_form_and_settles_on_the_target(y0, y_star):
    lam = 1.5
    t = np.linspace(0.0, 20.0, 401)
    sol = solve_ivp(lambda t, y: _vec(command_rhs(y, y_star, lam)), (0, 20), [y0, 0.0, 0.0], t_eval=t,
                    rtol=1e-12, atol=1e-14)
    exact = command_analytic(t, y0, y_star, lam)
    np.testing.assert_allclose(sol.y.T, exact, rtol=0, atol=1e-9 * max(1.0, abs(y_star - y0)))
    # Unit DC gain: the final value is the target, derivatives vanish.
    assert exact[-1, 0] == pytest.approx(y_star, abs=1e-8 * abs(y_star - y0) + 1e-12)
    np.testing.assert_allclose(exact[-1, 1:], 0.0, atol=1e-7)


def test_derivative_states_are_derivatives():
    t = np.linspace(0.0, 8.0, 8001)
    y = command_analytic(t, 0.0, 2 * np.pi, 1.5)
    for k in (0, 1):
        fd = np.gradient(y[:, k], t, edge_order=2)
        # central differences on a 1 ms grid: error ~ dt^2/6 |y'''|, ~1e-6 of the signal
        assert np.max(np.abs(fd[1:-1] - y[1:-1, k + 1])) <= 1e-5 * np.max(np.abs(y[:, k + 1]))


def test_dc_gain_is_one_for_any_pole():
    for lam in (0.3, 1.5, 7.0):
        # steady state of y''' = l^3 (y* - y) - 3 l^2 y' - 3 l y'' is y = y*.
        np.testing.assert_allclose(_vec(command_rhs((4.2, 0.0, 0.0), 4.2, lam)), 0.0)
        assert float(command_rhs((0.0, 0.0, 0.0), 1.0, lam)[2]) == pytest.approx(lam**3)


def test_phi_r_within_1_deg_of_360_only_after_6_7_s():
    t = np.linspace(0, 10, 100001)
    phi = np.degrees(command_analytic(t, 0.0, 2 * np.pi, 1.5)[:, 0])
    t_in = t[np.argmax(np.abs(phi - 360.0) < 1.0)]
    assert 6.6 < t_in < 6.8
