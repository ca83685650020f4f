"""What the paper's two laws share beyond Step 1: the SDU design parameters gamma_i and the
signs of B's leading minors (Eqs. 7-12, the laws' one assumption), and the triangular
solve of Step 2 (Eq. 26)."""

from __future__ import annotations

from typing import Annotated, NamedTuple

import casadi as ca
import numpy as np
from pydantic import Field

from ..base.errors import ConfigError, DecompositionError
from ..base.schema import Nominal, Sign, Vec3Pos
from ..model.aircraft import resolve_aircraft
from ..model.layout import vector
from ..model.regressor import N_WA
from ..model.truth import Analysis, true_analysis
from .step1 import AdaptiveStep1

MINOR_COEFFICIENTS = {1: "l_da", 2: "l_da, l_dr, n_da, n_dr", 3: "mbar_de"}
"""The coefficients each leading minor of B is made of: Delta_1 = l_da, Delta_2 = l_da n_dr -
l_dr n_da, Delta_3 = Delta_2 mbar_de (Eq. 6)."""


class SDULaw(AdaptiveStep1):
    """... and the SDU design parameters (Eq. 10) of the paper's laws."""

    gamma: Vec3Pos = Field(description="the SDU design parameters gamma_i (Eq. 10)")
    minor_signs: Annotated[list[Sign], Field(min_length=3, max_length=3)] | None = Field(
        default=None,
        description="signs of B's leading minors the designer assumes; default: the true ones",
    )


class SDUDesign(NamedTuple):
    """What an SDU law's design takes from the aircraft (:func:`sdu_design`)."""

    analysis: Analysis
    ds: tuple[float, float, float]
    sgn_D1: float


class SDUParams(NamedTuple):
    """The true analysis and the values of :data:`PARAMS` (:func:`sdu_params`)."""

    analysis: Analysis
    values: dict


class NominalValues(NamedTuple):
    """A nominal airframe's scaled true ``w_a`` (42,) and ``u_s1`` (:func:`nominal_values`)."""

    w_a: np.ndarray
    u_s1: float


def sdu_design(ctx) -> SDUDesign:
    """The true analysis of the case's aircraft with the law's gamma, ``ds`` (the diagonal
    of ``Ds = diag(sgn(d*_i) gamma_i)``) and ``sgn(Delta_1)``, from the minors' signs the
    designer assumes (default: the true ones): ``sgn(d*_i) = sgn(Delta_i / Delta_(i-1))``."""
    ctl = ctx.controller
    try:
        analysis = true_analysis(ctx.aircraft, ctl.gamma)
    except DecompositionError as exc:
        if exc.minor is None:
            raise ConfigError(ctx.source, "controller.gamma", str(exc)) from None
        # A zero leading minor is the aircraft's, not the law's: name its data and coefficients.
        where = "coefficient_overrides" if ctx.config.coefficient_overrides else None
        source = ctx.source if where else ctx.aircraft.source
        raise ConfigError(source, where or MINOR_COEFFICIENTS[exc.minor], str(exc)) from None
    signs = (
        np.array(ctl.minor_signs, dtype=float)
        if ctl.minor_signs is not None
        else analysis.sdu.minor_signs.astype(float)
    )
    dstar_signs = signs * np.concatenate([[1.0], signs[:-1]])
    ds = dstar_signs * np.array(ctl.gamma, dtype=float)
    return SDUDesign(analysis, (float(ds[0]), float(ds[1]), float(ds[2])), float(signs[0]))


def nominal_values(nominal: Nominal | None, gamma, source: str, key: str) -> NominalValues:
    """``scale`` times a nominal airframe's true ``(w_a, u_s1)`` for ``gamma`` (zeros if none)."""
    if nominal is None:
        return NominalValues(np.zeros(N_WA), 0.0)
    try:
        a = true_analysis(resolve_aircraft(nominal), gamma)
    except DecompositionError as exc:
        raise ConfigError(source, key, f"nominal model: {exc}") from None
    return NominalValues(nominal.scale * a.w_a, nominal.scale * a.u_s1)


PARAMS = (vector("ds", 3, "-"), vector("sgn_D1", 1, "-"))
"""The SDU laws' design parameters: the diagonal of Ds and sgn(Delta_1)."""


def sdu_params(ctx) -> SDUParams:
    """The true analysis and the values of :data:`PARAMS` (:func:`sdu_design`)."""
    d = sdu_design(ctx)
    return SDUParams(d.analysis, {"ds": d.ds, "sgn_D1": d.sgn_D1})


def solve_triangular_law(u, ds, gamma1_sgn_D1_u_s1):
    """Eq. (26): solve ``Ds delta + [gamma1 sgn(D1) u_s1 delta_r, 0, 0] = u`` for delta (3,).

    ``delta_r`` and ``delta_e`` come first; ``delta_a`` then uses ``delta_r`` (no algebraic
    loop). ``ds`` is the diagonal of ``Ds``.
    """
    delta_r = u[1] / ds[1]
    delta_e = u[2] / ds[2]
    delta_a = (u[0] - gamma1_sgn_D1_u_s1 * delta_r) / ds[0]
    return ca.vertcat(delta_a, delta_r, delta_e)


__all__ = ["PARAMS", "NominalValues", "SDUDesign", "SDULaw", "SDUParams", "nominal_values", "sdu_design",
           "sdu_params", "solve_triangular_law"]
