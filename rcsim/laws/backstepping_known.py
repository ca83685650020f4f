"""Baseline: the same backstepping with the true parameters (docs/baselines.md): the
model-inverting Step 2 of :mod:`rcsim.laws.inverse` with the truth, ``K = 0`` and lambda_hat
fixed at the true lambda. On the design model ``V = (|z1|^2 + |z2|^2)/2`` has
``V' = -C1|z1|^2 - C2|z2|^2``."""

from __future__ import annotations

from typing import Literal

import numpy as np

from ..model.plant import B_matrix
from . import inverse, step1
from .registry import Built, Law, register
from .step1 import Backstepping


class BacksteppingKnown(Backstepping):
    """Baseline: the same backstepping with the true parameters (docs/baselines.md)."""

    law: Literal["backstepping_known"]


def build(ctx) -> Built:
    """The truth's w, B^-1 and lambda; lambda_hat starts at the true lambda and is not adapted."""
    c = ctx.aircraft.coefficients
    params = {**step1.step1_params(ctx, adapt_lambda=False), "C2": float(ctx.controller.C2), "K": [0.0] * 3,
              "eps": 1.0, "B_model_inv": np.linalg.inv(np.array(B_matrix(c))).ravel(),
              "lam_model": inverse.lam_of(c), "w_model": inverse.w_of(c)}
    return Built(params=params, initial={"lambda_hat": inverse.lam_of(c)}, true_values=step1.true_lambda(ctx))


LAW = register(
    Law(name="backstepping_known", label="backstepping, known parameters", config=BacksteppingKnown,
        control=inverse.control, build=build, params=inverse.PARAMS, blocks=step1.BLOCKS,
        signals=step1.SIGNALS, structure=inverse.structure)
)

__all__ = ["BacksteppingKnown", "LAW", "build"]
