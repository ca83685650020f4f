"""A tuning file -> one sweep plan per law (and one more per law whose match sweeps extra keys),
every run's config validated before anything runs.

:func:`load_tuning` reads a tuning file; :func:`config_tuning` makes the tuning of one config
from ``--over KEY=RANGE`` options, with the default procedure.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ...base.dotted import get_dotted, split_key
from ...base.errors import ConfigError
from ...base.validation import validate
from ...base.yamlio import read_yaml
from ...io.config import Config, load_config
from ..sweeps.plan import Axis, Plan, apply_fixed, points_of
from ..sweeps.values import axis_values
from .spec import LABEL, LawTuning, Match, TuningError, TuningSpec

STRUCTURE = ("C1", "C2", "K0", "Gamma1", "gamma", "eps_radps", "switching", "Gamma_lambda2")
"""Controller keys the report lists as held fixed when they are not free (the structural design)."""


@dataclass(frozen=True)
class LawPlan:
    """One law's tuning: its label, base config (after ``fixed``, the tuning's fixed keys and
    ``--set`` overrides), the plan of its free gains and, with a match that sweeps extra keys,
    the plan of the free gains x those keys."""

    label: str
    base_path: Path
    base: Config
    fixed: Mapping[str, Any]
    spec: LawTuning
    free: tuple[Axis, ...]
    plan: Plan
    matched: Plan | None

    @property
    def match(self) -> Match | None:
        return self.spec.match

    def fixed_structure(self) -> dict[str, Any]:
        """The controller's structural keys that are not free, with their values."""
        ctl = self.base.controller.model_dump(mode="json")
        tuned = {split_key(a.key)[1] for a in self.free if split_key(a.key)[0] == "controller"}
        return {k: ctl[k] for k in STRUCTURE if k in ctl and k not in tuned}


def expand(base: Config, key: str, value: Any) -> Any:
    """``value`` as ``key`` takes it: a number for a list-valued key fills every entry."""
    current = get_dotted(base.model_dump(), key, None)
    if isinstance(current, list) and not isinstance(value, list | str):
        return [value] * len(current)
    return value


def _axis(base: Config, key: str, raw: Any, source: str, where: str) -> Axis:
    try:
        split_key(key)
        if key.split("[")[0].split(".")[0] in ("name", "description"):
            raise ValueError("cannot tune the config's name or description")
        values, spacing = axis_values(raw)
    except ValueError as exc:
        raise TuningError(source, where, str(exc)) from None
    for v in values:
        try:
            base.with_updates({key: expand(base, key, v)}, source)
        except ConfigError as exc:
            if exc.reason == "unknown key":
                raise TuningError(source, where, "unknown config key") from None
            raise TuningError(source, where, f"value {v!r}: {exc.reason}") from None
    return Axis(key, values, spacing)


def _plan(name: str, label: str, source: str, base_path: Path, base: Config, spec: LawTuning,
          axes: Sequence[Axis]) -> Plan:
    points = points_of(axes, "grid")
    configs = []
    for i, point in enumerate(points):
        updates = {k: expand(base, k, v) for k, v in point.items()}
        try:
            configs.append(base.with_updates({**updates, "name": f"{name}_run{i}"}, source))
        except ConfigError as exc:
            desc = ", ".join(f"{k}={v!r}" for k, v in point.items())
            raise TuningError(source, f"laws.{label} (point {i}: {desc})",
                              f"{exc.key}: {exc.reason}") from None
    return Plan.build(name=name, description=f"tuning of {label}: {base_path.name}", source=source,
                      base_path=base_path, base=base, spec=spec, mode="grid", axes=axes, points=points,
                      configs=configs)


def load_base(source: str, label: str, base_path: Path, fixed: Mapping[str, Any],
              overrides: Mapping[str, Any] | None) -> Config:
    """Law ``label``'s base config at ``base_path`` with the tuning file's ``fixed`` settings and
    then the ``--set`` ``overrides`` laid over it; errors are :class:`TuningError` naming
    ``source`` and ``laws.<label>.base``, ``fixed.<key>`` or the ``--set`` key."""
    if not base_path.is_file():
        raise TuningError(source, f"laws.{label}.base", f"base config not found: {base_path}")
    try:
        base = load_config(base_path)
    except ConfigError as exc:
        raise TuningError(source, f"laws.{label}.base", str(exc)) from None
    base = apply_fixed(base, fixed, source, "fixed.", TuningError)
    return apply_fixed(base, overrides, "--set", "", TuningError) if overrides else base


def plan_tuning(spec: TuningSpec, source: str, here: Path, overrides: Mapping[str, Any] | None = None
                ) -> tuple[LawPlan, ...]:
    """Every law's plans; base configs relative to ``here``; ``overrides`` (``--set``) after
    the spec's ``fixed``. References come before the laws matched to them."""
    name = spec.name or Path(source).stem
    out = []
    order = sorted(spec.laws.items(), key=lambda kv: kv[1].match is not None)
    for label, law in order:
        base_path = Path(os.path.normpath(law.base if Path(law.base).is_absolute() else here / law.base))
        base = load_base(source, label, base_path, spec.fixed, overrides)
        free = tuple(_axis(base, k, raw, source, f"laws.{label}.free.{k}") for k, raw in law.free.items())
        plan = _plan(f"{name}_{label}", label, source, base_path, base, law, free)
        matched = None
        if law.match is not None and law.match.vary:
            extra = tuple(_axis(base, k, raw, source, f"laws.{label}.match.vary.{k}")
                          for k, raw in law.match.vary.items())
            matched = _plan(f"{name}_{label}_matched", label, source, base_path, base, law, free + extra)
        out.append(LawPlan(label=label, base_path=base_path, base=base,
                           fixed={**spec.fixed, **(overrides or {})}, spec=law, free=free, plan=plan,
                           matched=matched))
    return tuple(out)


def read_tuning(path: str | Path) -> TuningSpec:
    """Read and validate a tuning file (no plans)."""
    p = Path(path)
    return validate(TuningSpec, read_yaml(p, TuningError, what="a tuning file"), str(p), TuningError)


def load_tuning(path: str | Path, overrides: Mapping[str, Any] | None = None
                ) -> tuple[TuningSpec, tuple[LawPlan, ...]]:
    """Read, validate and plan a tuning file."""
    p = Path(path)
    spec = read_tuning(p)
    return spec, plan_tuning(spec, str(p), p.parent, overrides)


def parse_over(items: Sequence[str]) -> dict[str, str]:
    """``--over KEY=VALUES`` options -> ``{key: values text}`` (the sweep value grammar)."""
    out: dict[str, str] = {}
    for item in items:
        key, sep, text = item.partition("=")
        if not sep or not key.strip() or not text.strip():
            raise TuningError("--over", None,
                              f"expected KEY=VALUES such as controller.K=1:1000:log:7, got {item!r}")
        if key.strip() in out:
            raise TuningError("--over", key.strip(), "given twice")
        out[key.strip()] = text.strip()
    return out


def config_tuning(config: str | Path, over: Mapping[str, str], overrides: Mapping[str, Any] | None = None
                  ) -> tuple[TuningSpec, tuple[LawPlan, ...]]:
    """The tuning of one config over ``over`` (key -> values text) with the default procedure;
    the law's label is the config's stem."""
    p = Path(config)
    if not over:
        raise TuningError("--over", None, "give the free gains: --over KEY=VALUES (repeatable)")
    load_config(p)  # a bad config is the config's error, not the tuning's
    label = p.stem if LABEL.match(p.stem) else "law"
    spec = TuningSpec(name=p.stem, description=f"tuning of {p.name}", laws={
        label: LawTuning(base=str(p.resolve()), free=dict(over))})
    origins = {k: f"--over {k}" for k in over}
    try:
        return spec, plan_tuning(spec, str(p), p.parent, overrides)
    except TuningError as exc:
        key = (exc.key or "").removeprefix(f"laws.{label}.free.")
        if key in origins:
            raise TuningError("--over", key, exc.reason) from None
        raise


__all__ = ["STRUCTURE", "LawPlan", "config_tuning", "expand", "load_tuning", "parse_over", "plan_tuning",
           "read_tuning"]
