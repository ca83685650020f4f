"""Figures of a sweep file (``rcsim plot SWEEP.h5``): metrics against the varied parameters.

What is drawn depends on how many keys actually vary (axes with more than one value):

- none or one (and every zip sweep, along its first key): one figure of small multiples, each
  metric against the parameter (log x-axis when the values are log-spaced), runs that did not
  complete marked with a red x;
- two (grid): one figure of heatmaps, one per metric, the first key down, the second across;
- three or more (grid): one heatmap figure per pair of keys, the other keys held at their
  middle value (stated in the title).

Heatmap cells are evenly spaced by index with the values on the ticks (so log-spaced values
look log-scaled), NaN cells are grey, and cells of runs that did not complete carry an x.
Every figure's title names the sweep, the law, the flight condition (FC2 is marked
approximate) and the base config; axes carry the units of the metric names' suffixes.
Figures are made with matplotlib's object API on the Agg canvas (no pyplot, no global state).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping
from pathlib import Path

import numpy as np
from matplotlib import colormaps
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..base.errors import InputError
from ..io.store import atomic_write
from ..io.sweep_file import SweepFile, metric_units, read_sweep
from ..sim.metrics import METRICS

NCOLS = 4
"""Small multiples per row."""
PANEL_IN = (4.0, 3.0)
"""Width and height of one panel, inches."""
MAX_TICKS = 10
"""Most tick labels on a heatmap axis."""
CMAP = colormaps["viridis"].with_extremes(bad="0.8")
"""Heatmap colours; NaN cells (no result) grey."""


def _title(sf: SweepFile) -> str:
    a = sf.attrs
    base = Path(str(a.get("base_config_path", "?"))).name
    sizes = dict(zip(sf.axes, sf.shape, strict=True)) if sf.mode == "grid" else {}
    varied = {k for k in sf.axes if sizes.get(k, 2) > 1}
    many = bool(varied & {"flight_condition", "parameter_file"})
    fc = "several flight conditions" if many else a.get("flight_condition_label", "?")
    return f"sweep {sf.name}: {a.get('law', '?')} law at {fc}, base {base}, {sf.n_runs} runs"


def _grid(sf: SweepFile, figure_metrics: list[str]) -> Figure:
    n = len(figure_metrics)
    ncols = min(NCOLS, n)
    nrows = math.ceil(n / ncols)
    fig = Figure(figsize=(PANEL_IN[0] * ncols, PANEL_IN[1] * nrows + 0.6), layout="constrained")
    FigureCanvasAgg(fig)
    fig.subplots(nrows, ncols, squeeze=False)
    for ax in fig.axes[n:]:
        ax.set_visible(False)
    return fig


def _lines(sf: SweepFile, key: str | None, names: list[str]) -> Figure:
    fig = _grid(sf, names)
    if key is None:
        x, xlabel, log = np.arange(sf.n_runs, dtype=float), "run", False
    else:
        x = np.asarray(sf.params[key])
        xlabel, log = sf.label(key), sf.is_log(key)
        if x.dtype.kind not in "fi":
            x = np.arange(sf.n_runs, dtype=float)
    order = np.argsort(x, kind="stable")
    bad = np.asarray(sf.runs["status"] != "completed")
    for ax, name in zip(fig.axes, names, strict=False):
        y = np.asarray(sf.metrics[name], dtype=float)
        ax.plot(x[order], y[order], marker="o", markersize=3)
        if bad.any():
            ax.plot(x[bad], y[bad], "x", color="C3", markersize=8, label="not completed")
        if log:
            ax.set_xscale("log")
        ax.set_title(METRICS[name], fontsize=9)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(f"{name} [{metric_units(name)}]", fontsize=8)
        ax.grid(True, alpha=0.3)
    if bad.any():
        fig.axes[0].legend(fontsize=8)
    fig.suptitle(_title(sf))
    return fig


def _ticks(values: np.ndarray) -> tuple[np.ndarray, list[str]]:
    step = max(1, math.ceil(len(values) / MAX_TICKS))
    idx = np.arange(0, len(values), step)
    labels = [f"{values[i]:.3g}" if values.dtype.kind in "fi" else str(values[i]) for i in idx]
    return idx, labels


def _heatmaps(sf: SweepFile, pair: tuple[int, int], names: list[str]) -> Figure:
    """Heatmaps over the grid axes ``pair = (i, j)``, i < j (indices into ``sf.axes``), the others
    at their middle index."""
    fig = _grid(sf, names)
    i, j = pair
    index: list[int | slice] = [n // 2 for n in sf.shape]
    index[i], index[j] = slice(None), slice(None)
    fixed = [f"{sf.label(k)}={sf.axis_values(k)[index[a]]:.3g}" for a, k in enumerate(sf.axes)
             if a not in pair and sf.shape[a] > 1]
    status = np.asarray(sf.runs["status"]).reshape(sf.shape)[tuple(index)]
    bad = np.argwhere(status != "completed")
    yv, xv = sf.axis_values(sf.axes[i]), sf.axis_values(sf.axes[j])
    for ax, name in zip(fig.axes, names, strict=False):
        z = np.asarray(sf.metrics[name], dtype=float).reshape(sf.shape)[tuple(index)]
        mesh = ax.pcolormesh(np.ma.masked_invalid(z), cmap=CMAP, shading="flat")
        if bad.size:
            ax.plot(bad[:, 1] + 0.5, bad[:, 0] + 0.5, "x", color="C3", markersize=6)
        fig.colorbar(mesh, ax=ax, label=metric_units(name))
        for setter, values in ((ax.set_yticks, yv), (ax.set_xticks, xv)):
            idx, labels = _ticks(values)
            setter(idx + 0.5, labels, fontsize=7)
        ax.set_ylabel(sf.label(sf.axes[i]))
        ax.set_xlabel(sf.label(sf.axes[j]))
        ax.set_title(METRICS[name], fontsize=9)
    suffix = f" ({', '.join(fixed)})" if fixed else ""
    fig.suptitle(_title(sf) + suffix)
    return fig


def plot_sweep(path: str | Path, out_dir: str | Path, fmt: str = "png",
               metrics: list[str] | None = None) -> list[Path]:
    """Draw the figures of the sweep file ``path`` into ``out_dir``; returns the files written.

    ``metrics`` restricts the panels (default: every :data:`~rcsim.sim.metrics.METRICS` entry).
    A missing or non-sweep file is a :class:`~rcsim.base.errors.ResultFileError`.
    """
    sf = read_sweep(path)
    names = list(METRICS) if metrics is None else list(metrics)
    unknown = [m for m in names if m not in sf.metrics]
    if unknown or not names:
        raise InputError("metrics", unknown[0] if unknown else None,
                         f"unknown metric (known: {', '.join(METRICS)})" if unknown else "no metric given")
    if fmt not in FigureCanvasAgg.get_supported_filetypes():
        raise InputError("fmt", None, f"unsupported figure format {fmt!r}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    stem = Path(path).stem
    varied = [a for a, n in enumerate(sf.shape) if n > 1]
    figures: list[tuple[str, Figure]] = []
    if sf.mode == "zip" or len(varied) <= 1:
        key = (sf.axes[varied[0]] if sf.mode == "grid" else sf.axes[0]) if varied else None
        figures.append((f"{stem}_lines", _lines(sf, key, names)))
    elif len(varied) == 2:
        figures.append((f"{stem}_heatmap", _heatmaps(sf, (varied[0], varied[1]), names)))
    else:
        for i, j in itertools.combinations(varied, 2):
            tag = f"{sf.label(sf.axes[i])}_{sf.label(sf.axes[j])}".replace("[", "").replace("]", "")
            figures.append((f"{stem}_heatmap_{tag}", _heatmaps(sf, (i, j), names)))
    written = []
    for name, fig in figures:
        target = out / f"{name}.{fmt}"
        fig.savefig(target)
        written.append(target)
    return written


def campaign_figures(success_rate_pct: Mapping[str, float], tracking_deg: Mapping[str, np.ndarray],
                     deflection_deg: Mapping[str, np.ndarray], n_draws: int,
                     out_dir: str | Path) -> list[Path]:
    """``success.png`` (success rate per controller, %) and ``metrics.png`` (distributions of
    each controller's peak tracking errors and peak deflections per run, deg) of a campaign;
    the campaign (:mod:`rcsim.experiments.campaign`) decides what success is."""
    out_dir = Path(out_dir)
    labels = list(success_rate_pct)
    fig = Figure(figsize=(max(3.5, 0.5 * len(labels) + 1.0), 2.4 + 0.08 * max(map(len, labels), default=0)),
                 layout="constrained")
    ax = fig.add_subplot()
    ax.bar(labels, [success_rate_pct[k] for k in labels], color=[f"C{i}" for i in range(len(labels))])
    for i, k in enumerate(labels):
        ax.text(i, success_rate_pct[k] + 1.5, f"{success_rate_pct[k]:.0f}", ha="center", fontsize=6)
    ax.set_ylabel("success rate (%)")
    ax.set_ylim(0, 108)
    ax.set_title(f"{n_draws} parameter sets", fontsize=8)
    ax.tick_params(axis="x", labelsize=7)
    ax.set_xticks(range(len(labels)), labels, rotation=35, ha="right")
    written = [atomic_write(out_dir / "success.png", lambda p: fig.savefig(p, format="png", dpi=200),
                            force=True)]
    fig = Figure(figsize=(7.0, 2.6), layout="constrained")
    for j, (title, values) in enumerate((("peak tracking error", tracking_deg),
                                         ("peak deflection", deflection_deg))):
        ax = fig.add_subplot(1, 2, j + 1)
        data = [np.asarray(values[k], dtype=float) for k in labels]
        ax.boxplot([d if d.size else np.array([np.nan]) for d in data], tick_labels=labels)
        ax.set_yscale("log")
        ax.set_ylabel(f"{title} (deg)")
        ax.tick_params(axis="x", labelsize=7, rotation=20)
    written.append(atomic_write(out_dir / "metrics.png", lambda p: fig.savefig(p, format="png", dpi=200),
                                force=True))
    return written


__all__ = ["campaign_figures", "plot_sweep"]
