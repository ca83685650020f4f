"""Figure panels of the paper, drawn from stored results (never by re-simulating).

Panels (keys of :data:`PANELS`; the paper's letters are aliases):

=============  =====  ================================================================
key            alias  contents
=============  =====  ================================================================
``rates``      a      p, q, r (deg/s)
``angles``     b      alpha (deg, left axis), beta (deg, its own right axis); alpha_ref
``attitude``   c      phi, theta (deg); phi_ref
``deflections`` d     delta_a, delta_r, delta_e (deg)
``w_a10``             estimate of s11*z_alpha (the paper's w_a10) and its true value
``w_a13``             estimate of s12*y_beta (the paper's w_a13) and its true value
``u_s1``              estimate of u_s1 and its true value
``w_norm``            ||w_a_hat|| and ||w_a||
=============  =====  ================================================================

Symbols are drawn as symbols (mathtext: phi, alpha, beta, delta_a, ...). beta has its own axis
on the right of panel b: it is the headline result (peak |beta| 0.008 deg against alpha's
10 deg), a flat line on alpha's scale. Every line style has one meaning per figure: a result's
signals are solid (one result) or solid, dashed and dotted (first, second, third signal of a
panel, in an overlay), references dash-dot-dotted and grey, the stop of a run dash-dotted, a
true value dashed (estimate figures only). Estimate panels are scaled to the estimates: a true
value inside their range is a dashed line, one outside is a triangle on the axis edge pointing
to it, its value in the legend (the estimates of the paper's runs are far from the true
values; scaling to those flattened the estimates).

References and estimates are found by the role the law declared for them
(:class:`rcsim.model.layout.Role`), never by a law's signal names.

Several results overlay on the same panels (a colour per result, a line style per signal):
each panel's legend, beside it, names the signals by line style, and one legend under the
title names the results by colour. A single result colours its signals instead.
A run that did not complete (``left_region``, ``failed``) is marked where it stopped: a
dash-dot vertical line at ``t_stop`` on every panel and an x at the last sample of each of its
traces, and its status (:func:`status_text`) is written under the title (a single result) or in
its entry of the results legend (an overlay); a run without samples says so inside each panel
instead of leaving it blank. Completed runs are drawn as before.
Figures are sized for a journal page (7.0 in wide, 8-pt text) and saved through matplotlib's
Agg renderer; pyplot is never imported, so the process's backend (a notebook's) is left as it
is. The layout is fixed, in inches (:data:`LAYOUT_IN`): panel legends sit beside their axes,
never over a trace, and no layout engine runs (``tight_layout`` cost a third of the drawing
time).
"""

from __future__ import annotations

import re
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib import rc_context
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from ..base.errors import InputError
from ..io.result import Result
from ..io.store import check_writable
from ..laws import get_law
from ..sim.metrics import estimate_trace
from .files import check_format, overlay_stem, save_figure

FIG_WIDTH_IN = 7.0
"""Double-column journal width; each of the two panel columns is about one column wide."""
ROW_HEIGHT_IN = 2.3
DPI = 200
STYLE = {
    "font.size": 8, "axes.titlesize": 8, "axes.labelsize": 8, "legend.fontsize": 6.5,
    "xtick.labelsize": 7, "ytick.labelsize": 7, "lines.linewidth": 1.0, "axes.grid": True,
    "grid.alpha": 0.3,
}
PNG_COMPRESS_LEVEL = 1
"""zlib level of PNG files: level 1 encodes a figure in about half the time of the default
(measured: 45 against 100 ms for a 1400 x 1020 figure) for files about 12 % larger."""
SIGNAL_STYLES = ("-", "--", ":")
"""The line styles of a panel's first, second and third signal in an overlay (colours name
the results)."""
OVERLAY_KEY_COLOR = "0.15"
"""Colour of the line-style keys in an overlay's panel legends (the colours name results)."""
LAYOUT_IN = {"left": 0.6, "right": 0.04, "legend": 0.82, "bottom": 0.42, "top": 0.5, "row_gap": 0.42,
             "title": 0.3, "result_row": 0.15, "twin": 0.5}
"""Fixed layout (inches): margins, the column each panel legend takes beside its axes
(``legend``: signal names up to ~12 characters), the gap between rows (the panel title),
the title band, for overlays, one row per result of the results legend, and the room a right
axis (``twin``: beta's) takes between its panel and the panel's legend."""
REF_STYLE = {"color": "0.35", "linestyle": (0, (5, 1.5, 1, 1.5, 1, 1.5)), "linewidth": 0.8}
"""References (phi_ref, alpha_ref): grey and dash-dot-dotted, a style no signal has."""
TRUE_STYLE = {"linestyle": "--", "linewidth": 0.8}
"""A true value inside an estimate panel's range (in the result's colour)."""
OFF_SCALE = {"markersize": 6, "linestyle": "none", "clip_on": False, "zorder": 6}
"""The triangle on the edge of an estimate panel, pointing to a true value outside its range."""
TWINNED = {"angles": "beta"}
"""Panels whose named signal has its own axis on the right (its scale is not the others')."""
STOP_STYLE = {"linestyle": "-.", "linewidth": 0.9}
"""The vertical line at ``t_stop`` of a run that did not complete (in the run's colour; black
for a single result)."""
END_STYLE = {"marker": "x", "markersize": 5, "markeredgewidth": 1.2, "linestyle": "none", "zorder": 5}
"""The x at the last sample of each trace of a run that did not complete."""
STATUS_WORDS = {"left_region": "left region", "failed": "failed"}
STATUS_MAX_CHARS = 110
"""A status detail longer than this is cut (with an ellipsis) in figures; the full text is in
the result file and the command's output."""

SYMBOLS = {"phi": r"$\phi$", "alpha": r"$\alpha$", "beta": r"$\beta$", "theta": r"$\theta$",
           "delta_a": r"$\delta_a$", "delta_r": r"$\delta_r$", "delta_e": r"$\delta_e$",
           "alpha0": r"$\alpha_0$", "p": "$p$", "q": "$q$", "r": "$r$"}
"""Signal and parameter names as the symbols figures draw (mathtext)."""


def symbol(name: str) -> str:
    """``name`` as a symbol (``alpha`` -> ``$\\alpha$``); a name without one as it is."""
    return SYMBOLS.get(name, name)


RESPONSE = ("rates", "angles", "attitude", "deflections")
ESTIMATES = ("w_a10", "w_a13", "u_s1", "w_norm")
ALIASES = {"a": "rates", "b": "angles", "c": "attitude", "d": "deflections"}


def _deg(x: np.ndarray) -> np.ndarray:
    return np.degrees(x)


def _key(linestyle, **kw):
    """A legend key for a line style, in the overlay key colour."""
    return Line2D([], [], color=OVERLAY_KEY_COLOR, linestyle=linestyle, **kw)


def stopped(result: Result) -> bool:
    """Whether ``result`` ended before its end time (``left_region`` or ``failed``)."""
    return not result.success


def status_text(result: Result, max_chars: int = STATUS_MAX_CHARS) -> str:
    """How a run that did not complete ended, for a figure: ``left region at t = 3.21 s:
    <detail>`` or ``failed at t = ...: <detail>`` (the detail cut at ``max_chars``); ``""`` for
    a completed run."""
    if result.success:
        return ""
    word = STATUS_WORDS.get(result.status.value, result.status.value)
    detail = " ".join(str(result.status_detail).split())
    detail = re.sub(r"\s*\bat t = [-+0-9.eE]+ s\b", "", detail, count=1)  # the time is said first
    if len(detail) > max_chars:
        detail = detail[:max_chars - 3].rstrip() + "..."
    text = f"{word} at t = {float(result.t_stop):.4g} s"
    if len(result.t) == 0:
        text += " (no samples)"
    return f"{text}: {detail}" if detail else text


def _stop_color(i: int, single: bool) -> str:
    return "k" if single else f"C{i}"


def _end_mark(ax, res: Result, line) -> None:
    """An x at the last sample of ``line`` (a trace of ``res``) if ``res`` stopped early."""
    if stopped(res):
        x, y = line.get_data()
        if len(x):
            ax.plot(x[-1:], y[-1:], color=line.get_color(), **END_STYLE)


def _stop_key(single: bool) -> Line2D:
    return Line2D([], [], color="k" if single else OVERLAY_KEY_COLOR, marker="x", markersize=4,
                  **{k: v for k, v in STOP_STYLE.items()})


def _mark_stops(ax, results) -> list[tuple[Line2D, str]]:
    """The stop line of every result that stopped early (and, for one without samples, its
    status inside the axes); returns the legend entry for them, if any."""
    single = len(results) == 1
    out = []
    for i, res in enumerate(results):
        if not stopped(res):
            continue
        ax.axvline(float(res.t_stop), color=_stop_color(i, single), **STOP_STYLE)
        if len(res.t) == 0:
            ax.text(0.5, 0.5 - 0.12 * i, status_text(res, 60).replace(": ", ":\n", 1), transform=ax.transAxes,
                    ha="center", va="center", fontsize=7, color="C3",
                    bbox={"facecolor": "white", "edgecolor": "C3", "linewidth": 0.6, "pad": 2.0})
        if not out:
            out.append((_stop_key(single), "stopped"))
    return out


def _right_axis(ax):
    """The panel's right axis (made once per panel, reused by :func:`refill`)."""
    twin = getattr(ax, "_rcsim_twin", None)
    if twin is None:
        twin = ax.twinx()
        twin.grid(False)
        ax._rcsim_twin = twin
    return twin


def _signal_panel(ax, results, signals, refs, ylabel, title, right=None):
    """One line per signal and result (``right``: ``(key, axis label)`` of the signal drawn on
    the panel's right axis); returns the legend's (handles, labels)."""
    single = len(results) == 1
    handles, labels, drawn_refs = [], [], set()
    twin = _right_axis(ax) if right is not None else None
    for i, res in enumerate(results):
        for j, (key, label) in enumerate(signals):
            if key not in res.signals:
                continue
            on = twin if right is not None and key == right[0] else ax
            kw = ({"color": f"C{j}", "linestyle": "-"} if single
                  else {"color": f"C{i}", "linestyle": SIGNAL_STYLES[j % 3]})
            (line,) = on.plot(res.t, _deg(res[key]), **kw)
            _end_mark(on, res, line)
            if label not in labels:
                handles.append(line if single else _key(kw["linestyle"]))
                labels.append(label)
        for key, label in refs:  # the reference of a plant signal, found by its role
            ref = res.reference_of(key)
            if ref is not None:
                (line,) = ax.plot(res.t, _deg(ref), **REF_STYLE)
                if key not in drawn_refs:
                    drawn_refs.add(key)
                    handles.append(line)
                    labels.append(f"{label} (ref)")
    ax.set_ylabel(ylabel)
    if twin is not None:
        twin.set_ylabel(right[1])
        twin.yaxis.get_major_formatter().set_useOffset(False)
    ax.set_title(title, y=1.0)  # a fixed place: no search for decorations to avoid
    return handles, labels


def has_estimates(result: Result) -> bool:
    """Whether ``result`` has the estimates of the paper's Figs. 5 and 7 (found by role and
    column, :data:`rcsim.sim.metrics.ESTIMATE_COLUMNS`)."""
    try:
        estimate_trace(result, "w_a10")
    except KeyError:
        return False
    return True


def _short(value: float) -> str:
    """``.3g`` with a short exponent (``1.98e3``, ``-2.5e-4``): it fits a panel legend."""
    return re.sub(r"e([+-])0*(\d)", lambda m: "e" + ("-" if m[1] == "-" else "") + m[2], f"{value:.3g}")


ESTIMATE_MARGIN = 0.08
"""Room above and below the estimates in their panel, as a fraction of their range."""


def _estimate_panel(ax, results, extract, ylabel, title):
    """The estimates, scaled to themselves; each true value a dashed line where it falls in
    their range, else a triangle on the axis edge pointing to it (its value in the legend)."""
    single = len(results) == 1
    drawn = []
    for i, res in enumerate(results):
        if not has_estimates(res):
            continue
        est, true = extract(res)
        (line,) = ax.plot(res.t, est, color=f"C{i}")
        _end_mark(ax, res, line)
        drawn.append((i, np.asarray(est, dtype=float), float(true)))
    values = np.concatenate([e[np.isfinite(e)] for _, e, _ in drawn]) if drawn else np.zeros(0)
    lo, hi = (float(values.min()), float(values.max())) if values.size else (0.0, 1.0)
    pad = ESTIMATE_MARGIN * (hi - lo) if hi > lo else max(abs(hi), 1e-9) * 0.5
    lo, hi = lo - pad, hi + pad
    ax.set_ylim(lo, hi)
    ax.set_autoscaley_on(False)  # the true values do not rescale the panel
    color = "C0" if single else OVERLAY_KEY_COLOR
    handles = [Line2D([], [], color=color), Line2D([], [], color=color, **TRUE_STYLE)]
    labels = ["estimate", "true"]
    for i, _, true in drawn:
        if lo <= true <= hi:
            ax.axhline(true, color=f"C{i}", **TRUE_STYLE)
            continue
        above = true > hi
        marker = "^" if above else "v"
        ax.plot([0.97 - 0.05 * i], [1.0 if above else 0.0], marker=marker, color=f"C{i}",
                transform=ax.transAxes, **OFF_SCALE)
        handles.append(Line2D([], [], marker=marker, color=f"C{i}", linestyle="none", markersize=5))
        labels.append(f"true {_short(true)}\n(off scale)")
    ax.ticklabel_format(axis="y", style="sci", scilimits=(-2, 4))
    ax.set_ylabel(ylabel)
    ax.set_title(title, y=1.0)  # a fixed place: no search for decorations to avoid
    return handles, labels


def _trace(name: str):
    """``result -> (estimate trace, true value)`` of :data:`rcsim.sim.metrics.ESTIMATES` ``name``."""
    return lambda r: estimate_trace(r, name)


PANELS = {
    "rates": lambda ax, rs: _signal_panel(ax, rs, [("p", "$p$"), ("q", "$q$"), ("r", "$r$")], [],
                                          "angular velocity (deg/s)", "a) angular velocities"),
    "angles": lambda ax, rs: _signal_panel(ax, rs, [("alpha", r"$\alpha$"), ("beta", r"$\beta$")],
                                           [("alpha", r"$\alpha$")], r"$\alpha$ (deg)",
                                           r"b) $\alpha$, $\beta$", right=("beta", r"$\beta$ (deg)")),
    "attitude": lambda ax, rs: _signal_panel(ax, rs, [("phi", r"$\phi$"), ("theta", r"$\theta$")],
                                             [("phi", r"$\phi$")], "angle (deg)", r"c) $\phi$, $\theta$"),
    "deflections": lambda ax, rs: _signal_panel(
        ax, rs, [("delta_a", r"$\delta_a$"), ("delta_r", r"$\delta_r$"), ("delta_e", r"$\delta_e$")], [],
        "deflection (deg)", "d) control surface deflections"),
    "w_a10": lambda ax, rs: _estimate_panel(ax, rs, _trace("w_a10"), r"$\hat w_{a10}$ (1/s)",
                                            r"a) $w_{a10} = s_{11} z_\alpha$"),
    "w_a13": lambda ax, rs: _estimate_panel(ax, rs, _trace("w_a13"), r"$\hat w_{a13}$ (1/s)",
                                            r"b) $w_{a13} = s_{12} y_\beta$"),
    "u_s1": lambda ax, rs: _estimate_panel(ax, rs, _trace("u_s1"), r"$\hat u_{s1}$ (-)", r"c) $u_{s1}$"),
    "w_norm": lambda ax, rs: _estimate_panel(ax, rs, _trace("w_norm"), r"$\|\hat w_a\|$ (mixed units)",
                                             r"d) norm of $\hat w_a$"),
}
"""Panel key -> function drawing it on an Axes from a list of results; it returns the panel
legend's ``(handles, labels)``."""


def parse_panels(spec: str | Sequence[str] | None, results: Sequence[Result]) -> tuple[str, ...]:
    """Panel keys from a comma list (aliases a-d, groups ``response`` and ``estimates``);
    by default: the response panels (open loop: ``angles`` only, as the paper's Fig. 1) and,
    if any result is adaptive, the estimate panels."""
    if spec is None or spec == "" or spec == []:
        if not any(r.reference_of("phi") is not None for r in results):  # open loop: no commands
            return ("angles",)
        keys = RESPONSE
        if any(has_estimates(r) for r in results):
            keys = keys + ESTIMATES
        return keys
    items = spec.split(",") if isinstance(spec, str) else list(spec)
    out: list[str] = []
    for item in (s.strip() for s in items):
        group = {"response": RESPONSE, "estimates": ESTIMATES}.get(item)
        for key in group or (ALIASES.get(item, item),):
            if key not in PANELS:
                known = ", ".join([*PANELS, *ALIASES])
                raise InputError("--panels", item, f"unknown panel (known: {known})")
            if key in ESTIMATES and not any(has_estimates(r) for r in results):
                raise InputError("--panels", item, "estimate panels need an adaptive-law result")
            if key not in out:
                out.append(key)
    return tuple(out)


def describe(result: Result) -> str:
    """``name: law, flight condition, gamma (...)`` (FC2 marked approximate; the adaptation
    gains from the run's config, which is what tells runs of one law apart)."""
    fc = result.attrs.get("flight_condition_label", result.attrs.get("flight_condition", "?"))
    gamma = _gamma(result)
    return f"{result.name}: {law_label(result.law)}, {fc}" + (f", gamma {gamma}" if gamma else "")


def _gamma(result: Result) -> str:
    """``(1, 100, 0.2)``: the run's ``controller.gamma``, or ``""``."""
    controller = getattr(result.config, "controller", None)
    gamma = getattr(controller, "gamma", None)
    if gamma is None and result.config is None and result.config_text:
        import yaml

        try:
            gamma = ((yaml.safe_load(result.config_text) or {}).get("controller") or {}).get("gamma")
        except yaml.YAMLError:
            gamma = None
    try:
        return "(" + ", ".join(f"{float(g):g}" for g in gamma) + ")" if gamma is not None else ""
    except (TypeError, ValueError):
        return ""


def law_label(name: str) -> str:
    """A law's label from the registry (the name itself for a law not registered here)."""
    try:
        return get_law(name).label
    except InputError:
        return name


def _legend_rows(results: Sequence[Result]) -> int:
    """Rows of the legend under the title: one per result of an overlay, one per run that
    stopped early (its status)."""
    return (len(results) if len(results) > 1 else 0) + sum(stopped(r) for r in results)


def layout_key(results: Sequence[Result], panels: Sequence[str]) -> tuple:
    """What a figure's layout depends on: :func:`refill` reuses a figure for the same key."""
    return (tuple(panels), len(results), _legend_rows(results))


def figure(results: Sequence[Result], panels: Sequence[str], title: str | None = None,
           labels: Sequence[str] | None = None) -> Figure:
    """A figure with ``panels`` in a two-column grid, all results overlaid. ``labels`` name the
    results in the overlay legend (default: :func:`describe`); ``title`` defaults to the
    description of a single result, or to the names of overlaid ones."""
    n = len(panels)
    ncols = 1 if n == 1 else 2
    nrows = (n + ncols - 1) // ncols
    L = LAYOUT_IN
    width = FIG_WIDTH_IN if ncols == 2 else FIG_WIDTH_IN / 2 + 0.5
    rows = _legend_rows(results)
    height = ROW_HEIGHT_IN * nrows + 0.5 + L["result_row"] * rows
    top = L["top"] + L["result_row"] * rows
    legend = L["legend"] + (L["twin"] if any(k in TWINNED for k in panels) else 0.0)
    axes_w = (width - L["left"] - L["right"] - ncols * legend - (ncols - 1) * L["left"]) / ncols
    axes_h = (height - top - L["bottom"] - (nrows - 1) * L["row_gap"]) / nrows
    with rc_context(STYLE):
        fig = Figure(figsize=(width, height), dpi=DPI)
        axes = fig.subplots(nrows, ncols, squeeze=False, sharex=True, gridspec_kw={
            "left": L["left"] / width, "right": 1 - (L["right"] + legend) / width,
            "bottom": L["bottom"] / height, "top": 1 - top / height,
            "wspace": (legend + L["left"]) / axes_w, "hspace": L["row_gap"] / axes_h})
        for ax in axes.flat[n:]:
            ax.set_visible(False)
        for ax in axes[-1]:
            ax.set_xlabel("time (s)")
        if ncols == 2 and n % 2 == 1:
            axes[-2][1].set_xlabel("time (s)")
            axes[-2][1].tick_params(labelbottom=True)
        fig._rcsim_panels = list(axes.flat[:n])  # right axes are added to fig.axes: not panels
        _fill(fig, results, panels, title, labels)
    fig._rcsim_layout = layout_key(results, panels)  # what refill() may reuse it for
    return fig


def panel_axes(fig: Figure) -> list:
    """The panels of a figure made by :func:`figure`, in order (``fig.axes`` also holds the
    panels' right axes, e.g. beta's)."""
    return list(fig._rcsim_panels)


def refill(fig: Figure, results: Sequence[Result], panels: Sequence[str], title: str | None = None,
           labels: Sequence[str] | None = None) -> Figure:
    """``fig``, made by :func:`figure` for the same :func:`layout_key` (panels, number of
    results, legend rows), redrawn with other ``results``: lines, texts, legends and titles
    replaced and the axes rescaled; the axes, their ticks and the layout kept. A quarter cheaper
    than a new figure; the same picture."""
    if getattr(fig, "_rcsim_layout", None) != layout_key(results, panels):
        raise ValueError("refill needs a figure made by figure() for the same panels and number of results "
                         "(and of runs that stopped early)")
    for ax in fig._rcsim_panels:
        for on in (ax, getattr(ax, "_rcsim_twin", None)):
            for artist in [*on.lines, *on.texts] if on is not None else ():
                artist.remove()
        if ax.get_legend() is not None:
            ax.get_legend().remove()
        ax.set_autoscaley_on(True)
    for legend in list(fig.legends):
        legend.remove()
    with rc_context(STYLE):
        _fill(fig, results, panels, title, labels)
    return fig


def _fill(fig: Figure, results: Sequence[Result], panels: Sequence[str], title: str | None,
          labels: Sequence[str] | None) -> None:
    """Draw the results on the panels (the first ``len(panels)`` axes, row by row), their
    legends, the title and the legend under it (an overlay's results, the status of every run
    that stopped early)."""
    results = list(results)
    overlay = len(results) > 1
    height = fig.get_figheight()
    for ax, key in zip(fig._rcsim_panels, panels, strict=True):
        handles, names = PANELS[key](ax, results)
        for handle, name in _mark_stops(ax, results):
            handles.append(handle)
            names.append(name)
        twin = getattr(ax, "_rcsim_twin", None)
        for on in (ax, twin) if twin is not None else (ax,):
            on.relim()
            on.autoscale_view()
        if not any(len(r.t) for r in results):  # nothing to scale to: the run's time span
            ax.set_xlim(0.0, max(1.0, 1.05 * max(float(r.t_stop) for r in results)))
        # beside the axes (and beyond a right axis): never over a trace
        room = LAYOUT_IN["twin"] / (ax.get_position().width * fig.get_figwidth()) if twin is not None else 0.0
        ax.legend(handles, names, loc="upper left", bbox_to_anchor=(1.0 + room, 1.0), frameon=False,
                  borderaxespad=0.3, handlelength=2.2)
    if title is None:  # an overlay's legend describes its results
        title = describe(results[0]) if not overlay else "overlay: " + ", ".join(r.name for r in results)
    fig.suptitle(title, fontsize=8, y=1 - 0.08 / height, va="top")
    handles, names = [], []
    if overlay:
        handles += [Line2D([], [], color=f"C{i}") for i in range(len(results))]
        names += list(labels) if labels is not None else [describe(r) for r in results]
    for i, res in enumerate(results):
        if stopped(res):
            color = _stop_color(i, not overlay)
            handles.append(Line2D([], [], color=color, marker="x", markersize=4, **STOP_STYLE))
            names.append(status_text(res))
    if handles:
        legend = fig.legend(handles, names, loc="upper center",
                            bbox_to_anchor=(0.5, 1 - LAYOUT_IN["title"] / height), ncol=1,
                            frameon=False, borderaxespad=0.0, handlelength=2.2)
        for text in legend.get_texts()[len(results) if overlay else 0:]:
            text.set_color("C3")  # the status of a run that stopped early


def save(fig: Figure, path: Path | str, force: bool = True) -> Path:
    """Write ``fig`` atomically (the format follows the suffix; PNG at compression level
    :data:`PNG_COMPRESS_LEVEL`) and close it if pyplot manages it (the figures made here are
    not registered with pyplot, so they can be refilled after saving; rcsim never imports
    pyplot, whose import would also fix the process's backend)."""
    path = Path(path)
    fmt = path.suffix.lstrip(".")
    try:
        extra = {"pil_kwargs": {"compress_level": PNG_COMPRESS_LEVEL}} if fmt == "png" else {}
        return save_figure(fig, path, fmt, force=force, dpi=DPI, **extra)
    finally:
        pyplot = sys.modules.get("matplotlib.pyplot")  # only a figure of the caller's can be pyplot's
        if pyplot is not None:
            pyplot.close(fig)


def plot_results(
    results: Sequence[Result],
    out_dir: Path | str,
    panels: str | Sequence[str] | None = None,
    fmt: str = "png",
    stem: str | None = None,
    force: bool = True,
) -> list[Path]:
    """Draw ``results`` (overlaid) and write ``<stem>_response.<fmt>`` (panels a-d and the
    open-loop panel) and ``<stem>_estimates.<fmt>`` (estimate panels) as needed. Without
    ``force`` an existing figure is refused before anything is drawn
    (:class:`~rcsim.base.errors.OutputExistsError`), and one that appears while drawing is not
    replaced (``rcsim plot`` without ``--force``)."""
    check_format(fmt)
    keys = parse_panels(panels, results)
    stem = stem or overlay_stem([r.name for r in results])
    figures = [(members, Path(out_dir) / f"{stem}_{group}.{fmt}")
               for group, members in (("response", [k for k in keys if k not in ESTIMATES]),
                                      ("estimates", [k for k in keys if k in ESTIMATES])) if members]
    for _, path in figures:
        check_writable(path, force)
    return [save(figure(results, members), path, force=force) for members, path in figures]
