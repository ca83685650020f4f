"""Experiment configs: YAML files validated once, at the boundary, by pydantic.

Every key carries its unit in its name where it has one (``phi_star_deg``, ``duration_s``);
the controller block is selected by its ``law``. Unknown keys, wrong types and out-of-range
values are errors. :func:`load_config` turns any failure into a one-line
:class:`~rcsim.base.errors.ConfigError` naming the file, the key and the reason.
"""

from __future__ import annotations

import functools
import math
import sys
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Annotated, Any, ClassVar, Literal, Union

import yaml
from pydantic import Field, PositiveFloat, PositiveInt, create_model, field_validator, model_validator

from ..base.dotted import set_dotted
from ..base.errors import ConfigError
from ..base.schema import Model, Vec3Pos
from ..base.validation import path_argument, type_argument, validate
from ..base.yamlio import read_yaml
from ..laws import laws
from ..model.aircraft import BUILTIN, COEFFICIENT_NAMES
from ..solvers import CASADI as CASADI_METHODS
from ..solvers import NAMES as METHOD_NAMES
from ..solvers import REMOVED as REMOVED_METHODS


def law_names() -> tuple[str, ...]:
    """The registered laws' names (``controller.law``)."""
    return tuple(law.name for law in laws())


class Targets(Model):
    """Command generator (SPEC 6): targets and the triple pole ``-lambda_r``."""

    phi_star_deg: float = 360.0
    alpha_star_deg: float = 10.0
    lambda_r: PositiveFloat = 1.5



MAX_OUTPUT_SAMPLES = 10_000_000
"""Most output samples of a run (``duration_s / solver.output_dt_s + 1``), and most sample
instants of a sampled-data controller (``duration_s * actuators.sample_rate_hz + 1``): checked
when a config is validated, before anything is allocated (a 10 s run at the default 5 ms has
2001 output samples; at 100 Hz, 1001 sample instants)."""


def output_samples(duration_s: float, output_dt_s: float) -> float:
    """The number of output samples of a run: a whole number of intervals closest to
    ``output_dt_s``, ending at ``duration_s``, plus the initial sample (``inf`` if it overflows)."""
    ratio = duration_s / output_dt_s
    return max(1, round(ratio)) + 1 if math.isfinite(ratio) else math.inf


def sample_instants(duration_s: float, sample_rate_hz: float) -> float:
    """The number of sample instants ``k / sample_rate_hz`` within ``[0, duration_s]`` of a
    sampled-data controller (as :func:`rcsim.sim.integrate.merged_grid` counts them; ``inf`` if
    it overflows)."""
    ratio = duration_s * sample_rate_hz
    return math.floor(ratio * (1 + 1e-12)) + 1 if math.isfinite(ratio) else math.inf


def _round_down(x: float) -> float:
    """``x > 0`` rounded down to three significant digits (a limit to suggest that holds)."""
    unit = 10.0 ** (math.floor(math.log10(x)) - 2)
    return math.floor(x / unit) * unit


RTOL_RANGE = (1e-13, 1e-2)
"""Valid ``solver.rtol``. Below 1e-13 no integrator meets the tolerance in double precision:
scipy's ``solve_ivp`` raises any rtol under 100 x machine epsilon (2.2e-14) to that silently,
Hairer's Radau5 refuses rtol under 10 x epsilon, SUNDIALS CVODES cannot attain it (its error
test fails near round-off); above 1e-2 the trajectories, and every metric, are qualitatively
wrong (the default is 1e-8)."""
ATOL_RANGE = (sys.float_info.min, 1.0)
"""Valid ``solver.atol``: positive and normal (a subnormal atol makes the error weights
1/atol infinite), at most 1 (the states are angles and rates of order 1 rad, 1 rad/s: an atol
of 1 already accepts errors as large as the states; the default is 1e-10)."""


class Solver(Model):
    """Integrator settings (docs/solvers.md). ``cvodes`` (default) and ``idas`` are SUNDIALS'
    BDF integrators through CasADi, with exact Jacobians; the others are
    ``scipy.integrate.solve_ivp`` methods over the same compiled functions (cross-checks).
    ``rtol`` and ``atol`` are SUNDIALS' ``reltol`` and ``abstol``. ``max_steps``: most steps
    per output interval; ``max_step_s``: the longest step, in seconds. ``jit``: compile the
    closed loop to machine code (``auto``: when a C compiler is found; cached on disk)."""

    method: Literal[METHOD_NAMES] = METHOD_NAMES[0]  # the table in rcsim/solvers.py
    # rtol 1e-8, atol 1e-10 keep every metric of a run within 1e-3 deg of a 1e-11 run across
    # the gamma range (docs/solvers.md).
    rtol: PositiveFloat = 1e-8
    atol: PositiveFloat = 1e-10
    max_step_s: PositiveFloat | None = None
    output_dt_s: PositiveFloat = 0.005
    max_steps: PositiveInt = 50_000
    jit: Literal["auto", "on", "off"] = "auto"
    chunk_s: PositiveFloat | None = Field(
        None, description="integrate in chunks of at most this long (s), the region checked between them: "
        "a run with region stop bounds then ends soon after it crosses one; the first chunks are 1, 2, 4, "
        "... output intervals (default: one call per 100 s at the default output_dt_s)")
    sampled: Literal["adams", "bdf"] = Field(
        "adams", description="with a sampled-data controller and cvodes: how the intervals between samples "
        "are integrated, adams (Adams-Moulton, no Jacobian; 2-3x faster per interval; a chunk where it fails "
        "is done again by BDF) or bdf")

    @model_validator(mode="before")
    @classmethod
    def _removed(cls, data: Any) -> Any:
        method = data.get("method") if isinstance(data, dict) else None
        if isinstance(method, str) and method in REMOVED_METHODS:
            raise ValueError(f"method {method!r} was rcsim's own solver before version 0.2; use "
                             f"{REMOVED_METHODS[method]!r} (SUNDIALS), or drop the key")
        return data

    @field_validator("rtol", "atol")
    @classmethod
    def _tolerance_in_range(cls, v: float, info) -> float:
        lo, hi = RTOL_RANGE if info.field_name == "rtol" else ATOL_RANGE
        if not lo <= v <= hi:
            low = f"{lo:g}" if info.field_name == "rtol" else f"{lo:.2g} (the smallest normal double)"
            what = " (subnormal)" if 0 < v < sys.float_info.min else ""
            raise ValueError(f"must be within [{low}, {hi:g}], got {v:g}{what}")
        return v


class Noise(Model):
    """Seeded Gaussian measurement error, drawn at each sample instant and held."""

    angles_deg: Annotated[float, Field(ge=0.0)] = 0.0
    rates_degps: Annotated[float, Field(ge=0.0)] = 0.0
    seed: Annotated[int, Field(ge=0)] = 0


DEFAULT_PADE_ORDER = 4
"""The default order of the delay's Pade approximant: its phase error is 0.05 deg at
``w tau = pi`` and 0.31 deg at ``1.25 pi`` (order 3: 1.1 and 4.2 deg; order 5: 0.001 and
0.014 deg), and a delay margin puts ``w_c tau = PM <= pi`` at the crossover (docs/actuators.md)."""


class Actuators(Model):
    """Actuator realism and sampled-data control (docs/actuators.md); all off by default."""

    position_limit_deg: Vec3Pos | None = None
    rate_limit_degps: Vec3Pos | None = None
    lag_s: Vec3Pos | None = None
    bandwidth_radps: Vec3Pos | None = Field(
        None, description="second-order actuators: natural frequency per surface (rad/s)")
    damping: Vec3Pos | None = Field(None, description="second-order actuators: damping ratio per surface")
    delay_s: Annotated[float, Field(ge=0.0, allow_inf_nan=False)] | None = Field(
        None, description="transport delay on the command path (s), as a Pade approximant")
    delay_pade_order: Annotated[int, Field(ge=1, le=10)] = DEFAULT_PADE_ORDER
    sample_rate_hz: PositiveFloat | None = None
    noise: Noise | None = None

    @model_validator(mode="after")
    def _consistent(self) -> Actuators:
        dynamic = self.lag_s is not None or self.bandwidth_radps is not None
        if self.rate_limit_degps is not None and not dynamic and self.sample_rate_hz is None:
            raise ValueError("rate_limit_degps needs lag_s or bandwidth_radps (actuator states) or "
                             "sample_rate_hz (ZOH)")
        if self.noise is not None and self.sample_rate_hz is None:
            raise ValueError("noise needs sample_rate_hz (the error is drawn at each sample)")
        if self.lag_s is not None and self.bandwidth_radps is not None:
            raise ValueError("give lag_s (first-order actuators) or bandwidth_radps (second-order), not both")
        if self.bandwidth_radps is not None and self.damping is None:
            raise ValueError("bandwidth_radps needs damping (second-order actuators)")
        return self

    @property
    def active(self) -> bool:
        return any(v is not None for v in (self.position_limit_deg, self.rate_limit_degps, self.lag_s,
                                           self.bandwidth_radps, self.delay_s, self.sample_rate_hz,
                                           self.noise))


class Region(Model):
    """Where the model is valid (SPEC 2): runs stop when they leave it."""

    theta_max_deg: Annotated[float, Field(gt=0.0, lt=90.0)] = 85.0
    det_G1_min: PositiveFloat = 0.01
    deflection_max_deg: PositiveFloat | None = Field(
        None, description="stop the run when a deflection exceeds this (deg); default: never")
    tracking_max_deg: PositiveFloat | None = Field(
        None, description="stop the run when |phi - phi_ref|, |alpha - alpha_ref| or |beta| exceeds this "
        "(deg)")


class Config(Model):
    """One experiment: aircraft, plant, controller, targets, time span and numerics."""

    name: str | None = None
    description: str = ""
    flight_condition: Literal["fc1", "fc2"] | None = None
    parameter_file: str | None = None
    plant: Literal["full", "design"] = "full"
    coefficient_overrides: dict[str, float] = Field(
        default_factory=dict,
        description="true coefficients replaced in the plant (rad, rad/s, s), e.g. {l_da: -40.0}",
    )
    duration_s: PositiveFloat
    controller: Model = Field(description="the law's block; its model is the registered law's (config_model)")
    targets: Targets = Targets()
    solver: Solver = Solver()
    region: Region = Region()
    actuators: Actuators = Actuators()
    law_configs: ClassVar[tuple[type, ...]] = ()  # the laws' config models (set by config_model)

    @model_validator(mode="before")
    @classmethod
    def _not_the_base(cls, data: Any) -> Any:
        if cls is Config:
            raise TypeError("Config is the base of the validating models: validate with "
                            "rcsim.validate_config(data) or config_model().model_validate(data)")
        return data

    @field_validator("coefficient_overrides")
    @classmethod
    def _known_coefficients(cls, v: dict[str, float]) -> dict[str, float]:
        for key, value in v.items():
            if key not in COEFFICIENT_NAMES:
                raise ValueError(f"unknown coefficient {key!r}")
            if not math.isfinite(value):
                raise ValueError(f"{key} must be finite")
        return v

    @model_validator(mode="after")
    def _one_aircraft(self) -> Config:
        if (self.flight_condition is None) == (self.parameter_file is None):
            raise ValueError("give exactly one of flight_condition or parameter_file")
        if self.solver.output_dt_s > self.duration_s:
            raise ValueError("solver.output_dt_s: must not exceed duration_s")
        n_out = output_samples(self.duration_s, self.solver.output_dt_s)
        if n_out > MAX_OUTPUT_SAMPLES:
            need = (f"{n_out} output samples, more than the limit of" if math.isfinite(n_out)
                    else "more output samples than the limit of")
            raise ValueError(
                f"solver.output_dt_s: duration_s {self.duration_s:g} s at output_dt_s "
                f"{self.solver.output_dt_s:g} s would need {need} {MAX_OUTPUT_SAMPLES}; use output_dt_s >= "
                f"{self.duration_s / (MAX_OUTPUT_SAMPLES - 1):.3g} s or a shorter duration_s")
        a = self.actuators
        n_samples = sample_instants(self.duration_s, a.sample_rate_hz) if a.sample_rate_hz else 0
        if n_samples > MAX_OUTPUT_SAMPLES:
            count = f"{n_samples}" if n_samples < 1e15 else f"{n_samples:.3g}"
            need = (f"{count} sample instants, more than the limit of" if math.isfinite(n_samples)
                    else "more sample instants than the limit of")
            highest = _round_down((MAX_OUTPUT_SAMPLES - 1) / self.duration_s)
            raise ValueError(
                f"actuators.sample_rate_hz: duration_s {self.duration_s:g} s at sample_rate_hz "
                f"{a.sample_rate_hz:g} Hz would need {need} {MAX_OUTPUT_SAMPLES}; use sample_rate_hz <= "
                f"{highest:g} Hz or a shorter duration_s")
        if getattr(self.controller, "switching", "sat") == "sgn" and a.sample_rate_hz is None:
            raise ValueError(
                "controller.switching: sgn without actuators.sample_rate_hz makes the right-hand side "
                "discontinuous on the sliding surface (ideal sliding mode); no adaptive integrator can "
                "follow it: use switching: sat (the paper's boundary layer) or add actuators.sample_rate_hz")
        sampled = a.sample_rate_hz is not None or a.noise is not None
        if sampled and self.solver.method not in CASADI_METHODS:
            raise ValueError("solver.method: actuators.sample_rate_hz and noise need a SUNDIALS method "
                             f"({', '.join(CASADI_METHODS)})")
        return self

    def with_updates(self, updates: dict[str, Any], source: str = "<override>") -> Config:
        """A validated copy with dotted keys replaced, e.g. ``{"controller.gamma": [1, 1, 1]}`` or
        ``{"controller.gamma[0]": 2.0}`` (:func:`rcsim.base.dotted.set_dotted`)."""
        type_argument(updates, Mapping, "updates", "Config.with_updates",
                      'a mapping of dotted keys to values, e.g. {"controller.C1": 5.0}')
        for key in updates:
            type_argument(key, str, "updates", "Config.with_updates",
                          f"keyed by dotted-key strings (got key {key!r})")
        data = self.model_dump()
        for dotted, value in updates.items():
            set_dotted(data, dotted, value, source=source, error=ConfigError)
        return validate_config(data, source)

    def __reduce__(self) -> tuple:
        # Instances belong to a model built per set of laws (config_model), which pickle cannot
        # find by name; they travel (e.g. to sweep workers) as that set and their state.
        return _restore, (type(self).law_configs, self.__getstate__())


def _restore(law_configs: tuple[type, ...], state: dict) -> Config:
    model = _config_model(law_configs)
    config = model.__new__(model)
    config.__setstate__(state)
    return config


@functools.lru_cache(maxsize=8)
def _config_model(law_configs: tuple[type, ...]) -> type[Config]:
    union = Annotated[Union[law_configs], Field(discriminator="law")]  # noqa: UP007 - built at run time
    model = create_model("Config", __base__=Config, __module__=__name__, controller=(union, ...))
    model.law_configs = law_configs
    return model


def config_model() -> type[Config]:
    """The validating config model of the laws registered now: :class:`Config` with its
    ``controller`` a union of their config models, told apart by their ``law`` key. Built once
    per set of laws (a law registered later, e.g. from a notebook, gets a new model; nothing is
    changed in place); its instances are :class:`Config` instances."""
    return _config_model(tuple(law.config for law in laws()))


def validate_config(data: object, source: str | Path = "<config>") -> Config:
    """Validate a parsed mapping; raise :class:`ConfigError` on the first problem."""
    if not isinstance(data, dict):
        raise ConfigError(source, None, "a config must be a YAML mapping")
    return validate(config_model(), data, source, ConfigError, tags={"law": law_names()})


def load_config(path: str | Path) -> Config:
    """Read and validate a YAML config. The config's name defaults to the file stem."""
    p = path_argument(path, "path", "load_config")
    cfg = validate_config(read_yaml(p, ConfigError), p)
    updates: dict[str, Any] = {}
    if cfg.name is None:
        updates["name"] = p.stem
    if cfg.parameter_file is not None and not Path(cfg.parameter_file).is_absolute():
        updates["parameter_file"] = str((p.parent / cfg.parameter_file).resolve())
    return cfg.model_copy(update=updates) if updates else cfg


def packaged_configs_dir() -> Path:
    """The directory of the configs shipped with rcsim (the paper's cases, baselines, demos)."""
    return Path(str(resources.files("rcsim").joinpath("data", "configs")))


_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)  # libyaml's, ~6x faster when present


def config_to_yaml(cfg: Config) -> str:
    """The resolved config (every default filled in) as YAML."""
    return yaml.dump(cfg.model_dump(mode="json"), Dumper=_DUMPER, sort_keys=False)


__all__ = ["BUILTIN", "DEFAULT_PADE_ORDER", "MAX_OUTPUT_SAMPLES",
           "Config", "config_to_yaml", "load_config", "output_samples",
           "packaged_configs_dir", "sample_instants", "validate_config"]
