"""Aircraft data: the coefficients of the full model (SPEC section 3) and their provenance.

An :class:`Aircraft` is a frozen, validated record. Its :attr:`Aircraft.coefficients` is a
:class:`Coefficients` named tuple (its fields are numbers, or CasADi symbols when the closed
loop is built). FC1 is read from ``rcsim/data/fc1.yaml``; FC2 is *derived* from FC1 by
:func:`derive_by_dynamic_pressure` following the rule stated in ``rcsim/data/fc2.yaml``.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace
from importlib import resources
from pathlib import Path
from typing import NamedTuple

from ..base.errors import ParameterFileError
from ..base.validation import path_argument, type_argument
from ..base.yamlio import parse_yaml, read_yaml

G0_FTPS2 = 32.174
"""Standard gravity, ft/s^2 (SPEC section 1)."""


class Coefficients(NamedTuple):
    """The 29 aerodynamic and inertia coefficients of Eq. (1) plus V (rad, rad/s, s, ft/s).

    Symbols as in the paper: ``mbar_*`` are its m-bar terms, ``m_alphadot`` < 0 for FC1.
    ``gV = g0/V`` and ``alpha0`` / ``theta0`` (rad) ride along because every model function
    needs them.
    """

    l_beta: float
    l_q: float
    l_r: float
    l_betaalpha: float
    l_ralpha: float
    l_p: float
    i1: float
    l_da: float
    l_alphada: float
    l_dr: float
    mbar_alpha: float
    mbar_q: float
    m_alphadot: float
    i2: float
    mbar_de: float
    n_beta: float
    n_r: float
    n_p: float
    n_palpha: float
    n_q: float
    i3: float
    n_da: float
    n_alphada: float
    n_dr: float
    z_alpha: float
    z_de: float
    y_beta: float
    y_da: float
    y_dr: float
    V: float
    gV: float
    alpha0: float
    theta0: float


COEFFICIENT_NAMES: tuple[str, ...] = Coefficients._fields[:29]
"""The coefficient keys a parameter file must give (everything but V, gV, alpha0, theta0)."""

# How each coefficient scales with flight condition at fixed non-dimensional derivatives
# (SPEC section 3): moment-per-inertia terms of angles and controls scale with qbar; rate
# terms (a derivative times b/2V or c/2V) with qbar/V; force terms (force over mass and speed,
# 1/s) with qbar/V = rho*V/2 by their definition (SPEC's literal text says rho; see fc2.yaml).
# mbar_alpha and mbar_q are composites, handled in derive_by_dynamic_pressure.
SCALES_WITH_QBAR = (
    "l_beta", "l_betaalpha", "l_da", "l_alphada", "l_dr", "mbar_de",
    "n_beta", "n_da", "n_alphada", "n_dr",
)
SCALES_WITH_QBAR_OVER_V = (
    "l_p", "l_q", "l_r", "l_ralpha", "n_p", "n_r", "n_palpha", "n_q", "m_alphadot",
)
FORCE_TERMS = ("z_alpha", "z_de", "y_beta", "y_da", "y_dr")
INERTIA_TERMS = ("i1", "i2", "i3")
FORCE_SCALINGS = ("rho_V", "rho")


@dataclass(frozen=True)
class Aircraft:
    """One flight condition: its coefficients, where they come from, and whether approximate.

    Raises ``ValueError`` (as :class:`~rcsim.base.errors.ParameterFileError`) if a coefficient is
    not finite or V is not positive. (Whether B has the SDU decomposition is a property of the
    controller's design, checked by :func:`rcsim.model.sdu.sdu`, not of the airframe.)
    """

    name: str
    description: str
    provenance: str
    approximate: bool
    coefficients: Coefficients
    source: str = "<memory>"
    perturbed: bool = False

    def __post_init__(self) -> None:
        c = self.coefficients
        if not c.V > 0:
            raise ParameterFileError(self.source, "V_ftps", f"must be > 0, got {c.V}")
        for key, value in c._asdict().items():
            if not math.isfinite(value):
                raise ParameterFileError(self.source, _FILE_KEY.get(key, key), f"must be finite, got {value}")

    @property
    def label(self) -> str:
        """Short name for titles; approximate data are marked as such."""
        tags = [t for t, on in (("approximate", self.approximate), ("perturbed", self.perturbed)) if on]
        return f"{self.name} ({', '.join(tags)})" if tags else self.name

    def with_coefficients(self, **changes: float) -> Aircraft:
        """A copy with some of the 29 coefficients replaced (perturbation studies); its label
        and provenance say so."""
        bad = sorted(set(changes) - set(COEFFICIENT_NAMES))
        if bad:
            raise ParameterFileError(self.source, bad[0], "unknown coefficient")
        if not changes:
            return self
        note = f"; coefficients overridden: {', '.join(sorted(changes))}"
        return replace(self, coefficients=self.coefficients._replace(**changes),
                       provenance=self.provenance + note, perturbed=True)


_FILE_KEY = {"V": "V_ftps", "gV": "V_ftps", "alpha0": "alpha0_deg", "theta0": "theta0_deg"}
"""The parameter-file key a derived :class:`Coefficients` field comes from (others: their own)."""


def _make_coefficients(values: dict[str, float], V: float, alpha0: float, theta0: float):
    return Coefficients(**values, V=V, gV=G0_FTPS2 / V, alpha0=alpha0, theta0=theta0)


def derive_by_dynamic_pressure(
    base: Coefficients,
    rho_from: float,
    rho_to: float,
    V_from: float,
    V_to: float,
    force_terms: str = "rho_V",
) -> dict[str, float]:
    """FC2 from FC1 by dynamic-pressure scaling with Mach-independent coefficients (SPEC 3).

    With ``kq = (rho_to V_to^2) / (rho_from V_from^2)`` and ``kr = kq V_from / V_to``:
    angle and control moment terms scale with ``kq``, rate terms with ``kr``, force terms with
    ``kr`` (``force_terms="rho_V"``, their dimensional definition) or ``rho_to/rho_from``
    (``"rho"``, SPEC's literal text); ``mbar_alpha = m_alpha + m_alphadot z_alpha`` and
    ``mbar_q = m_q + m_alphadot`` are split, their parts scaled, and recombined; the inertia
    ratios i1, i2, i3 are unchanged.
    """
    if force_terms not in FORCE_SCALINGS:
        raise ValueError(f"force_terms must be one of {FORCE_SCALINGS}, got {force_terms!r}")
    kq = (rho_to * V_to**2) / (rho_from * V_from**2)
    kr = kq * V_from / V_to
    kf = kr if force_terms == "rho_V" else rho_to / rho_from
    b = base._asdict()
    out: dict[str, float] = {}
    out.update({k: b[k] * kq for k in SCALES_WITH_QBAR})
    out.update({k: b[k] * kr for k in SCALES_WITH_QBAR_OVER_V})
    out.update({k: b[k] * kf for k in FORCE_TERMS})
    out.update({k: b[k] for k in INERTIA_TERMS})
    m_alpha = b["mbar_alpha"] - b["m_alphadot"] * b["z_alpha"]
    m_q = b["mbar_q"] - b["m_alphadot"]
    out["mbar_alpha"] = m_alpha * kq + out["m_alphadot"] * out["z_alpha"]
    out["mbar_q"] = m_q * kr + out["m_alphadot"]
    return {k: out[k] for k in COEFFICIENT_NAMES}


BUILTIN = ("fc1", "fc2")
"""Flight conditions shipped with rcsim."""

_FILE_KEYS = {
    "name", "description", "provenance", "approximate", "V_ftps", "alpha0_deg", "theta0_deg",
    "coefficients", "derived_from", "scaling",
}
_SCALING_KEYS = {"rho_from_slugft3", "rho_to_slugft3", "V_from_ftps", "V_to_ftps", "force_terms"}


def _number(source: str, key: str, value: object) -> float:
    """``value`` as a finite float; anything else is a :class:`ParameterFileError` on ``key``."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ParameterFileError(source, key, f"must be a number, got {value!r}")
    try:
        number = float(value)
    except OverflowError:  # an integer beyond the range of a double
        number = math.inf if value > 0 else -math.inf
    if not math.isfinite(number):
        raise ParameterFileError(source, key, f"must be finite, got {number}")
    return number


def _speed(source: str, key: str, value: float) -> float:
    """``value`` (ft/s, finite) if it is a usable airspeed: > 0, and g0/V finite."""
    if not value > 0:
        raise ParameterFileError(source, key, f"must be > 0, got {value}")
    if not math.isfinite(G0_FTPS2 / value):
        raise ParameterFileError(source, key, f"too small, got {value} (g0/V overflows)")
    return value


def _text(source: str, key: str, data: dict, default: str) -> str:
    """The string ``data[key]`` (``default`` if absent); any other type is refused."""
    value = data.get(key, default)
    if not isinstance(value, str):
        raise ParameterFileError(source, key, f"must be a string, got {value!r}")
    return value


def _from_mapping(data: dict, source: str, _depth: int = 0) -> Aircraft:
    unknown = sorted(set(data) - _FILE_KEYS)
    if unknown:
        raise ParameterFileError(source, unknown[0], "unknown key")
    V = _speed(source, "V_ftps", _number(source, "V_ftps", data["V_ftps"])) if "V_ftps" in data else None
    approximate = data.get("approximate", False)
    if not isinstance(approximate, bool):
        raise ParameterFileError(source, "approximate", f"must be true or false, got {approximate!r}")
    name = _text(source, "name", data, Path(source).stem)
    description = _text(source, "description", data, "")
    provenance = _text(source, "provenance", data, "user-supplied parameter file")
    alpha0 = math.radians(_number(source, "alpha0_deg", data.get("alpha0_deg", 1.5)))
    theta0 = math.radians(_number(source, "theta0_deg", data.get("theta0_deg", 0.0)))
    if "derived_from" in data:
        if _depth > 3:
            raise ParameterFileError(source, "derived_from", "derivation chain too deep")
        derived_from = data["derived_from"]
        if not isinstance(derived_from, str) or derived_from.lower() not in BUILTIN:
            known = ", ".join(BUILTIN)
            raise ParameterFileError(source, "derived_from",
                                     f"unknown flight condition {derived_from!r} (known: {known})")
        base = flight_condition(derived_from, _depth=_depth + 1)
        sc = data.get("scaling")
        if not isinstance(sc, dict):
            raise ParameterFileError(source, "scaling", "required with derived_from")
        bad = sorted(set(sc) - _SCALING_KEYS)
        if bad:
            raise ParameterFileError(source, f"scaling.{bad[0]}", "unknown key")
        nums = {}
        for k in ("rho_from_slugft3", "rho_to_slugft3", "V_from_ftps", "V_to_ftps"):
            if k not in sc:
                raise ParameterFileError(source, f"scaling.{k}", "missing")
            nums[k] = _number(source, f"scaling.{k}", sc[k])
            if nums[k] <= 0:
                raise ParameterFileError(source, f"scaling.{k}", "must be > 0")
        force = sc.get("force_terms", "rho_V")
        if force not in FORCE_SCALINGS:
            raise ParameterFileError(source, "scaling.force_terms", f"must be one of {FORCE_SCALINGS}")
        try:
            values = derive_by_dynamic_pressure(
                base.coefficients, nums["rho_from_slugft3"], nums["rho_to_slugft3"],
                nums["V_from_ftps"], nums["V_to_ftps"], force,
            )
        except (OverflowError, ZeroDivisionError):  # rho V^2 beyond the range of a double
            raise ParameterFileError(source, "scaling",
                                     "out of range: rho V^2 overflows or underflows") from None
        bad = [k for k, v in values.items() if not math.isfinite(v)]
        if bad:
            raise ParameterFileError(source, "scaling", f"out of range: the derived coefficient {bad[0]} "
                                     f"is {values[bad[0]]}")
        V = _speed(source, "scaling.V_to_ftps", nums["V_to_ftps"]) if V is None else V
        approximate = True
    else:
        coeffs = data.get("coefficients")
        if not isinstance(coeffs, dict):
            raise ParameterFileError(source, "coefficients", "missing or not a mapping")
        for k in COEFFICIENT_NAMES:
            if k not in coeffs:
                raise ParameterFileError(source, f"coefficients.{k}", "missing coefficient")
        extra = sorted(set(coeffs) - set(COEFFICIENT_NAMES))
        if extra:
            raise ParameterFileError(source, f"coefficients.{extra[0]}", "unknown coefficient")
        values = {k: _number(source, f"coefficients.{k}", coeffs[k]) for k in COEFFICIENT_NAMES}
        if V is None:
            raise ParameterFileError(source, "V_ftps", "missing")
    return Aircraft(
        name=name,
        description=description,
        provenance=provenance,
        approximate=approximate,
        coefficients=_make_coefficients(values, V, alpha0, theta0),
        source=source,
    )


def flight_condition(name: str, _depth: int = 0) -> Aircraft:
    """A built-in flight condition by name (``"fc1"`` or ``"fc2"``)."""
    key = type_argument(name, str, "name", "flight_condition",
                        "a flight condition's name ('fc1' or 'fc2')").lower()
    if key in BUILTIN:
        return _builtin(key, _depth)
    raise ParameterFileError(name, None, f"unknown flight condition (known: {', '.join(BUILTIN)})")


@functools.cache
def _builtin(key: str, _depth: int) -> Aircraft:
    """Parse a packaged flight condition once per process (an Aircraft is immutable)."""
    source = f"rcsim/data/{key}.yaml"
    data = parse_yaml(resources.files("rcsim").joinpath("data", f"{key}.yaml").read_text(), source,
                      ParameterFileError)
    return _from_mapping(data, source, _depth)


def load_parameter_file(path: Path | str) -> Aircraft:
    """Read a user's aircraft parameter file (same format as ``rcsim/data/fc1.yaml``)."""
    p = path_argument(path, "path", "load_parameter_file")
    return _from_mapping(read_yaml(p, ParameterFileError, what="a parameter file"), str(p))


class Known(NamedTuple):
    """What the controllers know of the airframe: the constants of the known functions
    f10, f11, G1 and the regressor structure of f2 (SPEC sections 4, 9). No coefficient."""

    gV: float
    alpha0: float
    theta0: float


def resolve_aircraft(ref) -> Aircraft:
    """The :class:`Aircraft` a reference names: anything with ``flight_condition`` (a
    built-in name or None) and ``parameter_file`` (a path or None), exactly one set."""
    if ref.flight_condition is not None:
        return flight_condition(ref.flight_condition)
    return load_parameter_file(ref.parameter_file)


def flown_aircraft(cfg) -> Aircraft:
    """The aircraft a config flies: :func:`resolve_aircraft`'s with the config's
    ``coefficient_overrides`` applied (what a campaign's draw scales)."""
    return resolve_aircraft(cfg).with_coefficients(**cfg.coefficient_overrides)


def known_of(c: Coefficients) -> Known:
    """The :class:`Known` part of a coefficient set (``g0/V``, ``alpha0``, ``theta0``)."""
    return Known(gV=c.gV, alpha0=c.alpha0, theta0=c.theta0)
