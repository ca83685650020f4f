"""Baseline: sliding mode on a nominal model, no decomposition (docs/baselines.md; the
approach the paper contrasts with after Eq. 23): the model-inverting Step 2 of
:mod:`rcsim.laws.inverse` with a nominal ``B* = scale B``, ``w* = w_scale w`` and the Step-1
estimate of lambda; it dominates the mismatch only while ``||dB B*^-1|| < 1``."""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field

from ..base.errors import ConfigError
from ..base.schema import Float, Nominal
from ..model.aircraft import resolve_aircraft
from ..model.plant import B_matrix
from . import inverse, step1
from .registry import Built, Law, register
from .sliding import SlidingMode, sliding_params
from .step1 import AdaptiveStep1


class VSCNominal(AdaptiveStep1, SlidingMode):
    """Baseline: sliding mode on a nominal model, no decomposition (docs/baselines.md)."""

    law: Literal["vsc_nominal"]
    nominal: Nominal = Field(description="the nominal model: B* = scale * B; w* = w_scale * w")
    w_scale: Float = Field(0.0, description="fraction of the nominal w used as w* (0: 100 % uncertainty)")


def build(ctx) -> Built:
    """The nominal model's B*^-1 and w*; lambda from the Step-1 estimate."""
    ctl = ctx.controller
    c = resolve_aircraft(ctl.nominal).coefficients
    B = ctl.nominal.scale * np.array(B_matrix(c))
    if np.linalg.det(B) == 0.0:
        raise ConfigError(ctx.source, "controller.nominal", "the nominal B* is singular")
    params = {**step1.step1_params(ctx), "C2": float(ctl.C2), **sliding_params(ctl),
              "B_model_inv": np.linalg.inv(B).ravel(), "lam_model": (0.0, 0.0),
              "w_model": ctl.w_scale * ctl.nominal.scale * inverse.w_of(c)}
    return Built(params=params, true_values=step1.true_lambda(ctx))


LAW = register(
    Law(name="vsc_nominal", label="VSC on a nominal model", config=VSCNominal, control=inverse.control,
        build=build, params=inverse.PARAMS, blocks=step1.BLOCKS, signals=step1.SIGNALS,
        structure=inverse.structure)
)

__all__ = ["LAW", "VSCNominal", "build"]
