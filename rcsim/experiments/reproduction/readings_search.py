"""The readings search (``rcsim readings``, docs/readings.md) as data and pure functions.

Several inputs of the paper's cases are not printed (or are lost in the OCR text) and were
inferred: the targets phi* and alpha*, the filter pole lambda_r, alpha0, K0, C1 and C2 of the
adaptive runs, the boundary layer eps, the gamma2 reading and the Fig. 1 input timing. The
search varies them around their current readings and scores every reading against all of
the paper's reported numbers at once.

- :class:`SearchDef` is ``rcsim/data/readings_search.yaml``, validated (unknown keys are
  errors; one-line messages naming the key): the quantities (key, the cases they affect,
  current reading, reduced and full grids, a justification), the joint grids and the open
  statements (the report rows each one is about);
- :func:`plan` lists the readings of a grid: the default, one-at-a-time variations, the joint
  grids; :func:`case_overrides` says what a reading changes in which case;
- :func:`analyse` takes the verdicts of every reading (a synthetic table will do) and says,
  per open statement, which readings explain it, what else they break, and whether one
  reading explains them all; :func:`combine` merges the best explanations into one reading.

Nothing here simulates or writes files: :mod:`rcsim.experiments.readings` does.
"""

from __future__ import annotations

import functools
import itertools
import json
import math
from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Literal

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from ...base.errors import InputError
from ..report import Tolerance

AIRCRAFT_PREFIX = "aircraft."
"""Keys that change the airframe a case flies rather than its config: :data:`ALPHA0_KEY`, and
``aircraft.<coefficient>_scale``, a factor on one of the case's own coefficients (FC1 and FC2
alike: a control power 5 % larger at both)."""
ALPHA0_KEY = "aircraft.alpha0_deg"
"""The airframe's reference angle of attack (deg)."""
SCALE_SUFFIX = "_scale"
MEASURE_PREFIX = "measure."
"""Keys that change how a case's runs are measured, not the runs: ``measure.settle_band``, the
settling band (:data:`rcsim.sim.metrics.SETTLE_BANDS`)."""

Grid = Literal["reduced", "full"]
GRIDS: tuple[Grid, ...] = ("reduced", "full")


class SearchError(InputError):
    """An invalid readings-search table."""


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class QuantityDef(_Strict):
    """One inferred input: its key, the cases it affects, its current reading and grids."""

    key: str
    laws: tuple[str, ...] = ()
    """The cases whose controller law is one of these ..."""
    cases: tuple[str, ...] = ()
    """... and these cases by name."""
    current: Any
    reduced: tuple[Any, ...] = ()
    full: tuple[Any, ...] = Field(min_length=1)
    why: str = Field(min_length=1)
    """What the paper's text allows: the justification of the range, one sentence."""

    @model_validator(mode="after")
    def _valid(self) -> QuantityDef:
        if not self.laws and not self.cases:
            raise ValueError("give laws or cases (which cases the quantity affects)")
        for grid in GRIDS:
            values = getattr(self, grid)
            if any(_same(v, self.current) for v in values):
                raise ValueError(
                    f"{grid}: lists the current reading {self.current!r} (every grid includes it)"
                )
            if len({canonical(v) for v in values}) != len(values):
                raise ValueError(f"{grid}: a value is listed twice")
        return self

    def grid(self, grid: Grid) -> tuple[Any, ...]:
        return self.reduced if grid == "reduced" else self.full


class StatementDef(_Strict):
    """An open statement of the report: its text (``{value}``: rcsim's value at the current
    readings) and the rows (paths of paper_figures.yaml) that judge it."""

    text: str
    rows: tuple[str, ...] = Field(min_length=1)


class JointDef(_Strict):
    """A joint grid: every combination of the values of a few quantities (current included)."""

    statement: str
    full: dict[str, tuple[Any, ...]] = Field(min_length=2)
    reduced: dict[str, tuple[Any, ...]] | None = None

    def grid(self, grid: Grid) -> dict[str, tuple[Any, ...]] | None:
        return self.full if grid == "full" else self.reduced


class LinspaceDef(_Strict):
    """``n`` evenly spaced values from ``lo`` to ``hi`` (both included)."""

    lo: float
    hi: float
    n: int = Field(ge=2)

    @model_validator(mode="after")
    def _ordered(self) -> LinspaceDef:
        if not self.lo < self.hi:
            raise ValueError(f"need lo < hi, got {self.lo:g}, {self.hi:g}")
        return self

    def values(self) -> tuple[float, ...]:
        return tuple(float(v) for v in np.round(np.linspace(self.lo, self.hi, self.n), 12))


class CurveGridDef(_Strict):
    reduced: LinspaceDef
    full: LinspaceDef

    def grid(self, grid: Grid) -> LinspaceDef:
        return self.reduced if grid == "reduced" else self.full


class Fig1ThresholdDef(_Strict):
    """Fig. 1 near its jump threshold (:mod:`.fig1_threshold`): the open-loop case, the run
    lengths (s) and, per parameter (``delta_a_deg``, ``l_da_scale``), its values in each grid."""

    case: str
    durations_s: tuple[float, ...] = Field(min_length=1)
    curves: dict[Literal["delta_a_deg", "l_da_scale"], CurveGridDef] = Field(min_length=1)
    why: str = Field(min_length=1)


class SearchDef(_Strict):
    """The whole of ``readings_search.yaml``."""

    explained_by: tuple[Literal["matches", "close"], ...] = ("matches",)
    statements: dict[str, StatementDef] = Field(min_length=1)
    quantities: dict[str, QuantityDef] = Field(min_length=1)
    joint: dict[str, JointDef] = Field(default_factory=dict)
    fig1_threshold: Fig1ThresholdDef | None = None

    @model_validator(mode="after")
    def _refs(self) -> SearchDef:
        for name, j in self.joint.items():
            if j.statement not in self.statements:
                raise ValueError(f"joint.{name}.statement: unknown statement {j.statement!r}")
            for grid in GRIDS:
                for q in j.grid(grid) or {}:
                    if q not in self.quantities:
                        raise ValueError(f"joint.{name}.{grid}: unknown quantity {q!r}")
        return self

    @property
    def current(self) -> dict[str, Any]:
        return {name: q.current for name, q in self.quantities.items()}


def canonical(value: Any) -> str:
    """A value as a hashable, comparable text (lists and floats alike)."""
    return json.dumps(value, sort_keys=True)


def _same(a: Any, b: Any) -> bool:
    return canonical(a) == canonical(b)


def search_path() -> Path:
    return Path(str(resources.files("rcsim").joinpath("data", "readings_search.yaml")))


_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def parse_search(
    data: object,
    source: str = "readings_search.yaml",
    case_names: Sequence[str] | None = None,
    paper_rows: Sequence[str] | None = None,
) -> SearchDef:
    """Validate a parsed table; ``case_names`` and ``paper_rows`` (the reproduction's cases and
    spec paths) check the cross-references. One-line :class:`SearchError` on the first problem."""
    try:
        search = SearchDef.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = ".".join(str(x) for x in err["loc"]) or None
        raise SearchError(source, loc, err["msg"]) from None
    if case_names is not None:
        if search.fig1_threshold is not None and search.fig1_threshold.case not in case_names:
            raise SearchError(source, "fig1_threshold.case", f"unknown case {search.fig1_threshold.case!r}")
        for name, q in search.quantities.items():
            for c in q.cases:
                if c not in case_names:
                    raise SearchError(source, f"quantities.{name}.cases", f"unknown case {c!r}")
    if paper_rows is not None:
        for name, s in search.statements.items():
            for r in s.rows:
                if r not in paper_rows:
                    raise SearchError(source, f"statements.{name}.rows", f"no reported quantity {r!r}")
    return search


@functools.cache
def load_search() -> SearchDef:
    """The packaged table, validated against the reproduction tables."""
    from .tables import load_tables

    tables = load_tables()
    path = search_path()
    data = yaml.load(path.read_text(), Loader=_LOADER)
    return parse_search(data, str(path), tuple(tables.cases), tuple(s.path for s in tables.expanded))


# --- the readings of a grid -----------------------------------------------------------------


@dataclass(frozen=True)
class Reading:
    """A set of values of some quantities (the rest at their current readings)."""

    id: str
    values: dict[str, Any]
    """Quantity -> value, only those that differ from the current reading."""
    origin: str
    """``default``, ``one at a time``, ``joint <name>`` or ``combined``."""

    def label(self) -> str:
        if not self.values:
            return "current readings"
        return ", ".join(f"{q} = {_show(v)}" for q, v in self.values.items())


def _show(value: Any) -> str:
    if isinstance(value, list | tuple):
        return (
            _show(value[0])
            if len({canonical(v) for v in value}) == 1
            else f"({', '.join(map(_show, value))})"
        )
    if value is None:
        return "none"
    return f"{value:g}" if isinstance(value, float | int) else str(value)


def _key(values: Mapping[str, Any]) -> str:
    return canonical(sorted((q, canonical(v)) for q, v in values.items()))


def plan(search: SearchDef, grid: Grid = "reduced") -> list[Reading]:
    """The readings of ``grid``: the default first, then each quantity one at a time over its
    grid, then the joint grids; duplicates (a joint point that is a one-at-a-time reading)
    appear once, under their first origin."""
    out: list[Reading] = []
    seen: set[str] = set()

    def add(values: dict[str, Any], origin: str) -> None:
        values = {q: v for q, v in values.items() if not _same(v, search.quantities[q].current)}
        k = _key(values)
        if k not in seen:
            seen.add(k)
            out.append(Reading(f"r{len(out):04d}", values, origin))

    add({}, "default")
    for name, q in search.quantities.items():
        for v in q.grid(grid):
            add({name: v}, "one at a time")
    for jname, j in search.joint.items():
        axes = j.grid(grid)
        if not axes:
            continue
        names = list(axes)
        lists = [
            [
                search.quantities[n].current,
                *[v for v in axes[n] if not _same(v, search.quantities[n].current)],
            ]
            for n in names
        ]
        for combo in itertools.product(*lists):
            add(dict(zip(names, combo, strict=True)), f"joint {jname}")
    return out


def affected_cases(search: SearchDef, quantity: str, laws_by_case: Mapping[str, str]) -> list[str]:
    """The cases a quantity applies to, in the tables' order."""
    q = search.quantities[quantity]
    return [c for c, law in laws_by_case.items() if law in q.laws or c in q.cases]


def case_overrides(
    search: SearchDef, reading: Reading, laws_by_case: Mapping[str, str]
) -> dict[str, dict[str, Any]]:
    """Case -> the keys the reading sets in it (config keys, :data:`AIRCRAFT_PREFIX` and
    :data:`MEASURE_PREFIX` keys), for the
    cases it affects only (a quantity at its current reading affects nothing)."""
    out: dict[str, dict[str, Any]] = {}
    for q, v in reading.values.items():
        for c in affected_cases(search, q, laws_by_case):
            out.setdefault(c, {})[search.quantities[q].key] = v
    return out


# --- explaining the open statements -----------------------------------------------------------


@dataclass(frozen=True)
class Explanation:
    """A reading that explains a statement (or several) and what it costs."""

    reading: str
    broken: tuple[str, ...]
    """FC1 rows (exact data) that match at the current readings and do not under this one: the
    cost that ranks explanations."""
    fixed: tuple[str, ...]
    """Rows that do not match at the current readings and do under this one."""
    matches: int
    broken_approx: tuple[str, ...] = ()
    """The same for the rows of approximate data (FC2, qualitative), reported apart."""


@dataclass(frozen=True)
class Analysis:
    """Per statement, the readings that explain it (fewest broken rows first); the readings
    that explain every statement; those that do so and break nothing (clear evidence)."""

    statements: dict[str, list[Explanation]]
    explains_all: list[Explanation]
    clear: list[Explanation]
    default_explained: dict[str, bool] = field(default_factory=dict)


def explains(verdicts: Mapping[str, str], rows: Sequence[str], explained_by: Sequence[str]) -> bool:
    """Whether every row of a statement has a verdict that explains it (a missing row does not)."""
    return all(verdicts.get(r) in explained_by for r in rows)


def explanation(
    rid: str, verdicts: Mapping[str, str], default: Mapping[str, str], approximate: Collection[str] = ()
) -> Explanation:
    """What reading ``rid`` breaks and fixes against the default; rows in ``approximate``
    (FC2) are broken apart from the others."""
    lost = [r for r, v in default.items() if v == "matches" and verdicts.get(r) != "matches"]
    fixed = tuple(r for r, v in verdicts.items() if v == "matches" and default.get(r) != "matches")
    return Explanation(
        rid,
        tuple(r for r in lost if r not in approximate),
        fixed,
        sum(v == "matches" for v in verdicts.values()),
        tuple(r for r in lost if r in approximate),
    )


def _order(e: Explanation) -> tuple[int, int, str]:
    return (len(e.broken), -e.matches, e.reading)


def analyse(
    verdicts: Mapping[str, Mapping[str, str]],
    default: str,
    statements: Mapping[str, Sequence[str]],
    explained_by: Sequence[str] = ("matches",),
    approximate: Collection[str] = (),
) -> Analysis:
    """``verdicts``: reading id -> row path -> verdict (every row of the report); ``default``:
    the id of the current readings; ``statements``: statement -> its rows; ``approximate``: the
    rows of approximate data (FC2), whose breaks are reported apart and cost nothing."""
    base = verdicts[default]
    approximate = frozenset(approximate)
    per: dict[str, list[Explanation]] = {s: [] for s in statements}
    every: list[Explanation] = []
    for rid, v in verdicts.items():
        e = explanation(rid, v, base, approximate)
        hits = [s for s, rows in statements.items() if explains(v, rows, explained_by)]
        for s in hits:
            per[s].append(e)
        if len(hits) == len(statements):
            every.append(e)
    for s in per:
        per[s].sort(key=_order)
    every.sort(key=_order)
    return Analysis(
        per,
        every,
        [e for e in every if not e.broken],
        {s: explains(base, rows, explained_by) for s, rows in statements.items()},
    )


@dataclass(frozen=True)
class Chance:
    """How many readings would explain a statement by chance: its target permuted over the
    grid. Each of the ``n`` readings that rerun the statement's cases lends its own values of
    the statement's rows as a pseudo-target, judged with the rows' tolerances as if the paper
    had printed them; ``counts`` are the readings that explain each pseudo-target (the reading
    itself included, as the paper's reading would be, were it in the grid), ``free`` whether one
    of them breaks no exact-data row. ``explained``: the readings that explain the paper's own
    target."""

    n: int
    explained: int
    counts: tuple[int, ...]
    free: tuple[bool, ...]

    @property
    def median(self) -> float:
        return float(np.median(self.counts)) if self.counts else math.nan

    @property
    def at_least(self) -> float:
        """The share of pseudo-targets explained at least as often as the paper's target."""
        return float(np.mean([c >= self.explained for c in self.counts])) if self.counts else math.nan

    @property
    def free_share(self) -> float:
        """The share of pseudo-targets that a reading explains without breaking an exact-data row."""
        return float(np.mean(self.free)) if self.free else math.nan


def _explains_target(
    values: Sequence[Any], target: Sequence[Any], tolerances: Sequence[Tolerance], explained_by: Sequence[str]
) -> bool:
    for v, t, tol in zip(values, target, tolerances, strict=True):
        if not _finite(v):
            return False
        try:
            if tol.verdict(float(t), float(v)) not in explained_by:
                return False
        except ZeroDivisionError:
            return False
    return True


def _finite(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)


def chance(
    values: Mapping[str, Sequence[Any]],
    target: Sequence[Any],
    tolerances: Sequence[Tolerance],
    free: Collection[str] = (),
    explained_by: Sequence[str] = ("matches",),
) -> Chance:
    """:class:`Chance` of a statement: ``values`` reading -> its values of the statement's rows
    (the readings that rerun the statement's cases, default included), ``target`` the paper's
    values of those rows, ``tolerances`` theirs, ``free`` the readings that break no exact-data
    row. A pseudo-target with a value that is not a finite number (a run that never settled) is
    left out."""
    rows = {rid: tuple(v) for rid, v in values.items()}
    explained = sum(_explains_target(v, target, tolerances, explained_by) for v in rows.values())
    counts, frees = [], []
    for pseudo in rows.values():
        if not all(_finite(v) for v in pseudo):
            continue
        hits = [rid for rid, v in rows.items() if _explains_target(v, pseudo, tolerances, explained_by)]
        counts.append(len(hits))
        frees.append(any(h in free for h in hits))
    return Chance(len(rows), explained, tuple(counts), tuple(frees))


def combine(analysis: Analysis, readings: Mapping[str, Reading], default_id: str) -> Reading | None:
    """One reading built from the best explanation of each statement the current readings do
    not explain (statements with the fewest explanations first; for each, its explanation with
    the fewest broken rows that does not contradict the values already taken). It is the
    reading already in ``readings`` when one has the same values, a new one (origin
    ``combined``) otherwise; None when no reading explains any open statement."""
    merged: dict[str, Any] = {}
    open_ = [s for s in analysis.statements if not analysis.default_explained.get(s)]
    open_.sort(key=lambda s: len(analysis.statements[s]))  # the most constrained first
    for s in open_:
        for e in analysis.statements[s]:
            if e.reading == default_id:
                continue
            vals = readings[e.reading].values
            if all(q not in merged or _same(merged[q], v) for q, v in vals.items()):
                merged.update(vals)
                break
    if not merged:
        return None
    k = _key(merged)
    for r in readings.values():
        if _key(r.values) == k:
            return r
    return Reading(f"r{len(readings):04d}", merged, "combined")


__all__ = [
    "AIRCRAFT_PREFIX",
    "ALPHA0_KEY",
    "MEASURE_PREFIX",
    "SCALE_SUFFIX",
    "GRIDS",
    "Analysis",
    "Chance",
    "Explanation",
    "Fig1ThresholdDef",
    "Grid",
    "JointDef",
    "QuantityDef",
    "Reading",
    "SearchDef",
    "SearchError",
    "StatementDef",
    "affected_cases",
    "analyse",
    "canonical",
    "case_overrides",
    "chance",
    "combine",
    "explains",
    "explanation",
    "load_search",
    "parse_search",
    "plan",
    "search_path",
]
