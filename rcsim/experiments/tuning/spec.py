"""Tuning files: which laws, their free gains and ranges, one procedure for all (validated).

A tuning file (YAML; every key but ``laws`` optional, the procedure's defaults are
:mod:`.select`'s)::

    name: fc1_tuning
    description: "..."
    fixed: {duration_s: 10.0}            # config keys set for every law (before the free gains)
    objective: {worst_of: [phi_err_peak_deg, alpha_err_peak_deg, beta_peak_abs_deg]}
    constraints:
      - {worst_of: [delta_a_peak_abs_deg, delta_r_peak_abs_deg, delta_e_peak_abs_deg], max: 30.0}
      - {worst_of: [tv_delta_deg], max: 80.0}
    near_optimal: 0.01                   # within 1 % of the best objective: equally good
    prefer: [stiffness_per_s, tv_delta_deg]   # ... then the gentlest
    laws:
      avsc:
        base: ../configs/fc1_avsc.yaml   # relative to this file
        free: {controller.K: 0.01:1000:log:11}     # the sweep value grammar
        description: "AVSC at FC1, tuned"        # of the tuned config (default: the base's)
      vsc_nominal:
        base: ../configs/fc1_vsc_nominal.yaml
        free: {controller.K: 0.1:100000:log:25}
        match: {reference: avsc, factor: 1.5}      # also: the best point at avsc's z2-loop bandwidth
      adaptive_inverse:
        base: ../configs/fc1_adaptive_inverse.yaml
        free: {controller.Gamma_w: 1e-6:10:log:15, controller.Gamma_B: 1e-5:10:log:13}
        match: {reference: adaptive, factor: 1.5, vary: {controller.C2: 4:1024:log:9}}

A free key whose config value is a list takes the swept value in every entry (``controller.K``
= k [1, 1, 1]); ``controller.K[0]`` tunes one entry. ``match`` asks for a second choice: the best
point whose ``stiffness_per_s`` (the z2 loop's bandwidth at t = 0) is within ``factor`` of the
reference law's chosen point's; ``match.vary`` names keys swept only for that choice (the key
that sets the bandwidth when the free gains cannot), on a grid with the free gains.
"""

from __future__ import annotations

import re
from typing import Any

from pydantic import Field, field_validator, model_validator

from ...base.errors import InputError
from ...base.schema import Model, PlainName
from .select import Procedure

LABEL = re.compile(r"^[A-Za-z][A-Za-z0-9_-]*$")


class TuningError(InputError):
    """An invalid tuning file or ``rcsim tune`` option."""


class Match(Model):
    """A second choice at the reference law's z2-loop bandwidth."""

    reference: str
    factor: float = Field(1.5, gt=1.0, allow_inf_nan=False)
    vary: dict[str, Any] = Field(default_factory=dict)


class LawTuning(Model):
    """One law: its base config, its free gains and their values, an optional match, and the
    tuned config's description (default: the base's)."""

    base: str
    free: dict[str, Any]
    match: Match | None = None
    description: str | None = None

    @field_validator("free")
    @classmethod
    def _something_free(cls, v: dict[str, Any]) -> dict[str, Any]:
        if not v:
            raise ValueError("no free gains (empty mapping)")
        return v

    @model_validator(mode="after")
    def _disjoint(self) -> LawTuning:
        if self.match is not None:
            both = sorted(set(self.free) & set(self.match.vary))
            if both:
                raise ValueError(f"match.vary: {both[0]} is already a free gain")
        return self


class TuningSpec(Procedure):
    """A tuning file, validated (unknown keys are errors)."""

    name: PlainName | None = None
    description: str = ""
    fixed: dict[str, Any] = Field(default_factory=dict)
    laws: dict[str, LawTuning] = Field(min_length=1)

    @field_validator("laws")
    @classmethod
    def _labels(cls, v: dict[str, LawTuning]) -> dict[str, LawTuning]:
        for label, law in v.items():
            if not LABEL.match(label):
                raise ValueError(f"{label}: a law's label must be a name (letters, digits, _ and -)")
            if law.match is None:
                continue
            ref = law.match.reference
            if ref == label:
                raise ValueError(f"{label}.match.reference: a law cannot be its own reference")
            if ref not in v:
                raise ValueError(f"{label}.match.reference: unknown law {ref!r} (known: {', '.join(v)})")
            if v[ref].match is not None:
                raise ValueError(f"{label}.match.reference: {ref} is matched itself; a reference must not be")
        return v

    def procedure(self) -> Procedure:
        """The procedure part (objective, constraints, rule among equals)."""
        return Procedure(objective=self.objective, constraints=self.constraints,
                         near_optimal=self.near_optimal, prefer=self.prefer)


__all__ = ["LABEL", "LawTuning", "Match", "TuningError", "TuningSpec"]
