"""The work-precision diagram of ``rcsim bench --work-precision`` (SciML-benchmark style):
time against error, log-log, one line per method, one panel per case. Made with matplotlib's
object API on the Agg canvas (no pyplot, no global state)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from .files import save_figure

STYLE = {"rcsim auto": ("C3", "o", "-"), "rcsim radau5": ("C1", "s", "--"), "rcsim dopri5": ("C5", "^", ":"),
         "LSODA": ("C0", "v", "-"), "Radau": ("C2", "D", "-"), "BDF": ("C4", "P", "-"),
         "odeint": ("C7", "X", "-"), "CVODE": ("C9", "*", "-")}


def work_precision_figure(curves: Mapping[str, Sequence[Any]], cases: Sequence[str],
                          accuracy: float | None = None) -> Figure:
    """One panel per case: every method's ladder as a line of (error, wall time) points.
    ``curves`` maps ``"<case>|<method>"`` to points with ``error`` (rad) and ``wall_s``
    (:class:`rcsim.experiments.bench.Point`); ``accuracy`` draws a vertical guide."""
    fig = Figure(figsize=(6.0 * len(cases), 4.8), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(1, len(cases), squeeze=False)[0]
    for ax, case in zip(axes, cases, strict=True):
        for key, points in curves.items():
            label, method = key.split("|", 1)
            pts = [p for p in points if label == case and p.error > 0 and p.error < float("inf")]
            if not pts:
                continue
            color, marker, ls = STYLE.get(method, ("k", ".", "-"))
            ax.plot([p.error for p in pts], [p.wall_s * 1e3 for p in pts], color=color, marker=marker,
                    linestyle=ls, label=method, markersize=5)
        if accuracy is not None:
            ax.axvline(accuracy, color="0.6", linewidth=0.8, linestyle=":")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("max error of phi, alpha, beta, deflections [rad]")
        ax.set_ylabel("integration wall time [ms]")
        ax.set_title(case)
        ax.grid(True, which="both", linewidth=0.3, alpha=0.5)
    entries: dict[str, object] = {}
    for ax in axes:
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            entries.setdefault(label, handle)
    if entries:  # one legend for every panel, under them: never over a curve
        fig.legend(list(entries.values()), list(entries), loc="outside lower center",
                   ncol=min(len(entries), 8),
                   fontsize=8, frameon=False)
    fig.suptitle("Work-precision: rcsim's compiled solvers vs plain loops over rcsim.sim.closedloop.rhs "
                 "(rtol 1e-4..1e-10, atol = rtol/100)", fontsize=10)
    return fig


def save_work_precision(curves: Mapping[str, Sequence[Any]], cases: Sequence[str], path: str | Path,
                        accuracy: float | None = None, force: bool = False) -> Path:
    """Draw :func:`work_precision_figure` and write it atomically (PNG, PDF or SVG by the
    suffix); an existing ``path`` is replaced only with ``force``."""
    path = Path(path)
    fig = work_precision_figure(curves, cases, accuracy)
    fmt = path.suffix.lstrip(".").lower() or "png"
    return save_figure(fig, path, fmt, force=force, dpi=120)


__all__ = ["save_work_precision", "work_precision_figure"]
