"""Figures of a sweep file (``rcsim plot SWEEP.h5``): metrics against the varied parameters.

What is drawn depends on how many keys actually vary (axes with more than one value):

- none or one (and every zip sweep, along its first key): one figure of small multiples, each
  metric against the parameter (a log x-axis, minor ticks at 2 and 5 of each decade, when the
  values are log-spaced; a categorical one, its values as tick labels, when they are strings
  such as ``flight_condition: [fc1, fc2]``), runs that did not complete marked with a red x;
- two (grid): one figure of heatmaps, one per metric, the first key down, the second across;
- three or more (grid): one heatmap figure per pair of keys, the other keys held at their
  middle value (stated in the title).

Heatmap cells are evenly spaced by index with the values on the ticks (so log-spaced values
look log-scaled); the ticks label every k-th cell (k 1, 2, 5, 10, ... so that the labels, in a
compact ``.3g`` format, fit the axis: checked after the layout and thinned further if two
labels still touch). NaN cells are grey and cells of runs that did not complete carry an x, both
explained in a note under the panels. Colour bars carry the metric's name and unit, tick
labels without an offset, and a metric constant up to solver noise says so in its label
(``constant: 7.155 (spread 2e-06)``) instead of colouring the noise. Panel titles wrap to the
panel; legends sit outside the axes (never over data).
Every figure's title names the sweep, the law, the flight condition (FC2 is marked
approximate) and the base config; axes carry the units of the metric names' suffixes.
Figures are made with matplotlib's object API on the Agg canvas (no pyplot, no global state).
"""

from __future__ import annotations

import itertools
import math
import textwrap
from collections.abc import Callable, Mapping
from pathlib import Path

import numpy as np
from matplotlib import colormaps
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.ticker import FuncFormatter, LogLocator

from ..base.errors import InputError
from ..io.store import check_writable
from ..io.sweep_file import SweepFile, metric_units, read_sweep
from ..sim.metrics import METRICS
from .files import check_format, save_figure
from .png import save_png
from .ticks import cell_ticks, declutter, set_cell_ticks

CAMPAIGN_DPI = 200
"""Resolution of a campaign's ``success.png`` and ``metrics.png`` (written by
:func:`rcsim.plotting.png.save_png`: the pixels ``savefig`` would draw, encoded faster)."""

NCOLS = 4
"""Small multiples per row."""
PANEL_IN = (4.0, 3.0)
"""Width and height of one panel, inches."""
MAX_TICKS = 10
"""Most tick labels on a heatmap axis."""
CMAP = colormaps["viridis"].with_extremes(bad="0.8")
"""Heatmap colours; NaN cells (no result) grey."""
TICK_FONT_PT = 7
TITLE_FONT_PT = 8
TITLE_CHARS = 40
"""Panel titles wrap at this many characters (about the width of a heatmap and its colour bar
at 8 pt)."""
NOISE_REL = 1e-5
"""A metric whose spread over the panel is at most this fraction of its magnitude is constant
up to solver noise (the default tolerances are rtol 1e-9): its colour bar says so."""
BAD_MARK = {"marker": "x", "color": "C3", "linestyle": "none"}
LOG_MINOR = (2.0, 5.0)
"""Minor ticks of a log x-axis, per decade. With matplotlib's default (2 to 9) the ticks were
most of a lines figure's drawing: ``plot_sweep`` of a one-key sweep over two decades (18
panels) took 5.3-8.1 s with it, 4.0-4.9 s with these (4 interleaved runs each, a slow hour)."""


def metric_label(name: str) -> str:
    """``name (unit)``, e.g. ``switch_rate_hz (Hz)``."""
    unit = metric_units(name)
    return f"{name} ({unit})" if unit else name


def _wrap(text: str, width: int = TITLE_CHARS) -> str:
    return "\n".join(textwrap.wrap(text, width)) or text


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
    categories: list[str] = []
    if key is None:
        x, xlabel, log = np.arange(sf.n_runs, dtype=float), "run", False
    else:
        x = np.asarray(sf.params[key])
        xlabel, log = sf.label(key), sf.is_log(key)
        if x.dtype.kind not in "fi":  # strings (flight_condition: [fc1, fc2]): a categorical axis
            categories = list(dict.fromkeys(str(v) for v in sf.axis_values(key)))
            categories += [c for c in dict.fromkeys(str(v) for v in x) if c not in categories]
            x = np.array([categories.index(str(v)) for v in x], dtype=float)
    order = np.argsort(x, kind="stable")
    bad = np.asarray(sf.runs["status"] != "completed")
    for ax, name in zip(fig.axes, names, strict=False):
        y = np.asarray(sf.metrics[name], dtype=float)
        ax.plot(x[order], y[order], marker="o", markersize=3)
        if bad.any():  # at their value, or (no value: NaN) on the axis
            has = bad & np.isfinite(y)
            ax.plot(x[has], y[has], markersize=8, **BAD_MARK)
            ax.plot(x[bad & ~has], np.full(int((bad & ~has).sum()), 0.04), markersize=8,
                    transform=ax.get_xaxis_transform(), clip_on=False, **BAD_MARK)
        if log:
            ax.set_xscale("log")
            ax.xaxis.set_minor_locator(LogLocator(subs=LOG_MINOR))
        if categories:
            ax.set_xticks(range(len(categories)), categories, fontsize=TICK_FONT_PT)
            ax.set_xlim(-0.5, len(categories) - 0.5)
        ax.set_title(_wrap(METRICS[name]), fontsize=TITLE_FONT_PT)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(metric_label(name), fontsize=8)
        ax.yaxis.get_major_formatter().set_useOffset(False)
        ax.grid(True, alpha=0.3)
    if bad.any():  # outside the axes: never over a point
        fig.legend([Line2D([], [], markersize=8, **BAD_MARK)],
                   [f"run did not complete ({int(bad.sum())} of {sf.n_runs})"],
                   loc="outside lower center", frameon=False, fontsize=8)
    fig.suptitle(_title(sf))
    return fig


def compact_format(lo: float, hi: float) -> FuncFormatter:
    """Tick labels of a colour bar over ``[lo, hi]``: fixed-point with as many decimals as the
    tick spacing (about an eighth of the range) needs, ``.3g``-like for very large or small
    magnitudes; never an offset."""
    step = (hi - lo) / 8 if hi > lo else abs(hi) or 1.0
    mag = max(abs(lo), abs(hi)) or 1.0
    if 1e-3 <= mag < 1e6:
        decimals = int(np.clip(-math.floor(math.log10(step)), 0, 8))
        return FuncFormatter(lambda v, _pos: f"{v:.{decimals}f}")
    digits = int(np.clip(math.ceil(math.log10(mag / step)) + 1, 2, 6))
    return FuncFormatter(lambda v, _pos: f"{v:.{digits}g}")


def _colorbar(fig: Figure, ax, mesh, z: np.ndarray, name: str) -> None:
    finite = z[np.isfinite(z)]
    label = metric_label(name)
    if finite.size:
        lo, hi = float(finite.min()), float(finite.max())
        mag = max(abs(lo), abs(hi))
        if finite.size > 1 and hi - lo <= NOISE_REL * mag:  # constant up to solver noise
            mid = 0.5 * (lo + hi)
            half = max(abs(mid) * 1e-3, 1e-12)
            mesh.set_clim(mid - half, mid + half)
            cb = fig.colorbar(mesh, ax=ax, ticks=[mid], format=FuncFormatter(lambda v, _p: f"{v:.4g}"))
            cb.set_label(f"{label}\nconstant: {mid:.4g} (spread {hi - lo:.1g})", fontsize=7)
            cb.ax.tick_params(labelsize=TICK_FONT_PT)
            return
        cb = fig.colorbar(mesh, ax=ax, format=compact_format(lo, hi))
    else:
        cb = fig.colorbar(mesh, ax=ax)
        label += "\n(no values)"
    cb.set_label(label, fontsize=7)
    cb.ax.tick_params(labelsize=TICK_FONT_PT)
    cb.ax.yaxis.get_offset_text().set_visible(False)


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
    axes_w, axes_h = PANEL_IN[0] - 1.6, PANEL_IN[1] - 1.1  # less tick labels, axis labels, colour bar
    cell_pt = 72 * min(axes_w / max(1, len(xv)), axes_h / max(1, len(yv)))
    mark = float(np.clip(0.9 * cell_pt, 4.0, 6.0))
    any_nan = False
    axes_ticks = []
    for ax, name in zip(fig.axes, names, strict=False):
        z = np.asarray(sf.metrics[name], dtype=float).reshape(sf.shape)[tuple(index)]
        any_nan |= bool(np.isnan(z).any())
        mesh = ax.pcolormesh(np.ma.masked_invalid(z), cmap=CMAP, shading="flat")
        if bad.size:
            ax.plot(bad[:, 1] + 0.5, bad[:, 0] + 0.5, markersize=mark, markeredgewidth=1.0, **BAD_MARK)
        _colorbar(fig, ax, mesh, z, name)
        for axis, values, length, across in ((ax.yaxis, yv, axes_h, False), (ax.xaxis, xv, axes_w, True)):
            idx, _ = cell_ticks(np.asarray(values), length, across, TICK_FONT_PT, MAX_TICKS)
            set_cell_ticks(ax, axis, np.asarray(values), idx, TICK_FONT_PT)
            axes_ticks.append((ax, axis, np.asarray(values)))
        ax.set_ylabel(sf.label(sf.axes[i]))
        ax.set_xlabel(sf.label(sf.axes[j]))
        ax.set_title(_wrap(METRICS[name]), fontsize=TITLE_FONT_PT)
    notes = []
    if bad.size:
        notes.append((Line2D([], [], markersize=6, **BAD_MARK),
                      f"run did not complete ({len(bad)} of {status.size} cells)"))
    if any_nan:
        grey = Line2D([], [], marker="s", markersize=7, color="0.8", linestyle="none")
        notes.append((grey, "no value (NaN)"))
    if notes:  # outside the axes: never over a cell
        fig.legend(*zip(*notes, strict=True), loc="outside lower center", ncol=len(notes), frameon=False,
                   fontsize=8)
    suffix = f" ({', '.join(fixed)})" if fixed else ""
    fig.suptitle(_title(sf) + suffix)
    declutter(fig, axes_ticks, TICK_FONT_PT)
    return fig


def _figures(sf: SweepFile, stem: str, names: list[str]) -> list[tuple[str, Callable[[], Figure]]]:
    """The figures of a sweep, each its name and how to draw it: ``<stem>_lines`` (one varied
    key, or a zip sweep: metric-vs-parameter lines), ``<stem>_heatmap`` (two) or one
    ``<stem>_heatmap_<key>_<key>`` per pair of varied keys (more)."""
    varied = [a for a, n in enumerate(sf.shape) if n > 1]
    if sf.mode == "zip" or len(varied) <= 1:
        key = (sf.axes[varied[0]] if sf.mode == "grid" else sf.axes[0]) if varied else None
        return [(f"{stem}_lines", lambda: _lines(sf, key, names))]
    if len(varied) == 2:
        return [(f"{stem}_heatmap", lambda: _heatmaps(sf, (varied[0], varied[1]), names))]
    tags = [sf.label(a).replace("[", "").replace("]", "") for a in sf.axes]
    return [(f"{stem}_heatmap_{tags[i]}_{tags[j]}", lambda i=i, j=j: _heatmaps(sf, (i, j), names))
            for i, j in itertools.combinations(varied, 2)]


def plot_sweep(path: str | Path, out_dir: str | Path, fmt: str = "png",
               metrics: list[str] | None = None, force: bool = True) -> list[Path]:
    """Draw the figures of the sweep file ``path`` into ``out_dir``; returns the files written.

    ``metrics`` restricts the panels (default: every :data:`~rcsim.sim.metrics.METRICS` entry).
    A missing or non-sweep file is a :class:`~rcsim.base.errors.ResultFileError`; without
    ``force`` an existing figure is refused before anything is drawn.
    """
    sf = read_sweep(path)
    names = list(METRICS) if metrics is None else list(metrics)
    unknown = [m for m in names if m not in sf.metrics]
    if unknown or not names:
        raise InputError("metrics", unknown[0] if unknown else None,
                         f"unknown metric (known: {', '.join(METRICS)})" if unknown else "no metric given")
    check_format(fmt)
    out = Path(out_dir)
    figures = _figures(sf, Path(path).stem, names)
    for name, _ in figures:
        check_writable(out / f"{name}.{fmt}", force)
    out.mkdir(parents=True, exist_ok=True)
    return [save_figure(draw(), out / f"{name}.{fmt}", force=force) for name, draw in figures]


def campaign_success_figure(success_rate_pct: Mapping[str, float], n_draws: int, name: str = "") -> Figure:
    """The success rate per controller (%) of a campaign."""
    labels = list(success_rate_pct)
    fig = Figure(figsize=(max(3.5, 0.5 * len(labels) + 1.0), 2.4 + 0.08 * max(map(len, labels), default=0)),
                 layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    ax.bar(labels, [success_rate_pct[k] for k in labels], color=[f"C{i}" for i in range(len(labels))])
    for i, k in enumerate(labels):
        ax.text(i, success_rate_pct[k] + 1.5, f"{success_rate_pct[k]:.0f}", ha="center", fontsize=6)
    ax.set_ylabel("success rate (%)")
    ax.set_ylim(0, 108)
    ax.set_title(_wrap(f"{'campaign ' + name + ': ' if name else ''}{n_draws} parameter sets"), fontsize=8)
    ax.tick_params(axis="x", labelsize=7)
    ax.set_xticks(range(len(labels)), labels, rotation=35, ha="right")
    return fig


THRESHOLD_STYLE = {"color": "C3", "linestyle": "--", "linewidth": 1.0}
"""A campaign's success threshold (tracking tolerance, deflection limit) on its metrics figure."""


def campaign_metrics_figure(tracking_deg: Mapping[str, np.ndarray], deflection_deg: Mapping[str, np.ndarray],
                            n_draws: int, name: str = "", tracking_label: str = "peak tracking error",
                            deflection_label: str = "peak deflection", tracking_tol_deg: float | None = None,
                            delta_limit_deg: float | None = None) -> Figure:
    """Box plots per controller of each run's tracking error (log axis: it spans decades) and
    deflection (linear axis, deg), titled with the campaign and saying which quantities they are
    (``tracking_label``, e.g. 'largest of peak |phi - phi_ref|, peak |alpha - alpha_ref|, peak
    |beta|'); the success thresholds ``tracking_tol_deg`` and ``delta_limit_deg``, when given, are
    dashed red lines, named in a legend under the panels."""
    labels = list(tracking_deg)
    fig = Figure(figsize=(7.0, 3.2), layout="constrained")
    FigureCanvasAgg(fig)
    thresholds = []
    for j, (quantity, what, values, limit, scale) in enumerate((
            ("tracking error", tracking_label, tracking_deg, tracking_tol_deg, "log"),
            ("deflection", deflection_label, deflection_deg, delta_limit_deg, "linear"))):
        ax = fig.add_subplot(1, 2, j + 1)
        data = [np.asarray(values[k], dtype=float) for k in labels]
        ax.boxplot([d if d.size else np.array([np.nan]) for d in data], tick_labels=labels)
        ax.set_yscale(scale)
        if limit is not None:
            line = ax.axhline(limit, **THRESHOLD_STYLE)
            thresholds.append((line, rf"success: {quantity} $\leq$ {limit:g} deg"))
            if scale == "linear":
                ax.set_ylim(0.0, max([limit, *(float(np.nanmax(d)) for d in data if d.size)]) * 1.08)
        ax.set_title(_wrap(what, 56), fontsize=7)
        ax.set_ylabel(f"{quantity} per run (deg)", fontsize=8)
        ax.set_xlabel("controller", fontsize=8)
        ax.tick_params(axis="x", labelsize=7, rotation=20)
    if thresholds:  # under the panels: never over a box
        fig.legend(*zip(*thresholds, strict=True), loc="outside lower center", ncol=len(thresholds),
                   frameon=False, fontsize=7)
    runs = sum(len(np.asarray(v)) for v in tracking_deg.values())
    fig.suptitle(f"{'Campaign ' + name + ': t' if name else 'T'}racking error and deflection per run "
                 f"({n_draws} parameter sets per controller, {runs} runs with a result)", fontsize=8)
    return fig


def campaign_figures(success_rate_pct: Mapping[str, float], tracking_deg: Mapping[str, np.ndarray],
                     deflection_deg: Mapping[str, np.ndarray], n_draws: int,
                     out_dir: str | Path, name: str = "", tracking_label: str = "peak tracking error",
                     deflection_label: str = "peak deflection", tracking_tol_deg: float | None = None,
                     delta_limit_deg: float | None = None) -> list[Path]:
    """``success.png`` (success rate per controller, %) and ``metrics.png`` (distributions of
    each controller's peak tracking errors and peak deflections per run, deg) of a campaign
    ``name``; the campaign (:mod:`rcsim.experiments.campaign`) decides what success is and
    which errors count (``tracking_label``, ``deflection_label`` say so on the figure)."""
    out_dir = Path(out_dir)
    written = []
    for file, fig in (("success.png", campaign_success_figure(success_rate_pct, n_draws, name)),
                      ("metrics.png", campaign_metrics_figure(
                          tracking_deg, deflection_deg, n_draws, name, tracking_label, deflection_label,
                          tracking_tol_deg, delta_limit_deg))):
        written.append(save_png(fig, out_dir / file, CAMPAIGN_DPI))
    return written


__all__ = ["campaign_figures", "campaign_metrics_figure", "campaign_success_figure", "metric_label",
           "plot_sweep"]
