"""Sweep specs and plans: what a sweep runs, every run's config validated before anything runs.

Sweep spec (YAML, every key but ``base`` and ``vary`` optional)::

    base: ../configs/fc1_avsc.yaml    # the base config, relative to this file
    name: avsc_gamma                  # default: the spec file's stem
    description: ""
    mode: grid                        # grid (cartesian product, first key slowest) or zip
    fixed:                            # overrides applied to every run
      duration_s: 5.0
    vary:                             # dotted config keys; key[i] is element i (0-based)
      controller.gamma[0]: 0.1:100:log:9      # start:stop:lin|log:n
      controller.gamma[1]: [0.5, 1.0, 2.0]    # a list (numbers or strings)
      controller.C1: 10.0                     # one value
    save_histories: [0, 4]            # run indices whose time histories are kept, or all

:func:`load_spec` plans a spec file, :func:`gamma_plan` the options of ``rcsim sweep gamma``;
:meth:`Plan.build` is the plan of any set of runs (a campaign's): it fills in the metadata the
sweep file records (law, plant, flight condition of the base case, the spec as YAML).
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import yaml
from pydantic import Field, field_validator

from ...base.dotted import split_key
from ...base.errors import ConfigError, InputError, SweepError
from ...base.limits import MAX_RUNS
from ...base.schema import Model, PlainName
from ...base.validation import path_argument, type_argument, validate
from ...base.yamlio import read_yaml
from ...io.config import Config, config_to_yaml, load_config
from ...sim.case import build_case
from .values import GAMMA_KEYS, TooManyValuesError, axis_label, axis_values, format_value

PROGRESS_EVERY = 1000
"""Runs between two calls of a planning ``progress`` callback."""

PlanProgress = Callable[[int, int], None]
"""``progress(done, total)``: how many runs' configs are built."""


class SweepSpec(Model):
    """A sweep file, validated (unknown keys are errors)."""

    base: str
    name: PlainName | None = None
    description: str = ""
    mode: Literal["grid", "zip"] = "grid"
    fixed: dict[str, Any] = Field(default_factory=dict)
    vary: dict[str, Any]
    save_histories: list[int] | Literal["all"] = Field(default_factory=list)

    @field_validator("vary")
    @classmethod
    def _something_varies(cls, v: dict[str, Any]) -> dict[str, Any]:
        if not v:
            raise ValueError("nothing to vary (empty mapping)")
        return v


@dataclass(frozen=True)
class Axis:
    """One varied key and its values (numbers or strings)."""

    key: str
    values: tuple[Any, ...]
    spacing: str

    @property
    def label(self) -> str:
        return axis_label(self.key)


@dataclass(frozen=True)
class Plan:
    """A validated sweep: every run's config, built and checked before anything runs.

    ``configs[i]`` is run ``i``; ``points[i]`` its varied values (key -> value); ``meta`` the
    base case's law and flight condition (root attributes of the sweep file).
    """

    name: str
    description: str
    source: str
    base_path: Path
    base: Config
    spec_yaml: str
    mode: str
    axes: tuple[Axis, ...]
    points: tuple[dict[str, Any], ...]
    configs: tuple[Config, ...]
    histories: tuple[int, ...]
    meta: Mapping[str, Any] = field(default_factory=dict)

    @classmethod
    def build(cls, *, name: str, description: str, source: str, base_path: Path, base: Config, spec: Model,
              mode: str, axes: Sequence[Axis], points: Sequence[dict[str, Any]], configs: Sequence[Config],
              histories: Sequence[int] = (), law: str | None = None, **extra: Any) -> Plan:
        """The plan of the given runs (``configs[i]`` at ``points[i]``, validated by the
        caller); the sweep file's metadata come from the base case, ``law`` replaces its law's
        name (a campaign's several laws), ``extra`` are a subclass's fields."""
        case = build_case(base, str(base_path))
        ac = case.aircraft
        meta = {"law": law or case.law, "plant": base.plant, "flight_condition": ac.name,
                "flight_condition_label": ac.label, "approximate": bool(ac.approximate)}
        return cls(name=name, description=description, source=source, base_path=base_path, base=base,
                   spec_yaml=yaml.safe_dump(spec.model_dump(mode="json"), sort_keys=False), mode=mode,
                   axes=tuple(axes), points=tuple(points), configs=tuple(configs),
                   histories=tuple(histories), meta=meta, **extra)

    @property
    def n_runs(self) -> int:
        return len(self.configs)

    @property
    def shape(self) -> tuple[int, ...]:
        """Grid: one length per axis (run ``i`` is ``unravel_index(i, shape)``); zip: (n_runs,)."""
        return tuple(len(a.values) for a in self.axes) if self.mode == "grid" else (self.n_runs,)

    @property
    def base_yaml(self) -> str:
        return config_to_yaml(self.base)

    @property
    def fingerprint(self) -> str:
        """A hash of what the runs compute: the base config, the points, the kept histories,
        every run's config (a campaign's or a protocol's runs are not its base at its points:
        their axes are labels and indices) and the contents of the parameter files they read.
        A journal or a finished file belongs to this sweep only if the fingerprints agree."""
        h = hashlib.sha256(json.dumps({"base": self.base_yaml, "mode": self.mode,
                                       "axes": [[a.key, list(a.values)] for a in self.axes],
                                       "histories": list(self.histories)}, sort_keys=True).encode())
        for cfg in self.configs:  # 5 us a config
            h.update(cfg.model_dump_json().encode())
        for name in sorted({c.parameter_file for c in self.configs if c.parameter_file is not None}):
            try:
                h.update(Path(name).read_bytes())
            except OSError:  # the runs will say so
                h.update(f"unreadable {name}".encode())
        return h.hexdigest()[:32]

    def describe(self, index: int) -> str:
        """``gamma1=0.1, gamma2=1`` for run ``index``."""
        return ", ".join(f"{axis_label(k)}={format_value(v)}" for k, v in self.points[index].items())


def points_of(axes: Sequence[Axis], mode: str) -> tuple[dict[str, Any], ...]:
    """Every run's point: the cartesian product (grid, first axis slowest) or the pairs (zip)."""
    combos: Iterable[tuple[Any, ...]] = (itertools.product(*(a.values for a in axes)) if mode == "grid"
                                         else zip(*(a.values for a in axes), strict=True))
    return tuple({a.key: v for a, v in zip(axes, combo, strict=True)} for combo in combos)


def kept_histories(requested: Sequence[int] | Literal["all"], n_runs: int, source: str) -> tuple[int, ...]:
    """The run indices whose histories are kept; an index out of range is a :class:`SweepError`."""
    if requested == "all":
        return tuple(range(n_runs))
    bad = [i for i in requested if not 0 <= i < n_runs]
    if bad:
        raise SweepError(source, "save_histories", f"run index {bad[0]} out of range (0..{n_runs - 1})")
    return tuple(sorted(set(requested)))


def apply_fixed(base: Config, fixed: Mapping[str, Any], source: str, prefix: str,
                error: type[InputError] = SweepError) -> Config:
    """``base`` with every ``key: value`` of ``fixed`` set, one at a time, so that a refused
    value is reported as ``error`` naming ``source`` and ``<prefix><key>`` (a spec's ``fixed``,
    ``--set``)."""
    for key, value in fixed.items():
        try:
            base = base.with_updates({key: value}, source)
        except ConfigError as exc:
            raise error(source, f"{prefix}{key}", exc.reason) from None
    return base


def too_many_runs(count: int, limit: int, what: str = "runs") -> str:
    """The reason of a plan refused for its size."""
    return (f"{count} {what}, more than the limit of {limit} runs; raise it with --max-runs {count} "
            f"(max_runs={count} in the API)")


def check_size(count: int, limit: int | None, source: object, key: str, what: str = "runs") -> None:
    """Refuse (:class:`SweepError`) a plan of more than ``limit`` runs, before it is built."""
    if limit is not None and count > limit:
        raise SweepError(source, key, too_many_runs(count, limit, what))


def _axis(base: Config, key: str, raw: Any, src: str, where: str, limit: int | None = None) -> Axis:
    """The axis of ``key``, every value checked against the base config."""
    try:
        split_key(key)
        if key.split("[")[0] in ("name", "description"):
            raise ValueError("cannot vary the config's name or description")
        values, spacing = axis_values(raw, limit)
    except TooManyValuesError as exc:
        raise SweepError(src, where, too_many_runs(exc.count, exc.limit, "values")) from None
    except ValueError as exc:
        raise SweepError(src, where, str(exc)) from None
    for v in values:
        try:
            base.with_updates({key: v}, src)
        except ConfigError as exc:
            if exc.reason == "unknown key":
                raise SweepError(src, where, "unknown config key") from None
            raise SweepError(src, where, f"value {v!r}: {exc.reason}") from None
    return Axis(key, values, spacing)


def _build(spec: SweepSpec, source: str, base_path: Path,
           origins: Mapping[str, tuple[str, str]] | None = None,
           overrides: Mapping[str, Any] | None = None, max_runs: int | None = MAX_RUNS,
           progress: PlanProgress | None = None) -> Plan:
    """The plan of ``spec``; ``origins`` maps a vary key to the ``(source, key)`` errors name;
    ``overrides`` (``--set``) are applied after the spec's ``fixed`` and recorded in it; more
    than ``max_runs`` runs (None: no limit) are refused before any is built; ``progress(done,
    total)`` is called while the runs' configs are built."""
    origins = dict(origins or {})
    if not base_path.is_file():
        raise SweepError(source, "base", f"base config not found: {base_path}")
    base = apply_fixed(load_config(base_path), spec.fixed, source, "fixed.")
    if overrides:
        base = apply_fixed(base, overrides, "--set", "")
        spec = spec.model_copy(update={"fixed": {**spec.fixed, **overrides}})
    axes = [_axis(base, key, raw, *origins.get(key, (source, f"vary.{key}")), limit=max_runs)
            for key, raw in spec.vary.items()]
    if spec.mode == "zip" and len({len(a.values) for a in axes}) > 1:
        lens = ", ".join(f"{a.key}: {len(a.values)}" for a in axes)
        raise SweepError(source, "vary", f"zip mode needs equally many values per key ({lens})")
    n_runs = math.prod(len(a.values) for a in axes) if spec.mode == "grid" else len(axes[0].values)
    shape = " x ".join(str(len(a.values)) for a in axes)
    given = [origins[k][0] for k in spec.vary if k in origins]
    where = (" x ".join(given), None) if len(given) == len(axes) else (source, "vary")
    check_size(n_runs, max_runs, *where, f"runs ({spec.mode} of {shape})" if len(axes) > 1 else "runs")
    points = points_of(axes, spec.mode)
    name = spec.name or Path(source).stem
    configs = []
    for i, point in enumerate(points):
        try:
            configs.append(base.with_updates({**point, "name": f"{name}_run{i}"}, source))
        except ConfigError as exc:
            desc = ", ".join(f"{k}={v!r}" for k, v in point.items())
            raise SweepError(source, f"run {i} ({desc})", f"{exc.key}: {exc.reason}") from None
        if progress is not None and (i + 1) % PROGRESS_EVERY == 0:
            progress(i + 1, n_runs)
    if progress is not None:
        progress(n_runs, n_runs)
    return Plan.build(name=name, description=spec.description, source=source, base_path=base_path, base=base,
                      spec=spec, mode=spec.mode, axes=axes, points=points, configs=configs,
                      histories=kept_histories(spec.save_histories, len(configs), source))


def load_spec(path: str | Path, save_histories: list[int] | Literal["all"] | None = None,
              overrides: Mapping[str, Any] | None = None, max_runs: int | None = MAX_RUNS,
              progress: PlanProgress | None = None) -> Plan:
    """Read, validate and plan a sweep file; ``save_histories`` overrides the file's and
    ``overrides`` (dotted key -> value) are applied to every run after its ``fixed``. A plan
    of more than ``max_runs`` runs (default :data:`MAX_RUNS`; None: no limit) is refused
    before it is built; ``progress(done, total)`` follows the building of the runs."""
    p = path_argument(path, "path", "load_spec")
    data = read_yaml(p, SweepError, what="a sweep spec")
    if save_histories is not None:
        data = {**data, "save_histories": save_histories}
    spec = validate(SweepSpec, data, str(p), SweepError)
    base = Path(spec.base)
    return _build(spec, str(p), base if base.is_absolute() else p.parent / base, overrides=overrides,
                  max_runs=max_runs, progress=progress)


def gamma_plan(base_config: str | Path, gammas: Mapping[int, str | None], name: str | None = None,
               save_histories: list[int] | Literal["all"] | None = None,
               overrides: Mapping[str, Any] | None = None, max_runs: int | None = MAX_RUNS,
               progress: PlanProgress | None = None) -> Plan:
    """The plan of ``rcsim sweep gamma``: ``gammas`` maps i (1, 2, 3) to the values of
    gamma_i as text (``0.1:100:log:9``, ``0.1,1,10`` or one value); None keeps the base's.
    ``overrides`` (dotted key -> value) are applied to every run; ``max_runs`` and
    ``progress`` as for :func:`load_spec`."""
    base_path = path_argument(base_config, "base_config", "gamma_plan")
    type_argument(gammas, Mapping, "gammas", "gamma_plan", 'a mapping such as {1: "0.1:100:log:9", 2: None}')
    vary = {GAMMA_KEYS[i]: text for i, text in sorted(gammas.items()) if text is not None}
    if not vary:
        raise SweepError("rcsim sweep gamma", None, "give at least one of --gamma1, --gamma2, --gamma3")
    controller = load_config(base_path).controller
    if "gamma" not in type(controller).model_fields:
        raise SweepError(base_path, "controller.law", f"law {controller.law} has no gamma; vary its "
                         "parameters with a sweep spec instead")
    origins = {GAMMA_KEYS[i]: (f"--gamma{i}", GAMMA_KEYS[i]) for i in gammas}
    spec = SweepSpec(base=str(base_path.resolve()), name=name or f"{base_path.stem}_gamma", vary=vary,
                     save_histories=save_histories or [])
    return _build(spec, str(base_path), base_path, origins, overrides, max_runs=max_runs, progress=progress)


def default_sweep_output(plan: Plan, results_dir: str | Path = "results") -> Path:
    """``results/sweep_<name>.h5``."""
    return Path(results_dir) / f"sweep_{plan.name}.h5"


__all__ = ["MAX_RUNS", "Axis", "Plan", "apply_fixed", "PlanProgress", "SweepSpec", "check_size",
           "default_sweep_output", "gamma_plan", "kept_histories", "load_spec", "points_of", "too_many_runs"]
