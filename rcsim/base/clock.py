"""The one clock of rcsim's files: creation stamps in ISO 8601 UTC, to the second."""

from __future__ import annotations

import datetime as _dt


def utc_now_iso() -> str:
    """Now, e.g. ``2026-12-14T09:30:00+00:00``."""
    return _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")


__all__ = ["utc_now_iso"]
