"""Hardware profiles: an ``actuators`` block laid over any config (``--profile`` of ``run``,
``sweep``, ``campaign``, ``tune``, ``margins``, ``frontier``).

A profile file (YAML, validated; unknown keys are errors)::

    name: realistic
    description: "..."
    actuators:                  # any keys of a config's actuators block (docs/actuators.md)
      sample_rate_hz: 100.0
      lag_s: [0.0495, 0.0495, 0.0495]
      ...

:func:`apply_profile` sets each given key of the profile's ``actuators`` in the config (the
keys the profile does not name keep the config's values), then validates the result: a profile
that makes a config invalid is that config's error, naming the profile. ``lag_s`` and
``bandwidth_radps`` exclude each other: a profile giving one removes the config's other.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pydantic import Field, field_validator, model_validator

from ..base.errors import ConfigError, InputError
from ..base.schema import Model
from ..base.validation import path_argument, validate
from ..base.yamlio import read_yaml
from .config import Actuators, Config


class ProfileError(InputError):
    """An invalid profile file, or a config the profile makes invalid."""


class Profile(Model):
    """A profile file, validated: the ``actuators`` keys it sets (only those)."""

    name: str | None = None
    description: str = ""
    actuators: dict[str, Any] = Field(min_length=1)

    @model_validator(mode="before")
    @classmethod
    def _known_actuator_keys(cls, data: Any) -> Any:
        given = data.get("actuators") if isinstance(data, dict) else None
        if not isinstance(given, dict):
            return data  # the field's own validation says what is wrong
        unknown = sorted(map(str, set(given) - set(Actuators.model_fields)))
        if unknown:
            known = ", ".join(Actuators.model_fields)
            raise ValueError(f"actuators.{unknown[0]}: unknown key (known: {known})")
        return data

    @field_validator("actuators")
    @classmethod
    def _valid_actuators(cls, v: dict[str, Any]) -> dict[str, Any]:
        # On its own, too: a profile is a whole hardware. Validated here, in the field's validator,
        # its errors are located under ``actuators`` (actuators.bandwidth_radps.1), as in a config.
        Actuators.model_validate(v)
        return v


def load_profile(path: str | Path) -> tuple[Profile, str]:
    """Read and validate a profile file: ``(profile, its path as text)``."""
    p = path_argument(path, "path", "load_profile")
    return validate(Profile, read_yaml(p, ProfileError, what="a profile file"), str(p), ProfileError), str(p)


def apply_profile(cfg: Config, profile: Profile, source: str = "<profile>") -> Config:
    """``cfg`` with the profile's actuator keys set (module docstring)."""
    current = cfg.actuators.model_dump(exclude_none=True)
    given = dict(profile.actuators)
    if "lag_s" in given:
        current.pop("bandwidth_radps", None)
        current.pop("damping", None)
    if "bandwidth_radps" in given:
        current.pop("lag_s", None)
    try:
        return cfg.with_updates({"actuators": {**current, **given}}, source)
    except ConfigError as exc:
        raise ProfileError(source, exc.key, f"applied to {cfg.name or 'the config'}: {exc.reason}") from None


ACTUATOR_ORDER = ("sample_rate_hz", "damping", "bandwidth_radps", "lag_s", "delay_pade_order", "delay_s",
                  "position_limit_deg", "rate_limit_degps", "noise")


def profile_overrides(profile: Profile) -> dict[str, Any]:
    """The profile as dotted-key overrides (``--set``'s form: ``{"actuators.sample_rate_hz":
    100.0, ...}``), for the commands that apply overrides to every run (sweep, campaign, tune);
    ``lag_s`` and ``bandwidth_radps`` clear each other (module docstring)."""
    given = profile.actuators
    out: dict[str, Any] = {}
    if "lag_s" in given:
        out["actuators.bandwidth_radps"] = None
    if "bandwidth_radps" in given:
        out["actuators.lag_s"] = None
    # in an order in which every intermediate config is valid (overrides apply one at a time)
    order = [k for k in ACTUATOR_ORDER if k in given] + [k for k in given if k not in ACTUATOR_ORDER]
    out.update({f"actuators.{k}": given[k] for k in order})
    return out


def profiled(cfg: Config, profile: tuple[Profile, str] | None) -> Config:
    """``cfg`` under ``profile`` (a :func:`load_profile` result), or ``cfg`` if None."""
    return cfg if profile is None else apply_profile(cfg, profile[0], profile[1])


__all__ = ["Profile", "ProfileError", "apply_profile", "load_profile", "profile_overrides", "profiled"]
