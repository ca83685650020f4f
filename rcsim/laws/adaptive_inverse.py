"""Certainty-equivalence adaptive feedback linearisation (the approach of the paper's
refs. 16-17; docs/baselines.md): estimate w, B and lambda and invert the estimate of B.

With ``f2 w_hat`` (Eq. 2), ``B_hat`` (entries l_da, l_dr, n_da, n_dr, mbar_de) and a Step-2
estimate ``lambda2_hat`` of lambda,

    delta = B_hat^-1 { -f2(x) w_hat + h10 + h11 lambda2_hat - C2 z2 - G1^T z1 },
    w_hat' = Gamma_w^-1 f2(x)^T z2,   b_hat_ij' = Gamma_B^-1 z2_i delta_j,
    lambda2_hat' = -Gamma_lam2^-1 h11^T z2,

so that on the design model ``V = V1 + (|z2|^2 + w~' Gamma_w w~ + b~' Gamma_B b~
+ l2~' Gamma_lam2 l2~)/2`` has ``V' = -C1|z1|^2 - C2|z2|^2``. Nothing keeps ``B_hat``
invertible: when its determinant passes near zero the deflections diverge, which is the
failure mode the SDU laws avoid. The run stops when ``|det B_hat|`` falls below
``det_B_rel_min |det B_hat(0)|`` (:func:`law_margin`).
"""

from __future__ import annotations

from typing import Annotated, Literal, NamedTuple

import numpy as np
from pydantic import Field

from ..base.errors import ConfigError
from ..base.jit import jit
from ..base.schema import Nominal, PosFloat, Vec2Pos
from ..model.aircraft import resolve_aircraft
from ..model.layout import BlockSpec
from ..model.linalg3 import det3, inv3, mv
from ..model.plant import B_ENTRIES, N_W, N_WP, N_WQ, N_WR, B_matrix, f2_rows
from .inverse import cancel_model, lam_of, w_of
from .registry import Built, Law, as_array, register
from .step1 import AdaptiveStep1, Step1Params, step1_params

W_HAT = BlockSpec("w_hat", tuple(f"w_hat_{i}" for i in range(N_W)), "mixed (w_p, w_r, w_q)", self_free=True)
"""The estimate of w = (w_p, w_r, w_q); its rate ``Gamma_w^-1 f2^T z2`` does not depend on it."""
B_HAT = BlockSpec("B_hat", tuple(f"{b}_hat" for b in B_ENTRIES), "1/s^2 (l_da, l_dr, n_da, n_dr, mbar_de)")
"""The estimate of B's five structural entries (Eq. 6)."""
LAMBDA2_HAT = BlockSpec("lambda2_hat", ("z_alpha_hat2", "y_beta_hat2"), "1/s")
"""The Step-2 estimate of lambda."""


class AdaptiveInverse(AdaptiveStep1):
    """Baseline: certainty-equivalence adaptive feedback linearisation (docs/baselines.md)."""

    law: Literal["adaptive_inverse"]
    Gamma_w: PosFloat | Annotated[list[PosFloat], Field(min_length=N_W, max_length=N_W)] = 2.0
    Gamma_B: PosFloat | Annotated[list[PosFloat], Field(min_length=5, max_length=5)] = 1.0
    Gamma_lambda2: PosFloat | Vec2Pos = 20.0
    initial_B: Nominal = Field(description="B_hat(0) = scale * B of this model (must be invertible)")
    initial_w: Nominal | None = Field(
        default=None, description="w_hat(0), lambda_hat(0), lambda2_hat(0) from this model (default 0)"
    )
    det_B_rel_min: PosFloat = Field(
        1e-6, description="stop when |det B_hat| falls below this fraction of |det B_hat(0)|"
    )


class AdaptiveInverseParams(NamedTuple):
    """Compiled parameters: Step 1's ``s1``, ``C2``, ``Gamma_lam2_inv`` (2), ``det_B0`` =
    det B_hat(0), ``det_B_rel_min``, and the offsets ``w``, ``b``, ``lam2`` of the law's blocks."""

    s1: Step1Params
    C2: float
    Gamma_lam2_inv: tuple[float, float]
    det_B0: float
    det_B_rel_min: float
    w: int
    b: int
    lam2: int


class AdaptiveInverseArrays(NamedTuple):
    """``Gamma_w_inv`` (17) and ``Gamma_B_inv`` (5): diagonals of the adaptation gains' inverses."""

    Gamma_w_inv: np.ndarray
    Gamma_B_inv: np.ndarray


@jit
def B_hat_of(y, b):
    """The estimate ``B_hat`` (rows p, r, q) from its five state entries at offset ``b``."""
    return ((y[b], y[b + 1], 0.0), (y[b + 2], y[b + 3], 0.0), (0.0, 0.0, y[b + 4]))


@jit
def margin(y, lp, L):
    """``|det B_hat| / |det B_hat(0)| - det_B_rel_min``: negative once B_hat is near singular."""
    return abs(det3(B_hat_of(y, lp.b))) / abs(lp.det_B0) - lp.det_B_rel_min


@jit
def control(t, y, kn, lp, la, L, out):
    """The certainty-equivalence law and its adaptation (module docstring)."""
    lam2 = (y[lp.lam2], y[lp.lam2 + 1])
    v, z1, z2, x2d, h11a, h11b = cancel_model(y, kn, lp.s1, lp.C2, L, out, y[lp.w : lp.w + N_W], lam2, False)
    B_hat = B_hat_of(y, lp.b)
    delta = mv(inv3(B_hat), v)  # not finite if B_hat is singular: the run then stops
    F_p, F_r, F_q = f2_rows(y, kn)
    # w_hat' = Gamma_w^-1 f2^T z2: f2 is block diagonal, row p over w_p, r over w_r, q over w_q
    w, o_r, o_q = lp.w, N_WP, N_WP + N_WR
    for j in range(N_WP):
        out[w + j] = la.Gamma_w_inv[j] * F_p[j] * z2[0]
    for j in range(N_WR):
        out[w + o_r + j] = la.Gamma_w_inv[o_r + j] * F_r[j] * z2[1]
    for j in range(N_WQ):
        out[w + o_q + j] = la.Gamma_w_inv[o_q + j] * F_q[j] * z2[2]
    gb, b = la.Gamma_B_inv, lp.b
    out[b], out[b + 1] = gb[0] * z2[0] * delta[0], gb[1] * z2[0] * delta[1]
    out[b + 2], out[b + 3] = gb[2] * z2[1] * delta[0], gb[3] * z2[1] * delta[1]
    out[b + 4] = gb[4] * z2[2] * delta[2]
    h11_z2 = (
        h11a[0] * z2[0] + h11a[1] * z2[1] + h11a[2] * z2[2],
        h11b[0] * z2[0] + h11b[1] * z2[1] + h11b[2] * z2[2],
    )
    out[lp.lam2] = -lp.Gamma_lam2_inv[0] * h11_z2[0]
    out[lp.lam2 + 1] = -lp.Gamma_lam2_inv[1] * h11_z2[1]
    return delta, z1, z2, x2d


def build(ctx) -> Built:
    """B_hat(0) from ``initial_B``; w_hat(0), lambda_hat(0), lambda2_hat(0) from ``initial_w``."""
    ctl, lay = ctx.controller, ctx.layout
    c0 = resolve_aircraft(ctl.initial_B).coefficients
    B0 = tuple(tuple(ctl.initial_B.scale * v for v in row) for row in B_matrix(c0))
    if abs(det3(B0)) == 0.0:
        raise ConfigError(ctx.source, "controller.initial_B", "B_hat(0) is singular")
    lam2_inv = 1.0 / as_array(ctl.Gamma_lambda2, 2)
    lp = AdaptiveInverseParams(
        s1=step1_params(ctx),
        C2=float(ctl.C2),
        Gamma_lam2_inv=(float(lam2_inv[0]), float(lam2_inv[1])),
        det_B0=float(det3(B0)),
        det_B_rel_min=float(ctl.det_B_rel_min),
        w=lay["w_hat"].start,
        b=lay["B_hat"].start,
        lam2=lay["lambda2_hat"].start,
    )
    initial = {"B_hat": [B0[0][0], B0[0][1], B0[1][0], B0[1][1], B0[2][2]]}
    if ctl.initial_w is not None:
        cw, scale = resolve_aircraft(ctl.initial_w).coefficients, ctl.initial_w.scale
        lam0 = tuple(scale * v for v in lam_of(cw))
        initial.update(w_hat=scale * w_of(cw), lambda2_hat=lam0, lambda_hat=lam0)
    la = AdaptiveInverseArrays(1.0 / as_array(ctl.Gamma_w, N_W), 1.0 / as_array(ctl.Gamma_B, 5))
    return Built(lp=lp, la=la, initial=initial)


LAW = register(
    Law(
        name="adaptive_inverse",
        label="adaptive inversion (certainty equivalence)",
        config=AdaptiveInverse,
        params_type=AdaptiveInverseParams,
        build=build,
        control=control,
        blocks=(B_HAT, LAMBDA2_HAT, W_HAT),
        margin=margin,
        margin_message="the law's estimate of B became singular (|det B_hat| below "
        "controller.det_B_rel_min of its initial value) at t = {t:.4g} s",
    )
)

__all__ = [
    "AdaptiveInverse",
    "AdaptiveInverseArrays",
    "AdaptiveInverseParams",
    "B_HAT",
    "LAMBDA2_HAT",
    "LAW",
    "W_HAT",
    "build",
    "control",
    "margin",
]
