"""Model-inverting baselines (docs/baselines.md): exact backstepping with the true parameters
(``backstepping_known``) and sliding-mode control on a nominal model without decomposition
(``vsc_nominal``, the approach the paper contrasts with after Eq. 23).

Both invert a model ``(w_m, B_m, lambda_m)`` of Eq. (21):

    delta = B_m^-1 { -f2(x) w_m + h10 + h11 lambda_m - C2 z2 - G1^T z1 - K sat(z2) },

with ``K = 0`` and the true values for ``backstepping_known`` (then, on the design model,
``z2' = -C2 z2 - G1^T z1`` and ``V = (|z1|^2 + |z2|^2)/2`` has ``V' = -C1|z1|^2 - C2|z2|^2``),
and with a nominal ``B* = B_m``, ``w* = w_m`` and the Step-1 estimate ``lambda_hat`` for
``vsc_nominal``; the latter dominates the mismatch only while ``||dB B*^-1|| < 1``.
"""

from __future__ import annotations

from ..base.jit import jit
from ..model.linalg3 import mul, mv, sub
from . import VSC_NOMINAL
from .avsc import switch
from .common import cancel_model


@jit
def control(t, y, kn, lp, la, L, out):
    """The model-inverting Step 2 above, after the shared Step 1 (Eqs. 13-19)."""
    v, z1, z2, x2d, _, _ = cancel_model(y, kn, lp, L, out, la.w_model, lp.lam_model,
                                        lp.law == VSC_NOMINAL)
    v = sub(v, mul(lp.K, switch(z2, lp.eps, lp.switching)))
    return mv(lp.B_model_inv, v), z1, z2, x2d
