"""Baseline: sliding mode on a nominal model, no decomposition (docs/baselines.md; the
approach the paper contrasts with after Eq. 23): the model-inverting Step 2 of
:mod:`rcsim.laws.inverse` with a nominal ``B* = scale B``, ``w* = w_scale w`` and the Step-1
estimate of lambda; it dominates the mismatch only while ``||dB B*^-1|| < 1``."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from ..base.errors import ConfigError
from ..base.schema import Float, Nominal
from ..model.aircraft import resolve_aircraft
from ..model.linalg3 import det3, inv3
from ..model.plant import B_matrix
from .inverse import InverseArrays, InverseParams, control, w_of
from .registry import Built, Law, register
from .sliding import SlidingMode, sliding_params
from .step1 import AdaptiveStep1, step1_params


class VSCNominal(AdaptiveStep1, SlidingMode):
    """Baseline: sliding mode on a nominal model, no decomposition (docs/baselines.md)."""

    law: Literal["vsc_nominal"]
    nominal: Nominal = Field(description="the nominal model: B* = scale * B; w* = w_scale * w")
    w_scale: Float = Field(0.0, description="fraction of the nominal w used as w* (0: 100 % uncertainty)")


def build(ctx) -> Built:
    """The nominal model's B*^-1 and w*; lambda from the Step-1 estimate."""
    ctl = ctx.controller
    c = resolve_aircraft(ctl.nominal).coefficients
    B = tuple(tuple(ctl.nominal.scale * v for v in row) for row in B_matrix(c))
    if abs(det3(B)) == 0.0:
        raise ConfigError(ctx.source, "controller.nominal", "the nominal B* is singular")
    lp = InverseParams(
        s1=step1_params(ctx),
        C2=float(ctl.C2),
        **sliding_params(ctl),
        B_model_inv=inv3(B),
        lam_model=(0.0, 0.0),
        use_lambda_hat=True,
    )
    return Built(lp=lp, la=InverseArrays(ctl.w_scale * ctl.nominal.scale * w_of(c)))


LAW = register(
    Law(
        name="vsc_nominal",
        label="VSC on a nominal model",
        config=VSCNominal,
        params_type=InverseParams,
        build=build,
        control=control,
    )
)

__all__ = ["LAW", "VSCNominal", "build"]
