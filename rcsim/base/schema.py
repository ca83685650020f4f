"""The one pydantic base of rcsim's validated inputs, and the field types they share.

Every input model (experiment configs, the laws' controller blocks, sweep specs, campaign
files) derives from :class:`Model`: unknown keys are errors, types are strict (a string is
not a number), values are frozen, and every float is finite unless a field says otherwise.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import AfterValidator, BaseModel, ConfigDict, Field, model_validator

Float = Annotated[float, Field(allow_inf_nan=False)]
"""A finite float."""
PosFloat = Annotated[float, Field(gt=0.0, allow_inf_nan=False)]
"""A finite float > 0."""
NonNegFloat = Annotated[float, Field(ge=0.0, allow_inf_nan=False)]
"""A finite float >= 0."""
Vec3Pos = Annotated[list[PosFloat], Field(min_length=3, max_length=3)]
Vec2Pos = Annotated[list[PosFloat], Field(min_length=2, max_length=2)]


def _plain_name(name: str) -> str:
    if not name or name in (".", "..") or any(c in name for c in "/\\\0"):
        raise ValueError("must be a plain name (it names output files): no '/', '\\', '.' or '..'")
    return name


PlainName = Annotated[str, AfterValidator(_plain_name)]
"""A name that output files are named after (``results/sweep_<name>.h5``): no path separator,
not ``.`` or ``..``."""
Sign = Literal[-1, 1]
FlightCondition = Literal["fc1", "fc2"]


class Model(BaseModel):
    """Base of every validated input: extra keys forbidden, strict types, frozen, finite floats."""

    model_config = ConfigDict(extra="forbid", strict=True, frozen=True, allow_inf_nan=False)


class AircraftRef(Model):
    """An aircraft: a built-in flight condition or a parameter file (exactly one)."""

    flight_condition: FlightCondition | None = None
    parameter_file: str | None = None

    @model_validator(mode="after")
    def _exactly_one(self) -> AircraftRef:
        if (self.flight_condition is None) == (self.parameter_file is None):
            raise ValueError("give exactly one of flight_condition or parameter_file")
        return self


class Nominal(AircraftRef):
    """A nominal airframe the designer believes in: a law's nominal parameters or initial
    estimates are ``scale`` times this airframe's true values."""

    scale: Float = 1.0


__all__ = [
    "AircraftRef",
    "FlightCondition",
    "Float",
    "Model",
    "NonNegFloat",
    "Nominal",
    "PosFloat",
    "Sign",
    "Vec2Pos",
    "Vec3Pos",
]
