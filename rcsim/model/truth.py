"""True values the controllers never see: the SDU factors of the aircraft's B for a law's
gamma, and the true w_a and u_s1 the adaptive law estimates (SPEC sections 5, 9; docs/model.md).
For analysis only: tests, Lyapunov functions, the HDF5 file."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .aircraft import Aircraft
from .plant import B_matrix
from .regressor import w_a_true
from .sdu import SDU, sdu


@dataclass(frozen=True)
class Analysis:
    """``sdu``: the SDU factors of the true B; ``w_a`` (42,) and ``u_s1``: the true parameters
    the adaptive law estimates."""

    sdu: SDU
    w_a: np.ndarray
    u_s1: float


def true_analysis(aircraft: Aircraft, gamma) -> Analysis:
    """SDU of the aircraft's B with ``gamma`` (Eqs. 9-11), and the true w_a and u_s1."""
    c = aircraft.coefficients
    dec = sdu(np.array(B_matrix(c)), gamma)
    return Analysis(sdu=dec, w_a=w_a_true(c, dec.S_inv), u_s1=float(dec.Us[0, 1]))


__all__ = ["Analysis", "true_analysis"]
