"""The selection step of a tuning: a landscape (every grid point's quantities), one objective,
constraints -> the chosen point. Pure: no runs, no files.

A *measure* is the worst (largest) of one or more quantities: a metric of
:data:`rcsim.sim.metrics.METRICS` or ``stiffness_per_s`` (the largest |eigenvalue| of the
closed loop's Jacobian at t = 0). The objective is a measure to minimise; a constraint bounds a
measure from above (``max``) and/or below (``min``). :func:`select`:

1. feasible = the run completed, every constraint holds and the objective is finite;
2. ``J*`` = the smallest objective of a feasible point; the *near-optimal* points are the
   feasible ones with ``J <= J* + near_optimal |J*|``;
3. the chosen point is the near-optimal one that is smallest in the ``prefer`` quantities
   (lexicographically, each to :data:`PREFER_DIGITS` significant digits; then the objective,
   then the index): the gentlest of the equally good;
4. the runner-up is the next in that ranking (the other near-optimal points, then the rest of
   the feasible ones by objective).

No feasible point is a :class:`NoFeasiblePointError` naming the least-violating point.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from pydantic import Field, model_validator

from ...base.errors import RcsimError
from ...base.schema import Float, Model, NonNegFloat
from ...sim.metrics import METRICS

STIFFNESS = "stiffness_per_s"
QUANTITIES: tuple[str, ...] = (*METRICS, STIFFNESS)
"""What a measure may name: every run metric, and the closed loop's stiffness at t = 0."""
Quantity = Literal[QUANTITIES]  # type: ignore[valid-type]

TRACKING = ("phi_err_peak_deg", "alpha_err_peak_deg", "beta_peak_abs_deg")
"""The campaign's tracking measure (:data:`rcsim.experiments.campaign.TRACKING`)."""
DEFLECTIONS = ("delta_a_peak_abs_deg", "delta_r_peak_abs_deg", "delta_e_peak_abs_deg")


class NoFeasiblePointError(RcsimError):
    """No point of a landscape satisfies the constraints (exit code 1: the sweep ran)."""


class Measure(Model):
    """The worst (largest) of ``worst_of`` at each point; ``name`` labels it in reports."""

    worst_of: list[Quantity] = Field(min_length=1)  # type: ignore[valid-type]
    name: str | None = None

    @property
    def label(self) -> str:
        if self.name:
            return self.name
        return self.worst_of[0] if len(self.worst_of) == 1 else f"max({', '.join(self.worst_of)})"

    @property
    def definition(self) -> str:
        """``name = max(a, b)``, or the quantity."""
        full = self.worst_of[0] if len(self.worst_of) == 1 else f"max({', '.join(self.worst_of)})"
        return f"{self.name} = {full}" if self.name and self.name != full else full

    def of(self, values: Mapping[str, np.ndarray]) -> np.ndarray:
        """The measure at every point (NaN where any of its quantities is NaN)."""
        stack = np.vstack([np.asarray(values[q], dtype=float) for q in self.worst_of])
        out = np.max(stack, axis=0)
        out[np.any(np.isnan(stack), axis=0)] = np.nan
        return out


class Constraint(Measure):
    """``min <= measure <= max`` (either bound may be omitted, not both); ``why`` is stated in
    the report."""

    max: Float | None = None
    min: Float | None = None
    why: str = ""

    @model_validator(mode="after")
    def _a_bound(self) -> Constraint:
        if self.max is None and self.min is None:
            raise ValueError("give max, min or both")
        if self.max is not None and self.min is not None and self.min > self.max:
            raise ValueError("min exceeds max")
        return self

    @property
    def text(self) -> str:
        """``label <= max`` (or ``>= min``, or both)."""
        return self._bounded(self.label)

    @property
    def full_text(self) -> str:
        """As :attr:`text`, with the measure's definition."""
        return self._bounded(self.definition)

    def _bounded(self, what: str) -> str:
        if self.max is not None and self.min is not None:
            return f"{self.min:.4g} <= {what} <= {self.max:.4g}"
        return f"{what} <= {self.max:g}" if self.max is not None else f"{what} >= {self.min:g}"

    def margin(self, values: Mapping[str, np.ndarray]) -> np.ndarray:
        """The smallest distance to a bound, in the measure's unit: >= 0 where it holds, NaN
        where the measure is NaN."""
        m = self.of(values)
        out = np.full(m.shape, np.inf)
        if self.max is not None:
            out = np.minimum(out, self.max - m)
        if self.min is not None:
            out = np.minimum(out, m - self.min)
        out[np.isnan(m)] = np.nan
        return out

    def scale(self) -> float:
        """A size for relative violations: the larger bound's magnitude (1 if both are 0)."""
        return max(abs(self.max or 0.0), abs(self.min or 0.0)) or 1.0


DEFAULT_OBJECTIVE = Measure(worst_of=list(TRACKING), name="J")
DEFAULT_CONSTRAINTS = (
    Constraint(worst_of=list(DEFLECTIONS), name="peak deflection", max=30.0,
               why="the campaign's deflection limit"),
    Constraint(worst_of=["tv_delta_deg"], max=80.0,
               why="twice the 41 deg of surface travel the maneuver needs (backstepping with the true "
                   "parameters): more means the surfaces reverse, i.e. oscillate or chatter"),
)
DEFAULT_PREFER = ("stiffness_per_s", "tv_delta_deg")


class Procedure(Model):
    """The objective, the constraints and the rule among equals: one procedure for every law."""

    objective: Measure = DEFAULT_OBJECTIVE
    constraints: list[Constraint] = Field(default_factory=lambda: list(DEFAULT_CONSTRAINTS))
    near_optimal: NonNegFloat = Field(
        0.01, description="points within this fraction of the best objective count as equally good")
    prefer: list[Quantity] = Field(  # type: ignore[valid-type]
        default_factory=lambda: list(DEFAULT_PREFER),
        description="among the equally good, the smallest in these (lexicographically)")


@dataclass(frozen=True)
class Landscape:
    """Every point of a tuning sweep: ``params[key][i]`` the value of a varied key at point
    ``i``, ``values[q][i]`` each quantity, ``completed[i]`` whether the run completed.
    ``axes`` and ``shape`` describe the grid (run ``i`` at ``numpy.unravel_index(i, shape)``)."""

    axes: tuple[str, ...]
    shape: tuple[int, ...]
    params: Mapping[str, np.ndarray]
    values: Mapping[str, np.ndarray]
    completed: np.ndarray

    @property
    def n(self) -> int:
        return int(self.completed.size)

    def point(self, i: int) -> dict[str, Any]:
        """The varied keys' values at point ``i`` (plain Python numbers or strings)."""
        return {k: _plain(self.params[k][i]) for k in self.axes}

    @classmethod
    def from_columns(cls, axes: Sequence[str], shape: Sequence[int], params: Mapping[str, Sequence[Any]],
                     values: Mapping[str, Sequence[float]], completed: Sequence[bool]) -> Landscape:
        n = len(completed)
        vals = {q: np.asarray(values[q], dtype=float) if q in values else np.full(n, np.nan)
                for q in QUANTITIES}
        for q, v in vals.items():
            if v.shape != (n,):
                raise ValueError(f"{q}: expected {n} values, got shape {v.shape}")
        return cls(axes=tuple(axes), shape=tuple(int(s) for s in shape),
                   params={k: np.asarray(params[k]) for k in axes}, values=vals,
                   completed=np.asarray(completed, dtype=bool))

    @classmethod
    def from_dataset(cls, ds: Any) -> Landscape:
        """From an ``xarray.Dataset`` as :meth:`rcsim.io.sweep_file.SweepFile.to_xarray` gives
        it (a grid on the swept keys, or a zip sweep along ``run``): quantities are its data
        variables, ``status == "completed"`` marks completed runs."""
        grid = "run" not in ds.dims
        axes = (tuple(ds.dims) if grid
                else tuple(k for k in ds.coords if k != "run" and ds[k].dims == ("run",)))
        shape = tuple(int(ds.sizes[d]) for d in ds.dims) if grid else (int(ds.sizes["run"]),)
        if grid:
            mesh = np.meshgrid(*(np.asarray(ds[a].values) for a in axes), indexing="ij")
            params = {a: m.ravel() for a, m in zip(axes, mesh, strict=True)}
        else:
            params = {a: np.asarray(ds[a].values) for a in axes}
        values = {q: np.asarray(ds[q].values, dtype=float).ravel() for q in QUANTITIES if q in ds.data_vars}
        completed = np.asarray(ds["status"].values).astype(str).ravel() == "completed"
        return cls.from_columns(axes, shape, params, values, completed)


@dataclass(frozen=True)
class Candidate:
    """One point as the report states it: its gains, objective and every constraint's value
    and margin (``(label, text, value, margin)``), and every quantity."""

    index: int
    point: dict[str, Any]
    objective: float
    constraints: tuple[tuple[str, str, float, float], ...]
    values: dict[str, float]

    def to_dict(self) -> dict[str, Any]:
        return {"index": self.index, "gains": self.point, "objective": _num(self.objective),
                "constraints": [{"constraint": t, "value": _num(v), "margin": _num(m)}
                                for _, t, v, m in self.constraints],
                "values": {k: _num(v) for k, v in self.values.items()}}


@dataclass(frozen=True)
class Selection:
    """What :func:`select` chose: ``chosen``, ``runner_up`` (None with a single feasible
    point), the best feasible objective ``best_objective``, the counts, and the masks the
    figures draw (``feasible``, ``near_optimal``; (n,) booleans)."""

    chosen: Candidate
    runner_up: Candidate | None
    best_objective: float
    n_points: int
    n_completed: int
    n_feasible: int
    n_near_optimal: int
    feasible: np.ndarray
    near_optimal: np.ndarray

    def to_dict(self) -> dict[str, Any]:
        return {"chosen": self.chosen.to_dict(),
                "runner_up": None if self.runner_up is None else self.runner_up.to_dict(),
                "best_objective": _num(self.best_objective), "points": self.n_points,
                "completed": self.n_completed, "feasible": self.n_feasible,
                "near_optimal": self.n_near_optimal}


def _plain(v: Any) -> Any:
    return v.item() if isinstance(v, np.generic) else v


def _num(v: float) -> float | None:
    return None if v is None or not math.isfinite(v) else float(v)


def _candidate(land: Landscape, i: int, J: np.ndarray, constraints: Sequence[Constraint]) -> Candidate:
    cons = tuple((c.label, c.text, float(c.of(land.values)[i]), float(c.margin(land.values)[i]))
                 for c in constraints)
    return Candidate(index=int(i), point=land.point(i), objective=float(J[i]), constraints=cons,
                     values={q: float(v[i]) for q, v in land.values.items()})


PREFER_DIGITS = 3
"""Significant digits to which the ``prefer`` quantities are compared: points whose values agree
to these digits are equally preferred (the stiffness is exact now, from AD, but the rule was set
when it was a power iteration on finite differences, and the shipped tunings were chosen by it)."""


def _sort_key(v: float) -> float:
    return math.inf if not math.isfinite(v) else float(f"{v:.{PREFER_DIGITS}g}")


def feasibility(land: Landscape, procedure: Procedure, extra: Sequence[Constraint] = ()) -> np.ndarray:
    """The (n,) mask of feasible points: completed, every constraint's margin >= 0, a finite
    objective."""
    ok = land.completed & np.isfinite(procedure.objective.of(land.values))
    for c in (*procedure.constraints, *extra):
        with np.errstate(invalid="ignore"):
            ok &= np.nan_to_num(c.margin(land.values), nan=-1.0) >= 0.0
    return ok


def _least_violating(land: Landscape, constraints: Sequence[Constraint]) -> str:
    done = np.flatnonzero(land.completed)
    if done.size == 0:
        return f"none of the {land.n} runs completed"
    violation = np.zeros(land.n)
    for c in constraints:
        m = np.nan_to_num(c.margin(land.values), nan=-math.inf)
        violation += np.maximum(0.0, -m) / c.scale()
    i = int(done[np.argmin(violation[done])])
    broken = [f"{c.text} ({c.label} = {c.of(land.values)[i]:.4g})" for c in constraints
              if not c.margin(land.values)[i] >= 0.0]
    gains = ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in land.point(i).items())
    return f"the least violating point, {gains}, breaks {'; '.join(broken) or 'no constraint'}"


def select(land: Landscape, procedure: Procedure, extra: Sequence[Constraint] = (),
           what: str = "tuning") -> Selection:
    """The chosen point of ``land`` under ``procedure`` (module docstring); ``extra``
    constraints are added to the procedure's (a matching band). No feasible point is a
    :class:`NoFeasiblePointError` naming ``what`` and the least-violating point."""
    constraints = (*procedure.constraints, *extra)
    J = procedure.objective.of(land.values)
    feasible = feasibility(land, procedure, extra)
    idx = np.flatnonzero(feasible)
    if idx.size == 0:
        raise NoFeasiblePointError(f"{what}: no feasible point among {land.n} ({int(land.completed.sum())} "
                              f"completed); {_least_violating(land, constraints)}")
    best = float(np.min(J[idx]))
    near = feasible & (best + procedure.near_optimal * abs(best) >= J)
    prefer = [land.values[q] for q in procedure.prefer]

    def tie_key(i: int) -> tuple:
        return (*(_sort_key(float(v[i])) for v in prefer), float(J[i]), int(i))

    ranking = sorted(np.flatnonzero(near), key=tie_key)
    ranking += sorted(np.flatnonzero(feasible & ~near), key=lambda i: (float(J[i]), int(i)))
    chosen = _candidate(land, ranking[0], J, constraints)
    runner = _candidate(land, ranking[1], J, constraints) if len(ranking) > 1 else None
    return Selection(chosen=chosen, runner_up=runner, best_objective=best, n_points=land.n,
                     n_completed=int(land.completed.sum()), n_feasible=int(idx.size),
                     n_near_optimal=int(near.sum()), feasible=feasible, near_optimal=near)


def band(reference: float, factor: float, quantity: str = STIFFNESS) -> Constraint:
    """``reference / factor <= quantity <= reference * factor``: a matching band."""
    return Constraint(worst_of=[quantity], min=reference / factor, max=reference * factor,
                      why=f"matched: within a factor {factor:g} of the reference's {reference:.4g}")


__all__ = ["DEFAULT_CONSTRAINTS", "DEFAULT_OBJECTIVE", "DEFAULT_PREFER", "PREFER_DIGITS", "QUANTITIES",
           "STIFFNESS", "Candidate", "Constraint", "Landscape", "Measure", "NoFeasiblePointError",
           "Procedure", "Selection", "band", "feasibility", "select"]
