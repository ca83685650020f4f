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

from typing import NamedTuple

import numpy as np

from ..base.jit import jit
from ..model.linalg3 import add, mtv, mul, mv, scale, sub
from ..model.plant import N_WP, N_WQ, N_WR, f2_rows, lam, w_vectors
from .backstep import x2d_dot_split
from .sliding import switch
from .step1 import Step1Params, backstep_front


class InverseParams(NamedTuple):
    """Compiled parameters of the model-inverting law: Step 1's ``s1``, ``C2``, ``K`` (3),
    ``eps``, ``switching``, the inverted model's ``B_model_inv`` (3 x 3) and ``lam_model``,
    and ``use_lambda_hat`` (use the Step-1 estimate instead of ``lam_model``)."""

    s1: Step1Params
    C2: float
    K: tuple[float, float, float]
    eps: float
    switching: int
    B_model_inv: tuple
    lam_model: tuple[float, float]
    use_lambda_hat: bool


class InverseArrays(NamedTuple):
    """``w_model`` (17): the w the law cancels."""

    w_model: np.ndarray


def w_of(c) -> np.ndarray:
    """w = (w_p, w_r, w_q) (17,) of a coefficient set (Eq. 2)."""
    return np.concatenate([np.array(v) for v in w_vectors(c)])


def lam_of(c) -> tuple[float, float]:
    """lambda = (z_alpha, y_beta) of a coefficient set."""
    return tuple(float(v) for v in lam(c))


@jit
def f2_times(x, w, kn):
    """``f2(x) w`` for any parameter vector ``w`` (17,) laid out as (w_p, w_r, w_q) (Eq. 2)."""
    F_p, F_r, F_q = f2_rows(x, kn)
    a = 0.0
    for j in range(N_WP):
        a += F_p[j] * w[j]
    b = 0.0
    for j in range(N_WR):
        b += F_r[j] * w[N_WP + j]
    c = 0.0
    for j in range(N_WQ):
        c += F_q[j] * w[N_WP + N_WR + j]
    return (a, b, c)


@jit
def cancel_model(y, kn, s1, C2, L, out, w, lam_m, use_lambda_hat):
    """Step 1, then the model-cancelling part of Step 2:
    ``v = h10 + h11 lam - f2(x) w - C2 z2 - G1^T z1`` (Eqs. 21-23).

    ``lam_m`` is the lambda of the model, or the Step-1 estimate if ``use_lambda_hat``.
    Returns ``(v, z1, z2, x2d, h11_z_alpha, h11_y_beta)``.
    """
    x1, x2, theta, xt, z1, x2d, z2, G1_, G1_inv, x1r_d, x1r_dd, lambda_hat = backstep_front(y, kn, s1, L, out)
    h10, h11a, h11b = x2d_dot_split(
        x1, x2, theta, xt, z1, x2d, x1r_d, x1r_dd, lambda_hat, G1_, G1_inv, kn, s1
    )
    if use_lambda_hat:
        lam_m = lambda_hat
    x2d_dot = add(h10, add(scale(lam_m[0], h11a), scale(lam_m[1], h11b)))
    v = sub(sub(sub(x2d_dot, f2_times(y, w, kn)), scale(C2, z2)), mtv(G1_, z1))
    return v, z1, z2, x2d, h11a, h11b


@jit
def control(t, y, kn, lp, la, L, out):
    """``delta = B_m^-1 { v - K sat(z2) }`` after the shared Step 1 (Eqs. 13-19)."""
    v, z1, z2, x2d, _, _ = cancel_model(
        y, kn, lp.s1, lp.C2, L, out, la.w_model, lp.lam_model, lp.use_lambda_hat
    )
    v = sub(v, mul(lp.K, switch(z2, lp.eps, lp.switching)))
    return mv(lp.B_model_inv, v), z1, z2, x2d


__all__ = ["InverseArrays", "InverseParams", "cancel_model", "control", "f2_times", "lam_of", "w_of"]
