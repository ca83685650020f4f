"""Validation at the input boundary: a parsed document through a pydantic model, and the first
pydantic error as ``(dotted key, reason)``, the key and reason of a one-line
:class:`~rcsim.base.errors.InputError`."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, TypeVar

from pydantic import BaseModel, ValidationError

from .errors import InputError

TOP_LEVEL = "(top level)"
"""The key named when an error concerns the whole document."""

_REASONS = {
    "extra_forbidden": "unknown key",
    "missing": "required key is missing",
    "finite_number": "not a finite number",
}

M = TypeVar("M", bound=BaseModel)


def _has(node: Any, part: Any) -> bool:
    if isinstance(node, list):
        return isinstance(part, int) and 0 <= part < len(node)
    return isinstance(node, Mapping) and part in node


def _location(loc: Sequence[Any], data: Any) -> list[str]:
    """``loc`` without the tags pydantic inserts for unions: a part that names nothing in the
    input (a law's name after ``controller``, a member type such as ``list[int]``) is dropped,
    unless it is the last part (a missing or unknown key)."""
    out: list[str] = []
    node = data
    for n, part in enumerate(loc):
        last = n == len(loc) - 1
        if _has(node, part):
            node = node[part]
        elif not last:
            continue  # a union tag
        out.append(str(part))
    return out


def format_validation_error(exc: ValidationError, data: Any = None,
                            tags: Mapping[str, Sequence[str]] | None = None) -> tuple[str, str]:
    """The first error of ``exc`` as ``(dotted key, reason)``.

    ``data`` is the validated input (to tell the keys of the location from union tags);
    ``tags`` maps a discriminator key to its known values (``{"law": ("avsc", ...)}``) for the
    message of a missing or unknown tag. A list element is ``key.i``. Reasons: ``unknown key``,
    ``required key is missing``, ``not a finite number`` (NaN, inf), a validator's own message
    (a cross-field check may blame a key: ``"solver.output_dt_s: must not exceed duration_s"``),
    else pydantic's.
    """
    err = exc.errors()[0]
    kind = err["type"]
    loc = _location(err["loc"], data) if data is not None else [str(p) for p in err["loc"]]
    msg = _REASONS.get(kind, err["msg"])
    if msg.startswith("Value error, "):
        msg = msg[len("Value error, "):]
        head, sep, rest = msg.partition(": ")
        if sep and "." in head and " " not in head:
            loc, msg = [*loc, head], rest
    if kind in ("union_tag_invalid", "union_tag_not_found"):
        ctx = err.get("ctx") or {}
        disc = str(ctx.get("discriminator", "")).strip("'")
        known_tags = (tags or {}).get(disc)
        known = (", ".join(known_tags) if known_tags is not None
                 else str(ctx.get("expected_tags", "")).replace("'", ""))
        loc = [*loc, disc] if disc else loc
        name = disc or "tag"
        msg = (f"unknown {name} {ctx.get('tag')!r} (known: {known})" if kind == "union_tag_invalid"
               else f"required key is missing (one of: {known})" if known else "required key is missing")
    return (".".join(loc) or TOP_LEVEL), msg


def validate(model: type[M], data: Any, source: object, error: type[InputError] = InputError,
             tags: Mapping[str, Sequence[str]] | None = None) -> M:
    """``model`` validated from ``data``; the first problem is ``error(source, key, reason)``."""
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        key, reason = format_validation_error(exc, data, tags)
        raise error(source, key, reason) from None




def path_argument(value: object, name: str, function: str) -> Path:
    """``value`` as a :class:`~pathlib.Path`; anything but a ``str`` or ``os.PathLike`` is a
    ``TypeError`` naming ``function``'s parameter ``name`` (not ``Path``'s own message)."""
    if isinstance(value, str | os.PathLike):
        return Path(value)
    raise TypeError(f"{function}(): {name} must be a path (str or os.PathLike), got {type(value).__name__}")


def type_argument(value: Any, expected: type | tuple[type, ...], name: str, function: str, what: str) -> Any:
    """``value`` if it is an instance of ``expected``, else a ``TypeError`` naming ``function``'s
    parameter ``name`` and what it must be (``what``: 'a Config or a path')."""
    if isinstance(value, expected):
        return value
    raise TypeError(f"{function}(): {name} must be {what}, got {type(value).__name__}")


__all__ = ["TOP_LEVEL", "format_validation_error", "path_argument", "type_argument", "validate"]
