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
``det_B_rel_min |det B_hat(0)|`` (the margin of :func:`control`).
"""

from __future__ import annotations

from typing import Annotated, Literal

import casadi as ca
import numpy as np
from pydantic import Field

from ..base.errors import ConfigError
from ..base.schema import Nominal, PosFloat, Vec2Pos
from ..model.aircraft import resolve_aircraft
from ..model.layout import BlockSpec, Role, SignalSpec, vector
from ..model.plant import B_ENTRIES, N_W, B_matrix, f2_rows
from . import inverse, step1
from .registry import Built, Law, LawInput, LawOutput, as_array, register
from .step1 import AdaptiveStep1

W_HAT = BlockSpec("w_hat", tuple(f"w_hat_{i}" for i in range(N_W)), "mixed (w_p, w_r, w_q)")
"""The estimate of w = (w_p, w_r, w_q)."""
B_HAT = BlockSpec("B_hat", tuple(f"{b}_hat" for b in B_ENTRIES), "1/s^2 (l_da, l_dr, n_da, n_dr, mbar_de)")
"""The estimate of B's five structural entries (Eq. 6)."""
LAMBDA2_HAT = BlockSpec("lambda2_hat", ("z_alpha_hat2", "y_beta_hat2"), "1/s")
"""The Step-2 estimate of lambda."""
PARAMS = (*step1.PARAMS, vector("C2", 1, "1/s"), vector("Gamma_w_inv", N_W, "-"),
          vector("Gamma_B_inv", 5, "-"), vector("Gamma_lam2_inv", 2, "-"), vector("det_B0", 1, "1/s^4"),
          vector("det_B_rel_min", 1, "-"))
SIGNALS = (*step1.SIGNALS,
           *(SignalSpec(b.name, b.entries, b.units, Role.ESTIMATE) for b in (B_HAT, LAMBDA2_HAT, W_HAT)))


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
        1e-3,
        description="stop when |det B_hat| falls below this fraction of |det B_hat(0)| (docs/baselines.md)",
    )


def B_hat_of(b):
    """The estimate ``B_hat`` (3, 3; rows p, r, q) from its five entries ``b`` (5,)."""
    return ca.vertcat(ca.horzcat(b[0], b[1], 0.0), ca.horzcat(b[2], b[3], 0.0), ca.horzcat(0.0, 0.0, b[4]))


def control(inp: LawInput) -> LawOutput:
    """The certainty-equivalence law and its adaptation (module docstring); its margin is
    ``|det B_hat| / |det B_hat(0)| - det_B_rel_min``, negative once B_hat is near singular."""
    f, p = step1.front(inp), inp.p
    z2 = f.s.z2
    w_hat, b, lam2 = inp.s["w_hat"], inp.s["B_hat"], inp.s["lambda2_hat"]
    v, h11 = inverse.cancel_model(f, w_hat, lam2)
    B_hat = B_hat_of(b)
    delta = ca.mtimes(ca.inv(B_hat), v)  # not finite if B_hat is singular: the run then stops
    F_p, F_r, F_q = f2_rows(inp.x, inp.known)
    # w_hat' = Gamma_w^-1 f2^T z2: f2 is block diagonal, row p over w_p, r over w_r, q over w_q
    w_rate = p["Gamma_w_inv"] * ca.vertcat(F_p * z2[0], F_r * z2[1], F_q * z2[2])
    # b_hat_ij' = Gamma_B^-1 z2_i delta_j over the entries (l_da, l_dr, n_da, n_dr, mbar_de)
    b_rate = p["Gamma_B_inv"] * ca.vertcat(z2[0] * delta[0], z2[0] * delta[1], z2[1] * delta[0],
                                           z2[1] * delta[1], z2[2] * delta[2])
    rates = {**f.rates, "w_hat": w_rate, "B_hat": b_rate,
             "lambda2_hat": -p["Gamma_lam2_inv"] * ca.mtimes(h11.T, z2)}
    margin = ca.fabs(ca.det(B_hat)) / ca.fabs(p["det_B0"]) - p["det_B_rel_min"]
    return LawOutput(delta, rates, {**f.signals, "w_hat": w_hat, "B_hat": b, "lambda2_hat": lam2}, margin)


def build(ctx) -> Built:
    """B_hat(0) from ``initial_B``; w_hat(0), lambda_hat(0), lambda2_hat(0) from ``initial_w``."""
    ctl = ctx.controller
    c0 = resolve_aircraft(ctl.initial_B).coefficients
    B0 = ctl.initial_B.scale * np.array(B_matrix(c0))
    det_B0 = float(np.linalg.det(B0))
    if det_B0 == 0.0:
        raise ConfigError(ctx.source, "controller.initial_B", "B_hat(0) is singular")
    params = {**step1.step1_params(ctx), "C2": float(ctl.C2), "Gamma_w_inv": 1.0 / as_array(ctl.Gamma_w, N_W),
              "Gamma_B_inv": 1.0 / as_array(ctl.Gamma_B, 5),
              "Gamma_lam2_inv": 1.0 / as_array(ctl.Gamma_lambda2, 2),
              "det_B0": det_B0, "det_B_rel_min": float(ctl.det_B_rel_min)}
    initial = {"B_hat": [B0[0, 0], B0[0, 1], B0[1, 0], B0[1, 1], B0[2, 2]]}
    if ctl.initial_w is not None:
        cw, scale = resolve_aircraft(ctl.initial_w).coefficients, ctl.initial_w.scale
        lam0 = tuple(scale * v for v in inverse.lam_of(cw))
        initial.update(w_hat=scale * inverse.w_of(cw), lambda2_hat=lam0, lambda_hat=lam0)
    c = ctx.aircraft.coefficients
    truth = {**step1.true_lambda(ctx), "w_hat": inverse.w_of(c), "lambda2_hat": inverse.lam_of(c),
             "B_hat": np.array([getattr(c, e) for e in B_ENTRIES])}
    return Built(params=params, initial=initial, true_values=truth)


LAW = register(
    Law(
        name="adaptive_inverse",
        label="adaptive inversion (certainty equivalence)",
        config=AdaptiveInverse,
        control=control,
        build=build,
        params=PARAMS,
        blocks=(*step1.BLOCKS, B_HAT, LAMBDA2_HAT, W_HAT),
        signals=SIGNALS,
        margin_message="the law's estimate of B became singular (|det B_hat| below "
        "controller.det_B_rel_min of its initial value) at t = {t:.4g} s",
    )
)

__all__ = ["AdaptiveInverse", "B_HAT", "LAMBDA2_HAT", "LAW", "PARAMS", "SIGNALS", "W_HAT", "build", "control"]
