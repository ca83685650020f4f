"""Limits on the size of the work a user asks for and of the input that asks for it, checked
before anything runs.

Kept free of heavy imports: the command line reads them to write its ``--help`` and to check
its options (YAML itself is imported only where a file is read, :mod:`rcsim.base.yamlio`)."""

from typing import Any

MAX_RUNS = 100_000
"""Most runs a sweep or campaign plan may have (``--max-runs`` raises it): checked before any
run's config is built."""

MAX_DEPTH = 50
"""Deepest nesting of mappings and lists in an input (rcsim's inputs need four or five levels)."""

TOO_DEEP = f"nested more than {MAX_DEPTH} levels deep (rcsim's inputs need a few)"


def depth(value: Any, limit: int = MAX_DEPTH) -> int:
    """How deeply mappings and lists nest in ``value`` (a scalar: 0), counted up to ``limit + 1``
    (without recursion: a value parsed elsewhere, e.g. JSON, may be arbitrarily deep)."""
    deepest, stack = 0, [(value, 0)]
    while stack:
        node, level = stack.pop()
        if isinstance(node, dict | list | tuple):
            level += 1
            deepest = max(deepest, level)
            if deepest > limit:
                return deepest
            stack.extend((v, level) for v in (node.values() if isinstance(node, dict) else node))
    return deepest


__all__ = ["MAX_DEPTH", "MAX_RUNS", "TOO_DEEP", "depth"]
