"""The result of one simulation: a frozen record of named, unit-tagged time histories.

Like python-control's ``TimeResponseData``, it states its array layout: every signal is an
array whose first axis is time (``N`` samples at ``t``); a signal of several columns has a
second axis, its columns named in :attr:`Result.columns`. Each signal carries its
:class:`~rcsim.model.layout.SignalSpec` (units, :class:`~rcsim.model.layout.Role`, what it
refers to), so that plots and metrics choose signals by role, not by name. Angles are in rad,
rates in rad/s. Results do not plot and do not write themselves: see :mod:`rcsim.io.store`
and :mod:`rcsim.plotting.runs`.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

import numpy as np

from ..model.layout import Role, SignalSpec
from .config import config_to_yaml


class Status(Enum):
    """How a run ended."""

    COMPLETED = "completed"
    LEFT_REGION = "left_region"
    FAILED = "failed"

    @property
    def advice(self) -> str:
        """What to try next."""
        return {
            Status.COMPLETED: "",
            Status.LEFT_REGION: (
                "the state left the model's region (docs/model.md, section 2.2); shorten the run, soften the "
                "maneuver, or relax region.theta_max_deg / region.det_G1_min"
            ),
            Status.FAILED: (
                "the integrator or the law failed; try a tighter solver.rtol, the other SUNDIALS "
                "method (solver.method: idas) or a larger solver.max_steps; the discontinuous "
                "switching: sgn needs actuators.sample_rate_hz (or use sat)"
            ),
        }[self]


@dataclass(frozen=True)
class Result:
    """One run: signals, how it ended, the resolved config and true analysis values.

    ``signals`` maps names to arrays (N,) or (N, k) (``t`` the times);
    ``status``/``status_detail`` say how and when the run ended (``t_stop``);
    ``attrs`` holds run metadata and the true analysis values (``w_a_true``, ``u_s1_true``,
    ``S``, ``Ds``, ``Us``); ``stats`` solver statistics (``nsteps``, ``nfev``, ``njev``, ...,
    ``wall_s``: docs/solvers.md, "Statistics").
    """

    name: str
    status: Status
    status_detail: str
    t_stop: float
    signals: Mapping[str, np.ndarray]
    config_text: str | None = None
    """The resolved config as YAML, when it came from a file (:func:`rcsim.io.store.read_result`)."""
    config: Any = None
    """The resolved :class:`rcsim.io.config.Config`, for a result simulated in this process."""
    attrs: Mapping[str, Any] = field(default_factory=dict)
    stats: Mapping[str, float] = field(default_factory=dict)
    units: Mapping[str, str] = field(default_factory=dict)
    """Unit of each signal."""
    columns: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    """The names of the columns of each (N, k) signal, e.g. ``delta_cmd``:
    ``(delta_a, delta_r, delta_e)``."""
    specs: Mapping[str, SignalSpec] = field(default_factory=dict)
    """What each signal is (:class:`~rcsim.model.layout.SignalSpec`, with its role)."""
    true_values: Mapping[str, Any] = field(default_factory=dict)
    """The true value of each estimate signal that has one (a number or an array of its
    columns)."""

    def with_role(self, role: Role) -> list[SignalSpec]:
        """The specs of the signals of ``role``, in recording order."""
        return [s for s in self.specs.values() if s.role is role]

    def reference_of(self, name: str) -> np.ndarray | None:
        """The reference signal of the plant signal ``name`` (a column of the signal of role
        reference whose ``of`` names it), or None."""
        for s in self.with_role(Role.REFERENCE):
            if name in s.of:
                v = np.asarray(self.signals[s.name])
                return v if v.ndim == 1 else v[:, s.of.index(name)]
        return None

    @functools.cached_property
    def config_yaml(self) -> str:
        """The resolved config (every default filled in) as YAML; rendered on first use, so
        that sweep runs, which never store it, do not pay for it."""
        if self.config_text is not None:
            return self.config_text
        return config_to_yaml(self.config) if self.config is not None else ""

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.signals[name]
        except (KeyError, TypeError):
            known = ", ".join(self.signals)
            raise KeyError(f"{self.name} has no signal {name!r} (signals: {known})") from None

    @property
    def t(self) -> np.ndarray:
        return self.signals["t"]

    @property
    def success(self) -> bool:
        return self.status is Status.COMPLETED

    @property
    def law(self) -> str:
        return str(self.attrs.get("law", ""))

    def summary(self) -> dict[str, float]:
        """Key numbers in degrees and deg/s: final phi and alpha, peak |beta|, peak rates and
        peak deflections (signed: the value of largest magnitude)."""
        deg = np.degrees
        s = self.signals
        out = {
            "t_stop_s": float(self.t_stop),
            "phi_final_deg": float(deg(s["phi"][-1])),
            "alpha_final_deg": float(deg(s["alpha"][-1])),
            "beta_peak_abs_deg": float(deg(np.max(np.abs(s["beta"])))),
        }
        for k in ("p", "q", "r", "delta_a", "delta_r", "delta_e"):
            v = s[k]
            unit = "degps" if k in ("p", "q", "r") else "deg"
            out[f"{k}_peak_{unit}"] = float(deg(v[np.argmax(np.abs(v))]))
        return out
