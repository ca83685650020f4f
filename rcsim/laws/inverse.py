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

from .._jit import jit
from ..backstep import x2d_dot_split
from ..linalg3 import add, mtv, mul, mv, scale, sub
from . import BACKSTEPPING_KNOWN
from .avsc import switch
from .common import backstep_front, f2_times


@jit
def control(t, y, kn, lp, la, L, out):
    """The model-inverting Step 2 above, after the shared Step 1 (Eqs. 13-19)."""
    x1, x2, theta, xt, z1, x2d, z2, G1_, G1_inv, x1r_d, x1r_dd, lambda_hat = (
        backstep_front(y, kn, lp, L, out))
    h10, h11a, h11b = x2d_dot_split(x1, x2, theta, xt, z1, x2d, x1r_d, x1r_dd, lambda_hat,
                                    G1_, G1_inv, kn, lp)
    lam = lp.lam_model if lp.law == BACKSTEPPING_KNOWN else lambda_hat
    x2d_dot = add(h10, add(scale(lam[0], h11a), scale(lam[1], h11b)))
    v = sub(sub(sub(x2d_dot, f2_times(y, la.w_model, kn)), scale(lp.C2, z2)), mtv(G1_, z1))
    v = sub(v, mul(lp.K, switch(z2, lp.eps, lp.switching)))
    return mv(lp.B_model_inv, v), z1, z2, x2d
