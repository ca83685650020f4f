"""Test helpers: evaluate Step-1 quantities, the regressor and Lyapunov functions at a state."""

from __future__ import annotations

import numpy as np

from rcsim.laws.backstep import x2d_dot_split
from rcsim.laws.step1 import backstep_front
from rcsim.model.layout import N_PLANT
from rcsim.model.plant import lam
from rcsim.model.regressor import psi_a
from rcsim.sim.closedloop import rhs


def step1_at(y, case):
    """``(z1, x2d, z2)`` as arrays at closed-loop state ``y``."""
    out = backstep_front(y, case.known, case.law_params.s1, case.layout.offsets, np.empty(y.size))
    return np.array(out[4]), np.array(out[5]), np.array(out[6])


def psi_at(y, case):
    """The regressor psi_a (3, 42) at ``y``."""
    kn, s1, L = case.known, case.law_params.s1, case.layout.offsets
    x1, x2, theta, xt, z1, x2d, z2, G1_, G1_inv, x1r_d, x1r_dd, lh = backstep_front(
        y, kn, s1, L, np.empty(y.size))
    h10, ha, hb = x2d_dot_split(x1, x2, theta, xt, z1, x2d, x1r_d, x1r_dd, lh, G1_, G1_inv, kn, s1)
    return psi_a(y[:N_PLANT], h10, ha, hb, kn)


def along_field(fun, y, case, h):
    """Derivative of ``fun(y)`` along the closed-loop vector field, by central differences with
    one Richardson extrapolation (error O(h^4))."""
    F = rhs(0.0, y, case.d0(), case.loop)

    def central(step):
        return (fun(y + step * F) - fun(y - step * F)) / (2.0 * step)

    return (4.0 * central(h / 2) - central(h)) / 3.0


def lyapunov_V(y, case):
    """SPEC 9: V_a = (|z1|^2 + lt' Gamma1 lt + z2' S^-1 z2 + wt' Gamma_a wt + Gamma_s ut^2) / 2."""
    a, lp, lay = case.analysis, case.law_params, case.layout
    z1, _, z2 = step1_at(y, case)
    lt = np.array(lam(case.aircraft.coefficients)) - y[lay["lambda_hat"].slice]
    wt = a.w_a - y[lay["w_a_hat"].slice]
    ut = a.u_s1 - y[lay["u_s1_hat"].start]
    Gamma1 = 1.0 / np.array(lp.s1.Gamma1_inv)
    Gamma_a = 1.0 / case.law_arrays.Gamma_a_inv
    return 0.5 * (z1 @ z1 + lt @ (Gamma1 * lt) + z2 @ a.sdu.S_inv @ z2 + wt @ (Gamma_a * wt)
                  + ut**2 / lp.Gamma_s_inv)


def dissipation(y, case):
    """``C1 |z1|^2 + C2 |z2|^2``."""
    z1, _, z2 = step1_at(y, case)
    return case.law_params.s1.C1 * z1 @ z1 + case.law_params.C2 * z2 @ z2
