"""Butcher tableaus as frozen, self-checking records (diffrax's habit); the kernels read
their arrays as compile-time constants."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ButcherTableau:
    """An explicit Runge-Kutta pair: nodes ``c`` (s,), coefficients ``a`` (s, s) strictly
    lower triangular, weights ``b`` (s,) of the propagated solution, error weights ``e``
    (s + 1,) (the last one multiplies the first-same-as-last stage ``f(t + h, y_new)``).

    Checked on construction: ``c_i = sum_j a_ij`` (to rounding), ``sum b = 1``, ``sum e = 0``.
    """

    c: np.ndarray
    a: np.ndarray
    b: np.ndarray
    e: np.ndarray
    order: int
    error_order: int

    def __post_init__(self) -> None:
        s = self.c.size
        if self.a.shape != (s, s) or self.b.shape != (s,) or self.e.shape != (s + 1,):
            raise ValueError("tableau shapes do not match its number of stages")
        if np.any(np.triu(self.a) != 0.0):
            raise ValueError("an explicit tableau's a must be strictly lower triangular")
        if not np.allclose(self.a.sum(axis=1), self.c, rtol=0.0, atol=1e-14):
            raise ValueError("the nodes c must be the row sums of a")
        if abs(self.b.sum() - 1.0) > 1e-14 or abs(self.e.sum()) > 1e-14:
            raise ValueError("the weights b must sum to 1 and the error weights e to 0")


DOPRI5 = ButcherTableau(
    c=np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0]),
    a=np.array([
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [1 / 5, 0.0, 0.0, 0.0, 0.0, 0.0],
        [3 / 40, 9 / 40, 0.0, 0.0, 0.0, 0.0],
        [44 / 45, -56 / 15, 32 / 9, 0.0, 0.0, 0.0],
        [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0.0, 0.0],
        [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656, 0.0],
    ]),
    b=np.array([35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84]),
    e=np.array([-71 / 57600, 0.0, 71 / 16695, -71 / 1920, 17253 / 339200, -22 / 525, 1 / 40]),
    order=5,
    error_order=4,
)
"""Dormand & Prince (1980), notation as in HNW I, Table II.5.2 and scipy's ``RK45``."""

__all__ = ["ButcherTableau", "DOPRI5"]
