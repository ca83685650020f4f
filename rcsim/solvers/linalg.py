"""Dense LU factorisation with partial pivoting, real or complex, for the implicit solver.

The Newton matrices of :mod:`rcsim.solvers.radau5` are small (n <= ~70) and factorised a few
dozen times per run; numba compiles these loops for float64 and complex128 alike (the same
source serves both). Reference: Golub & Van Loan, *Matrix Computations*, Alg. 3.4.1.

:func:`schur_factor` and :func:`schur_solve` solve ``(a I - J) x = b`` when ``J``'s trailing
block ``J[m:, m:]`` is zero (states whose rates do not depend on themselves, such as the
adaptive laws' parameter estimates): with ``J = [[J11, J12], [J21, 0]]``,

    x1 = (a I - J11 - J12 J21 / a)^-1 (b1 + J12 b2 / a),     x2 = (b2 + J21 x1) / a,

so only an m x m matrix is factorised. With ``m = n`` they are plain LU.
"""

from __future__ import annotations

from ..base.jit import jit, jit_fast


@jit
def lu_factor(A, piv):
    """Factor ``A`` (m, m) in place into ``P A = L U`` (unit lower ``L`` below the diagonal,
    ``U`` on and above it); ``piv`` (m,) receives the row swaps. Returns False if a pivot is
    exactly zero (the matrix is singular)."""
    m = A.shape[0]
    for k in range(m):
        p = k
        big = abs(A[k, k])
        for i in range(k + 1, m):
            if abs(A[i, k]) > big:
                big, p = abs(A[i, k]), i
        piv[k] = p
        if big == 0.0:
            return False
        if p != k:
            for j in range(m):
                A[k, j], A[p, j] = A[p, j], A[k, j]
        inv = 1.0 / A[k, k]
        for i in range(k + 1, m):
            A[i, k] *= inv
            lik = A[i, k]
            if lik != 0.0:
                for j in range(k + 1, m):
                    A[i, j] -= lik * A[k, j]
    return True


@jit_fast
def lu_solve(LU, piv, b):
    """Solve ``A x = b`` in place (``b`` (m,) becomes ``x``) from :func:`lu_factor`'s output."""
    m = LU.shape[0]
    for k in range(m):
        p = piv[k]
        if p != k:
            b[k], b[p] = b[p], b[k]
    for i in range(m):
        acc = b[i]
        for j in range(i):
            acc -= LU[i, j] * b[j]
        b[i] = acc
    for i in range(m - 1, -1, -1):
        acc = b[i]
        for j in range(i + 1, m):
            acc -= LU[i, j] * b[j]
        b[i] = acc / LU[i, i]


@jit
def schur_factor(a, J, JJ, m, LU, piv):
    """Form and factor ``a I - J11 - JJ / a`` into ``LU`` (m, m), where ``JJ = J12 J21``
    (:func:`schur_product`). Returns False if it is singular."""
    for i in range(m):
        for j in range(m):
            LU[i, j] = -J[i, j] - JJ[i, j] / a
        LU[i, i] += a
    return lu_factor(LU, piv)


@jit
def schur_product(J, m, JJ, rows):
    """``JJ = J12 J21`` (m, m) for ``J`` (n, n) split after row and column ``m``; ``rows``
    receives the rows of ``J12`` that are not all zero (their count is returned), which are
    all :func:`schur_solve` needs of it."""
    n = J.shape[0]
    count = 0
    for i in range(m):
        nonzero = False
        for k in range(m, n):
            if J[i, k] != 0.0:
                nonzero = True
                break
        if nonzero:
            rows[count] = i
            count += 1
    for i in range(m):
        for j in range(m):
            JJ[i, j] = 0.0
    for r in range(count):
        i = rows[r]
        for j in range(m):
            acc = 0.0
            for k in range(m, n):
                acc += J[i, k] * J[k, j]
            JJ[i, j] = acc
    return count


@jit_fast
def schur_solve(a, J, m, rows, n_rows, LU, piv, b):
    """Solve ``(a I - J) x = b`` in place (``b`` (n,), real or complex), ``J[m:, m:]`` taken
    as zero; ``rows[:n_rows]`` are the nonzero rows of ``J12`` (:func:`schur_product`)."""
    n = J.shape[0]
    inv_a = 1.0 / a
    if m < n:
        for r in range(n_rows):
            i = rows[r]
            acc = 0.0 * b[0]
            for k in range(m, n):
                acc += J[i, k] * b[k]
            b[i] += acc * inv_a
    lu_solve(LU, piv, b[:m])
    for k in range(m, n):
        acc = b[k]
        for j in range(m):
            acc += J[k, j] * b[j]
        b[k] = acc * inv_a


__all__ = ["lu_factor", "lu_solve", "schur_factor", "schur_product", "schur_solve"]
