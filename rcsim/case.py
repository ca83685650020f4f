"""Resolve a validated config into a :class:`Case`: everything ``simulate`` needs, built once.

This is where the truth and the controller part ways: the plant gets the aircraft's
:class:`~rcsim.aircraft.Coefficients`; the law gets :class:`~rcsim.laws.LawParams`, built from
the config, the signs of B's leading minors (the paper's one assumption) and, for a
configured nominal model, that model's values. The true SDU factors, w_a and u_s1 go into
:class:`Analysis` for tests, Lyapunov functions and the HDF5 file, never into the law.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .aircraft import Aircraft, Known, flight_condition, known_of, load_parameter_file
from .config import AVSC, Adaptive, AircraftRef, Config, Nominal, OpenLoop, Region, Solver
from .errors import ConfigError, DecompositionError
from .laws import ADAPTIVE, OPEN_LOOP, SAT, SGN, LawParams, neutral_params
from .laws import AVSC as AVSC_CODE
from .layout import ALPHA, LAW_BLOCKS, N_WA, REF, US1, WA, state_size
from .plant import DESIGN, FULL, B_matrix
from .regressor import w_a_true
from .sdu import SDU, sdu


@dataclass(frozen=True)
class Analysis:
    """True values derived from the aircraft and the law's gamma (analysis only).

    ``sdu``: the SDU factors of the true B; ``w_a`` (42,) and ``u_s1``: the true parameters
    the adaptive law estimates (SPEC 5, 9).
    """

    sdu: SDU
    w_a: np.ndarray
    u_s1: float


@dataclass(frozen=True)
class Case:
    """A fully resolved simulation: plant, law, initial state, sample times, numerics."""

    name: str
    config: Config
    aircraft: Aircraft
    known: Known
    model: int
    law: str
    blocks: tuple[str, ...]
    law_params: LawParams
    y0: np.ndarray
    t_out: np.ndarray
    solver: Solver
    theta_max: float
    det_G1_min: float
    analysis: Analysis | None

    @property
    def args(self) -> tuple:
        """The compiled vector field's ``args = (c, model, kn, lp)``."""
        return (self.aircraft.coefficients, self.model, self.known, self.law_params)


def resolve_aircraft(ref: AircraftRef | Config) -> Aircraft:
    """The :class:`Aircraft` a config (or nominal block) names."""
    if ref.flight_condition is not None:
        return flight_condition(ref.flight_condition)
    return load_parameter_file(ref.parameter_file)


def true_analysis(aircraft: Aircraft, gamma) -> Analysis:
    """SDU of the aircraft's B with ``gamma``, and the true w_a and u_s1 (SPEC 5, 9)."""
    c = aircraft.coefficients
    dec = sdu(B_matrix(c), gamma)
    return Analysis(sdu=dec, w_a=w_a_true(c, dec.S_inv), u_s1=float(dec.Us[0, 1]))


def _nominal_values(nominal: Nominal | None, gamma, source: str, key: str) -> tuple[np.ndarray, float]:
    if nominal is None:
        return np.zeros(N_WA), 0.0
    try:
        a = true_analysis(resolve_aircraft(nominal), gamma)
    except DecompositionError as exc:
        raise ConfigError(source, key, f"nominal model: {exc}") from None
    return nominal.scale * a.w_a, nominal.scale * a.u_s1


def _step1_params(ctl, cfg: Config, signs: np.ndarray) -> dict:
    """Fields of :class:`LawParams` shared by every backstepping law."""
    gamma = np.array(ctl.gamma, dtype=float)
    # sgn(d*_i) = sgn(Delta_i / Delta_(i-1)) from the minors' signs (Eq. 10).
    dstar_signs = signs * np.concatenate([[1.0], signs[:-1]])
    return dict(
        phi_star=math.radians(cfg.targets.phi_star_deg),
        alpha_star=math.radians(cfg.targets.alpha_star_deg),
        lam_r=cfg.targets.lambda_r,
        C1=ctl.C1,
        K0=np.array(ctl.K0, dtype=float),
        Gamma1_inv=1.0 / np.array(ctl.Gamma1, dtype=float),
        ds=dstar_signs * gamma,
        sgn_D1=float(signs[0]),
    )


def build_case(cfg: Config, source: str = "<config>") -> Case:
    """Resolve ``cfg`` (validated) into a :class:`Case`."""
    aircraft = resolve_aircraft(cfg).with_coefficients(**cfg.coefficient_overrides)
    c = aircraft.coefficients
    ctl = cfg.controller
    analysis = None
    if isinstance(ctl, OpenLoop):
        law, blocks = "open_loop", LAW_BLOCKS["open_loop"]
        delta = np.radians([ctl.delta_a_deg, ctl.delta_r_deg, ctl.delta_e_deg])
        lp = neutral_params(OPEN_LOOP, delta_open=delta)
    else:
        try:
            analysis = true_analysis(aircraft, ctl.gamma)
        except DecompositionError as exc:
            raise ConfigError(source, "controller.gamma", str(exc)) from None
        signs = (np.array(ctl.minor_signs, dtype=float) if ctl.minor_signs is not None
                 else analysis.sdu.minor_signs.astype(float))
        common = _step1_params(ctl, cfg, signs)
        if isinstance(ctl, AVSC):
            law, blocks = "avsc", LAW_BLOCKS["step1"]
            w_star, u_star = _nominal_values(ctl.nominal, ctl.gamma, source, "controller.nominal")
            lp = neutral_params(
                AVSC_CODE, **common, C2=ctl.C2, K=np.array(ctl.K, dtype=float), eps=ctl.eps_radps,
                switching={"sat": SAT, "sgn": SGN}[ctl.switching],
                use_nominal=bool(np.any(w_star != 0.0)), w_a_star=w_star, u_s1_star=u_star,
            )
        elif isinstance(ctl, Adaptive):
            law, blocks = "adaptive", LAW_BLOCKS["adaptive"]
            Gamma_a = np.broadcast_to(np.asarray(ctl.Gamma_a, dtype=float), (N_WA,))
            lp = neutral_params(
                ADAPTIVE, **common, C2=ctl.C2, Gamma_a_inv=1.0 / Gamma_a, Gamma_s_inv=1.0 / ctl.Gamma_s,
            )
        else:  # pragma: no cover - the config union admits nothing else
            raise ConfigError(source, "controller.law", f"unsupported law {ctl.law!r}")
    y0 = initial_state(c, blocks)
    if isinstance(ctl, Adaptive) and ctl.initial_estimates is not None:
        w0, u0 = _nominal_values(ctl.initial_estimates, ctl.gamma, source, "controller.initial_estimates")
        y0[WA:US1] = w0
        y0[US1] = u0
    # Samples: a whole number of intervals closest to output_dt_s, ending at duration_s.
    n_out = max(1, int(round(cfg.duration_s / cfg.solver.output_dt_s)))
    t_out = np.linspace(0.0, cfg.duration_s, n_out + 1)
    return Case(
        name=cfg.name or Path(source).stem,
        config=cfg,
        aircraft=aircraft,
        known=known_of(c),
        model={"full": FULL, "design": DESIGN}[cfg.plant],
        law=law,
        blocks=blocks,
        law_params=lp,
        y0=y0,
        t_out=t_out,
        solver=cfg.solver,
        theta_max=math.radians(cfg.region.theta_max_deg),
        det_G1_min=cfg.region.det_G1_min,
        analysis=analysis,
    )


def initial_state(c, blocks: tuple[str, ...]) -> np.ndarray:
    """SPEC 6: trimmed start (phi = beta = p = q = r = theta = 0, alpha = alpha0), command
    generators at rest with ``phi_r(0) = 0``, ``alpha_r(0) = alpha0``, all estimates zero."""
    y0 = np.zeros(state_size(blocks))
    y0[ALPHA] = c.alpha0
    if "reference" in blocks:
        y0[REF + 3] = c.alpha0
    return y0


__all__ = ["Analysis", "Case", "build_case", "initial_state", "true_analysis", "Region"]
