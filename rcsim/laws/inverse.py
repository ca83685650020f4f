"""The model-inverting Step 2 shared by the baselines (docs/baselines.md): every law that
cancels a model ``(w_m, B_m, lambda_m)`` of Eq. (21) instead of decomposing B.

    v = h10 + h11 lambda_m - f2(x) w_m - C2 z2 - G1^T z1              (Eqs. 21-23)
    delta = B_m^-1 { v - K sat(z2) }

``backstepping_known`` (the truth, K = 0) and ``vsc_nominal`` (a nominal model, the Step-1
estimate of lambda, K > 0) are this law with different parameters
(:mod:`rcsim.laws.backstepping_known`, :mod:`rcsim.laws.vsc_nominal`);
``adaptive_inverse`` reuses :func:`cancel_model` with estimates.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from ..model.layout import vector
from ..model.plant import N_W, f2_times, lam, w_vectors
from . import sliding, step1
from .registry import LawInput, LawOutput
from .sliding import SWITCH

PARAMS = (*step1.PARAMS, vector("C2", 1, "1/s"), *sliding.PARAMS, vector("B_model_inv", 9, "s^2"),
          vector("lam_model", 2, "1/s"), vector("w_model", N_W, "mixed (w_p, w_r, w_q)"))
"""The inverted model: B_m^-1 (row-major), lambda_m, w_m; and the gains."""


def w_of(c) -> np.ndarray:
    """w = (w_p, w_r, w_q) (17,) of a coefficient set (Eq. 2)."""
    return np.concatenate([np.array(v, dtype=float) for v in w_vectors(c)])


def lam_of(c) -> tuple[float, float]:
    """lambda = (z_alpha, y_beta) of a coefficient set."""
    return tuple(float(v) for v in lam(c))


def structure(ctl) -> tuple:
    """``(switching, lambda from the Step-1 estimate)``."""
    return (getattr(ctl, "switching", "sat"), ctl.law == "vsc_nominal")


def cancel_model(f: step1.Front, w, lam_m):
    """The model-cancelling part of Step 2 after Step 1 ``f``:
    ``v = h10 + h11 lam_m - f2(x) w - C2 z2 - G1^T z1`` (Eqs. 21-23). Returns ``(v, h11)``."""
    inp, s = f.inp, f.s
    h10, h11 = f.split()
    x2d_dot = h10 + ca.mtimes(h11, lam_m)
    v = x2d_dot - f2_times(inp.x, w, inp.known) - inp.p["C2"] * s.z2 + step1.minus_G1T_z1(s)
    return v, h11


def control(inp: LawInput) -> LawOutput:
    """``delta = B_m^-1 { v - K sat(z2) }`` after the shared Step 1 (Eqs. 13-19)."""
    switching, use_lambda_hat = inp.structure
    f, p = step1.front(inp), inp.p
    lam_m = inp.s["lambda_hat"] if use_lambda_hat else p["lam_model"]
    v, _ = cancel_model(f, p["w_model"], lam_m)
    v = v - p["K"] * SWITCH[switching](f.s.z2, p["eps"])
    B_inv = ca.reshape(p["B_model_inv"], 3, 3).T  # stored row-major
    return LawOutput(ca.mtimes(B_inv, v), f.rates, f.signals)


__all__ = ["PARAMS", "cancel_model", "control", "lam_of", "structure", "w_of"]
