"""Parsers of the option values the sweep commands share: ``--set KEY=VALUE`` and
``--save-histories``. A bad value is an :class:`~rcsim.base.errors.InputError` naming the
option (one line on stderr, exit 2)."""

from __future__ import annotations

import json
from collections.abc import Sequence
from typing import Any, Literal

from ..base.errors import InputError
from ..base.limits import MAX_DEPTH, TOO_DEEP, depth


def parse_histories(text: str | None, option: str = "--save-histories") -> list[int] | Literal["all"] | None:
    """``--save-histories`` (or ``option``): ``all`` or comma-separated run indices, each >= 0
    (None: not given). A bad value names the option, never a file."""
    if text is None:
        return None
    if text.strip() == "all":
        return "all"
    try:
        values = [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise InputError(option, None, f"expected 'all' or run indices such as 0,3,5, got {text!r}") from None
    negative = [v for v in values if v < 0]
    if negative:
        raise InputError(option, None, f"run indices start at 0, got {negative[0]}")
    return values


def parse_overrides(items: Sequence[str] | None) -> dict[str, Any]:
    """``--set KEY=VALUE`` options -> ``{dotted key: value}`` (applied with
    :func:`rcsim.base.dotted.set_dotted`); the value is read as JSON (numbers, lists) or else
    kept as a string."""
    out: dict[str, Any] = {}
    for item in items or ():
        key, sep, text = item.partition("=")
        if not sep or not key.strip():
            raise InputError("--set", None, f"expected KEY=VALUE, got {item!r}")
        try:
            value = json.loads(text)
            too_deep = depth(value) > MAX_DEPTH
        except json.JSONDecodeError:
            value, too_deep = text, False
        except RecursionError:  # deeper than the JSON decoder goes
            too_deep = True
        if too_deep:
            raise InputError("--set", key.strip(), f"the value is {TOO_DEEP}")
        out[key.strip()] = value
    return out


__all__ = ["parse_histories", "parse_overrides"]
