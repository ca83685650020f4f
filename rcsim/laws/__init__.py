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

    Diagonal gains are tuples (``K0`` 3, ``Gamma1_inv`` 2, ``K`` 3, ``ds`` 3) or arrays
    (``Gamma_a_inv`` and ``w_a_star``, 42). ``ds`` is the diagonal of
    ``Ds = diag(sgn(d*_i) gamma_i)``: the controller knows the minors' signs and its own
    gamma_i, nothing of B's values. Angles in rad.
    """

    law: int
    delta_open: tuple[float, float, float]
    phi_star: float
    alpha_star: float
    lam_r: float
    C1: float
    K0: tuple[float, float, float]
    Gamma1_inv: tuple[float, float]
    ds: tuple[float, float, float]
    sgn_D1: float
    C2: float
    K: tuple[float, float, float]
    eps: float
    switching: int
    use_nominal: bool
    w_a_star: np.ndarray
    u_s1_star: float
    Gamma_a_inv: np.ndarray
    Gamma_s_inv: float


def neutral_params(law: int, **fields) -> LawParams:
    """A :class:`LawParams` with every field neutral except ``fields``.

    Vector fields may be given as any sequence; they are stored as float tuples (or float
    arrays for the 42-entry ones), the types the compiled laws are specialised for.
    """
    base = dict(
        law=law, delta_open=(0.0, 0.0, 0.0), phi_star=0.0, alpha_star=0.0, lam_r=1.0, C1=1.0,
        K0=(0.0, 0.0, 0.0), Gamma1_inv=(0.0, 0.0), ds=(1.0, 1.0, 1.0), sgn_D1=1.0, C2=1.0,
        K=(0.0, 0.0, 0.0), eps=1.0, switching=SAT, use_nominal=False, w_a_star=np.zeros(42),
        u_s1_star=0.0, Gamma_a_inv=np.zeros(42), Gamma_s_inv=0.0,
    )
    base.update(fields)
    for key in ("delta_open", "K0", "Gamma1_inv", "ds", "K"):
        base[key] = tuple(float(v) for v in base[key])
    for key in ("w_a_star", "Gamma_a_inv"):
        base[key] = np.ascontiguousarray(base[key], dtype=float)
    for key in ("phi_star", "alpha_star", "lam_r", "C1", "sgn_D1", "C2", "eps", "u_s1_star",
                "Gamma_s_inv"):
        base[key] = float(base[key])
    base["law"], base["switching"] = int(base["law"]), int(base["switching"])
    base["use_nominal"] = bool(base["use_nominal"])
    return LawParams(**base)
