"""Resolve a validated config into a :class:`Case`: everything ``simulate`` needs, built once.

This is where the truth and the controller part ways: the plant gets the aircraft's
:class:`~rcsim.model.aircraft.Coefficients`; the law gets what its own ``build``
(:mod:`rcsim.laws`) makes of the config, the signs of B's leading minors (the paper's one
assumption) and, for the baselines that invert a model, that model. The true SDU factors,
w_a and u_s1 go into the :class:`~rcsim.model.truth.Analysis` for tests, Lyapunov functions
and the HDF5 file, never into the law.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..base.errors import ConfigError
from ..io.config import Actuators, Config, Solver, output_samples
from ..laws import Law, get_law
from ..laws.step1 import BLOCKS as STEP1_BLOCKS
from ..laws.step1 import initial_reference
from ..model.aircraft import Aircraft, Known, known_of, resolve_aircraft
from ..model.layout import (
    ACTUATOR,
    ALPHA,
    BETA,
    N_PLANT,
    PHI,
    PLANT,
    THETA,
    P,
    Q,
    R,
    StateLayout,
    make_layout,
)
from ..model.plant import DESIGN, FULL
from ..model.truth import Analysis, true_analysis
from .actuators import INF, MEM_SIZE, Actuator, ideal
from .closedloop import Functions, Loop, functions


@dataclass(frozen=True)
class LawContext:
    """What a law's ``build`` sees: the whole config, its controller block, the aircraft
    (for the SDU analysis and the baselines' models), the state layout, the config's name
    for error messages."""

    config: Config
    controller: Any
    aircraft: Aircraft
    layout: StateLayout
    source: str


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
    law_params: Any
    law_arrays: Any
    actuator: Actuator
    y0: np.ndarray
    t_out: np.ndarray
    solver: Solver
    theta_max: float
    det_G1_min: float
    analysis: Analysis | None
    law_attrs: dict

    @property
    def blocks(self) -> tuple[str, ...]:
        return self.layout.names

    @property
    def law_spec(self) -> Law:
        """The registered :class:`rcsim.laws.Law` of this case."""
        return get_law(self.law)

    @property
    def functions(self) -> Functions:
        """The compiled closed-loop functions for this case's law
        (:func:`rcsim.sim.closedloop.functions`)."""
        return functions(self.law_spec.external)

    @property
    def loop(self) -> Loop:
        """The compiled closed loop's parameter record (:class:`rcsim.sim.closedloop.Loop`)."""
        return Loop(
            self.aircraft.coefficients,
            self.model,
            self.known,
            self.law_params,
            self.law_arrays,
            self.layout.offsets,
            self.actuator,
            self.theta_max,
            self.det_G1_min,
        )

    def d0(self) -> np.ndarray:
        """A fresh sampled-data memory (held command, measurement error) for one run."""
        return np.zeros(MEM_SIZE)


def state_layout(law: Law, actuators: Actuators) -> StateLayout:
    """The plant, then (for a Step-1 law) the Step-1 blocks, the law's blocks and the
    actuator positions when a lag is modelled; self-free blocks last."""
    specs = [PLANT, *(STEP1_BLOCKS if law.step1 else ()), *law.blocks]
    if actuators.lag_s is not None:
        specs.append(ACTUATOR)
    return make_layout(specs)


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
        active=True,
        pos_max=tuple(float(v) for v in pos),
        rate_max=tuple(float(v) for v in rate),
        tau=tuple(float(v) for v in tau),
        zoh=zoh,
        dt=1.0 / a.sample_rate_hz if zoh else 0.0,
        noisy=a.noise is not None,
        noise_sigma=tuple(float(v) for v in sigma),
        seed=a.noise.seed if a.noise else 0,
    )


def initial_state(c, layout: StateLayout, initial: dict | None = None) -> np.ndarray:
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
"""Most memory a run's output arrays may take (the states, the deflections and the law's
signals at every output sample): checked before anything is allocated."""


def output_bytes(n_samples: int, n_state: int) -> int:
    """About how many bytes a run's outputs take: the state and its copies as signals, the
    deflections, commands and Step-1 signals (float64)."""
    return 8 * n_samples * (2 * n_state + 16)


def build_case(cfg: Config, source: str = "<config>", aircraft: Aircraft | None = None) -> Case:
    """Resolve ``cfg`` (validated) into a :class:`Case`. ``aircraft``: fly this airframe
    instead of the one ``cfg`` names (its coefficient overrides still apply), e.g. one with
    another ``alpha0`` (``rcsim readings``)."""
    aircraft = (aircraft or resolve_aircraft(cfg)).with_coefficients(**cfg.coefficient_overrides)
    c = aircraft.coefficients
    law = get_law(cfg.controller.law)
    layout = state_layout(law, cfg.actuators)
    built = law.build(LawContext(cfg, cfg.controller, aircraft, layout, source))
    unknown = sorted(set(built.initial) - set(layout.names))
    if unknown:
        raise ConfigError(
            source, "controller.law", f"law {law.name!r} set initial values of unknown blocks {unknown}"
        )
    # Samples: a whole number of intervals closest to output_dt_s, ending at duration_s.
    n_out = int(output_samples(cfg.duration_s, cfg.solver.output_dt_s)) - 1
    need = output_bytes(n_out + 1, layout.n)
    if need > MAX_OUTPUT_BYTES:
        raise ConfigError(
            source, "solver.output_dt_s",
            f"{n_out + 1} output samples of a {layout.n}-entry state need about {need / 2**30:.1f} GiB, more "
            f"than the limit of {MAX_OUTPUT_BYTES / 2**30:.0f} GiB; use output_dt_s >= "
            f"{cfg.solver.output_dt_s * need / MAX_OUTPUT_BYTES:.3g} s or a shorter duration_s")
    return Case(
        name=cfg.name or Path(source).stem,
        config=cfg,
        aircraft=aircraft,
        known=known_of(c),
        model={"full": FULL, "design": DESIGN}[cfg.plant],
        law=law.name,
        layout=layout,
        law_params=built.lp,
        law_arrays=built.la,
        actuator=_actuator(cfg.actuators),
        y0=initial_state(c, layout, built.initial),
        t_out=np.linspace(0.0, cfg.duration_s, n_out + 1),
        solver=cfg.solver,
        theta_max=math.radians(cfg.region.theta_max_deg),
        det_G1_min=cfg.region.det_G1_min,
        analysis=built.analysis,
        law_attrs=dict(built.attrs),
    )


__all__ = ["MAX_OUTPUT_BYTES", "Analysis", "Case", "LawContext", "build_case", "initial_state",
           "output_bytes", "state_layout", "true_analysis"]
