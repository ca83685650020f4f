"""Tick labels of heatmaps with one cell per value (sweeps, tuning landscapes): every k-th cell
labelled, k one of 1, 2, 5, 10, 20, ... so that the labels fit the axis, first by an estimate
of their size, then checked on the drawn figure (:func:`declutter` thins an axis whose labels
still touch: long category names, a small figure)."""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import numpy as np
from matplotlib.figure import Figure

STEPS = (1, 2, 5)
"""Tick steps (in cells) are these times powers of ten."""
CHAR_EM = 0.62
"""Estimated width of a label character, in units of the font size."""
GAP_IN = 0.12
"""Room left between two labels side by side, inches."""


def nice_step(n: int, fit: int) -> int:
    """The smallest step of :data:`STEPS` x 10^k that labels at most ``fit`` of ``n`` cells."""
    fit = max(1, fit)
    for decade in itertools.count():
        for m in STEPS:
            step = m * 10 ** decade
            if math.ceil(n / step) <= fit or step >= n:
                return step
    raise AssertionError  # pragma: no cover


def labels(values: np.ndarray) -> list[str]:
    """Compact labels: floats ``.3g``, anything else as written."""
    values = np.asarray(values)
    return [f"{v:.3g}" if values.dtype.kind == "f" else str(v) for v in values]


def cell_ticks(values: np.ndarray, length_in: float, across: bool, fontsize: float,
               max_ticks: int) -> tuple[np.ndarray, list[str]]:
    """The labelled cells of an axis ``length_in`` inches long and their labels: side by side
    (``across``, the x axis: by their estimated widths) or one above another, at most
    ``max_ticks``."""
    text = labels(values)
    size = ((max(map(len, text), default=1) * CHAR_EM * fontsize / 72 + GAP_IN) if across
            else 1.6 * fontsize / 72)
    step = nice_step(len(text), min(max_ticks, math.floor(length_in / size)))
    idx = np.arange(0, len(text), step)
    return idx, [text[i] for i in idx]


def set_cell_ticks(ax, axis, values: np.ndarray, idx: np.ndarray, fontsize: float) -> None:
    """Label the cells ``idx`` of ``axis`` (of ``ax``; cell ``i`` spans ``[i, i + 1]``)."""
    text = labels(values)
    setter = ax.set_xticks if axis is ax.xaxis else ax.set_yticks
    setter(idx + 0.5, [text[i] for i in idx], fontsize=fontsize)


def _touching(texts, renderer, gap_px: float) -> bool:
    boxes = [t.get_window_extent(renderer) for t in texts if t.get_visible() and t.get_text()]
    return any(a.x0 - gap_px < b.x1 and b.x0 - gap_px < a.x1 and a.y0 - gap_px < b.y1 and b.y0 - gap_px < a.y1
               for a, b in itertools.combinations(boxes, 2))


def declutter(fig: Figure, axes_values: Sequence[tuple], fontsize: float, gap_px: float = 3.0,
              rounds: int = 4) -> None:
    """Lay ``fig`` out and thin the ticks of every axis of ``axes_values`` (``(ax, axis, values)``)
    whose labels touch (closer than ``gap_px``), until none do. Laid out by matplotlib's draw
    without its painting (``draw_without_rendering``: every text's extent, no pixels), which
    :func:`~rcsim.plotting.files.save_figure` then keeps."""
    for _ in range(rounds):
        fig.draw_without_rendering()
        renderer = fig.canvas.get_renderer()
        changed = False
        for ax, axis, values in axes_values:
            ticks = [t for t in axis.get_major_ticks() if t.label1.get_text()]
            if len(ticks) > 1 and _touching([t.label1 for t in ticks], renderer, gap_px):
                idx = np.arange(0, len(values), nice_step(len(values), len(ticks) - 1))
                set_cell_ticks(ax, axis, values, idx, fontsize)
                changed = True
        if not changed:
            return


__all__ = ["cell_ticks", "declutter", "labels", "nice_step", "set_cell_ticks"]
