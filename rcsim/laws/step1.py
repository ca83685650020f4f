"""What every backstepping law shares: Step 1 (Eqs. 13-19), its state blocks, gains and signals.

- the blocks ``xs`` (integral of the tracking error, Eq. 13) and ``lambda_hat`` (estimate of
  lambda = (z_alpha, y_beta), Eq. 19);
- the parameters ``C1``, ``K0`` and ``Gamma1_inv`` (:data:`PARAMS`, :func:`step1_params`);
- the config bases :class:`Backstepping` (C1, C2, K0) and :class:`AdaptiveStep1` (+ Gamma1);
- :func:`front`, Step 1 of a law's ``control`` with its rates and signals (:data:`SIGNALS`).
"""

from __future__ import annotations

from typing import NamedTuple

import casadi as ca
import numpy as np
from pydantic import Field

from ..base.schema import Model, PosFloat, Vec2Pos, Vec3Pos
from ..model.layout import BlockSpec, Role, SignalSpec, vector
from ..model.plant import lam
from .backstep import Step1, lambda_hat_dot, step1, x2d_dot_split
from .registry import LawInput

XS = BlockSpec("xs", ("xs_phi", "xs_alpha", "xs_beta"), "rad s")
"""The integral of the tracking error x1 - x1r (Eq. 13)."""
LAMBDA_HAT = BlockSpec("lambda_hat", ("z_alpha_hat", "y_beta_hat"), "1/s")
"""The estimate of lambda = (z_alpha, y_beta) (Eq. 19)."""
BLOCKS = (XS, LAMBDA_HAT)
PARAMS = (vector("C1", 1, "1/s"), vector("K0", 3, "1/s"), vector("Gamma1_inv", 2, "-"))
"""Step 1's gains: C1, K0 (diagonal), Gamma1^-1 (diagonal; 0 where lambda_hat is not adapted)."""
SIGNALS = (
    SignalSpec("z1", ("phi", "alpha", "beta"), "rad", Role.TRACKING_ERROR, of=("phi", "alpha", "beta")),
    SignalSpec("z2", ("p", "r", "q"), "rad/s", Role.TRACKING_ERROR, of=("p", "r", "q")),
    SignalSpec("x2d", ("p", "r", "q"), "rad/s", Role.INTERNAL, of=("p", "r", "q")),
    SignalSpec("xs", XS.entries, XS.units, Role.INTERNAL),
    SignalSpec("lambda_hat", LAMBDA_HAT.entries, LAMBDA_HAT.units, Role.ESTIMATE),
)
"""What every Step-1 law records: z1, z2 (Eqs. 13-15), x2d, xs and lambda_hat."""


class Backstepping(Model):
    """Gains of every law built on the backstepping steps: C1, K0 (Eqs. 13-15), C2 (Step 2)."""

    C1: PosFloat
    C2: PosFloat
    K0: Vec3Pos = [1.0, 1.0, 1.0]


class AdaptiveStep1(Backstepping):
    """... with the lambda_hat adaptation of Step 1 (Eq. 19)."""

    Gamma1: Vec2Pos = Field(default=[20.0, 20.0], description="adaptation gains of lambda_hat (Eq. 19)")


def step1_params(ctx, adapt_lambda: bool = True) -> dict[str, object]:
    """Step 1's parameter values (:data:`PARAMS`) from a case context's controller gains."""
    ctl = ctx.controller
    return {"C1": float(ctl.C1), "K0": [float(v) for v in ctl.K0],
            "Gamma1_inv": 1.0 / np.array(ctl.Gamma1, dtype=float) if adapt_lambda else np.zeros(2)}


def true_lambda(ctx) -> dict[str, tuple[float, float]]:
    """The true value of the ``lambda_hat`` signal: the aircraft's (z_alpha, y_beta)."""
    return {"lambda_hat": tuple(float(v) for v in lam(ctx.aircraft.coefficients))}


class Front(NamedTuple):
    """Step 1 of a law's control: its values (:class:`rcsim.laws.backstep.Step1`), the
    rates of ``xs`` and ``lambda_hat`` and the :data:`SIGNALS`; :meth:`split` gives Eqs.
    (22)-(23)'s ``h10, h11`` at the same point."""

    s: Step1
    rates: dict
    signals: dict
    inp: LawInput

    def split(self):
        """``(h10, h11)`` of :func:`rcsim.laws.backstep.x2d_dot_split` here."""
        i, p = self.inp, self.inp.p
        return x2d_dot_split(i.x1, i.x2, i.theta, i.s["xs"], i.ref.x1r, i.ref.x1r_d, i.ref.x1r_dd,
                             i.s["lambda_hat"], i.known, p["C1"], p["K0"], p["Gamma1_inv"])


def front(inp: LawInput) -> Front:
    """Step 1 (Eqs. 13-19) at ``inp``: ``xs' = xt`` (Eq. 13), ``lambda_hat'`` (Eq. 19)."""
    p, ref = inp.p, inp.ref
    xs, lambda_hat = inp.s["xs"], inp.s["lambda_hat"]
    s = step1(inp.x1, inp.x2, inp.theta, xs, ref.x1r, ref.x1r_d, lambda_hat, inp.known, p["C1"], p["K0"])
    rates = {"xs": s.xt, "lambda_hat": lambda_hat_dot(inp.x1, s.z1, inp.known, p["Gamma1_inv"])}
    signals = {"z1": s.z1, "z2": s.z2, "x2d": s.x2d, "xs": xs, "lambda_hat": lambda_hat}
    return Front(s, rates, signals, inp)


def minus_G1T_z1(s: Step1):
    """``-G1^T z1``, the term of every Step 2 that cancels Step 1's cross term (Eqs. 26, 29, 35)."""
    return -ca.mtimes(s.G1.T, s.z1)


__all__ = ["AdaptiveStep1", "BLOCKS", "Backstepping", "Front", "LAMBDA_HAT", "PARAMS", "SIGNALS", "XS",
           "front", "minus_G1T_z1", "step1_params", "true_lambda"]
