"""Resolve a validated config into a :class:`Case`: everything ``simulate`` needs, built once.

This is where the truth and the controller part ways: the plant's parameters are the
aircraft's :class:`~rcsim.model.aircraft.Coefficients`; the law's are what its own ``build``
(:mod:`rcsim.laws`) makes of the config, the signs of B's leading minors (the paper's one
assumption) and, for the baselines that invert a model, that model. The true SDU factors,
w_a and u_s1 go into the :class:`~rcsim.model.truth.Analysis` for tests, Lyapunov functions
and the HDF5 file, never into the law.

A case names its closed loop by :class:`~rcsim.sim.closedloop.Structure` and carries its
parameter vector ``p``: runs that differ only in numbers share one built closed loop.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..base.errors import ConfigError
from ..base.validation import type_argument
from ..io.config import Actuators, Config, Solver, output_samples
from ..laws import Law, get_law
from ..model.aircraft import Aircraft, Known, known_of, resolve_aircraft
from ..model.layout import ALPHA, BETA, N_PLANT, PHI, THETA, Layout, P, Q, R
from ..model.reference import initial_reference
from ..model.truth import Analysis, true_analysis
from . import closedloop
from .actuators import Hardware
from .closedloop import ClosedLoop, Structure


@dataclass(frozen=True)
class LawContext:
    """What a law's ``build`` sees: the whole config, its controller block, the aircraft
    (for the SDU analysis and the baselines' models), the state layout, the config's name
    for error messages."""

    config: Config
    controller: Any
    aircraft: Aircraft
    layout: Layout
    source: str


@dataclass(frozen=True)
class Case:
    """A fully resolved simulation: its closed loop's structure, the parameter vector ``p``,
    the initial state ``y0``, the output times ``t_out`` and the solver settings.

    ``noise_sigma`` (7,): the standard deviation of the measurement error per plant state
    (zero without noise); ``true_values``: the true value of each estimate signal.
    """

    name: str
    config: Config
    aircraft: Aircraft
    known: Known
    law: str
    structure: Structure
    p: np.ndarray
    y0: np.ndarray
    t_out: np.ndarray
    solver: Solver
    analysis: Analysis | None
    law_attrs: dict
    true_values: dict
    noise_sigma: np.ndarray
    sample_dt: float

    @property
    def law_spec(self) -> Law:
        """The registered :class:`rcsim.laws.Law` of this case."""
        return get_law(self.law)

    @property
    def loop(self) -> ClosedLoop:
        """The symbolic closed loop of this case's structure (:func:`rcsim.sim.closedloop.build`)."""
        return closedloop.build(self.structure)

    @property
    def layout(self) -> Layout:
        """The state layout."""
        return self.loop.states

    @property
    def params(self) -> dict[str, np.ndarray]:
        """The parameter vector by block (views of :attr:`p`)."""
        return {b.name: self.p[b.slice] for b in self.loop.params}

    def u0(self) -> np.ndarray:
        """A fresh sampled-data memory (held command, measurement error) for one run."""
        return np.zeros(self.loop.memory.n)


def hardware(a: Actuators) -> Hardware:
    """Which actuator features a config's ``actuators`` block turns on."""
    return Hardware(limited=a.position_limit_deg is not None, lag=a.lag_s is not None,
                    zoh=a.sample_rate_hz is not None, noisy=a.noise is not None,
                    rate_limited=a.rate_limit_degps is not None, second_order=a.bandwidth_radps is not None,
                    delay_order=a.delay_pade_order if a.delay_s is not None else 0)


def _actuator_params(a: Actuators) -> list[float]:
    """The actuator parameter block (:data:`rcsim.sim.actuators.PARAMS`) of ``a``."""
    rad = np.radians
    pos = rad(a.position_limit_deg) if a.position_limit_deg else [math.inf] * 3
    rate = rad(a.rate_limit_degps) if a.rate_limit_degps else [math.inf] * 3
    tau = a.lag_s if a.lag_s else [1.0] * 3
    dt = 1.0 / a.sample_rate_hz if a.sample_rate_hz else 0.0
    omega = a.bandwidth_radps if a.bandwidth_radps else [1.0] * 3
    zeta = a.damping if a.damping else [1.0] * 3
    return [*map(float, pos), *map(float, rate), *map(float, tau), dt, *map(float, omega), *map(float, zeta),
            float(a.delay_s or 0.0)]


def _noise_sigma(a: Actuators) -> np.ndarray:
    sigma = np.zeros(N_PLANT)
    if a.noise is not None:
        sigma[[PHI, ALPHA, BETA, THETA]] = np.radians(a.noise.angles_deg)
        sigma[[P, Q, R]] = np.radians(a.noise.rates_degps)
    return sigma


def initial_state(c, layout: Layout, initial: dict | None = None) -> np.ndarray:
    """SPEC 6: trimmed start (phi = beta = p = q = r = theta = 0, alpha = alpha0), command
    generators at rest with ``phi_r(0) = 0``, ``alpha_r(0) = alpha0``, the law's blocks at
    the values its ``build`` gave (``initial``: block -> values; all else zero), actuators at
    zero deflection."""
    y0 = np.zeros(layout.n)
    y0[ALPHA] = c.alpha0
    if "reference" in layout:
        y0[layout["reference"].slice] = initial_reference(c.alpha0)
    for name, values in (initial or {}).items():
        y0[layout[name].slice] = values
    return y0


MAX_OUTPUT_BYTES = 4 * 2**30
"""Most memory a run's output arrays may take (the states and the signals at every output
sample): checked before anything is allocated."""


def output_bytes(n_samples: int, n_state: int, n_outputs: int) -> int:
    """About how many bytes a run's outputs take (float64): the state and the signals."""
    return 8 * n_samples * (n_state + n_outputs)


def build_case(cfg: Config, source: str = "<config>", aircraft: Aircraft | None = None) -> Case:
    """Resolve ``cfg`` (validated) into a :class:`Case`. ``aircraft``: fly this airframe
    instead of the one ``cfg`` names (its coefficient overrides still apply), e.g. one with
    another ``alpha0`` (``rcsim readings``)."""
    type_argument(cfg, Config, "cfg", "build_case", "a validated Config (rcsim.load_config(path))")
    aircraft = (aircraft or resolve_aircraft(cfg)).with_coefficients(**cfg.coefficient_overrides)
    c = aircraft.coefficients
    law = get_law(cfg.controller.law)
    a = cfg.actuators
    structure = Structure(law.name, law.structure(cfg.controller), cfg.plant, hardware(a))
    loop = closedloop.build(structure)
    built = law.build(LawContext(cfg, cfg.controller, aircraft, loop.states, source))
    unknown = sorted(set(built.initial) - {b.name for b in law.blocks})
    if unknown:
        raise ConfigError(source, "controller.law",
                          f"law {law.name!r} set initial values of unknown blocks {unknown}")
    kn = known_of(c)
    tg = cfg.targets
    values = {"plant": c, "known": kn,
              "region": (math.radians(cfg.region.theta_max_deg), cfg.region.det_G1_min,
                         math.radians(cfg.region.deflection_max_deg or math.inf),
                         math.radians(cfg.region.tracking_max_deg or math.inf)),
              "targets": (math.radians(tg.phi_star_deg), math.radians(tg.alpha_star_deg), tg.lambda_r),
              "actuator": _actuator_params(a), **built.params}
    # Samples: a whole number of intervals closest to output_dt_s, ending at duration_s.
    n_out = int(output_samples(cfg.duration_s, cfg.solver.output_dt_s))
    need = output_bytes(n_out, loop.states.n, loop.outputs.n)
    if need > MAX_OUTPUT_BYTES:
        raise ConfigError(
            source, "solver.output_dt_s",
            f"{n_out} output samples of a {loop.states.n}-entry state need about {need / 2**30:.1f} GiB, "
            f"more than the limit of {MAX_OUTPUT_BYTES / 2**30:.0f} GiB; use output_dt_s >= "
            f"{cfg.solver.output_dt_s * need / MAX_OUTPUT_BYTES:.3g} s or a shorter duration_s")
    return Case(
        name=cfg.name or Path(source).stem,
        config=cfg,
        aircraft=aircraft,
        known=kn,
        law=law.name,
        structure=structure,
        p=np.array(closedloop.parameter_vector(loop, values)),
        y0=initial_state(c, loop.states, built.initial),
        t_out=np.linspace(0.0, cfg.duration_s, n_out),
        solver=cfg.solver,
        analysis=built.analysis,
        law_attrs=dict(built.attrs),
        true_values=dict(built.true_values),
        noise_sigma=_noise_sigma(a),
        sample_dt=1.0 / a.sample_rate_hz if a.sample_rate_hz else 0.0,
    )


__all__ = ["MAX_OUTPUT_BYTES", "Analysis", "Case", "LawContext", "build_case", "hardware", "initial_state",
           "output_bytes", "true_analysis"]
