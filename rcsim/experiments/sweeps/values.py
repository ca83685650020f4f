"""The value grammar of sweeps: what a key's values may be written as, and how an axis is
labelled.

``start:stop:lin|log:n`` is n values from start to stop (both included), evenly or
logarithmically spaced; ``a,b,c`` a list; ``a`` one value. In a spec file a key's values may
also be a YAML list (numbers or strings) or one number.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np

from ...base.dotted import split_key

GAMMA_KEYS = {1: "controller.gamma[0]", 2: "controller.gamma[1]", 3: "controller.gamma[2]"}
"""The paper's gamma_i (1-based) and the config element it is."""

_RANGE = re.compile(r"^(?P<start>[^:]+):(?P<stop>[^:]+):(?P<spacing>[a-z]+):(?P<n>[^:]+)$")


class TooManyValuesError(ValueError):
    """More values than the caller's ``limit`` (``count`` of them), found before making them."""

    def __init__(self, count: int, limit: int) -> None:
        self.count = count
        self.limit = limit
        super().__init__(f"{count} values, more than the limit of {limit}")


class AxisValues(NamedTuple):
    """A swept key's values and how they were given (``spacing``): ``"lin"`` or ``"log"`` for a
    range, ``"list"`` for a list (a list whose values have a constant ratio and no constant
    step is called ``"log"``)."""

    values: tuple[Any, ...]
    spacing: str


def parse_values(text: str, limit: int | None = None) -> AxisValues:
    """``start:stop:lin|log:n`` -> n values, ``a,b,c`` -> a list, ``a`` -> one value.

    Returns ``(values, spacing)`` with spacing ``lin``, ``log`` or ``list``. Raises
    ``ValueError`` with the reason (the caller names the key); more than ``limit`` values is
    :class:`TooManyValuesError`, raised before they are made.
    """
    s = text.strip()
    if not s:
        raise ValueError("empty value")
    if ":" in s:
        m = _RANGE.match(s)
        if m is None or m["spacing"] not in ("lin", "log"):
            raise ValueError(f"malformed range {text!r} (expected start:stop:lin|log:n)")
        try:
            start, stop, n = float(m["start"]), float(m["stop"]), int(m["n"])
        except ValueError:
            raise ValueError(f"malformed range {text!r} (start and stop numbers, n an integer)") from None
        if n < 1:
            raise ValueError(f"empty range {text!r} (n = {n})")
        if n == 1 and start != stop:  # both ends cannot be included: which was meant?
            raise ValueError(f"range {text!r} has one value for two ends (n = 1): give n >= 2 or one value")
        if limit is not None and n > limit:
            raise TooManyValuesError(n, limit)
        if m["spacing"] == "log":
            if start <= 0 or stop <= 0:
                raise ValueError(f"log range {text!r} needs start and stop > 0")
            return AxisValues(tuple(float(v) for v in np.geomspace(start, stop, n)), "log")
        return AxisValues(tuple(float(v) for v in np.linspace(start, stop, n)), "lin")
    items = [x.strip() for x in s.split(",")]
    if limit is not None and len(items) > limit:
        raise TooManyValuesError(len(items), limit)
    if any(not x for x in items):
        raise ValueError(f"empty item in list {text!r}")
    try:
        return AxisValues(tuple(float(x) for x in items), "list")
    except ValueError:
        raise ValueError(f"malformed list {text!r} (expected numbers separated by commas, "
                         "or start:stop:lin|log:n)") from None


def looks_log_spaced(values: Sequence[float]) -> bool:
    """Whether positive ``values`` (3 or more) have a constant ratio and no constant step."""
    v = np.asarray(values, dtype=float)
    if v.size < 3 or not np.all(v > 0):
        return False
    ratios = v[1:] / v[:-1]
    steps = np.diff(v)
    return bool(np.allclose(ratios, ratios[0], rtol=1e-6) and not np.allclose(steps, steps[0], rtol=1e-6))


def axis_values(raw: Any, limit: int | None = None) -> AxisValues:
    """A key's values as a spec gives them (text in the grammar above, a YAML list of numbers
    or strings, or one number) -> ``(values, spacing)``; raises ``ValueError``
    (:class:`TooManyValuesError` beyond ``limit``)."""
    if isinstance(raw, str):
        values, spacing = parse_values(raw, limit)
        return AxisValues(values, "log" if spacing == "list" and looks_log_spaced(values) else spacing)
    if isinstance(raw, bool):
        raise ValueError(f"values must be numbers or strings, got {raw!r}")
    if isinstance(raw, int | float):
        return AxisValues((raw,), "list")
    if not isinstance(raw, list):
        raise ValueError("expected a list of values, a range start:stop:lin|log:n, or one value")
    if not raw:
        raise ValueError("empty list of values")
    if limit is not None and len(raw) > limit:
        raise TooManyValuesError(len(raw), limit)
    for v in raw:
        if isinstance(v, bool) or not isinstance(v, int | float | str):
            raise ValueError(f"values must be numbers or strings, got {v!r}")
    numeric = not any(isinstance(v, str) for v in raw)
    return tuple(raw), ("log" if numeric and looks_log_spaced(raw) else "list")


def axis_label(key: str) -> str:
    """A short label for a varied key: ``controller.gamma[1]`` -> ``gamma2`` (the paper's
    1-based gamma_i), ``controller.C1`` -> ``C1``, ``controller.K[1]`` -> ``K[1]``."""
    for k, v in GAMMA_KEYS.items():
        if key == v:
            return f"gamma{k}"
    try:
        parts = split_key(key)
    except ValueError:
        return key
    names = [i for i, p in enumerate(parts) if isinstance(p, str)]
    return str(parts[names[-1]]) + "".join(f"[{p}]" for p in parts[names[-1] + 1:])


def format_value(value: Any) -> str:
    """A varied value as the summaries print it (``0.1``, ``1e+03``, ``sat``)."""
    return f"{value:g}" if isinstance(value, float) else str(value)


__all__ = ["GAMMA_KEYS", "AxisValues", "TooManyValuesError", "axis_label", "axis_values",
           "format_value", "looks_log_spaced", "parse_values"]
