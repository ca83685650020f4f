"""The control laws. Each module exposes a compiled ``control(t, y, kn, lp, la, L, out)`` that
returns ``(delta, z1, z2, x2d)`` (3-tuples: the commanded deflections and the Step-1 signals)
and writes the derivative of the law's own states into ``out`` at the offsets ``L``
(:class:`rcsim.model.layout.Offsets`).

``kn`` is :class:`rcsim.model.aircraft.Known` (no aircraft coefficient: the paper's laws cannot see
them); ``lp`` and ``la`` the :class:`LawParams` and :class:`LawArrays` built by
:mod:`rcsim.sim.case` from the config, the minors' signs and, for the baselines that need one, a
model of the aircraft.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

OPEN_LOOP, AVSC, ADAPTIVE, BACKSTEPPING_KNOWN, VSC_NOMINAL, ADAPTIVE_INVERSE = range(6)
"""Law codes of the compiled dispatcher (:func:`rcsim.sim.closedloop.control`)."""
LAW_CODES = {"open_loop": OPEN_LOOP, "avsc": AVSC, "adaptive": ADAPTIVE,
             "backstepping_known": BACKSTEPPING_KNOWN, "vsc_nominal": VSC_NOMINAL,
             "adaptive_inverse": ADAPTIVE_INVERSE}
SAT, SGN = 0, 1
"""Switching-function codes of the AVSC and nominal VSC laws."""


class LawParams(NamedTuple):
    """Compiled parameters of every law (unused fields keep neutral values).

    Only scalars and tuples (diagonal gains ``K0`` 3, ``Gamma1_inv`` 2, ``K`` 3, ``ds`` 3,
    ``Gamma_lam2_inv`` 2): this record is passed to every function of the hot path, and numba
    reference-counts arrays at each call. Long vectors live in :class:`LawArrays`.
    ``ds`` is the diagonal of ``Ds = diag(sgn(d*_i) gamma_i)``: the paper's laws know the
    minors' signs and their own gamma_i, nothing of B's values. ``B_model_inv`` and
    ``lam_model`` belong to the model a baseline inverts (the truth for ``backstepping_known``,
    a nominal model for ``vsc_nominal``). Angles in rad.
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
    u_s1_star: float
    Gamma_s_inv: float
    B_model_inv: tuple
    lam_model: tuple[float, float]
    Gamma_lam2_inv: tuple[float, float]
    det_B0: float
    det_B_rel_min: float


_TUPLE3 = ("delta_open", "K0", "ds", "K")
_TUPLE2 = ("Gamma1_inv", "lam_model", "Gamma_lam2_inv")
_ARRAYS = {"w_a_star": 42, "Gamma_a_inv": 42, "w_model": 17, "Gamma_w_inv": 17, "Gamma_B_inv": 5}


class LawArrays(NamedTuple):
    """The long parameter vectors of the laws (passed only to the laws that use them).

    ``w_a_star`` (42): the AVSC law's nominal w_a*; ``Gamma_a_inv`` (42): the adaptive law's
    adaptation gains; ``w_model`` (17): the w a baseline inverts; ``Gamma_w_inv`` (17) and
    ``Gamma_B_inv`` (5): adaptive_inverse's adaptation gains.
    """

    w_a_star: np.ndarray
    Gamma_a_inv: np.ndarray
    w_model: np.ndarray
    Gamma_w_inv: np.ndarray
    Gamma_B_inv: np.ndarray
_FLOATS = ("phi_star", "alpha_star", "lam_r", "C1", "sgn_D1", "C2", "eps", "u_s1_star",
           "Gamma_s_inv", "det_B0", "det_B_rel_min")


def neutral_params(law: int, **fields) -> tuple[LawParams, LawArrays]:
    """A :class:`LawParams` and :class:`LawArrays` with every field neutral except ``fields``.

    Vector fields may be given as any sequence; they are stored as float tuples (or float
    arrays), the types the compiled laws are specialised for.
    """
    eye = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    base = dict(
        law=law, delta_open=(0.0, 0.0, 0.0), phi_star=0.0, alpha_star=0.0, lam_r=1.0, C1=1.0,
        K0=(0.0, 0.0, 0.0), Gamma1_inv=(0.0, 0.0), ds=(1.0, 1.0, 1.0), sgn_D1=1.0, C2=1.0,
        K=(0.0, 0.0, 0.0), eps=1.0, switching=SAT, use_nominal=False, u_s1_star=0.0,
        Gamma_s_inv=0.0, B_model_inv=eye, lam_model=(0.0, 0.0), Gamma_lam2_inv=(0.0, 0.0),
        det_B0=1.0, det_B_rel_min=0.0,
    )
    arrays = {k: np.zeros(n) for k, n in _ARRAYS.items()}
    for key in _ARRAYS:
        if key in fields:
            # A writable copy: a read-only broadcast view would be another type to compile for.
            arrays[key] = np.array(np.broadcast_to(fields.pop(key), (_ARRAYS[key],)), dtype=float)
    base.update(fields)
    for key in _TUPLE3 + _TUPLE2:
        base[key] = tuple(float(v) for v in base[key])
    for key in _FLOATS:
        base[key] = float(base[key])
    base["B_model_inv"] = tuple(tuple(float(v) for v in row) for row in base["B_model_inv"])
    base["law"], base["switching"] = int(base["law"]), int(base["switching"])
    base["use_nominal"] = bool(base["use_nominal"])
    return LawParams(**base), LawArrays(**arrays)
