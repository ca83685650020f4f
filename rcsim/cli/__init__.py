"""The command line: a thin typer layer over the Python API (:mod:`rcsim.cli.main`)."""

from .main import app, main

__all__ = ["app", "main"]
