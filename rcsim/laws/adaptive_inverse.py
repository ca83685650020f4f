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

from ..base.jit import jit
from ..model.layout import N_W
from ..model.linalg3 import det3, inv3, mv
from ..model.plant import N_WP, N_WQ, N_WR, f2_rows
from .common import cancel_model


@jit
def B_hat_of(y, L):
    """The estimate ``B_hat`` (rows p, r, q) from its five state entries."""
    b = L.b
    return ((y[b], y[b + 1], 0.0), (y[b + 2], y[b + 3], 0.0), (0.0, 0.0, y[b + 4]))


@jit
def law_margin(y, lp, L):
    """``|det B_hat| / |det B_hat(0)| - det_B_rel_min``: negative once B_hat is near singular."""
    return abs(det3(B_hat_of(y, L))) / abs(lp.det_B0) - lp.det_B_rel_min


@jit
def control(t, y, kn, lp, la, L, out):
    """The certainty-equivalence law and its adaptation (module docstring)."""
    lam2 = (y[L.lam2], y[L.lam2 + 1])
    v, z1, z2, x2d, h11a, h11b = cancel_model(y, kn, lp, L, out, y[L.w:L.w + N_W], lam2, False)
    B_hat = B_hat_of(y, L)
    delta = mv(inv3(B_hat), v)  # not finite if B_hat is singular: the run then stops
    F_p, F_r, F_q = f2_rows(y, kn)
    # w_hat' = Gamma_w^-1 f2^T z2: f2 is block diagonal, row p over w_p, r over w_r, q over w_q
    o_r, o_q = N_WP, N_WP + N_WR
    for j in range(N_WP):
        out[L.w + j] = la.Gamma_w_inv[j] * F_p[j] * z2[0]
    for j in range(N_WR):
        out[L.w + o_r + j] = la.Gamma_w_inv[o_r + j] * F_r[j] * z2[1]
    for j in range(N_WQ):
        out[L.w + o_q + j] = la.Gamma_w_inv[o_q + j] * F_q[j] * z2[2]
    gb = la.Gamma_B_inv
    out[L.b], out[L.b + 1] = gb[0] * z2[0] * delta[0], gb[1] * z2[0] * delta[1]
    out[L.b + 2], out[L.b + 3] = gb[2] * z2[1] * delta[0], gb[3] * z2[1] * delta[1]
    out[L.b + 4] = gb[4] * z2[2] * delta[2]
    h11_z2 = (h11a[0] * z2[0] + h11a[1] * z2[1] + h11a[2] * z2[2],
              h11b[0] * z2[0] + h11b[1] * z2[1] + h11b[2] * z2[2])
    out[L.lam2] = -lp.Gamma_lam2_inv[0] * h11_z2[0]
    out[L.lam2 + 1] = -lp.Gamma_lam2_inv[1] * h11_z2[1]
    return delta, z1, z2, x2d
