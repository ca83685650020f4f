"""The closed loop linearised: exact Jacobians from CasADi's AD.

:func:`jacobian` is ``A = d f / d x`` of the closed-loop vector field at any state;
:func:`stiffness` its largest ``|eigenvalue|`` at the start of a run (the fastest closed-loop
mode: for the backstepping laws the z2 loop, about ``S_ii C2 gamma_i``-scaled; SPEC 11), which
sweeps record as ``stiffness_per_s`` and tuning compares.
"""

from __future__ import annotations

import numpy as np

from ..base.buffers import f64
from .case import Case
from .closedloop import ClosedLoop
from .integrate import cached_call
from .simulate import compiled_loop


def jacobian(loop: ClosedLoop, p: np.ndarray, t: float, x: np.ndarray,
             u: np.ndarray | None = None) -> np.ndarray:
    """``d f / d x`` (n, n) of the closed loop with parameters ``p`` at ``(t, x)`` (memory ``u``)."""
    jac = loop.functions.jacobian
    sp = jac.sparsity_out(1)
    nz = np.empty(sp.nnz())
    u = np.zeros(loop.memory.n) if u is None else f64(u)
    cached_call(jac)({0: np.array([float(t)]), 1: f64(x), 3: np.concatenate([p, [0.0, 1.0]]), 4: u}, {1: nz})
    rows, cols = sp.get_triplet()
    A = np.zeros((loop.n, loop.n))
    A[rows, cols] = nz
    return A


def stiffness(case: Case) -> float:
    """The largest ``|eigenvalue|`` (1/s) of the closed loop's Jacobian at ``t = 0``."""
    loop = compiled_loop(case)
    return float(np.max(np.abs(np.linalg.eigvals(jacobian(loop, case.p, case.t_out[0], case.y0)))))


__all__ = ["jacobian", "stiffness"]
