"""References, templates and expressions: how the reproduction tables name values.

Pure string logic, no rcsim imports. Three notions:

- a **reference** is a dotted path into a *scope* (nested mappings and lists; a numeric part
  indexes a list): ``beta_peak_abs_deg``, ``cases.fig2_design.beta_peak_abs_deg``,
  ``paper.fig2_avsc_fc1.delta_peak_deg.e``, ``gamma.2``;
- a **template** is a :meth:`str.format` string whose fields are references, with an optional
  format spec: ``"the command filter alone needs {t_settle_ref_s:.1f} s"``; a list renders
  as ``(a, b, c)`` with the spec applied to each item;
- an **expression** is a reference or a number, or two of them joined by one operator
  (``<  <=  >  >=  ==  !=  +  -  *  /``), written with spaces: ``"beta_min_deg < limits.beta_deg"``,
  ``"paper.fig3_avsc_fc2.delta_peak_deg.e / cases.fig3.elevator_trim_deg"``.

:func:`stray_numbers` finds the numbers a template writes outside its fields, which is how the
tests keep every number of the report's prose tied to a measurement or to the paper.
"""

from __future__ import annotations

import math
import operator
import re
import string
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

_REF = re.compile(r"^[A-Za-z_]\w*(\.\w+)*$")
_FORMATTER = string.Formatter()

OPERATORS = {"<": operator.lt, "<=": operator.le, ">": operator.gt, ">=": operator.ge,
             "==": operator.eq, "!=": operator.ne, "+": operator.add, "-": operator.sub,
             "*": operator.mul, "/": operator.truediv}


class TemplateError(ValueError):
    """A template, reference or expression that cannot be parsed or resolved."""


def is_reference(text: str) -> bool:
    return bool(_REF.match(text))


def resolve(ref: str, scope: Mapping[str, Any]) -> Any:
    """The value at dotted path ``ref`` in ``scope``; :class:`TemplateError` if absent."""
    node: Any = scope
    for part in ref.split("."):
        if isinstance(node, Mapping):
            if part in node:
                node = node[part]
                continue
            if part.isdigit() and int(part) in node:
                node = node[int(part)]
                continue
        elif isinstance(node, Sequence) and not isinstance(node, str) and part.isdigit() \
                and int(part) < len(node):
            node = node[int(part)]
            continue
        raise TemplateError(f"{ref}: no value for {part!r}")
    return node


def fields(template: str) -> list[tuple[str, str]]:
    """The ``(reference, format spec)`` of every field of ``template``, in order."""
    out = []
    try:
        parsed = list(_FORMATTER.parse(template))
    except ValueError as exc:
        raise TemplateError(f"{template!r}: {exc}") from None
    for _, name, spec, conversion in parsed:
        if name is None:
            continue
        if conversion is not None:
            raise TemplateError(f"{{{name}!{conversion}}}: no conversions, only a format spec")
        if not is_reference(name):
            raise TemplateError(f"{{{name}}}: a field must be a dotted reference")
        if "{" in (spec or ""):
            raise TemplateError(f"{{{name}:{spec}}}: no nested fields")
        out.append((name, spec or ""))
    return out


def references(template: str) -> list[str]:
    return [name for name, _ in fields(template)]


def format_value(value: Any, spec: str = "") -> str:
    """``value`` formatted with ``spec``; lists and tuples as ``(a, b, c)``, item by item."""
    if isinstance(value, list | tuple):
        return "(" + ", ".join(format_value(v, spec) for v in value) + ")"
    if isinstance(value, bool) or value is None:
        return str(value)
    try:
        return format(value, spec)
    except (TypeError, ValueError) as exc:
        raise TemplateError(f"cannot format {value!r} with {spec!r}: {exc}") from None


def render(template: str, scope: Mapping[str, Any], missing: str | None = None) -> str:
    """``template`` with every field replaced by its value in ``scope``. A field that does not
    resolve raises :class:`TemplateError`, or renders as ``missing`` if that is given."""
    out = []
    for literal, name, spec, _ in _FORMATTER.parse(template):
        out.append(literal)
        if name is None:
            continue
        try:
            value = resolve(name, scope)
        except TemplateError:
            if missing is None:
                raise
            out.append(missing)
            continue
        out.append(format_value(value, spec or ""))
    return "".join(out)


def literal_text(template: str) -> str:
    """``template`` without its fields (what it writes whatever the values)."""
    return "".join(literal for literal, *_ in _FORMATTER.parse(template))


_NAMES_WITH_DIGITS = re.compile(
    r"[A-Za-z_]\w*\d\w*"                    # identifiers: FC1, gamma2, w_a10, s11*l_beta, u_s1
    r"|\b(?:Figs?|Eq)\.\s?\d+(?:[-/]\d+)*"   # the paper's figure and equation numbers
    r"|\bEqs\.\s?\d+(?:(?:[-/]|,\s?)\d+)*"    # Eqs. 35, 37
    r"|\bsections?\s\d+(?:\.\d+)*"           # docs/model.md section numbers
)
_NUMBER = re.compile(r"\d+(?:\.\d+)?")


def stray_numbers(template: str) -> list[str]:
    """Numbers ``template`` writes as literal text, outside its fields. Digits that belong to
    names are not numbers: identifiers (FC1, gamma2, w_a10, u_s1), the paper's ``Fig. N`` and
    ``Eq. N``, and ``section N.M`` of docs/model.md. Anything else is a value that should come
    from a measurement or from paper_figures.yaml through a field."""
    return _NUMBER.findall(_NAMES_WITH_DIGITS.sub(" ", literal_text(template)))


@dataclass(frozen=True)
class Expr:
    """``left`` alone, or ``left op right``; operands are references or numbers."""

    left: str | float
    op: str | None = None
    right: str | float | None = None

    @classmethod
    def parse(cls, text: str) -> Expr:
        tokens = str(text).split()
        if len(tokens) == 1:
            return cls(_operand(tokens[0], text))
        if len(tokens) == 3 and tokens[1] in OPERATORS:
            return cls(_operand(tokens[0], text), tokens[1], _operand(tokens[2], text))
        raise TemplateError(f"{text!r}: expected 'a', or 'a OP b' with OP one of {' '.join(OPERATORS)}")

    def references(self) -> list[str]:
        return [x for x in (self.left, self.right) if isinstance(x, str)]

    def evaluate(self, scope: Mapping[str, Any]) -> Any:
        left = _value(self.left, scope)
        if self.op is None:
            return left
        right = _value(self.right, scope)
        if self.op == "/" and right == 0:
            return math.nan
        return OPERATORS[self.op](left, right)

    def __str__(self) -> str:
        parts = [self.left] if self.op is None else [self.left, self.op, self.right]
        return " ".join(f"{p:g}" if isinstance(p, float) else str(p) for p in parts)


def _operand(token: str, text: str) -> str | float:
    try:
        return float(token)
    except ValueError:
        pass
    if not is_reference(token):
        raise TemplateError(f"{text!r}: {token!r} is neither a number nor a reference")
    return token


def _value(operand: str | float | None, scope: Mapping[str, Any]) -> Any:
    return resolve(operand, scope) if isinstance(operand, str) else operand


__all__ = ["Expr", "TemplateError", "fields", "format_value", "is_reference",
           "literal_text", "references", "render", "resolve", "stray_numbers"]
