"""The reproduction tables: cases, figures, reported quantities and prose of ``rcsim reproduce``,
as data (``rcsim/data/reproduction.yaml``), validated.

Schema (unknown keys are errors; every error is one line naming the key):

``tolerances``
    name -> ``{kind, match, close, unit}``: how a value is judged against the paper's
    (:class:`~rcsim.experiments.report.Tolerance`; kinds ``abs``, ``rel``, ``upper``, ``approx``,
    ``claim``).
``cases``
    name -> ``{config, overrides, title}``: a config file of the configs directory, dotted-key
    overrides (``controller.gamma: [50, 50, 50]``) and a title template over the case's own
    measurements (``"AVSC, FC1, gamma = {gamma:g}"``).
``figures``
    file stem -> ``{cases, panels, title}``: the cases overlaid, the panels (keys of
    :data:`rcsim.plotting.runs.PANELS`, or the groups ``response`` and ``estimates``) and a title
    template over ``cases.<case>.<measurement>``.
``specs``
    one entry per reported quantity of ``paper_figures.yaml``: ``path`` (its dotted key there),
    ``case`` (the case that measures it), ``tolerance`` (a name above), and either ``measure``
    (a measurement name, :data:`rcsim.sim.metrics.MEASUREMENTS`) or ``claim``
    (``{all: [expressions], like: comparison, shows: template}``: the predicate and what rcsim
    shows; ``like: {case, within: {tolerance: [measurements]}, verdict, expect}`` judges the
    row's case against another case with the tables' tolerances), optional ``limits`` (named
    numbers the claim and the note use), ``qualitative`` and a ``note`` template. ``keys``
    expands one entry into several: a list (``[a, r, e]``) or a mapping (``{0: w_a10}``);
    ``{key}`` and ``{item}`` in ``path``, ``measure``, ``claim`` and ``note`` are replaced before
    anything else. ``assign: true``: the measurement is a list whose entries are matched one to
    one to the paper's values of all the specs sharing it (the appendix's w_a entries).
``readings``
    the gamma readings section: ``readings`` (id -> ``{case, label}``), the paper groups
    ``scored`` for each reading (group -> column heading), ``rank_by`` (the group that ranks the
    ``candidates``), the section's ``title``, ``paper`` and ``text`` templates and the ``when``
    premises of its text.
``steady_rolls``
    ``{case, paper_beta_deg, figure}``: the Fig. 1 addendum
    (:mod:`rcsim.experiments.reproduction.fig1_rolls`).
``notes``
    the notes on the differences: ``{text, values, when}``; ``values`` name derived numbers
    (an expression, or ``{signal_at, case, t_s}``: a signal of a case at a time), ``when`` the
    premises of the wording (expressions that must hold; ``--check`` fails when one does not).

Templates and expressions (:mod:`.templates`) see: the row's case measurements by bare name,
``cases.<case>.<measurement>``, ``paper.<path>``, ``limits.<name>``; notes also ``values.<name>``,
``matched.<path>`` (whether that row matches) and ``analysis.steady_rolls``; the readings
templates ``readings.<id>.<field>`` and ``ranked.<i>.<field>`` (fields: the case's
measurements, ``label``, ``case``, ``matched.<group>``, ``scored.<group>``).
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Any, Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from ...base.errors import InputError
from ...sim.metrics import MEASUREMENTS
from ..report import Tolerance, lookup, paper_leaves
from .templates import Expr, TemplateError, references

RESERVED = ("cases", "paper", "limits", "values", "matched", "analysis", "readings", "ranked", "like",
            "assigned")
"""Roots of references that are not measurement names."""

_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class TablesError(InputError):
    """An invalid reproduction table."""


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class ToleranceDef(_Strict):
    kind: Literal["abs", "rel", "upper", "approx", "claim"]
    match: float = 0.0
    close: float = 0.0
    unit: str = ""

    @model_validator(mode="after")
    def _valid(self) -> ToleranceDef:
        self.tolerance()  # raises ValueError on inconsistent bounds
        return self

    def tolerance(self) -> Tolerance:
        return Tolerance(self.kind, self.match, self.close, self.unit)


class CaseDef(_Strict):
    """A reproduction case: a config of the configs directory, dotted-key overrides, a title."""

    config: str
    overrides: dict[str, Any] = Field(default_factory=dict)
    title: str


class FigureDef(_Strict):
    cases: tuple[str, ...] = Field(min_length=1)
    panels: tuple[str, ...] = Field(min_length=1)
    title: str

    @field_validator("panels", mode="before")
    @classmethod
    def _groups(cls, v: Any) -> Any:
        return [v] if isinstance(v, str) else v

    def panel_keys(self) -> tuple[str, ...]:
        """The panels with the groups ``response`` and ``estimates`` expanded."""
        from ...plotting.runs import ESTIMATES, RESPONSE

        groups = {"response": RESPONSE, "estimates": ESTIMATES}
        return tuple(k for p in self.panels for k in groups.get(p, (p,)))


class LikeDef(_Strict):
    """A comparison of the row's case with another: each named measurement judged by the named
    tolerance of the tables, the other case standing in for the paper."""

    case: str
    within: dict[str, tuple[str, ...]] = Field(min_length=1)
    """Tolerance name -> the measurements it judges."""
    verdict: Literal["matches", "close"] = "matches"
    """The verdict each must reach (``close`` admits ``matches`` too)."""
    expect: Literal["alike", "unlike"] = "alike"
    """``alike``: the claim needs every measurement to reach it; ``unlike``: at least one not to."""

    def pairs(self) -> list[tuple[str, str]]:
        return [(tol, m) for tol, ms in self.within.items() for m in ms]


class ClaimDef(_Strict):
    all: tuple[str, ...] = ()
    """Expressions that must all hold for the claim to match."""
    like: LikeDef | None = None
    """A comparison with another case that must come out as ``like.expect`` says."""
    shows: str
    """Template: what rcsim shows (the report's rcsim column); a ``like`` claim also sees
    ``like.failing``, the measurements that do not reach the verdict (or ``none``)."""

    @model_validator(mode="after")
    def _something(self) -> ClaimDef:
        if not self.all and self.like is None:
            raise ValueError("a claim needs all (expressions) or like (a comparison)")
        return self


class SpecDef(_Strict):
    """How one reported quantity is measured and judged."""

    path: str
    case: str
    tolerance: str
    measure: str | None = None
    claim: ClaimDef | None = None
    limits: dict[str, float] = Field(default_factory=dict)
    qualitative: bool = False
    note: str = ""
    keys: list[str] | dict[str, str] | None = None
    assign: bool = False
    """``measure`` is a list (with ``<measure>_names`` beside it) and the paper's values of the
    specs that share it and the case are matched to its entries one to one, nearest first (the
    paper does not say which entry is which); the row's value is the entry assigned to it, and
    its note sees ``assigned.name``."""

    @field_validator("keys", mode="before")
    @classmethod
    def _str_keys(cls, v: Any) -> Any:
        if isinstance(v, dict):
            return {str(k): str(x) for k, x in v.items()}
        if isinstance(v, list):
            return [str(x) for x in v]
        return v

    @model_validator(mode="after")
    def _one_kind(self) -> SpecDef:
        if (self.measure is None) == (self.claim is None):
            raise ValueError("give either measure or claim")
        if self.assign and self.measure is None:
            raise ValueError("assign needs a measure (a list)")
        return self

    def expand(self) -> list[SpecDef]:
        """One spec per key (``{key}``, ``{item}`` substituted); itself without ``keys``."""
        if self.keys is None:
            return [self]
        pairs = self.keys.items() if isinstance(self.keys, dict) else [(k, k) for k in self.keys]
        out = []
        for key, item in pairs:
            def sub(text: str, key: str = key, item: str = item) -> str:
                return text.replace("{key}", key).replace("{item}", item)

            data = self.model_dump(exclude={"keys"})
            data["path"], data["note"] = sub(self.path), sub(self.note)
            if self.measure is not None:
                data["measure"] = sub(self.measure)
            if self.claim is not None:
                data["claim"] = {**self.claim.model_dump(), "all": [sub(e) for e in self.claim.all],
                                 "shows": sub(self.claim.shows)}
            out.append(SpecDef.model_validate(data))
        return out

    def conditions(self) -> list[Expr]:
        return [Expr.parse(e) for e in self.claim.all] if self.claim else []


class SignalAt(_Strict):
    """A signal of a case at a time (deg, deg/s): :func:`rcsim.sim.metrics.signal_at_deg`."""

    signal_at: str
    case: str
    t_s: float | str
    """A number or a reference (``paper.fig2_avsc_fc1.settle_within_s``)."""


class NoteDef(_Strict):
    text: str
    values: dict[str, str | SignalAt] = Field(default_factory=dict)
    when: tuple[str, ...] = ()
    """Premises of the wording: expressions that must hold."""


class ReadingDef(_Strict):
    case: str
    label: str


class ReadingsDef(_Strict):
    title: str
    readings: dict[str, ReadingDef] = Field(min_length=1)
    scored: dict[str, str] = Field(min_length=1)
    """Paper group scored for every reading -> its column heading in the report."""
    rank_by: str
    candidates: tuple[str, ...] = Field(min_length=1)
    paper: str
    text: str
    when: tuple[str, ...] = ()


class SteadyRollsDef(_Strict):
    case: str
    paper_beta_deg: str
    figure: str


class Tables(_Strict):
    """The whole of ``reproduction.yaml``; :func:`load_tables` validates its cross-references."""

    tolerances: dict[str, ToleranceDef] = Field(min_length=1)
    cases: dict[str, CaseDef] = Field(min_length=1)
    figures: dict[str, FigureDef]
    specs: tuple[SpecDef, ...] = Field(min_length=1)
    readings: ReadingsDef
    steady_rolls: SteadyRollsDef
    notes: tuple[NoteDef, ...] = ()

    @functools.cached_property
    def expanded(self) -> tuple[SpecDef, ...]:
        """Every spec with its ``keys`` expanded, in file order."""
        return tuple(s for spec in self.specs for s in spec.expand())

    def tolerance(self, spec: SpecDef) -> Tolerance:
        return self.tolerances[spec.tolerance].tolerance()


# --- cross-references ----------------------------------------------------------------------

def _known_measure(name: str) -> bool:
    return name in MEASUREMENTS


def _check_ref(ref: str, roots: Mapping[str, Any], tables: Tables, paper: Mapping[str, Any]) -> str | None:
    """Why ``ref`` cannot resolve (None if it can, as far as the tables tell)."""
    head, *rest = ref.split(".")
    if head not in RESERVED:
        if "" not in roots:
            return f"{ref!r}: no measurements of a case here"
        if _known_measure(head):
            return None
        return f"unknown measurement {head!r}" + (f" in {ref!r}" if rest else "")
    if head not in roots:
        return f"{ref!r}: {head} is not available here"
    if head == "paper":
        try:
            lookup(paper, ".".join(rest))
        except (KeyError, IndexError, ValueError, TypeError):
            return f"{ref!r}: no such entry in paper_figures.yaml"
        return None
    if head == "cases":
        if len(rest) < 2:
            return f"{ref!r}: write cases.<case>.<measurement>"
        if rest[0] not in tables.cases:
            return f"{ref!r}: unknown case {rest[0]!r}"
        return None if _known_measure(rest[1]) else f"unknown measurement {rest[1]!r} in {ref!r}"
    if head == "matched":
        return None if ".".join(rest) in {s.path for s in tables.expanded} else f"{ref!r}: no such spec"
    allowed = roots[head]
    if allowed is None:
        return None
    if not rest or rest[0] not in allowed:
        return f"{ref!r}: unknown {head} entry (known: {', '.join(allowed) or 'none'})"
    if head in ("readings", "ranked") and len(rest) >= 2:
        field = rest[1]
        if field not in ("label", "case", "matched", "scored") and not _known_measure(field):
            return f"unknown measurement {field!r} in {ref!r}"
        if field in ("matched", "scored") and (len(rest) < 3 or rest[2] not in tables.readings.scored):
            return f"{ref!r}: write {field}.<group> with a group of readings.scored"
    return None


def _check_template(text: str, key: str, roots, tables, paper) -> None:
    try:
        refs = references(text)
    except TemplateError as exc:
        raise ValueError(f"{key}: {exc}") from None
    for ref in refs:
        why = _check_ref(ref, roots, tables, paper)
        if why:
            raise ValueError(f"{key}: {why}")


def _check_expr(text: str, key: str, roots, tables, paper) -> None:
    try:
        expr = Expr.parse(text)
    except TemplateError as exc:
        raise ValueError(f"{key}: {exc}") from None
    for ref in expr.references():
        why = _check_ref(ref, roots, tables, paper)
        if why:
            raise ValueError(f"{key}: {why}")


def check_tables(tables: Tables, paper: Mapping[str, Any]) -> None:
    """Every cross-reference of ``tables``: cases, tolerances, paper paths, measurement names,
    template fields and expressions; and that the specs cover every quantity of ``paper``
    exactly once. Raises ``ValueError("key: reason")`` on the first problem."""
    case_names = set(tables.cases)
    for name, case in tables.cases.items():
        _check_template(case.title, f"cases.{name}.title", {"": True}, tables, paper)
    from ...plotting.runs import PANELS

    for name, fig in tables.figures.items():
        for c in fig.cases:
            if c not in case_names:
                raise ValueError(f"figures.{name}.cases: unknown case {c!r}")
        for p in fig.panel_keys():
            if p not in PANELS:
                raise ValueError(f"figures.{name}.panels: unknown panel {p!r} (known: response, "
                                 f"estimates, {', '.join(PANELS)})")
        _check_template(fig.title, f"figures.{name}.title", {"cases": None, "paper": None}, tables, paper)
    seen: set[str] = set()
    for spec in tables.expanded:
        key = f"specs[{spec.path}]"
        if spec.path in seen:
            raise ValueError(f"{key}: reported quantity measured twice")
        seen.add(spec.path)
        if spec.case not in case_names:
            raise ValueError(f"{key}.case: unknown case {spec.case!r}")
        if spec.tolerance not in tables.tolerances:
            raise ValueError(f"{key}.tolerance: unknown tolerance {spec.tolerance!r} "
                             f"(known: {', '.join(tables.tolerances)})")
        is_claim = tables.tolerances[spec.tolerance].kind == "claim"
        if is_claim != (spec.claim is not None):
            raise ValueError(f"{key}.tolerance: a claim needs a claim tolerance, a measure a numeric one")
        try:
            lookup(paper, spec.path)
        except (KeyError, IndexError, ValueError, TypeError):
            raise ValueError(f"{key}.path: no such quantity in paper_figures.yaml") from None
        if spec.measure is not None and not _known_measure(spec.measure):
            raise ValueError(f"{key}.measure: unknown measurement {spec.measure!r}")
        if spec.assign and not _known_measure(f"{spec.measure}_names"):
            raise ValueError(f"{key}.assign: no measurement {spec.measure}_names beside {spec.measure!r}")
        roots = {"": True, "cases": None, "paper": None, "limits": tuple(spec.limits)}
        if spec.assign:
            roots["assigned"] = ("name",)
        _check_template(spec.note, f"{key}.note", roots, tables, paper)
        if spec.claim is not None:
            like = spec.claim.like
            if like is not None:
                if like.case not in case_names:
                    raise ValueError(f"{key}.claim.like.case: unknown case {like.case!r}")
                for tol, m in like.pairs():
                    if tol not in tables.tolerances or tables.tolerances[tol].kind == "claim":
                        raise ValueError(f"{key}.claim.like.within: {tol!r} is not a numeric tolerance")
                    if not _known_measure(m):
                        raise ValueError(f"{key}.claim.like.within.{tol}: unknown measurement {m!r}")
                roots = {**roots, "like": ("failing",)}
            _check_template(spec.claim.shows, f"{key}.claim.shows", roots, tables, paper)
            for i, e in enumerate(spec.claim.all):
                _check_expr(e, f"{key}.claim.all.{i}", roots, tables, paper)
    missing = sorted(set(paper_leaves(paper)) - seen)
    if missing:
        raise ValueError(f"specs: no measurement for reported quantities: {', '.join(missing)}")
    _check_readings(tables, paper)
    sr = tables.steady_rolls
    if sr.case not in case_names:
        raise ValueError(f"steady_rolls.case: unknown case {sr.case!r}")
    _check_expr(sr.paper_beta_deg, "steady_rolls.paper_beta_deg", {"paper": None}, tables, paper)
    for i, note in enumerate(tables.notes):
        names = tuple(note.values)
        roots = {"cases": None, "paper": None, "values": names, "matched": None,
                 "analysis": ("steady_rolls",)}
        for vname, v in note.values.items():
            vkey = f"notes.{i}.values.{vname}"
            if isinstance(v, SignalAt):
                if v.case not in case_names:
                    raise ValueError(f"{vkey}.case: unknown case {v.case!r}")
                if isinstance(v.t_s, str):
                    _check_expr(v.t_s, f"{vkey}.t_s", {"paper": None, "cases": None}, tables, paper)
            else:
                _check_expr(v, vkey, {"cases": None, "paper": None, "matched": None}, tables, paper)
        _check_template(note.text, f"notes.{i}.text", roots, tables, paper)
        # premises are checked from measurements alone (``--check``): no signal values
        expr_values = tuple(k for k, v in note.values.items() if not isinstance(v, SignalAt))
        premise_roots = {**roots, "values": expr_values, "analysis": ()}
        for j, e in enumerate(note.when):
            _check_expr(e, f"notes.{i}.when.{j}", premise_roots, tables, paper)


def _check_readings(tables: Tables, paper: Mapping[str, Any]) -> None:
    rd = tables.readings
    for rid, r in rd.readings.items():
        if r.case not in tables.cases:
            raise ValueError(f"readings.readings.{rid}.case: unknown case {r.case!r}")
        _check_template(r.label, f"readings.readings.{rid}.label", {"": True}, tables, paper)
    groups = {s.path.partition(".")[0] for s in tables.expanded}
    for g in rd.scored:
        if g not in groups:
            raise ValueError(f"readings.scored: {g!r} is not a figure of the specs")
    if rd.rank_by not in rd.scored:
        raise ValueError(f"readings.rank_by: {rd.rank_by!r} is not one of readings.scored")
    for c in rd.candidates:
        if c not in rd.readings:
            raise ValueError(f"readings.candidates: unknown reading {c!r}")
    ids = tuple(rd.readings)
    roots = {"readings": ids, "ranked": tuple(str(i) for i in range(len(rd.candidates))),
             "paper": None, "cases": None}
    for name in ("title", "paper", "text"):
        _check_template(getattr(rd, name), f"readings.{name}", roots, tables, paper)
    for j, e in enumerate(rd.when):
        _check_expr(e, f"readings.when.{j}", roots, tables, paper)


# --- loading -------------------------------------------------------------------------------

def packaged_tables_path() -> Path:
    return Path(str(resources.files("rcsim").joinpath("data", "reproduction.yaml")))


def _format_error(exc: ValidationError) -> tuple[str, str]:
    err = exc.errors()[0]
    key = ".".join(str(p) for p in err["loc"]) or "(top level)"
    msg = err["msg"]
    if err["type"] == "extra_forbidden":
        msg = "unknown key"
    elif err["type"] == "missing":
        msg = "required key is missing"
    elif msg.startswith("Value error, "):
        msg = msg[len("Value error, "):]
    return key, msg


def validate_tables(data: object, source: str | Path, paper: Mapping[str, Any]) -> Tables:
    """Validate parsed YAML: schema, then cross-references; :class:`TablesError` on the first
    problem."""
    if not isinstance(data, dict):
        raise TablesError(source, None, "reproduction tables must be a YAML mapping")
    try:
        tables = Tables.model_validate(data)
    except ValidationError as exc:
        raise TablesError(source, *_format_error(exc)) from None
    try:
        check_tables(tables, paper)
    except ValueError as exc:
        key, _, reason = str(exc).partition(": ")
        raise TablesError(source, key, reason) from None
    return tables


@functools.lru_cache(maxsize=8)
def _load(path: str, mtime_ns: int) -> Tables:
    from ..report import load_paper

    p = Path(path)
    try:
        data = yaml.load(p.read_text(), Loader=_LOADER)  # noqa: S506 - a safe loader
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        raise TablesError(p, None, f"malformed YAML{where}: {getattr(exc, 'problem', exc)}") from None
    return validate_tables(data, p.name if p == packaged_tables_path() else p, load_paper())


def load_tables(path: str | Path | None = None) -> Tables:
    """The reproduction tables at ``path`` (default: the packaged ``reproduction.yaml``),
    validated; parsed once per file version."""
    p = Path(path) if path is not None else packaged_tables_path()
    try:
        mtime = p.stat().st_mtime_ns
    except OSError:
        raise TablesError(p, None, "file not found") from None
    return _load(str(p), mtime)


__all__ = ["CaseDef", "ClaimDef", "FigureDef", "LikeDef", "NoteDef", "ReadingDef", "ReadingsDef", "SignalAt",
           "SpecDef", "SteadyRollsDef", "Tables", "TablesError", "ToleranceDef", "check_tables",
           "load_tables", "packaged_tables_path", "validate_tables"]
