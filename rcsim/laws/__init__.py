"""The control laws. Each module exposes a compiled ``control(t, y, kn, lp)`` returning
``(delta, lawdot, z1, z2, x2d)``: the deflections (3,), the derivative of the law's own states
(the blocks after ``plant`` in :mod:`rcsim.layout`), and the Step-1 signals for output.

``kn`` is :class:`rcsim.aircraft.Known` (no aircraft coefficient: the laws cannot see them) and
``lp`` the :class:`LawParams` built by :mod:`rcsim.case` from the config and the minors' signs.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

OPEN_LOOP, AVSC, ADAPTIVE = 0, 1, 2
"""Law codes of the compiled dispatcher (:func:`rcsim.closedloop.control`)."""
SAT, SGN = 0, 1
"""Switching-function codes of the AVSC law."""


class LawParams(NamedTuple):
    """Compiled parameters of every law (unused fields keep neutral values).

    Arrays hold diagonals: ``K0`` (3,), ``Gamma1_inv`` (2,), ``K`` (3,), ``Gamma_a_inv`` (42,).
    ``ds`` (3,) is the diagonal of ``Ds = diag(sgn(d*_i) gamma_i)``: the controller knows the
    minors' signs and its own gamma_i, nothing of B's values. Angles in rad.
    """

    law: int
    delta_open: np.ndarray
    phi_star: float
    alpha_star: float
    lam_r: float
    C1: float
    K0: np.ndarray
    Gamma1_inv: np.ndarray
    ds: np.ndarray
    sgn_D1: float
    C2: float
    K: np.ndarray
    eps: float
    switching: int
    use_nominal: bool
    w_a_star: np.ndarray
    u_s1_star: float
    Gamma_a_inv: np.ndarray
    Gamma_s_inv: float


def neutral_params(law: int, **fields) -> LawParams:
    """A :class:`LawParams` with every field neutral except ``fields``."""
    base = dict(
        law=law, delta_open=np.zeros(3), phi_star=0.0, alpha_star=0.0, lam_r=1.0, C1=1.0,
        K0=np.zeros(3), Gamma1_inv=np.zeros(2), ds=np.ones(3), sgn_D1=1.0, C2=1.0,
        K=np.zeros(3), eps=1.0, switching=SAT, use_nominal=False, w_a_star=np.zeros(42),
        u_s1_star=0.0, Gamma_a_inv=np.zeros(42), Gamma_s_inv=0.0,
    )
    base.update(fields)
    return LawParams(**base)
