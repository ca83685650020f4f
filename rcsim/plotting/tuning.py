"""The objective landscape of a tuning (``rcsim tune``): one panel per law, the objective over
the law's free gains with infeasible points marked and the chosen points starred.

A panel shows one or two axes of an N-D grid, the others held at a given point's values: a
line (log axes where the values are log-spaced; the z2-loop bandwidth on a second axis) for
one, a heatmap (cells evenly spaced by index, values on the ticks) for two: its colour bar
carries the objective's name and unit, on a log scale when the objective spans more than a
decade, linear otherwise. Infeasible points carry a red x; marks (chosen, runner-up, matched)
are drawn where they lie on the panel's slice. The caller decides what is feasible and chosen
(:mod:`rcsim.experiments.tuning`); this module only draws.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from matplotlib import colormaps
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import LogNorm
from matplotlib.figure import Figure

from .files import save_figure
from .sweeps import compact_format
from .ticks import cell_ticks, declutter, set_cell_ticks

CMAP = colormaps["viridis_r"].with_extremes(bad="0.8")
MARKS = {"chosen": ("*", "gold", 16), "runner-up": ("o", "white", 8), "matched": ("D", "C1", 9)}
"""Label -> (marker, face colour, size)."""
PANEL_IN = (4.6, 3.5)
MAX_TICKS = 8
TICK_FONT_PT = 7
LOG_SPREAD = 10.0
"""A heatmap's colours are log-scaled only when its objective spans more than this factor; a
smaller spread is linear (a log scale of 0.17..0.19 deg labels every tick 10^-1)."""


@dataclass(frozen=True)
class GridAxis:
    """One varied key: its label, its values and whether they are log-spaced."""

    label: str
    values: np.ndarray
    log: bool = False


@dataclass(frozen=True)
class Panel:
    """One law's landscape: per-point arrays (n,) on the grid ``shape`` over ``axes``; ``keep``
    the axes drawn (one or two indices), the others fixed at point ``at``'s coordinates;
    ``marks`` label -> point index."""

    title: str
    axes: tuple[GridAxis, ...]
    shape: tuple[int, ...]
    objective: np.ndarray
    feasible: np.ndarray
    keep: tuple[int, ...]
    at: int
    objective_label: str = "objective (deg)"
    stiffness: np.ndarray | None = None
    marks: Mapping[str, int] = field(default_factory=dict)
    infeasible_label: str = "infeasible"

    def sliced(self, values: np.ndarray) -> np.ndarray:
        fixed = np.unravel_index(self.at, self.shape)
        index = tuple(slice(None) if a in self.keep else int(fixed[a]) for a in range(len(self.shape)))
        return np.asarray(values).reshape(self.shape)[index]

    def on_slice(self) -> dict[str, tuple[int, ...]]:
        """The marks on this panel's slice, at their coordinates along ``keep``."""
        fixed = np.unravel_index(self.at, self.shape)
        out = {}
        for label, i in self.marks.items():
            c = np.unravel_index(i, self.shape)
            if all(c[a] == fixed[a] for a in range(len(self.shape)) if a not in self.keep):
                out[label] = tuple(int(c[a]) for a in self.keep)
        return out

    def fixed_text(self) -> str:
        fixed = np.unravel_index(self.at, self.shape)
        parts = [f"{ax.label}={_fmt(ax.values[fixed[a]])}" for a, ax in enumerate(self.axes)
                 if a not in self.keep and self.shape[a] > 1]
        return f" ({', '.join(parts)})" if parts else ""


def _fmt(v) -> str:
    return f"{v:.3g}" if isinstance(v, float | np.floating) else str(v)


def _line(fig: Figure, ax, p: Panel) -> list[tuple]:
    a = p.axes[p.keep[0]]
    x = np.asarray(a.values)
    numeric = x.dtype.kind in "fi"
    xs = x.astype(float) if numeric else np.arange(x.size, dtype=float)
    y, ok = p.sliced(p.objective), p.sliced(p.feasible).astype(bool)
    ax.plot(xs, y, "-", color="C0", lw=1.2)
    ax.plot(xs[ok], y[ok], "o", color="C0", ms=4, label="feasible")
    if (~ok).any():
        ax.plot(xs[~ok], y[~ok], "x", color="C3", ms=7, label=p.infeasible_label)
    for label, (k,) in p.on_slice().items():
        marker, colour, size = MARKS[label]
        ax.plot([xs[k]], [y[k]], marker, mfc=colour, mec="k", ms=size, label=label, zorder=5)
    if a.log and numeric:
        ax.set_xscale("log")
    if not numeric:
        ax.set_xticks(xs, [str(v) for v in x])
    finite = y[np.isfinite(y) & (y > 0)]
    if finite.size and finite.max() / finite.min() > 20:
        ax.set_yscale("log")
    ax.set_xlabel(a.label)
    ax.set_ylabel(p.objective_label)
    ax.grid(True, alpha=0.3)
    if p.stiffness is not None and np.isfinite(p.sliced(p.stiffness)).any():
        tw = ax.twinx()
        tw.plot(xs, p.sliced(p.stiffness), "--", color="0.45", lw=1.0, label="z2-loop bandwidth")
        tw.set_yscale("log")
        tw.set_ylabel("stiffness_per_s (1/s), dashed", color="0.35", fontsize=8)
    return []


def _heatmap(fig: Figure, ax, p: Panel) -> list[tuple]:
    """Draw the heatmap; returns its ``(ax, axis, values)`` of cell ticks (for
    :func:`~rcsim.plotting.ticks.declutter`)."""
    i, j = p.keep
    z = p.sliced(p.objective)
    ok = p.sliced(p.feasible).astype(bool)
    positive = z[np.isfinite(z) & (z > 0)]
    log = bool(positive.size) and positive.max() > LOG_SPREAD * positive.min()
    if log:  # a spread of decades: a log scale, on which a non-positive value has no colour
        norm = LogNorm(vmin=positive.min(), vmax=positive.max())
        z = np.where(z > 0, z, np.nan)
    else:
        norm = None
    mesh = ax.pcolormesh(np.ma.masked_invalid(z), cmap=CMAP, norm=norm, shading="flat")
    bad = np.argwhere(~ok)
    if bad.size:
        ax.plot(bad[:, 1] + 0.5, bad[:, 0] + 0.5, "x", color="C3", ms=5, label=p.infeasible_label)
    for label, (r, c) in p.on_slice().items():
        marker, colour, size = MARKS[label]
        ax.plot([c + 0.5], [r + 0.5], marker, mfc=colour, mec="k", ms=size, label=label, zorder=5)
    finite = z[np.isfinite(z)]
    lo, hi = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    cb = fig.colorbar(mesh, ax=ax, format=None if log else compact_format(lo, hi))
    cb.set_label(p.objective_label if "(" in p.objective_label else f"{p.objective_label} (deg)")
    cb.ax.yaxis.get_offset_text().set_visible(False)
    cells: list[tuple] = []
    for axis, a, length, across in ((ax.yaxis, p.axes[i], PANEL_IN[1] - 1.2, False),
                                    (ax.xaxis, p.axes[j], PANEL_IN[0] - 1.9, True)):
        idx, _ = cell_ticks(np.asarray(a.values), length, across, TICK_FONT_PT, MAX_TICKS)
        set_cell_ticks(ax, axis, np.asarray(a.values), idx, TICK_FONT_PT)
        cells.append((ax, axis, np.asarray(a.values)))
    ax.set_ylabel(p.axes[i].label)
    ax.set_xlabel(p.axes[j].label)
    return cells


def draw_landscape(panels: Sequence[Panel], suptitle: str = "", ncols: int | None = None) -> Figure:
    """``panels`` side by side (``ncols`` per row); one legend for all panels sits under them."""
    n = len(panels)
    ncols = min(n, ncols or n)
    nrows = math.ceil(n / ncols)
    fig = Figure(figsize=(PANEL_IN[0] * ncols, PANEL_IN[1] * nrows + (0.4 if suptitle else 0.0)),
                 layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, ncols, squeeze=False).ravel()
    for ax in axes[n:]:
        ax.set_visible(False)
    cells: list[tuple] = []  # (ax, axis, values) of the heatmaps' cell ticks
    for ax, p in zip(axes, panels, strict=False):
        cells += (_line if len(p.keep) == 1 else _heatmap)(fig, ax, p)
        ax.set_title(p.title + p.fixed_text(), fontsize=8)
    entries: dict[str, object] = {}
    for ax in fig.axes:
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            entries.setdefault(label, handle)
    if entries:  # one legend for every panel, under them: never over a point or a cell
        fig.legend(list(entries.values()), list(entries), loc="outside lower center",
                   ncol=min(len(entries), 6),
                   fontsize=7, frameon=False)
    if suptitle:
        fig.suptitle(suptitle, fontsize=9)
    if cells:  # heatmap tick labels that still touch after the layout are thinned
        declutter(fig, cells, TICK_FONT_PT)
    return fig


def landscape_figure(panels: Sequence[Panel], path: str | Path, suptitle: str = "", ncols: int | None = None
                     ) -> Path:
    """Draw ``panels`` (:func:`draw_landscape`) into the PNG ``path``."""
    fig = draw_landscape(panels, suptitle, ncols)
    return save_figure(fig, path, "png", dpi=110)


__all__ = ["GridAxis", "Panel", "draw_landscape", "landscape_figure"]
