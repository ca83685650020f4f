"""Drawing the reproduction's figures beside the simulations: worker tasks and the pool.

The figures are most of what ``rcsim reproduce`` costs (about 0.2 s of matplotlib each, against
a few ms to tens of ms per simulation), so they are drawn in worker processes while the parent
simulates, measures and writes the HDF5 files. A task takes the results it draws (the same
objects the parent writes) and writes its files (PNG by :mod:`.png`); figures of one layout are
drawn on one reused figure (:func:`rcsim.plotting.runs.refill`). Nothing is re-simulated
except the Fig. 1 steady-roll addendum's own short reruns (:mod:`rcsim.experiments.reproduction.fig1_rolls`).
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import sys
from collections.abc import Callable, Sequence
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ...io.result import Result
from ...plotting.png import save_png

DEFAULT_WORKERS = 2
"""Worker processes for the figures (the parent simulates and writes the results meanwhile).
Measured on this 2-core machine, warm, when otherwise idle: 2.0-2.9 s with the figures drawn
inline, 1.2-2.0 s with 2 workers (one takes the Fig. 1 addendum, about 0.7 s of CPU, the other
the first figures; each figure is about 0.15 s)."""


@dataclass(frozen=True)
class FigureTask:
    """One figure: results overlaid on ``panels``, ``title``, a legend label per result."""

    path: Path
    results: tuple[Result, ...]
    panels: tuple[str, ...]
    title: str
    labels: tuple[str, ...]


def draw_figures(tasks: Sequence[FigureTask]) -> list[Path]:
    """Draw and write figures of one layout (same panels, same number of results), reusing
    one figure (:func:`rcsim.plotting.runs.refill`: the same pictures, a quarter cheaper); a
    task whose layout differs (a case that stopped early adds a status row) gets a new figure."""
    from ...plotting.runs import DPI, figure, layout_key, refill

    fig, out = None, []
    for t in tasks:
        if fig is None or fig._rcsim_layout != layout_key(t.results, t.panels):
            fig = figure(t.results, t.panels, title=t.title, labels=t.labels)
        else:
            refill(fig, t.results, t.panels, title=t.title, labels=t.labels)
        out.append(save_png(fig, t.path, DPI))
    return out


def steady_rolls_note(result: Result, path: Path, paper_beta_deg: float) -> str:
    """The Fig. 1 addendum (a worker task): the run over its steady rolls to ``path`` and the
    note of :func:`rcsim.experiments.reproduction.fig1_rolls.note`, against the paper's
    sideslip ``paper_beta_deg``."""
    from ...plotting.rolls import jump_figure
    from ...plotting.runs import DPI
    from .fig1_rolls import fig1_rolls, note

    f = fig1_rolls(result)
    save_png(jump_figure(f.diagram, result, f.analysis, paper_beta_deg=paper_beta_deg), path, DPI)
    return note(f, paper_beta_deg=paper_beta_deg)


def _init_worker() -> None:
    """Ctrl-C is the parent's; fresh standard streams (a forked copy of a stream another thread
    of the parent held, a progress bar's, say, could stay locked); one BLAS thread."""
    from ..executors import limit_blas_threads

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    sys.stdout = open(os.devnull, "w")  # noqa: SIM115 - lives as long as the worker
    sys.stderr = open(2, "w", closefd=False)  # noqa: SIM115
    limit_blas_threads(1)


class Workers:
    """Run tasks in ``workers`` forked processes, started at the first :meth:`submit` (so
    they inherit whatever the parent has compiled by then); inline, at submission, when
    ``workers <= 1``, where fork is not available, or inside a daemonic pool worker. The parent
    forks from its main thread, holding no lock the tasks use; another thread it may run (the
    command line's progress display) writes to the standard streams, which the workers replace
    with fresh ones. ``workers=1`` avoids forking altogether."""

    def __init__(self, workers: int = DEFAULT_WORKERS) -> None:
        self.workers = int(workers)
        self._pool: ProcessPoolExecutor | None = None
        self._inline = (self.workers <= 1 or not sys.platform.startswith("linux")
                        or multiprocessing.current_process().daemon)  # a pool worker has no children

    def __enter__(self) -> Workers:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=exc_type is not None)
            self._pool = None

    def submit(self, fn: Callable[..., Any], *args: Any) -> Future:
        if self._inline:
            fut: Future = Future()
            try:
                fut.set_result(fn(*args))
            except BaseException as exc:  # noqa: BLE001 - handed to the caller by .result()
                fut.set_exception(exc)
            return fut
        if self._pool is None:
            self._pool = ProcessPoolExecutor(max_workers=self.workers, initializer=_init_worker,
                                             mp_context=multiprocessing.get_context("fork"))
        return self._pool.submit(fn, *args)


def wait_all(futures: Sequence[Future]) -> list[Any]:
    """Every future's result, in order (the first failure raises)."""
    return [f.result() for f in futures]


__all__ = ["DEFAULT_WORKERS", "FigureTask", "Workers", "draw_figures", "steady_rolls_note",
           "wait_all"]
