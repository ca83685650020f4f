"""Baseline: the same backstepping with the true parameters (docs/baselines.md): the
model-inverting Step 2 of :mod:`rcsim.laws.inverse` with the truth, ``K = 0`` and lambda_hat
fixed at the true lambda. On the design model ``V = (|z1|^2 + |z2|^2)/2`` has
``V' = -C1|z1|^2 - C2|z2|^2``."""

from __future__ import annotations

from typing import Literal

from ..model.linalg3 import inv3
from ..model.plant import B_matrix
from .inverse import InverseArrays, InverseParams, control, lam_of, w_of
from .registry import Built, Law, register
from .sliding import SAT
from .step1 import Backstepping, step1_params


class BacksteppingKnown(Backstepping):
    """Baseline: the same backstepping with the true parameters (docs/baselines.md)."""

    law: Literal["backstepping_known"]


def build(ctx) -> Built:
    """The truth's w, B^-1 and lambda; lambda_hat starts at the true lambda and is not adapted."""
    c = ctx.aircraft.coefficients
    lp = InverseParams(
        s1=step1_params(ctx, adapt_lambda=False),
        C2=float(ctx.controller.C2),
        K=(0.0, 0.0, 0.0),
        eps=1.0,
        switching=SAT,
        B_model_inv=inv3(B_matrix(c)),
        lam_model=lam_of(c),
        use_lambda_hat=False,
    )
    return Built(lp=lp, la=InverseArrays(w_of(c)), initial={"lambda_hat": lam_of(c)})


LAW = register(
    Law(
        name="backstepping_known",
        label="backstepping, known parameters",
        config=BacksteppingKnown,
        params_type=InverseParams,
        build=build,
        control=control,
    )
)

__all__ = ["BacksteppingKnown", "LAW", "build"]
