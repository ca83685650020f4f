"""Steady rolls of an airframe and their jumps: the bifurcation diagram in one control (or
coefficient), the aircraft-specific driver of :mod:`rcsim.analysis.continuation`.

A **branch** is one connected curve of steady states of the rate model
(:mod:`rcsim.analysis.trim`: Eq. 1 with the gravity terms dropped) as the parameter varies and
the other controls stay fixed. :func:`steady_rolls` starts at trim at the given controls,
follows that branch both ways through its folds until it leaves the parameter range, then
looks for steady states off it (every steady state at a few parameter values, by
:func:`rcsim.analysis.trim.steady_states`) and traces a branch through each one found.
Controls and steady states in rad and rad/s; the result is a frozen record.
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from ..base.errors import InputError
from ..base.validation import type_argument
from ..model.aircraft import COEFFICIENT_NAMES, Aircraft
from . import continuation as cont
from .trim import (
    CONTROLS,
    RATE_STATES,
    coefficient_derivative,
    rate_jacobians,
    rate_model,
    steady_states,
    trim,
)

AN_AIRCRAFT = "an Aircraft (rcsim.flight_condition('fc1'), rcsim.load_parameter_file(path))"

DEFAULT_DELTA_A_RANGE = (np.radians(-40.0), np.radians(40.0))
"""Default aileron range (rad): beyond the published folds (about +-29 deg at delta_e -0.05)."""

POINT_TYPES = {cont.REGULAR: "regular", cont.FOLD: "fold", cont.CROSSING: "stability change",
               cont.END: "range end"}


@dataclass(frozen=True)
class Branch:
    """One branch: ``m`` steady states ``y`` (m, 5) = (alpha, beta, p, r, q) at controls
    ``delta`` (m, 3), the parameter's values ``mu`` (m,), arclength ``s`` (m,), eigenvalues of
    the rate model's A (m, 5), ``stable`` (m,) and ``point_type`` (m,) (see
    :data:`POINT_TYPES`; a located stability change next to a stable part counts as stable: it
    bounds the stable set), why each end stopped, and the index of the point it was started from."""

    y: np.ndarray
    delta: np.ndarray
    mu: np.ndarray
    s: np.ndarray
    eigenvalues: np.ndarray
    stable: np.ndarray
    point_type: np.ndarray
    stops: tuple[str, str] = ("", "")
    start: int = 0

    def __getitem__(self, name: str) -> np.ndarray:
        """A column by name: a state of :data:`RATE_STATES` or a control of :data:`CONTROLS`."""
        if name in RATE_STATES:
            return self.y[:, RATE_STATES.index(name)]
        if name in CONTROLS:
            return self.delta[:, CONTROLS.index(name)]
        raise KeyError(name)

    def __len__(self) -> int:
        return len(self.mu)


@dataclass(frozen=True)
class Point:
    """A located fold or stability change: ``kind`` ("fold", "real" or "hopf"), the branch it
    is on, its state ``y`` (5,), controls ``delta`` (3,), parameter value and eigenvalues (5,);
    ``located`` is False if the location failed and the point is only interpolated."""

    kind: str
    branch: int
    y: np.ndarray
    delta: np.ndarray
    mu: float
    eigenvalues: np.ndarray
    located: bool = True

    def __getitem__(self, name: str) -> float:
        if name in RATE_STATES:
            return float(self.y[RATE_STATES.index(name)])
        if name in CONTROLS:
            return float(self.delta[CONTROLS.index(name)])
        raise KeyError(name)


@dataclass(frozen=True)
class SteadyRolls:
    """The bifurcation diagram: branches, folds and stability changes of one airframe in one
    parameter over ``mu_range``, the other controls fixed at ``delta`` (the parameter's entry
    is its start value), plus where the aircraft came from and what it cost."""

    aircraft: str
    label: str
    provenance: str
    alpha0: float
    parameter: str
    mu_range: tuple[float, float]
    branches: tuple[Branch, ...]
    folds: tuple[Point, ...]
    changes: tuple[Point, ...]
    stats: dict = field(default_factory=dict)

    @property
    def who(self) -> str:
        """The aircraft's label with its alpha0, once."""
        if "alpha0" in self.label:
            return self.label
        return f"{self.label}, alpha0 = {np.degrees(self.alpha0):g} deg"

    @property
    def delta_e_values(self) -> np.ndarray:
        """The distinct elevator settings of the branches (rad)."""
        if not self.branches:
            return np.array([])
        return np.unique(np.concatenate([b["delta_e"] for b in self.branches]))


def with_alpha0(aircraft: Aircraft, alpha0: float) -> Aircraft:
    """A copy of ``aircraft`` with its trim angle of attack replaced (rad); the published
    aircraft stability problem is FC1 with ``alpha0 = 0``."""
    c = aircraft.coefficients._replace(alpha0=float(alpha0))
    return replace(aircraft, coefficients=c, name=f"{aircraft.name}, alpha0 = {np.degrees(alpha0):g} deg",
                   provenance=aircraft.provenance + f"; alpha0 set to {np.degrees(alpha0):g} deg")


def _model(aircraft: Aircraft, parameter: str, delta: np.ndarray):
    """F(y, mu), J(y, mu) = [F_y | F_mu], the coefficients and controls at mu."""
    c0 = aircraft.coefficients
    if parameter in CONTROLS:
        k = CONTROLS.index(parameter)

        def at(mu):
            d = delta.copy()
            d[k] = mu
            return c0, d

        def J(y, mu):
            c, d = at(mu)
            A, B = rate_jacobians(y, d, c)
            return np.column_stack([A, B[:, k]])
    elif parameter in COEFFICIENT_NAMES or parameter == "alpha0":
        def at(mu):
            return c0._replace(**{parameter: mu}), delta

        def J(y, mu):
            c, d = at(mu)
            A, _ = rate_jacobians(y, d, c)
            return np.column_stack([A, coefficient_derivative(y, d, c, parameter)])
    else:
        known = ", ".join([*CONTROLS, *COEFFICIENT_NAMES, "alpha0"])
        raise InputError("parameter", parameter, f"unknown control or coefficient (known: {known})")

    def F(y, mu):
        c, d = at(mu)
        return rate_model(y, d, c)

    return F, J, at


def _crossings(curve: cont.Curve, mu: float) -> list[np.ndarray]:
    """Where a traced curve passes through parameter value ``mu`` (rough: chord interpolation)."""
    z = curve.z
    d = z[:, -1] - mu
    out = [z[i, :-1] + d[i] / (d[i] - d[i + 1]) * (z[i + 1, :-1] - z[i, :-1])
           for i in np.flatnonzero(d[:-1] * d[1:] <= 0) if d[i] != d[i + 1]]
    return out + [z[i, :-1] for i in np.flatnonzero(d == 0)]


def steady_rolls(
    aircraft: Aircraft,
    *,
    delta_a: float = 0.0,
    delta_r: float = 0.0,
    delta_e: float = 0.0,
    parameter: str = "delta_a",
    parameter_range: tuple[float, float] | None = None,
    options: cont.Options | None = None,
    seek_values: int = 5,
    y0: Sequence[float] | None = None,
) -> SteadyRolls:
    """The steady rolls of ``aircraft`` as ``parameter`` (a control of :data:`CONTROLS`, a
    coefficient name or ``"alpha0"``) runs over ``parameter_range`` (default: delta_a over
    +-40 deg; required for other parameters) with the other controls fixed (rad).

    Starts at trim (:func:`~rcsim.analysis.trim.trim`, from ``y0`` if given) at the given
    controls (the parameter at its given value, clipped into the range), traces that branch
    both ways, then at ``seek_values`` evenly spaced parameter values finds every steady state
    and traces a branch through each one not yet on a branch (``seek_values=0``: the trim
    branch only). ``options`` tune the continuation (its ``mu_range`` is set here).
    """
    t_start = time.perf_counter()
    type_argument(aircraft, Aircraft, "aircraft", "steady_rolls", AN_AIRCRAFT)
    delta = np.array([delta_a, delta_r, delta_e], float)
    F, J, at = _model(aircraft, parameter, delta)
    if parameter_range is None:
        if parameter != "delta_a":
            raise InputError("parameter_range", None, f"required when continuing in {parameter}")
        parameter_range = DEFAULT_DELTA_A_RANGE
    lo, hi = (float(v) for v in parameter_range)
    if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
        raise InputError("parameter_range", None, f"must be finite with low < high, got {lo:g}:{hi:g}")
    opts = replace(options or cont.Options(), mu_range=(lo, hi))
    mu0 = (delta[CONTROLS.index(parameter)] if parameter in CONTROLS
           else getattr(aircraft.coefficients, parameter))
    mu0 = float(np.clip(mu0, lo, hi))
    start = trim(*at(mu0), y0=y0)
    curves = [cont.trace(F, J, start.y, mu0, opts)]
    for mu in np.linspace(lo, hi, seek_values) if seek_values else ():
        c, d = at(mu)
        for s in steady_states(c, d, n_grid=601):
            on = (np.linalg.norm(s.y - y) < 1e-6 for cv in curves for y in _refined(cv, mu, F, J, opts))
            if not any(on):
                try:
                    curves.append(cont.trace(F, J, s.y, mu, opts))
                except cont.ContinuationError:
                    continue
    branches, folds, changes = [], [], []
    for k, cv in enumerate(curves):
        mu = cv.z[:, -1]
        deltas = np.array([at(m)[1] for m in mu])
        branches.append(Branch(y=cv.z[:, :-1], delta=deltas, mu=mu, s=cv.s, eigenvalues=cv.eigenvalues,
                               stable=cv.stable, point_type=cv.point_type, stops=cv.stops,
                               start=cv.start))
        for sp in cv.folds:
            folds.append(Point("fold", k, cv.z[sp.index, :-1], deltas[sp.index], float(mu[sp.index]),
                               cv.eigenvalues[sp.index], sp.located))
        for sp in cv.changes:
            changes.append(Point(sp.kind, k, cv.z[sp.index, :-1], deltas[sp.index], float(mu[sp.index]),
                                 cv.eigenvalues[sp.index], sp.located))
    stats = {"wall_s": time.perf_counter() - t_start, "points": int(sum(len(b) for b in branches)),
             "not_located": sum(not p.located for p in (*folds, *changes)),
             "residual_evaluations": sum(cv.stats["residual_evaluations"] for cv in curves),
             "jacobian_evaluations": sum(cv.stats["jacobian_evaluations"] for cv in curves)}
    return SteadyRolls(aircraft=aircraft.name, label=aircraft.label, provenance=aircraft.provenance,
                       alpha0=aircraft.coefficients.alpha0, parameter=parameter, mu_range=(lo, hi),
                       branches=tuple(branches), folds=tuple(folds), changes=tuple(changes), stats=stats)


def _refined(curve: cont.Curve, mu: float, F, J, opts) -> Iterable[np.ndarray]:
    """The curve's points at parameter value ``mu``, corrected at fixed mu."""
    for y in _crossings(curve, mu):
        y, ok = cont.solve_at(F, J, y, mu, opts)
        if ok:
            yield y


def merge(diagrams: Sequence[SteadyRolls]) -> SteadyRolls:
    """Several diagrams of one aircraft and parameter (e.g. one per delta_e) as one record."""
    if not diagrams:
        raise ValueError("nothing to merge")
    first = diagrams[0]
    branches, folds, changes, offset = [], [], [], 0
    for d in diagrams:
        if (d.aircraft, d.parameter) != (first.aircraft, first.parameter):
            raise ValueError("can only merge diagrams of one aircraft in one parameter")
        branches += d.branches
        folds += [replace(p, branch=p.branch + offset) for p in d.folds]
        changes += [replace(p, branch=p.branch + offset) for p in d.changes]
        offset += len(d.branches)
    lo = min(d.mu_range[0] for d in diagrams)
    hi = max(d.mu_range[1] for d in diagrams)
    stats = {k: sum(d.stats.get(k, 0) for d in diagrams) for k in first.stats}
    return replace(first, mu_range=(lo, hi), branches=tuple(branches), folds=tuple(folds),
                   changes=tuple(changes), stats=stats)


def _diagram_task(task: tuple) -> SteadyRolls:
    aircraft, kwargs = task
    return steady_rolls(aircraft, **kwargs)


def roll_diagrams(aircraft: Aircraft, delta_e_values: Sequence[float], executor=None,
                  **kwargs) -> SteadyRolls:
    """:func:`steady_rolls` at every elevator setting of ``delta_e_values`` (rad), merged in
    that order. ``executor``: an :mod:`rcsim.experiments.executors` executor (local processes or dask) to
    compute the diagrams in parallel; default inline."""
    type_argument(aircraft, Aircraft, "aircraft", "roll_diagrams", AN_AIRCRAFT)
    if isinstance(delta_e_values, str) or not isinstance(delta_e_values, Iterable):
        raise TypeError(f"roll_diagrams(): delta_e_values must be a sequence of elevator settings (rad), got "
                        f"{type(delta_e_values).__name__}")
    tasks = [(aircraft, {**kwargs, "delta_e": float(de)}) for de in delta_e_values]
    if executor is None:
        return merge([_diagram_task(t) for t in tasks])
    with executor as ex:
        done = list(ex.map_unordered(_diagram_task, tasks))
    order = {float(de): i for i, de in enumerate(delta_e_values)}
    done.sort(key=lambda d: order[float(d.branches[0]["delta_e"][0])])
    return merge(done)
