"""Resolve a validated config into a :class:`Case`: everything ``simulate`` needs, built once.

This is where the truth and the controller part ways: the plant gets the aircraft's
:class:`~rcsim.model.aircraft.Coefficients`; the law gets :class:`~rcsim.laws.LawParams`, built from
the config, the signs of B's leading minors (the paper's one assumption) and, for the
baselines that invert a model, that model (the truth only for ``backstepping_known``). The
true SDU factors, w_a and u_s1 go into :class:`Analysis` for tests, Lyapunov functions and
the HDF5 file, never into the law.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..base.errors import ConfigError, DecompositionError
from ..io.config import (
    AVSC,
    Actuators,
    Adaptive,
    AdaptiveInverse,
    AircraftRef,
    BacksteppingKnown,
    Config,
    Nominal,
    OpenLoop,
    Solver,
    VSCNominal,
)
from ..laws import LAW_CODES, SAT, SGN, LawArrays, LawParams, neutral_params
from ..model.aircraft import Aircraft, Known, flight_condition, known_of, load_parameter_file
from ..model.layout import (
    ALPHA,
    BETA,
    LAW_BLOCKS,
    N_PLANT,
    N_WA,
    PHI,
    THETA,
    P,
    Q,
    R,
    StateLayout,
    make_layout,
)
from ..model.linalg3 import det3, inv3
from ..model.plant import DESIGN, FULL, B_matrix, lam, w_vectors
from ..model.regressor import w_a_true
from ..model.sdu import SDU, sdu
from .actuators import INF, MEM_SIZE, Actuator, ideal
from .closedloop import Loop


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
    """A fully resolved simulation: plant, law, actuators, initial state, sample times."""

    name: str
    config: Config
    aircraft: Aircraft
    known: Known
    model: int
    law: str
    layout: StateLayout
    law_params: LawParams
    law_arrays: LawArrays
    actuator: Actuator
    y0: np.ndarray
    t_out: np.ndarray
    solver: Solver
    theta_max: float
    det_G1_min: float
    analysis: Analysis | None

    @property
    def blocks(self) -> tuple[str, ...]:
        return self.layout.names

    @property
    def loop(self) -> Loop:
        """The compiled closed loop's parameter record (:class:`rcsim.sim.closedloop.Loop`)."""
        return Loop(self.aircraft.coefficients, self.model, self.known, self.law_params, self.law_arrays,
                    self.layout.offsets, self.actuator, self.theta_max, self.det_G1_min)

    def d0(self) -> np.ndarray:
        """A fresh sampled-data memory (held command, measurement error) for one run."""
        return np.zeros(MEM_SIZE)


def resolve_aircraft(ref: AircraftRef | Config) -> Aircraft:
    """The :class:`Aircraft` a config (or nominal block) names."""
    if ref.flight_condition is not None:
        return flight_condition(ref.flight_condition)
    return load_parameter_file(ref.parameter_file)


def true_analysis(aircraft: Aircraft, gamma) -> Analysis:
    """SDU of the aircraft's B with ``gamma``, and the true w_a and u_s1 (SPEC 5, 9)."""
    c = aircraft.coefficients
    dec = sdu(np.array(B_matrix(c)), gamma)
    return Analysis(sdu=dec, w_a=w_a_true(c, dec.S_inv), u_s1=float(dec.Us[0, 1]))


def _nominal_values(nominal: Nominal | None, gamma, source: str, key: str) -> tuple[np.ndarray, float]:
    if nominal is None:
        return np.zeros(N_WA), 0.0
    try:
        a = true_analysis(resolve_aircraft(nominal), gamma)
    except DecompositionError as exc:
        raise ConfigError(source, key, f"nominal model: {exc}") from None
    return nominal.scale * a.w_a, nominal.scale * a.u_s1


def _model_of(nominal: Nominal) -> tuple[np.ndarray, tuple, tuple]:
    """``(w, B, lambda)`` of a nominal model, each scaled by its ``scale``."""
    c = resolve_aircraft(nominal).coefficients
    w = np.concatenate([np.array(v) for v in w_vectors(c)]) * nominal.scale
    B = tuple(tuple(nominal.scale * v for v in row) for row in B_matrix(c))
    return w, B, tuple(nominal.scale * v for v in lam(c))


def _step1_params(ctl, cfg: Config, signs: np.ndarray | None) -> dict:
    """Fields of :class:`LawParams` shared by every law built on Step 1."""
    out = dict(
        phi_star=math.radians(cfg.targets.phi_star_deg),
        alpha_star=math.radians(cfg.targets.alpha_star_deg),
        lam_r=cfg.targets.lambda_r,
        C1=ctl.C1,
        C2=ctl.C2,
        K0=ctl.K0,
        Gamma1_inv=1.0 / np.array(getattr(ctl, "Gamma1", [np.inf, np.inf]), dtype=float),
    )
    if signs is not None:
        # sgn(d*_i) = sgn(Delta_i / Delta_(i-1)) from the minors' signs (Eq. 10).
        dstar_signs = signs * np.concatenate([[1.0], signs[:-1]])
        out.update(ds=dstar_signs * np.array(ctl.gamma, dtype=float), sgn_D1=float(signs[0]))
    return out


def _law_params(cfg: Config, aircraft: Aircraft, source: str) -> tuple[tuple[LawParams, LawArrays],
                                                                        Analysis | None]:
    """The law's compiled parameters and, for the SDU laws, the true analysis values."""
    ctl = cfg.controller
    code = LAW_CODES[ctl.law]
    if isinstance(ctl, OpenLoop):
        return neutral_params(code, delta_open=np.radians([ctl.delta_a_deg, ctl.delta_r_deg,
                                                             ctl.delta_e_deg])), None
    analysis = None
    signs = None
    if isinstance(ctl, AVSC | Adaptive):
        try:
            analysis = true_analysis(aircraft, ctl.gamma)
        except DecompositionError as exc:
            raise ConfigError(source, "controller.gamma", str(exc)) from None
        signs = (np.array(ctl.minor_signs, dtype=float) if ctl.minor_signs is not None
                 else analysis.sdu.minor_signs.astype(float))
    common = _step1_params(ctl, cfg, signs)
    switching = {"sat": SAT, "sgn": SGN}
    if isinstance(ctl, AVSC):
        w_star, u_star = _nominal_values(ctl.nominal, ctl.gamma, source, "controller.nominal")
        lp = neutral_params(code, **common, K=ctl.K, eps=ctl.eps_radps, switching=switching[ctl.switching],
                            use_nominal=bool(np.any(w_star != 0.0)), w_a_star=w_star, u_s1_star=u_star)
    elif isinstance(ctl, Adaptive):
        Gamma_a = np.broadcast_to(np.asarray(ctl.Gamma_a, dtype=float), (N_WA,))
        lp = neutral_params(code, **common, Gamma_a_inv=1.0 / Gamma_a, Gamma_s_inv=1.0 / ctl.Gamma_s)
    elif isinstance(ctl, BacksteppingKnown):
        c = aircraft.coefficients
        w = np.concatenate([np.array(v) for v in w_vectors(c)])
        lp = neutral_params(code, **common, w_model=w, B_model_inv=inv3(B_matrix(c)), lam_model=lam(c))
    elif isinstance(ctl, VSCNominal):
        w, B, _ = _model_of(ctl.nominal)
        if abs(det3(B)) == 0.0:
            raise ConfigError(source, "controller.nominal", "the nominal B* is singular")
        lp = neutral_params(code, **common, w_model=ctl.w_scale * w, B_model_inv=inv3(B), K=ctl.K,
                            eps=ctl.eps_radps, switching=switching[ctl.switching])
    elif isinstance(ctl, AdaptiveInverse):
        _, B0, _ = _model_of(ctl.initial_B)
        if abs(det3(B0)) == 0.0:
            raise ConfigError(source, "controller.initial_B", "B_hat(0) is singular")
        lp = neutral_params(
            code, **common, det_B0=det3(B0), det_B_rel_min=ctl.det_B_rel_min,
            Gamma_w_inv=1.0 / np.broadcast_to(np.asarray(ctl.Gamma_w, dtype=float), (17,)),
            Gamma_B_inv=1.0 / np.broadcast_to(np.asarray(ctl.Gamma_B, dtype=float), (5,)),
            Gamma_lam2_inv=1.0 / np.broadcast_to(np.asarray(ctl.Gamma_lambda2, dtype=float), (2,)),
        )
    else:  # pragma: no cover - the config union admits nothing else
        raise ConfigError(source, "controller.law", f"unsupported law {ctl.law!r}")
    return lp, analysis


def _actuator(a: Actuators) -> Actuator:
    if not a.active:
        return ideal()
    rad = np.radians
    pos = tuple(rad(a.position_limit_deg)) if a.position_limit_deg else (INF, INF, INF)
    rate = tuple(rad(a.rate_limit_degps)) if a.rate_limit_degps else (INF, INF, INF)
    tau = tuple(a.lag_s) if a.lag_s else (0.0, 0.0, 0.0)
    sigma = np.zeros(N_PLANT)
    if a.noise is not None:
        sigma[[PHI, ALPHA, BETA, THETA]] = rad(a.noise.angles_deg)
        sigma[[P, Q, R]] = rad(a.noise.rates_degps)
    zoh = a.sample_rate_hz is not None
    return Actuator(
        active=True, pos_max=tuple(float(v) for v in pos), rate_max=tuple(float(v) for v in rate),
        tau=tuple(float(v) for v in tau), zoh=zoh, dt=1.0 / a.sample_rate_hz if zoh else 0.0,
        noisy=a.noise is not None, noise_sigma=tuple(float(v) for v in sigma),
        seed=a.noise.seed if a.noise else 0,
    )


def build_case(cfg: Config, source: str = "<config>") -> Case:
    """Resolve ``cfg`` (validated) into a :class:`Case`."""
    aircraft = resolve_aircraft(cfg).with_coefficients(**cfg.coefficient_overrides)
    c = aircraft.coefficients
    ctl = cfg.controller
    (lp, la), analysis = _law_params(cfg, aircraft, source)
    names = list(LAW_BLOCKS[ctl.law])
    if cfg.actuators.lag_s is not None:
        names.append("actuator")
    layout = make_layout(names)
    y0 = initial_state(c, layout)
    if isinstance(ctl, Adaptive) and ctl.initial_estimates is not None:
        w0, u0 = _nominal_values(ctl.initial_estimates, ctl.gamma, source, "controller.initial_estimates")
        y0[layout["w_a_hat"].slice] = w0
        y0[layout["u_s1_hat"].start] = u0
    if isinstance(ctl, BacksteppingKnown):
        y0[layout["lambda_hat"].slice] = lam(c)  # known, and not adapted (Gamma1^-1 = 0)
    if isinstance(ctl, AdaptiveInverse):
        _, B0, _ = _model_of(ctl.initial_B)
        y0[layout["B_hat"].slice] = [B0[0][0], B0[0][1], B0[1][0], B0[1][1], B0[2][2]]
        if ctl.initial_w is not None:
            w0, _, lam0 = _model_of(ctl.initial_w)
            y0[layout["w_hat"].slice] = w0
            y0[layout["lambda2_hat"].slice] = lam0
            y0[layout["lambda_hat"].slice] = lam0
    # Samples: a whole number of intervals closest to output_dt_s, ending at duration_s.
    n_out = max(1, int(round(cfg.duration_s / cfg.solver.output_dt_s)))
    t_out = np.linspace(0.0, cfg.duration_s, n_out + 1)
    return Case(
        name=cfg.name or Path(source).stem,
        config=cfg,
        aircraft=aircraft,
        known=known_of(c),
        model={"full": FULL, "design": DESIGN}[cfg.plant],
        law=ctl.law,
        layout=layout,
        law_params=lp,
        law_arrays=la,
        actuator=_actuator(cfg.actuators),
        y0=y0,
        t_out=t_out,
        solver=cfg.solver,
        theta_max=math.radians(cfg.region.theta_max_deg),
        det_G1_min=cfg.region.det_G1_min,
        analysis=analysis,
    )


def initial_state(c, layout: StateLayout) -> np.ndarray:
    """SPEC 6: trimmed start (phi = beta = p = q = r = theta = 0, alpha = alpha0), command
    generators at rest with ``phi_r(0) = 0``, ``alpha_r(0) = alpha0``, all estimates zero,
    actuators at zero deflection."""
    y0 = np.zeros(layout.n)
    y0[ALPHA] = c.alpha0
    if "reference" in layout:
        y0[layout["reference"].start + 3] = c.alpha0
    return y0


__all__ = ["Analysis", "Case", "build_case", "initial_state", "true_analysis"]
