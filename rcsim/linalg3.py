"""Small dense linear algebra for the compiled hot path (3x3 systems of the kinematics).

LAPACK through numba costs more in call overhead than a 3x3 solve costs in arithmetic, and
G1 (Eq. 3) is well conditioned wherever the model is valid (|det G1| is bounded below by
the region check, SPEC 2), so the adjugate formula is both faster and accurate enough.
"""

from __future__ import annotations

import numpy as np

from ._jit import jit


@jit
def inv3(M):
    """``M^-1`` (3, 3) by the adjugate; ``det M`` must be nonzero (the caller's region)."""
    a, b, c = M[0, 0], M[0, 1], M[0, 2]
    d, e, f = M[1, 0], M[1, 1], M[1, 2]
    g, h, i = M[2, 0], M[2, 1], M[2, 2]
    A = e * i - f * h
    B = -(d * i - f * g)
    C = d * h - e * g
    det = a * A + b * B + c * C
    out = np.empty((3, 3))
    out[0, 0], out[1, 0], out[2, 0] = A / det, B / det, C / det
    out[0, 1] = -(b * i - c * h) / det
    out[1, 1] = (a * i - c * g) / det
    out[2, 1] = -(a * h - b * g) / det
    out[0, 2] = (b * f - c * e) / det
    out[1, 2] = -(a * f - c * d) / det
    out[2, 2] = (a * e - b * d) / det
    return out


@jit
def mv(M, v):
    """``M @ v`` for a small matrix (m, k) and vector (k,), without a BLAS call."""
    m, k = M.shape
    out = np.zeros(m)
    for i in range(m):
        acc = 0.0
        for j in range(k):
            acc += M[i, j] * v[j]
        out[i] = acc
    return out


@jit
def mtv(M, v):
    """``M.T @ v`` for a small matrix (m, k) and vector (m,), without a BLAS call."""
    m, k = M.shape
    out = np.zeros(k)
    for j in range(k):
        acc = 0.0
        for i in range(m):
            acc += M[i, j] * v[i]
        out[j] = acc
    return out


@jit
def mm(M, N):
    """``M @ N`` for small matrices (m, k) and (k, l), without a BLAS call."""
    m, k = M.shape
    ell = N.shape[1]
    out = np.zeros((m, ell))
    for i in range(m):
        for j in range(ell):
            acc = 0.0
            for q in range(k):
                acc += M[i, q] * N[q, j]
            out[i, j] = acc
    return out
