"""Figures of steady rolls (``rcsim plot ROLLS.h5``): the bifurcation diagram, and Fig. 1's
open-loop trajectory drawn over it.

The diagram has three panels, p, alpha and beta against the continued parameter (degrees and
deg/s for controls and alpha0). Stable parts are solid, unstable parts dashed (a segment is
solid when both its ends are stable; a located stability change that bounds a stable part counts
as stable, so the style switches exactly there); folds are circles, Hopf points diamonds; one
colour per elevator setting. Figures use matplotlib's object API on the Agg canvas (no pyplot,
no global state) and the journal sizes of :mod:`rcsim.plotting.runs`.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib import rc_context
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from ..analysis.jump import JumpAnalysis
from ..analysis.rolls import Branch, SteadyRolls
from ..analysis.rolls_store import read_rolls
from ..analysis.trim import CONTROLS
from ..io.result import Result
from ..io.store import check_writable
from .files import check_format, overlay_stem, save_figure
from .runs import DPI, FIG_WIDTH_IN, STYLE, symbol

STATES = (("p", "$p$ (deg/s)"), ("alpha", r"$\alpha$ (deg)"), ("beta", r"$\beta$ (deg)"))
FOLD_STYLE = {"marker": "o", "markersize": 4.5, "markerfacecolor": "white", "linestyle": "none", "zorder": 4}
HOPF_STYLE = {"marker": "D", "markersize": 3.5, "linestyle": "none", "zorder": 4}
STEADY_STYLE = {"marker": "s", "markersize": 3.5, "color": "k", "linestyle": "none", "zorder": 5}
"""The steady rolls at a run's controls (Fig. 1's): squares, filled if stable, open if not; a
marker no fold or Hopf point has (a reader saw five folds where there are two)."""


def _in_degrees(parameter: str) -> bool:
    return parameter in (*CONTROLS, "alpha0")


def _x(rolls: SteadyRolls, mu: np.ndarray | float) -> np.ndarray:
    return np.degrees(mu) if _in_degrees(rolls.parameter) else np.asarray(mu)


def _xlabel(rolls: SteadyRolls) -> str:
    name = symbol(rolls.parameter)
    return f"{name} (deg)" if _in_degrees(rolls.parameter) else name


def _runs(stable: np.ndarray) -> list[tuple[int, int, bool]]:
    """(first, last point, stable) of the runs of equally styled segments."""
    seg = stable[:-1] & stable[1:]
    out, a = [], 0
    for i in range(1, len(seg) + 1):
        if i == len(seg) or seg[i] != seg[a]:
            out.append((a, i, bool(seg[a])))
            a = i
    return out


def _draw_branch(ax, rolls: SteadyRolls, b: Branch, state: str, color: str) -> None:
    x, y = _x(rolls, b.mu), np.degrees(b[state])
    if len(b) == 1:
        ax.plot(x, y, ".", color=color)
    for a, z, st in _runs(b.stable):
        ax.plot(x[a:z + 1], y[a:z + 1], color=color, linestyle="-" if st else "--",
                linewidth=1.0 if st else 0.8)


def _colours(rolls: SteadyRolls) -> dict[float, str]:
    return {float(de): f"C{i % 10}" for i, de in enumerate(rolls.delta_e_values)}


def draw_diagram(axes: Sequence, rolls: SteadyRolls, states=STATES) -> None:
    """Draw the branches, folds and Hopf points of ``rolls`` on one axis per state."""
    colour = _colours(rolls)
    for ax, (state, label) in zip(axes, states, strict=True):
        for b in rolls.branches:
            _draw_branch(ax, rolls, b, state, colour[float(b["delta_e"][0])])
        hopf = [c for c in rolls.changes if c.kind == "hopf"]
        for pts, style in ((rolls.folds, FOLD_STYLE), (hopf, HOPF_STYLE)):
            for pt in pts:
                ax.plot(_x(rolls, pt.mu), np.degrees(pt[state]), color=colour[float(pt["delta_e"])], **style)
        ax.set_ylabel(label)
    axes[-1].set_xlabel(_xlabel(rolls))


def _handles(rolls: SteadyRolls) -> list[Line2D]:
    colour = _colours(rolls)
    handles = [Line2D([], [], color=c, label=fr"$\delta_e$ = {np.degrees(de):.3g} deg")
               for de, c in colour.items()]
    return handles + [Line2D([], [], color="0.2", label="stable"),
                      Line2D([], [], color="0.2", linestyle="--", linewidth=0.8, label="unstable"),
                      Line2D([], [], color="0.2", label="fold", **FOLD_STYLE),
                      Line2D([], [], color="0.2", label="Hopf", **HOPF_STYLE)]


def _legend_below(fig: Figure, handles: Sequence[Line2D], ncol: int) -> float:
    """One legend under the panels (never over a branch or a trace); returns the fraction of
    the figure's height it takes (for ``tight_layout``'s ``rect``)."""
    fig.legend(handles=list(handles), loc="lower center", ncol=ncol, frameon=False, fontsize=6)
    rows = -(-len(handles) // ncol)
    return (0.08 + 0.13 * rows) / fig.get_figheight()


def _title(rolls: SteadyRolls) -> str:
    dr = ({float(v) for b in rolls.branches for v in np.unique(b["delta_r"])}
          if rolls.parameter != "delta_r" else set())
    fixed = fr", $\delta_r$ = {', '.join(f'{np.degrees(v):g}' for v in sorted(dr))} deg" if dr else ""
    return f"Steady rolls of {rolls.who} (rate model, gravity terms dropped){fixed}"


def diagram_figure(rolls: SteadyRolls, title: str | None = None) -> Figure:
    """p, alpha and beta against the parameter, one column of three panels."""
    with rc_context(STYLE):
        fig = Figure(figsize=(FIG_WIDTH_IN / 2 + 0.9, 6.6), dpi=DPI)
        FigureCanvasAgg(fig)
        axes = fig.subplots(3, 1, sharex=True)
        draw_diagram(axes, rolls)
        bottom = _legend_below(fig, _handles(rolls), ncol=3)
        fig.suptitle(title or _title(rolls), fontsize=7)
        fig.tight_layout(rect=(0, bottom, 1, 1))
    return fig


def jump_figure(rolls: SteadyRolls, result: Result, analysis: JumpAnalysis,
                paper_beta_deg: float = -20.0) -> Figure:
    """Fig. 1's open-loop run over the diagram at its elevator: p and beta against delta_a
    with the trajectory (grey), its late-time mean (star) and the steady rolls at its
    controls (filled: stable), and beta(t), p(t) against those steady rolls' levels."""
    s = result.signals
    with rc_context(STYLE):
        fig = Figure(figsize=(FIG_WIDTH_IN, 5.0), dpi=DPI)
        FigureCanvasAgg(fig)
        axes = fig.subplots(2, 2)
        diag = [axes[0][0], axes[1][0]]
        draw_diagram(diag, rolls, states=(STATES[0], STATES[2]))
        axes[0][0].tick_params(labelbottom=True)
        axes[0][0].set_xlabel(_xlabel(rolls))
        for ax, (state, _), k in ((diag[0], STATES[0], 2), (diag[1], STATES[2], 1)):
            ax.plot(np.degrees(s["delta_a"]), np.degrees(s[state]), color="0.55", linewidth=0.5, zorder=1,
                    label="Fig. 1 run")
            for st in analysis.steady:
                ax.plot(np.degrees(analysis.delta[0]), np.degrees(st.y[k]),
                        markerfacecolor="k" if st.stable else "white", **STEADY_STYLE)
            ax.plot(np.degrees(analysis.delta[0]), np.degrees(analysis.late[k]), "*", color="C3",
                    markersize=7, zorder=6, label="run, late mean")
        diag[1].axhline(paper_beta_deg, color="C3", linestyle=":", linewidth=0.8,
                        label=fr"paper: $\beta \to$ {paper_beta_deg:g} deg")
        for ax, (state, label), k in ((axes[0][1], STATES[0], 2), (axes[1][1], STATES[2], 1)):
            ax.plot(s["t"], np.degrees(s[state]), color="0.3", label="Fig. 1 run")
            for st in analysis.steady:
                if abs(np.degrees(st.y[k])) < 1.5 * np.max(np.abs(np.degrees(s[state]))):
                    ax.axhline(np.degrees(st.y[k]), color="C0" if st.stable else "C1",
                               linestyle="-" if st.stable else "--", linewidth=0.8)
            ax.set_ylabel(label)
            ax.set_xlabel("time (s)")
        axes[1][1].axhline(paper_beta_deg, color="C3", linestyle=":", linewidth=0.8)
        da = f"{np.degrees(analysis.delta[0]):g}"
        handles = [*_handles(rolls),
                   Line2D([], [], markerfacecolor="k", label=fr"steady roll at $\delta_a$ = {da} deg, stable",
                          **STEADY_STYLE),
                   Line2D([], [], markerfacecolor="white", label="the same, unstable", **STEADY_STYLE),
                   Line2D([], [], color="0.55", linewidth=0.5, label="Fig. 1 run (full model)"),
                   Line2D([], [], color="C3", marker="*", markersize=7, linestyle="none",
                          label="run, late mean"),
                   Line2D([], [], color="C3", linestyle=":", linewidth=0.8,
                          label=fr"paper: $\beta \to$ {paper_beta_deg:g} deg"),
                   Line2D([], [], color="C0", label="stable steady roll (right)"),
                   Line2D([], [], color="C1", linestyle="--", label="unstable steady roll (right)")]
        bottom = _legend_below(fig, handles, ncol=4)
        verdict = "a jump between branches" if analysis.jump else "not a jump: it stays on the trim branch"
        fig.suptitle(fr"Fig. 1 (open loop, $\delta_a$ {da} deg, $\delta_e$ "
                     f"{np.degrees(analysis.delta[2]):.3g} deg) over the steady rolls of {rolls.label}: "
                     f"{verdict}", fontsize=7)
        fig.tight_layout(rect=(0, bottom, 1, 1))
    return fig


def save_rolls_figure(fig: Figure, path: Path | str, force: bool = True, dpi: int = DPI) -> Path:
    """Write ``fig`` atomically (the format follows the suffix)."""
    return save_figure(fig, path, force=force, dpi=dpi)


def comparison_figure(diagrams: Sequence[SteadyRolls], titles: Sequence[str] | None = None) -> Figure:
    """Diagrams side by side (one column each, rows p, alpha, beta, shared axes)."""
    n = len(diagrams)
    with rc_context(STYLE):
        fig = Figure(figsize=(min(FIG_WIDTH_IN, 3.3 * n + 0.6), 6.6), dpi=DPI)
        FigureCanvasAgg(fig)
        axes = fig.subplots(3, n, sharex=True, sharey="row", squeeze=False)
        for j, rolls in enumerate(diagrams):
            draw_diagram(axes[:, j], rolls)
            axes[0][j].set_title(titles[j] if titles else rolls.who, fontsize=7)
            if j:
                for ax in axes[:, j]:
                    ax.set_ylabel("")
        handles = _handles(diagrams[0])
        fig.legend(handles=handles, loc="lower center", ncol=len(handles), frameon=False, fontsize=6)
        fig.suptitle("Steady rolls (rate model, gravity terms dropped)", fontsize=7)
        fig.tight_layout(rect=(0, 0.03, 1, 1))
    return fig


def plot_rolls(paths: Sequence[Path | str], out_dir: Path | str, fmt: str = "png",
               force: bool = True) -> list[Path]:
    """Read rolls files and write ``<stem>_diagram.<fmt>`` (one file) or
    ``<stem1>+<stem2>_diagrams.<fmt>`` (several, side by side) into ``out_dir``; without
    ``force`` an existing figure is refused before anything is drawn."""
    check_format(fmt)
    paths = [Path(p) for p in ([paths] if isinstance(paths, str | Path) else paths)]
    one = len(paths) == 1
    target = Path(out_dir) / (f"{paths[0].stem}_diagram.{fmt}" if one
                              else f"{overlay_stem([p.stem for p in paths])}_diagrams.{fmt}")
    check_writable(target, force)
    diagrams = [read_rolls(p) for p in paths]
    fig = diagram_figure(diagrams[0]) if one else comparison_figure(diagrams)
    return [save_rolls_figure(fig, target, force=force)]


RUN_STYLES = {10.0: {"marker": "o", "markersize": 3.0, "color": "C3"},
              60.0: {"marker": "x", "markersize": 3.5, "color": "k"}}
OTHER_RUN_STYLE = {"marker": "+", "markersize": 3.5, "color": "C2"}


def threshold_figure(curves: Sequence, paper_beta_deg: float = -20.0) -> Figure:
    """Fig. 1 near its jump threshold, one column per curve
    (:class:`rcsim.experiments.reproduction.fig1_threshold.Curve`): the runs' sideslip minimum
    (top) and late-time mean roll rate (middle) against the parameter, one marker per run length,
    over the steady rolls' beta and p (stable solid, unstable dashed); and when the longest runs
    are about the high-roll-rate steady roll (bottom: a bar from the first to the last time),
    against the report's run length."""
    with rc_context(STYLE):
        fig = Figure(figsize=(FIG_WIDTH_IN, 7.0), dpi=DPI)
        FigureCanvasAgg(fig)
        axes = fig.subplots(3, len(curves), squeeze=False)
        for j, c in enumerate(curves):
            values = [r.value for r in c.runs]
            lo, hi = min(values), max(values)
            for ax, state, field in ((axes[0][j], "beta", "beta_min_deg"), (axes[1][j], "p", "late_p_degps")):
                seen = [getattr(r, field) for r in c.runs]
                for b in c.diagram.branches:
                    x, y = b.mu / c.base, np.degrees(b[state])
                    seen += list(y[(x >= lo) & (x <= hi)])
                    for a, z, st in _runs(b.stable):
                        ax.plot(x[a:z + 1], y[a:z + 1], color="0.45", linestyle="-" if st else "--",
                                linewidth=1.0 if st else 0.8, zorder=1)
                for d in c.durations:
                    runs = c.window(d)
                    ax.plot([r.value for r in runs], [getattr(r, field) for r in runs], linestyle="none",
                            zorder=3, **RUN_STYLES.get(d, OTHER_RUN_STYLE))
                pad = 0.06 * (max(seen) - min(seen))
                ax.set_ylim(min(seen) - pad, max(seen) + pad)
            longest = max(c.durations)
            for r in c.window(longest):
                if r.linger_s is not None:
                    axes[2][j].plot([r.value, r.value], r.linger_s, color="k", linewidth=1.2,
                                    solid_capstyle="butt")
                axes[2][j].plot(r.value, r.t_stop_s, "_", color="0.45", markersize=4)
            for d in c.durations:
                axes[2][j].axhline(d, color=RUN_STYLES.get(d, OTHER_RUN_STYLE)["color"], linestyle=":",
                                   linewidth=0.8)
            for ax in axes[:, j]:
                ax.axvline(c.current, color="0.7", linewidth=0.6, zorder=0)
                ax.set_xlim(lo, hi)
                ax.set_xlabel(c.label)
            axes[0][j].axhline(paper_beta_deg, color="C3", linestyle=":", linewidth=0.8)
        axes[0][0].set_ylabel("beta (deg)")
        axes[1][0].set_ylabel("p (deg/s)")
        durations = sorted({d for c in curves for d in c.durations})
        axes[2][0].set_ylabel(f"t (s), {durations[-1]:g} s runs")
        handles = [Line2D([], [], linestyle="none", label=f"{d:g} s run: beta minimum, late mean p",
                          **RUN_STYLES.get(d, OTHER_RUN_STYLE)) for d in durations]
        handles += [Line2D([], [], color="0.45", label="stable steady roll"),
                    Line2D([], [], color="0.45", linestyle="--", linewidth=0.8, label="unstable steady roll"),
                    Line2D([], [], color="C3", linestyle=":", linewidth=0.8,
                           label=f"paper: beta -> {paper_beta_deg:g} deg"),
                    Line2D([], [], color="k", linewidth=1.2, label="about the high-roll-rate roll (bottom)"),
                    Line2D([], [], color="0.45", marker="_", linestyle="none", label="run's end (bottom)"),
                    Line2D([], [], color="0.7", linewidth=0.6, label="Fig. 1's own setting")]
        bottom = _legend_below(fig, handles, ncol=3)
        fig.suptitle("Fig. 1's open loop near its jump threshold: the same run against the aileron and its "
                     "power, over the steady rolls", fontsize=7)
        fig.tight_layout(rect=(0, bottom, 1, 1))
    return fig
