"""The SDU decomposition of a square matrix (Eqs. 7-12, SPEC section 5), for any n.

``B = L D* U`` (L unit lower, U unit upper, ``D* = diag(Delta_1, Delta_2/Delta_1, ...)``);
``Ds = diag(sgn(d*_i) gamma_i)``, ``S = L D* Ds^-1 L^T`` (symmetric positive definite),
``Us = Ds^-1 L^-T Ds U`` (unit upper), so that ``S Ds Us = B``.

The controllers need only the signs of the leading minors (and so ``Ds``); ``S``, ``Us`` and
everything built on them are "true" values for analysis, tests and Lyapunov functions.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..base.errors import DecompositionError

PIVOT_RTOL = 1e-10
"""A pivot ``d*_k`` with ``|d*_k| <= PIVOT_RTOL * max|B_ij|`` counts as a zero leading minor."""


@dataclass(frozen=True)
class SDU:
    """The factors of ``B = L D* U = S Ds Us``; arrays are (n, n), vectors (n,)."""

    B: np.ndarray
    gamma: np.ndarray
    L: np.ndarray
    Dstar: np.ndarray
    U: np.ndarray
    Ds: np.ndarray
    S: np.ndarray
    Us: np.ndarray
    minors: np.ndarray
    minor_signs: np.ndarray

    @property
    def S_inv(self) -> np.ndarray:
        """``S^-1`` (n, n), symmetrised (``S`` is symmetric positive definite)."""
        inv = np.linalg.inv(self.S)
        return 0.5 * (inv + inv.T)

    @property
    def ds(self) -> np.ndarray:
        """The diagonal of ``Ds`` (n,): ``sgn(d*_i) gamma_i``."""
        return np.diag(self.Ds).copy()


def ldu(B: np.ndarray, pivot_rtol: float = PIVOT_RTOL) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eq. (7): the unique ``B = L D* U`` without pivoting (Doolittle elimination).

    Returns ``L`` (unit lower), ``d*`` (n,) and ``U`` (unit upper). Raises
    :class:`~rcsim.base.errors.DecompositionError` if a leading principal minor is zero or tiny.
    """
    B = np.array(B, dtype=float)
    if B.ndim != 2 or B.shape[0] != B.shape[1] or B.shape[0] == 0:
        raise DecompositionError(f"B must be a non-empty square matrix, got shape {B.shape}")
    if not np.all(np.isfinite(B)):
        raise DecompositionError("B has non-finite entries")
    n = B.shape[0]
    scale = np.max(np.abs(B))
    R = B.copy()
    L = np.eye(n)
    for k in range(n):
        if abs(R[k, k]) <= pivot_rtol * scale or scale == 0.0:
            raise DecompositionError(
                f"leading principal minor Delta_{k + 1} of B is zero (pivot {R[k, k]:.3g}); "
                "the SDU decomposition needs every leading minor nonzero (Assumption 1)",
                minor=k + 1,
            )
        L[k + 1:, k] = R[k + 1:, k] / R[k, k]
        R[k + 1:, k:] -= np.outer(L[k + 1:, k], R[k, k:])
        R[k + 1:, k] = 0.0
    dstar = np.diag(R).copy()
    U = R / dstar[:, None]
    return L, dstar, U


def unit_lower_inverse(L: np.ndarray) -> np.ndarray:
    """``L^-1`` of a unit lower triangular ``L`` (n, n) by forward substitution: row ``i`` of
    the inverse is ``e_i - L[i, :i] L^-1[:i, :]``; its diagonal is exactly 1. (For the
    3 x 3 aircraft B this is ~100x faster than a LAPACK call through scipy.)"""
    n = L.shape[0]
    inv = np.eye(n)
    for i in range(1, n):
        inv[i, :i] = -L[i, :i] @ inv[:i, :i]
    return inv


def sdu(B: np.ndarray, gamma, pivot_rtol: float = PIVOT_RTOL) -> SDU:
    """Eqs. (9)-(11): ``B = S Ds Us`` with design parameters ``gamma`` (n,), all > 0."""
    try:
        B = np.array(B, dtype=float)
        gamma = np.array(gamma, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"sdu(): B and gamma must be arrays of numbers, got {type(B).__name__} and "
                        f"{type(gamma).__name__}") from None
    gamma = np.array(gamma, dtype=float).reshape(-1)
    L, dstar, U = ldu(B, pivot_rtol)
    if gamma.shape != dstar.shape:
        raise DecompositionError(f"gamma must have {len(dstar)} entries, got {gamma.size}")
    if not np.all(gamma > 0) or not np.all(np.isfinite(gamma)):
        raise DecompositionError(f"every gamma_i must be finite and > 0, got {gamma.tolist()}")
    ds = np.sign(dstar) * gamma
    S = L @ np.diag(dstar / ds) @ L.T
    S = 0.5 * (S + S.T)  # exactly symmetric (it is symmetric in exact arithmetic)
    Linv_T = unit_lower_inverse(L).T
    # Us = (Ds^-1 L^-T Ds) U with (Ds^-1 L^-T Ds)_ik = (L^-T)_ik ds_k / ds_i: both factors
    # are unit upper triangular with an exactly-1 diagonal, so Us's diagonal is exactly 1.
    Us = (Linv_T * (ds[None, :] / ds[:, None])) @ U
    minors = np.cumprod(dstar)
    return SDU(
        B=B, gamma=gamma, L=L, Dstar=np.diag(dstar), U=U, Ds=np.diag(ds), S=S, Us=Us,
        minors=minors, minor_signs=np.sign(minors),
    )


def u_s1_closed_form(B: np.ndarray, gamma) -> float:
    """Eq. (12): ``u_s1 = (Us)_12 = [b12 - (gamma2/gamma1) b21 sgn(Delta_2)] / b11`` (3x3 B)."""
    B = np.asarray(B, dtype=float)
    g1, g2 = float(gamma[0]), float(gamma[1])
    delta2 = B[0, 0] * B[1, 1] - B[1, 0] * B[0, 1]
    return (B[0, 1] - (g2 / g1) * B[1, 0] * np.sign(delta2)) / B[0, 0]
