"""What every CLI module shares: the consoles, the bad-input exit code and the one place that
turns an error into one line on stderr and that exit code."""

from __future__ import annotations

from typing import NoReturn

import typer
from rich.console import Console

console = Console(soft_wrap=True, emoji=False)
err_console = Console(stderr=True, emoji=False)

EXIT_INPUT = 2
"""Exit code for bad input of any kind (configs, parameter files, HDF5 files, arguments)."""


def fail(exc: Exception) -> NoReturn:
    """Print ``error: <exc>`` (one line, the file, key and reason) and exit with EXIT_INPUT."""
    err_console.print(f"error: {exc}", markup=False, highlight=False, soft_wrap=True)
    raise typer.Exit(code=EXIT_INPUT)
