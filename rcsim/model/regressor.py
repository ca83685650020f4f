"""The adaptive law's linear parameterization ``S^-1 (f2 w - x2d') = psi_a w_a`` (Eq. 27).

With ``S^-1 = [[s11, s12, 0], [s12, s22, 0], [0, 0, s33]]`` and ``x2d' = h10 + h11 lambda``
(:func:`rcsim.laws.backstep.x2d_dot_split`), the rows (p, r, q) of ``S^-1 (f2 w - h10 - h11 lambda)``
are linear in 42 unknown products (SPEC section 9). :data:`W_A_BLOCKS` is their layout: each
block is a product ``s_jk * (parameters)`` and the row regressor that multiplies it.

====  =====  =================================  ============================================
 idx  size   unknown product                     regressor (row)
====  =====  =================================  ============================================
  0    10    s11 * (w_p, 1, z_alpha, y_beta)     p row: (F_p, -h10_p, -h11_p)
 10     7    s12 * w_p                           r row: F_p
 17     6    s12 * w_r                           p row: F_r
 23     3    s12 * (1, z_alpha, y_beta)          p row: (-h10_r, -h11_r); r row: (-h10_p, -h11_p)
 26     9    s22 * (w_r, 1, z_alpha, y_beta)     r row: (F_r, -h10_r, -h11_r)
 35     7    s33 * (w_q, 1, z_alpha, y_beta)     q row: (F_q, -h10_q, -h11_q)
====  =====  =================================  ============================================

The paper's Fig. 5 shows ``w_a10 = s11 z_alpha`` and ``w_a13 = s12 y_beta`` from its own
32-entry vector; here they are entries :data:`S11_Z_ALPHA` and :data:`S12_Y_BETA`.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from .plant import f2_rows, lam, w_vectors

W_P_NAMES = ("l_beta", "l_q", "l_r", "l_betaalpha", "l_ralpha", "l_p", "-i1")
W_R_NAMES = ("n_beta", "n_r", "n_p", "n_palpha", "n_q", "-i3")
W_Q_NAMES = ("mbar_alpha", "mbar_q", "-m_alphadot", "i2")
ONE_LAMBDA = ("1", "z_alpha", "y_beta")

W_A_BLOCKS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("s11", W_P_NAMES + ONE_LAMBDA),
    ("s12", W_P_NAMES),
    ("s12", W_R_NAMES),
    ("s12", ONE_LAMBDA),
    ("s22", W_R_NAMES + ONE_LAMBDA),
    ("s33", W_Q_NAMES + ONE_LAMBDA),
)
W_A_NAMES: tuple[str, ...] = tuple(
    s if n == "1" else f"{s}*{n}" for s, names in W_A_BLOCKS for n in names
)
"""Human-readable name of each w_a entry, e.g. ``"s11*l_betaalpha"``."""
S11_Z_ALPHA = W_A_NAMES.index("s11*z_alpha")
S12_Y_BETA = W_A_NAMES.index("s12*y_beta")

_OFFSETS = np.cumsum([0] + [len(names) for _, names in W_A_BLOCKS]).tolist()
S11_THETA_P, S12_W_P, S12_W_R, S12_ONE_LAMBDA, S22_THETA_R, S33_THETA_Q = _OFFSETS[:6]
"""Offsets of the six blocks of w_a."""

N_WA = len(W_A_NAMES)
"""Number of entries of the adaptive law's parameter vector w_a (42; SPEC section 9)."""


def psi_a(x, h10, h11, kn):
    """Eq. (27): the regressor ``psi_a`` (3, 42) in the layout of :data:`W_A_BLOCKS`.

    ``x`` is the plant state (7,); ``h10`` (3,) and ``h11`` (3, 2) (columns: the coefficients
    of z_alpha and of y_beta) come from :func:`rcsim.laws.backstep.x2d_dot_split`. Rows are
    (p, r, q); the tail of row ``i`` is ``(-h10_i, -h11_i)``.
    """
    F_p, F_r, F_q = (v.T for v in f2_rows(x, kn))
    tail = [ca.horzcat(-h10[i], -h11[i, 0], -h11[i, 1]) for i in range(3)]

    def zeros(n):
        return ca.DM.zeros(1, n)

    # blocks:  s11 theta_p       s12 w_p    s12 w_r    s12 (1, lambda)  s22 theta_r          s33 theta_q
    p_row = ca.horzcat(F_p, tail[0], zeros(7), F_r,       tail[1],         zeros(9),            zeros(7))
    r_row = ca.horzcat(zeros(10),    F_p,      zeros(6),  tail[0],         F_r, tail[1],        zeros(7))
    q_row = ca.horzcat(zeros(10),    zeros(7), zeros(6),  zeros(3),        zeros(9),            F_q, tail[2])
    return ca.vertcat(p_row, r_row, q_row)


def w_a_true(c, S_inv: np.ndarray) -> np.ndarray:
    """The true ``w_a`` (42,) of an aircraft ``c`` for a given ``S^-1`` (analysis only).

    ``S^-1`` must have the block structure of the aircraft's B (zero (p, q) and (r, q) entries).
    """
    S_inv = np.asarray(S_inv, dtype=float)
    if abs(S_inv[0, 2]) + abs(S_inv[1, 2]) > 1e-12 * np.max(np.abs(S_inv)):
        raise ValueError("S^-1 does not have the block structure [[s11, s12, 0], [s12, s22, 0], [0, 0, s33]]")
    s11, s12, s22, s33 = S_inv[0, 0], S_inv[0, 1], S_inv[1, 1], S_inv[2, 2]
    w_p, w_r, w_q = (np.array(w) for w in w_vectors(c))
    one_lam = np.array((1.0, *lam(c)))
    return np.concatenate([
        s11 * np.concatenate([w_p, one_lam]), s12 * w_p, s12 * w_r, s12 * one_lam,
        s22 * np.concatenate([w_r, one_lam]), s33 * np.concatenate([w_q, one_lam]),
    ])
