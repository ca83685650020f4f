"""3-vectors and 3x3 matrices as tuples, for the compiled hot path.

The closed loop is evaluated ~10^5 times per run. Numba allocates every temporary numpy
array on the heap (~40 ns each), which made allocation the largest cost of a step; tuples
live in registers. Vectors are ``(a0, a1, a2)``, matrices tuples of rows. G1 (Eq. 3) is well
conditioned wherever the model is valid (|det G1| is bounded below by the region check,
SPEC 2), so the adjugate inverse is accurate there.
"""

from __future__ import annotations

from ..base.jit import jit


@jit
def add(a, b):
    """``a + b``."""
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


@jit
def sub(a, b):
    """``a - b``."""
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


@jit
def scale(s, a):
    """``s * a`` for a scalar ``s``."""
    return (s * a[0], s * a[1], s * a[2])


@jit
def mul(a, b):
    """Elementwise ``a * b`` (a diagonal matrix times a vector)."""
    return (a[0] * b[0], a[1] * b[1], a[2] * b[2])


@jit
def dot(a, b):
    """``a . b``."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@jit
def mv(M, v):
    """``M v``."""
    return (dot(M[0], v), dot(M[1], v), dot(M[2], v))


@jit
def mtv(M, v):
    """``M^T v``."""
    return (
        M[0][0] * v[0] + M[1][0] * v[1] + M[2][0] * v[2],
        M[0][1] * v[0] + M[1][1] * v[1] + M[2][1] * v[2],
        M[0][2] * v[0] + M[1][2] * v[1] + M[2][2] * v[2],
    )


@jit
def col(M, j):
    """Column ``j`` of ``M``."""
    return (M[0][j], M[1][j], M[2][j])


@jit
def det3(M):
    """``det M``."""
    return (M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1])
            - M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0])
            + M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]))


@jit
def inv3(M):
    """``M^-1`` by the adjugate; ``det M`` must be nonzero (the caller's region)."""
    (a, b, c), (d, e, f), (g, h, i) = M
    det = det3(M)
    return (
        ((e * i - f * h) / det, (c * h - b * i) / det, (b * f - c * e) / det),
        ((f * g - d * i) / det, (a * i - c * g) / det, (c * d - a * f) / det),
        ((d * h - e * g) / det, (b * g - a * h) / det, (a * e - b * d) / det),
    )
