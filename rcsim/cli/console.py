"""What every CLI module shares: the consoles, the exit codes, the one place that turns an
error into one line on stderr and its exit code, and the handling of Ctrl-C and SIGTERM.

Exit codes (README, "Exit codes"): 0 the work completed (a run that left the model's region
is a physical outcome and counts as completed); 1 a numerical failure outside a run (e.g. a
continuation that did not converge); 2 bad input of any kind, nothing written; 3 a run (or,
with ``--strict``, a run of a sweep) failed; 130 interrupted (Ctrl-C), 143 terminated
(SIGTERM), in both cases nothing partial written.
"""

from __future__ import annotations

import signal
from collections.abc import Iterator
from contextlib import contextmanager
from typing import NoReturn

import typer
from rich.console import Console

from ..base.errors import OutputExistsError

console = Console(soft_wrap=True, emoji=False)
err_console = Console(stderr=True, emoji=False)

EXIT_INPUT = 2
"""Exit code for bad input of any kind (configs, parameter files, HDF5 files, arguments)."""
EXIT_FAILED = 3
"""Exit code when a run failed (its status is ``failed``)."""
EXIT_INTERRUPTED = 130
"""Ctrl-C (128 + SIGINT)."""
EXIT_TERMINATED = 143
"""SIGTERM (128 + SIGTERM)."""


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised where Python next runs (between two chunks of compiled work)."""


@contextmanager
def interruptible(what: str) -> Iterator[None]:
    """Ctrl-C and SIGTERM end ``what`` with one line and exit 130 / 143. The compiled
    integrator runs in chunks of a few tens of milliseconds, so either is seen within that;
    results are written atomically, so nothing partial is left behind."""

    def on_term(signum, frame):
        raise Terminated()

    previous = signal.signal(signal.SIGTERM, on_term)
    try:
        yield
    except KeyboardInterrupt as exc:
        terminated = isinstance(exc, Terminated)
        word = "terminated" if terminated else "interrupted"
        err_console.print(f"{word}: {what} stopped; nothing was written", markup=False, highlight=False,
                          soft_wrap=True)
        raise typer.Exit(code=EXIT_TERMINATED if terminated else EXIT_INTERRUPTED) from None
    finally:
        signal.signal(signal.SIGTERM, previous)


def fail(exc: Exception) -> NoReturn:
    """Print ``error: <exc>`` (one line, the file, key and reason) and exit with EXIT_INPUT."""
    if isinstance(exc, OutputExistsError) and exc.reason.startswith("exists"):
        exc = f"{exc.path}: exists; pass --force to overwrite"
    err_console.print(f"error: {exc}", markup=False, highlight=False, soft_wrap=True)
    raise typer.Exit(code=EXIT_INPUT)
