"""Test helpers: the closed loop's vector field, its signals and the regressor at a state,
and the Lyapunov functions of the laws (all through the case's own closed loop)."""

from __future__ import annotations

import functools

import casadi as ca
import numpy as np

from rcsim.base.buffers import Call
from rcsim.laws import LawInput, Reference
from rcsim.laws.step1 import front
from rcsim.model.aircraft import Known
from rcsim.model.plant import lam
from rcsim.model.reference import x1r_derivatives
from rcsim.model.regressor import psi_a
from rcsim.sim.closedloop import _views
from rcsim.sim.integrate import _outputs


def rhs(y, case, t=0.0):
    """The closed-loop vector field ``f(t, y)`` (n,) of ``case``."""
    loop = case.loop
    out = np.empty(loop.n)
    Call(loop.functions.ode)({0: np.array([t]), 1: np.array(y, float),
                              3: np.concatenate([case.p, [0.0, 1.0]]), 4: case.u0()}, {0: out})
    return out


def signals_at(y, case, t=0.0):
    """Every recorded signal at state ``y`` (name -> array)."""
    loop = case.loop
    O = _outputs(loop, np.array([t]), np.array(y, float)[None, :], case.p, case.u0()[None, :])[0]
    return {b.name: O[b.slice] for b in loop.outputs}


def step1_at(y, case):
    """``(z1, x2d, z2)`` as arrays at closed-loop state ``y``."""
    s = signals_at(y, case)
    return s["z1"], s["x2d"], s["z2"]


@functools.cache
def _psi_function(structure):
    from rcsim.sim.closedloop import build

    loop = build(structure)
    y, p = ca.SX.sym("y", loop.n), ca.SX.sym("p", loop.params.n)
    X, P = _views(loop.states, y), _views(loop.params, p)
    inp = LawInput(0.0, X["plant"], Reference(*x1r_derivatives(X["reference"])),
                   {b.name: X[b.name] for b in loop.law.blocks}, {q.name: P[q.name] for q in loop.law.params},
                   Known(*ca.vertsplit(P["known"])), structure.law_structure)
    h10, h11 = front(inp).split()
    return ca.Function("psi", [y, p], [psi_a(X["plant"], h10, h11, inp.known)])


def psi_at(y, case):
    """The regressor psi_a (3, 42) at ``y``."""
    return np.array(_psi_function(case.structure)(y, case.p))


def along_field(fun, y, case, h):
    """Derivative of ``fun(y)`` along the closed-loop vector field, by central differences with
    one Richardson extrapolation (error O(h^4))."""
    F = rhs(y, case)

    def central(step):
        return (fun(y + step * F) - fun(y - step * F)) / (2.0 * step)

    return (4.0 * central(h / 2) - central(h)) / 3.0


def lyapunov_V(y, case):
    """SPEC 9: V_a = (|z1|^2 + lt' Gamma1 lt + z2' S^-1 z2 + wt' Gamma_a wt + Gamma_s ut^2) / 2."""
    a, pr, lay = case.analysis, case.params, case.layout
    z1, _, z2 = step1_at(y, case)
    lt = np.array(lam(case.aircraft.coefficients)) - y[lay["lambda_hat"].slice]
    wt = a.w_a - y[lay["w_a_hat"].slice]
    ut = a.u_s1 - y[lay["u_s1_hat"].start]
    return 0.5 * (z1 @ z1 + lt @ (lt / pr["Gamma1_inv"]) + z2 @ a.sdu.S_inv @ z2
                  + wt @ (wt / pr["Gamma_a_inv"]) + ut**2 / pr["Gamma_s_inv"][0])


def dissipation(y, case):
    """``C1 |z1|^2 + C2 |z2|^2``."""
    z1, _, z2 = step1_at(y, case)
    return case.params["C1"][0] * z1 @ z1 + case.params["C2"][0] * z2 @ z2
