"""Limits on the size of the work a user asks for, checked before anything runs.

Kept free of heavy imports: the command line reads them to write its ``--help``."""

MAX_RUNS = 100_000
"""Most runs a sweep or campaign plan may have (``--max-runs`` raises it): checked before any
run's config is built."""

__all__ = ["MAX_RUNS"]
