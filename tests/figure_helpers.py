"""Helpers of the figure tests: sweep files from synthetic records (nothing simulated) and
geometry read back from drawn figures (text extents, legends against the data)."""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import QuadMesh
from matplotlib.figure import Figure
from matplotlib.text import Text
from matplotlib.transforms import Bbox

from rcsim.io.sweep_file import Param, write_sweep_file
from rcsim.sim.metrics import METRICS

NOISE_METRIC = "beta_peak_abs_deg"
"""The metric :func:`synthetic_sweep` makes constant up to solver noise (7.155 +- 1e-6)."""


def synthetic_sweep(path: Path, ny: int, nx: int, *, failed: Sequence[int] = (), seed: int = 0,
                    scattered: bool = False) -> Path:
    """A grid sweep file of ``ny`` x ``nx`` runs over log-spaced gamma1 (down) and linear C1
    (across), every metric filled with smooth synthetic values (:data:`NOISE_METRIC` constant
    up to solver noise; ``scattered``: uniform random values instead, a zigzag that fills a line
    plot's axes); runs ``failed`` are marked ``failed`` with NaN metrics."""
    rng = np.random.default_rng(seed)
    g1 = np.geomspace(0.01234, 987.6, ny)
    c1 = np.linspace(0.1, 37.5, nx)
    points = list(itertools.product(g1, c1))
    n = len(points)
    status = ["completed"] * n
    for i in failed:
        status[i] = "failed"
    metrics = {}
    for k, name in enumerate(METRICS):
        values = np.array([(1 + k) * np.log10(a) * b + 1000.0 * k for a, b in points], dtype=float)
        if scattered:
            values = rng.uniform(0.0, 10.0, n)
        elif name == NOISE_METRIC:
            values = 7.155 + 1e-6 * rng.standard_normal(n)
        values[list(failed)] = np.nan
        metrics[name] = (values, METRICS[name])
    runs = {"status": status, "status_detail": [""] * n, "t_stop_s": [5.0] * n, "wall_s": [0.01] * n,
            "nfev": [100] * n}
    params = [Param("controller.gamma[0]", "gamma1", "log", list(g1), [p[0] for p in points]),
              Param("controller.C1", "C1", "lin", list(c1), [p[1] for p in points])]
    attrs = {"name": path.stem, "mode": "grid", "law": "avsc", "flight_condition_label": "FC1",
             "base_config_path": "configs/fc1_avsc.yaml"}
    return write_sweep_file(path, attrs=attrs, shape=(ny, nx), params=params, runs=runs, metrics=metrics,
                            histories=[], history_path=lambda i: Path(), force=True)


def renderer_of(fig: Figure):
    """The Agg renderer of ``fig``, after a full draw (text positions are final). A figure the
    code under test has already drawn on Agg and not changed since (matplotlib marks any change
    as ``stale``) is not drawn again: its positions are the drawn ones."""
    if isinstance(fig.canvas, FigureCanvasAgg) and not fig.stale:
        return fig.canvas.get_renderer()
    canvas = fig.canvas if isinstance(fig.canvas, FigureCanvasAgg) else FigureCanvasAgg(fig)
    canvas.draw()
    return canvas.get_renderer()


def visible_texts(texts: Sequence[Text]) -> list[Text]:
    return [t for t in texts if t.get_visible() and t.get_text().strip()]


def overlapping_pairs(texts: Sequence[Text], renderer, pad: float = 0.0) -> list[tuple[str, str]]:
    """The pairs of visible, non-empty texts whose window extents overlap by more than ``pad``
    pixels; a negative ``pad`` asks for a gap: texts closer than ``-pad`` pixels count too
    (labels that touch read as one: '8.4112.6')."""
    shown = visible_texts(texts)
    if len(shown) < 2:
        return []
    b = np.array([t.get_window_extent(renderer).extents for t in shown])  # x0, y0, x1, y1
    x0, y0, x1, y1 = (b[:, k] for k in range(4))
    hit = ((x0[:, None] + pad < x1[None, :]) & (x0[None, :] + pad < x1[:, None])
           & (y0[:, None] + pad < y1[None, :]) & (y0[None, :] + pad < y1[:, None]))
    i, j = np.nonzero(np.triu(hit, 1))
    return [(shown[a].get_text(), shown[c].get_text()) for a, c in zip(i, j, strict=True)]


def all_texts(fig: Figure) -> list[Text]:
    """Every text ``fig`` draws (non-empty, visible): the titles, axis labels, tick labels
    inside the view, offset texts, notes and legends of its visible axes (colour bars
    included), and the figure's own texts, title and legends."""
    out: list[Text] = [fig._suptitle] if fig._suptitle is not None else []
    out += list(fig.texts)
    for legend in fig.legends:
        out += list(legend.get_texts())
    for ax in fig.axes:
        if not ax.get_visible():
            continue
        out += [ax.title, ax._left_title, ax._right_title, *ax.texts]
        for axis in (ax.xaxis, ax.yaxis):
            out += [axis.label, axis.get_offset_text(), *tick_labels(axis)]
        if ax.get_legend() is not None:
            out += list(ax.get_legend().get_texts())
    unique = list({id(t): t for t in out}.values())
    return visible_texts(unique)


def tick_labels(axis) -> list[Text]:
    """The tick labels an axis draws (major ticks inside the view)."""
    lo, hi = sorted(axis.get_view_interval())
    return [t.label1 for t in axis.get_major_ticks()
            if t.label1.get_visible() and lo - 1e-9 <= t.get_loc() <= hi + 1e-9 and t.label1.get_text()]


def outside_figure(texts: Sequence[Text], fig: Figure, renderer, tol: float = 0.5) -> list[str]:
    """The visible texts that are (partly) outside the figure."""
    fb = fig.bbox
    return [t.get_text() for t in visible_texts(texts)
            if (b := t.get_window_extent(renderer)).x0 < fb.x0 - tol or b.x1 > fb.x1 + tol
            or b.y0 < fb.y0 - tol or b.y1 > fb.y1 + tol]


def legends_over_data(fig: Figure, renderer) -> list[str]:
    """Legends (of axes and of the figure) whose box covers a drawn data point of a line in
    any axes, or a heatmap's cells: one entry per (legend, line or mesh) that collide,
    ``'<axes title>: <line label>'``."""
    legends = [(ax.get_legend(), ax) for ax in fig.axes if ax.get_legend() is not None]
    legends += [(lg, None) for lg in fig.legends]
    out = []
    for legend, owner in legends:
        box = legend.get_window_extent(renderer)
        for ax in fig.axes:
            frame = ax.get_window_extent(renderer)
            for line in ax.get_lines():
                if not line.get_visible():
                    continue
                xy = line.get_transform().transform(np.column_stack(line.get_data()).astype(float))
                xy = xy[np.isfinite(xy).all(axis=1)]
                if line.get_linestyle() not in ("None", "none", " ", "") and len(xy) > 1:
                    s = np.linspace(0.0, 1.0, 25)[:-1, None]  # the segments, not only the vertices
                    seg = (xy[:-1, None] + s * (xy[1:, None] - xy[:-1, None])).reshape(-1, 2)
                    xy = np.vstack([seg, xy[-1:]])
                inside = ((xy[:, 0] >= frame.x0) & (xy[:, 0] <= frame.x1)
                          & (xy[:, 1] >= frame.y0) & (xy[:, 1] <= frame.y1))
                xy = xy[inside]
                if xy.size and ((xy[:, 0] >= box.x0) & (xy[:, 0] <= box.x1)
                                & (xy[:, 1] >= box.y0) & (xy[:, 1] <= box.y1)).any():
                    owner_name = owner.get_title() if owner is not None else "figure"
                    out.append(f"{owner_name}: {line.get_label()}")
            for mesh in ax.collections:
                if isinstance(mesh, QuadMesh) and mesh.get_visible():
                    cells = mesh.get_window_extent(renderer)
                    cells = Bbox.intersection(cells, frame)
                    if cells is not None and box.overlaps(cells):
                        owner_name = owner.get_title() if owner is not None else "figure"
                        out.append(f"{owner_name}: heatmap of {ax.get_title()!r}")
    return out


def synthetic_result(name: str = "run", status: str = "completed", t_stop: float = 5.0, n: int = 200,
                     detail: str = "", adaptive: bool = False, scale: float = 1.0):
    """A :class:`~rcsim.io.result.Result` with smooth made-up signals on ``[0, t_stop]``
    (``n`` samples; ``n = 0``: none), ending with ``status`` (nothing simulated)."""
    from rcsim.io.result import Result, Status
    from rcsim.model.layout import Role, SignalSpec

    t = np.linspace(0.0, t_stop, n)
    w = np.sin(np.outer(t, [1.0, 0.7, 1.3])) * scale
    sig = {"t": t}
    for k, key in enumerate(("phi", "alpha", "beta", "theta")):
        sig[key] = 0.3 * w[:, k % 3] + 0.05 * k
    for k, key in enumerate(("p", "q", "r", "delta_a", "delta_r", "delta_e")):
        sig[key] = 0.2 * np.cos((1 + k) * t) * scale
    sig["phi_ref"] = 0.25 * (1 - np.exp(-t))
    sig["alpha_ref"] = 0.1 + 0.0 * t
    attrs = {"law": "avsc", "flight_condition_label": "FC1"}
    specs = {k: SignalSpec(k, (k,), "rad", Role.REFERENCE, of=(k[:-4],)) for k in ("phi_ref", "alpha_ref")}
    true_values = {}
    if adaptive:
        from rcsim.model.regressor import W_A_NAMES

        sig["w_a_hat"] = np.outer(1 - np.exp(-t), np.linspace(0.1, 1.0, 42))
        sig["u_s1_hat"] = 0.5 * (1 - np.exp(-t))
        attrs.update(law="adaptive", w_a_true=np.linspace(0.1, 1.0, 42), u_s1_true=0.5)
        specs["w_a_hat"] = SignalSpec("w_a_hat", W_A_NAMES, "mixed", Role.ESTIMATE)
        specs["u_s1_hat"] = SignalSpec("u_s1_hat", ("u_s1_hat",), "1", Role.ESTIMATE)
        true_values.update(w_a_hat=attrs["w_a_true"], u_s1_hat=0.5)
    return Result(name=name, status=Status(status), status_detail=detail, t_stop=t_stop, signals=sig,
                  attrs=attrs, specs=specs, true_values=true_values)
