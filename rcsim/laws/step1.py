"""What every backstepping law shares: Step 1 (Eqs. 13-19), its state blocks, its gains.

- the blocks ``reference`` (command generators, SPEC 6), ``xs`` (integral of the tracking
  error, Eq. 13) and ``lambda_hat`` (estimate of lambda = (z_alpha, y_beta), Eq. 19);
- :class:`Step1Params`, the compiled gains of Step 1, which every Step-1 law's parameter
  record carries as its field ``s1``;
- the config bases :class:`Backstepping` (C1, C2, K0) and :class:`AdaptiveStep1` (+ Gamma1);
- :func:`backstep_front`, the compiled front of every Step-1 law's control function.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from pydantic import Field

from ..base.jit import jit
from ..base.schema import Model, PosFloat, Vec2Pos, Vec3Pos
from ..model.layout import ALPHA, BETA, PHI, THETA, BlockSpec, P, Q, R
from ..model.reference import command_rhs, x1r_derivatives
from .backstep import lambda_hat_dot, step1

REFERENCE = BlockSpec(
    "reference",
    ("phi_r", "phi_r_d", "phi_r_dd", "alpha_r", "alpha_r_d", "alpha_r_dd"),
    "rad, rad/s, rad/s^2",
    signal=False,
)
"""(phi_r, phi_r', phi_r'', alpha_r, alpha_r', alpha_r'') (SPEC section 6)."""
XS = BlockSpec("xs", ("xs_phi", "xs_alpha", "xs_beta"), "rad s")
"""The integral of the tracking error x1 - x1r (Eq. 13)."""
LAMBDA_HAT = BlockSpec("lambda_hat", ("z_alpha_hat", "y_beta_hat"), "1/s")
"""The estimate of lambda = (z_alpha, y_beta) (Eq. 19)."""
BLOCKS = (REFERENCE, XS, LAMBDA_HAT)


class Step1Params(NamedTuple):
    """Step 1's compiled gains and targets (rad): ``phi_star``, ``alpha_star``, ``lam_r``
    (command generators), ``C1``, ``K0`` (3, diagonal), ``Gamma1_inv`` (2, diagonal of
    Gamma1^-1; 0 where lambda_hat is not adapted)."""

    phi_star: float
    alpha_star: float
    lam_r: float
    C1: float
    K0: tuple[float, float, float]
    Gamma1_inv: tuple[float, float]


class Backstepping(Model):
    """Gains of every law built on the backstepping steps: C1, K0 (Eqs. 13-15), C2 (Step 2)."""

    C1: PosFloat
    C2: PosFloat
    K0: Vec3Pos = [1.0, 1.0, 1.0]


class AdaptiveStep1(Backstepping):
    """... with the lambda_hat adaptation of Step 1 (Eq. 19)."""

    Gamma1: Vec2Pos = Field(default=[20.0, 20.0], description="adaptation gains of lambda_hat (Eq. 19)")


def step1_params(ctx, adapt_lambda: bool = True) -> Step1Params:
    """:class:`Step1Params` from a case context's targets and controller gains."""
    ctl, targets = ctx.controller, ctx.config.targets
    gamma1_inv = (1.0 / np.array(ctl.Gamma1, dtype=float)) if adapt_lambda else np.zeros(2)
    return Step1Params(
        phi_star=math.radians(targets.phi_star_deg),
        alpha_star=math.radians(targets.alpha_star_deg),
        lam_r=float(targets.lambda_r),
        C1=float(ctl.C1),
        K0=tuple(float(v) for v in ctl.K0),
        Gamma1_inv=(float(gamma1_inv[0]), float(gamma1_inv[1])),
    )


def initial_reference(alpha0: float) -> np.ndarray:
    """SPEC 6: command generators at rest with ``phi_r(0) = 0``, ``alpha_r(0) = alpha0``."""
    return np.array([0.0, 0.0, 0.0, alpha0, 0.0, 0.0])


@jit
def backstep_front(y, kn, s1, L, out):
    """Unpack the closed-loop state ``y``, evaluate Step 1 with the gains ``s1``
    (:class:`Step1Params`) and write the derivatives of the reference, xs and lambda_hat
    blocks into ``out``.

    Returns ``(x1, x2, theta, xt, z1, x2d, z2, G1_, G1_inv, x1r_d, x1r_dd, lambda_hat)``.
    """
    x1 = (y[PHI], y[ALPHA], y[BETA])
    x2 = (y[P], y[R], y[Q])
    theta = y[THETA]
    o = L.ref
    ref = (y[o], y[o + 1], y[o + 2], y[o + 3], y[o + 4], y[o + 5])
    xs = (y[L.xs], y[L.xs + 1], y[L.xs + 2])
    lambda_hat = (y[L.lam], y[L.lam + 1])
    x1r, x1r_d, x1r_dd = x1r_derivatives(ref)
    xt, z1, x2d, z2, G1_, G1_inv = step1(x1, x2, theta, xs, x1r, x1r_d, lambda_hat, kn, s1)
    out[o], out[o + 1], out[o + 2] = command_rhs(ref[0:3], s1.phi_star, s1.lam_r)
    out[o + 3], out[o + 4], out[o + 5] = command_rhs(ref[3:6], s1.alpha_star, s1.lam_r)
    out[L.xs], out[L.xs + 1], out[L.xs + 2] = xt
    out[L.lam], out[L.lam + 1] = lambda_hat_dot(x1, z1, kn, s1)
    return x1, x2, theta, xt, z1, x2d, z2, G1_, G1_inv, x1r_d, x1r_dd, lambda_hat


__all__ = [
    "AdaptiveStep1",
    "BLOCKS",
    "Backstepping",
    "LAMBDA_HAT",
    "REFERENCE",
    "Step1Params",
    "XS",
    "backstep_front",
    "initial_reference",
    "step1_params",
]
