"""Dotted keys into nested mappings: ``controller.gamma[1]`` (or ``controller.gamma.1``) is
element 1 of the list ``gamma`` of the mapping ``controller``.

One grammar and one pair of functions for every place that names a value inside a document:
``--set KEY=VALUE``, a sweep's ``fixed`` and ``vary`` keys, a campaign's ``fixed``,
:meth:`rcsim.io.config.Config.with_updates`, and the report's paths into the paper's figures.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, MutableMapping
from typing import Any

from .errors import InputError

_PART = re.compile(r"(?P<name>[A-Za-z_]\w*)(?P<index>(?:\[\d+\])*)")
_INDEX = re.compile(r"\[(\d+)\]")

MALFORMED = ("malformed key (expected a dotted key such as controller.C1, or controller.gamma[0] "
             "for one element)")

_MISSING = object()


def split_key(key: str) -> list[str | int]:
    """``"controller.gamma[1]"`` -> ``["controller", "gamma", 1]``; a part of digits is an
    index too (``"claims.0"`` -> ``["claims", 0]``). Raises ``ValueError`` (:data:`MALFORMED`)."""
    out: list[str | int] = []
    for n, part in enumerate(key.split(".")):
        if part.isdigit() and n > 0:
            out.append(int(part))
            continue
        m = _PART.fullmatch(part)
        if m is None:
            raise ValueError(MALFORMED)
        out.append(m["name"])
        out.extend(int(i) for i in _INDEX.findall(m["index"]))
    return out


def _has(node: Any, part: str | int) -> bool:
    if isinstance(part, int):
        return isinstance(node, list) and part < len(node)
    return isinstance(node, Mapping) and part in node


def get_dotted(data: Any, key: str, default: Any = _MISSING) -> Any:
    """The value ``key`` names in ``data``; ``default`` if there is none (``KeyError`` without
    a default)."""
    node = data
    for part in split_key(key):
        if isinstance(part, int) and isinstance(node, Mapping):
            part = str(part)  # a mapping's key of digits
        if _has(node, part):
            node = node[part]
        elif default is _MISSING:
            raise KeyError(key)
        else:
            return default
    return node


def set_dotted(data: MutableMapping[str, Any], key: str, value: Any, *, source: object = "<override>",
               error: type[InputError] = InputError, create: bool = False) -> None:
    """Replace the value ``key`` names in ``data`` (in place) by ``value``.

    Every part of ``key`` must already exist (a mapping key, or an index within its list),
    except, with ``create``, the last key of a mapping. A failure is ``error(source, key,
    reason)``: ``malformed key ...``, ``unknown key``, ``not a list``, ``index i out of range
    (the list has n entries)``.
    """
    try:
        parts = split_key(key)
    except ValueError as exc:
        raise error(source, key, str(exc)) from None
    node: Any = data
    for n, part in enumerate(parts):
        last = n == len(parts) - 1
        if isinstance(part, int) and isinstance(node, Mapping):
            part = str(part)  # a mapping's key of digits
        if isinstance(part, int):
            if not isinstance(node, list):
                raise error(source, key, "not a list")
            if part >= len(node):
                raise error(source, key, f"index {part} out of range (the list has {len(node)} entries)")
        elif not isinstance(node, MutableMapping) or (part not in node and not (create and last)):
            raise error(source, key, "unknown key")
        if last:
            node[part] = value
        else:
            node = node[part]


__all__ = ["MALFORMED", "get_dotted", "set_dotted", "split_key"]
