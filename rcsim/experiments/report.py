"""The reproduction report: the paper's reported numbers next to rcsim's, with verdicts.

Pure logic, no simulation: the paper's numbers (:func:`load_paper`,
``rcsim/data/paper_figures.yaml``: the values the paper reports in its Section IV and
appendix, transcribed from its text), the verdict logic (:class:`Tolerance`), one
:class:`Row` per reported quantity and the :class:`Report` that renders report.md and
report.json. Which case measures which quantity, and with which tolerance, is data
(``rcsim/data/reproduction.yaml``, :mod:`rcsim.experiments.reproduction`).
Each row's verdict follows a stated :class:`Tolerance`:

- ``abs``: ``|rcsim - paper| <= match`` matches, ``<= close`` is close, else differs;
- ``rel``: the same on ``|rcsim - paper| / |paper|``;
- ``upper``: the paper states a bound ("within", "less than"): ``rcsim <= paper`` matches,
  ``rcsim <= close * paper`` is close, else differs;
- ``approx``: the paper says "about": ``|rcsim/paper - 1| <= match`` matches, ``rcsim/paper``
  within a factor ``close`` is close, else differs;
- ``claim``: a qualitative statement checked by a stated predicate (matches or differs).
"""

from __future__ import annotations

import functools
import json
import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from importlib import resources
from typing import Any, Literal

import yaml

Verdict = Literal["matches", "close", "differs"]
VERDICTS: tuple[str, ...] = ("matches", "close", "differs")


@dataclass(frozen=True)
class Tolerance:
    """How a measured value is judged against the paper's (see the module docstring)."""

    kind: Literal["abs", "rel", "upper", "approx", "claim"]
    match: float = 0.0
    close: float = 0.0
    unit: str = ""

    def __post_init__(self) -> None:
        if self.kind in ("abs", "rel", "approx") and not 0 <= self.match <= self.close:
            raise ValueError(f"need 0 <= match <= close, got {self.match}, {self.close}")
        if self.kind == "upper" and self.close < 1.0:
            raise ValueError("an upper-bound tolerance needs close >= 1 (a factor on the bound)")

    def verdict(self, paper: float | bool, rcsim: float | bool) -> Verdict:
        """The verdict for one pair of values (``claim``: ``rcsim`` is the predicate's result)."""
        if self.kind == "claim":
            return "matches" if bool(rcsim) else "differs"
        if rcsim is None or not math.isfinite(rcsim):
            return "differs"
        if self.kind == "abs":
            d = abs(rcsim - paper)
        elif self.kind == "rel":
            d = abs(rcsim - paper) / abs(paper)
        elif self.kind == "approx":
            d = abs(rcsim / paper - 1.0)
            if d <= self.match:
                return "matches"
            ratio = rcsim / paper
            return "close" if ratio > 0 and 1 / self.close <= ratio <= self.close else "differs"
        else:  # upper
            if rcsim <= paper:
                return "matches"
            return "close" if rcsim <= self.close * paper else "differs"
        return "matches" if d <= self.match else ("close" if d <= self.close else "differs")

    def describe(self) -> str:
        u = f" {self.unit}" if self.unit else ""
        return {
            "abs": f"matches <= {self.match:g}{u}, close <= {self.close:g}{u}",
            "rel": f"matches <= {100 * self.match:g} %, close <= {100 * self.close:g} %",
            "upper": f"bound: matches <= paper, close <= {self.close:g} x paper",
            "approx": f"'about': matches within {100 * self.match:g} %, close within x{self.close:g}",
            "claim": "predicate (see note)",
        }[self.kind]


@dataclass(frozen=True)
class Row:
    """One reported quantity: the paper's value, rcsim's, the difference and the verdict."""

    figure: str
    quantity: str
    paper: Any
    rcsim: Any
    difference: float | None
    verdict: Verdict
    tolerance: str
    case: str
    qualitative: bool = False
    note: str = ""


def lookup(tree: Mapping[str, Any], path: str) -> Any:
    """The entry at dotted ``path`` of a nested mapping (list items by index)."""
    node: Any = tree
    for part in path.split("."):
        node = node[int(part)] if isinstance(node, list) else node[part]
    return node


def paper_leaves(tree: Mapping[str, Any], prefix: str = "") -> list[str]:
    """Every reported quantity of paper_figures.yaml as a dotted path (list items by index).

    A ``note`` beside a number only words that number ("about 1 deg") and is not a quantity
    of its own; a ``note`` standing alone is the paper's claim and is one.
    """
    out: list[str] = []
    for key, value in tree.items():
        if key == "note" and len(tree) > 1:
            continue
        path = f"{prefix}{key}"
        if isinstance(value, dict):
            out.extend(paper_leaves(value, path + "."))
        elif isinstance(value, list):
            out.extend(f"{path}.{i}" for i in range(len(value)))
        else:
            out.append(path)
    return out


@functools.lru_cache(maxsize=1)
def _paper_text() -> str:
    return resources.files("rcsim").joinpath("data", "paper_figures.yaml").read_text()


def load_paper() -> dict:
    """The paper's reported numbers, transcribed from its text (``rcsim/data/paper_figures.yaml``)."""
    return yaml.safe_load(_paper_text())


APPROXIMATE_DATA = "[docs/model.md, section 3.5](docs/model.md#35-fc2-derived-approximate)"
"""Where the model documentation says why FC2's data are an approximation."""


@dataclass
class Report:
    """Everything report.md and report.json say (all prose already filled in)."""

    rows: list[Row]
    provenance: dict[str, str]
    readings: list[dict[str, Any]] = field(default_factory=list)
    reading_verdict: str = ""
    cases: dict[str, dict[str, Any]] = field(default_factory=dict)
    meta: dict[str, Any] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    readings_title: str = "Readings"
    readings_paper: str = ""
    readings_columns: dict[str, str] = field(default_factory=dict)
    """Paper group -> column heading of the readings table."""
    case_table: list[dict[str, Any]] = field(default_factory=list)
    """One entry per case: ``case``, ``config``, ``overrides``, ``title``, ``status``."""

    def to_json(self) -> str:
        def clean(v):
            if isinstance(v, float) and not math.isfinite(v):
                return None
            if isinstance(v, dict):
                return {k: clean(x) for k, x in v.items()}
            if isinstance(v, list | tuple):
                return [clean(x) for x in v]
            return v

        return json.dumps(clean({
            "meta": self.meta, "provenance": self.provenance, "case_table": self.case_table,
            "rows": [asdict(r) for r in self.rows],
            "gamma_readings": self.readings, "gamma_reading_verdict": self.reading_verdict,
            "cases": self.cases, "notes": self.notes,
        }), indent=2)

    def to_markdown(self) -> str:
        out = ["# rcsim reproduction of Lee, Nambisan & Singh", ""]
        for k, v in self.meta.items():
            out.append(f"- {k}: {v}")
        out += ["", "## Flight-condition data", ""]
        for name, text in self.provenance.items():
            out.append(f"- **{name}**: {text}")
        if self.case_table:
            out += ["", "## Cases", "", "| case | config | overrides | what it is | status |",
                    "|---|---|---|---|---|"]
            for c in self.case_table:
                over = ", ".join(f"{k}: {_fmt(v)}" for k, v in c["overrides"].items())
                out.append(f"| {c['case']} | {c['config']} | {over} | {_fmt(c['title'])} | "
                           f"{c.get('status', '')} |")
        counts = {v: sum(r.verdict == v for r in self.rows) for v in VERDICTS}
        out += ["", "## Reported quantities", "",
                f"{len(self.rows)} rows: {counts['matches']} match, {counts['close']} close, "
                f"{counts['differs']} differ. Rows marked (Q) are FC2: its data are an approximation "
                f"({APPROXIMATE_DATA}), so those comparisons are qualitative.", "",
                "| figure | quantity | paper | rcsim | difference | verdict | tolerance | note |",
                "|---|---|---|---|---|---|---|---|"]
        for r in self.rows:
            q = " (Q)" if r.qualitative else ""
            out.append(f"| {r.figure}{q} | {r.quantity} | {_fmt(r.paper)} | {_fmt(r.rcsim)} | "
                       f"{_fmt(r.difference)} | {r.verdict} | {r.tolerance} | {_fmt(r.note)} |")
        if self.readings:
            heads = list(self.readings_columns.values())
            out += ["", f"## {self.readings_title}", "",
                    "| reading | gamma | peak abs(beta) (deg) | peak delta a, r, e (deg) | peak p (deg/s) | "
                    "u_s1 | largest w_a entry | " + " | ".join(heads) + " |",
                    "|---|---|---|---|---|---|---|" + "---|" * len(heads)]
            for rd in self.readings:
                matched = " | ".join(rd["matched"][g] for g in self.readings_columns)
                out.append(
                    f"| {rd['reading']} | {_fmt_gamma(rd['gamma'])} | {rd['beta_peak_abs_deg']:.4g} | "
                    f"{rd['delta_a_peak_deg']:.2f}, {rd['delta_r_peak_deg']:.2f}, "
                    f"{rd['delta_e_peak_deg']:.2f} | "
                    f"{rd['p_peak_degps']:.1f} | {rd['u_s1_true']:.4f} | {rd['w_a_largest']:.1f} "
                    f"({rd['w_a_largest_name']}) | {matched} |")
            out += ["", self.readings_paper, "", self.reading_verdict]
        if self.notes:
            out += ["", "## Notes on the differences", ""]
            out += [f"- {n}" for n in self.notes]
        return "\n".join(out) + "\n"


def _fmt_gamma(gamma: Any) -> str:
    return "(" + ", ".join(f"{g:g}" for g in gamma) + ")" if gamma is not None else ""


def _fmt(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return str(v)
    if isinstance(v, float):
        return "" if not math.isfinite(v) else f"{v:.4g}"
    if isinstance(v, dict):
        return ", ".join(f"{k} {_fmt(x)}" for k, x in v.items())
    return str(v).replace("|", "/")
