"""The loop's frequency responses with the margins marked (``rcsim margins``): per actuator
channel (loop at a time, the others closed) the magnitude and phase of ``L_i(j w)`` at every
analysis point, the crossover (|L| = 1) and the phase crossover (-180 deg) marked, the margins
written in each panel; the multiloop disk margin and the same-delay margin in the title.
Only draws: the numbers come from :mod:`rcsim.experiments.margins`."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from .files import save_figure


def _fmt(v: float, unit: str, scale: float = 1.0, spec: str = ".3g") -> str:
    return "inf" if math.isinf(v) else ("-" if math.isnan(v) else f"{scale * v:{spec}} {unit}")


def margins_figure(report, path: str | Path, dpi: int = 110) -> Path:
    """Draw ``report`` (:class:`rcsim.experiments.margins.MarginReport`) into ``path``."""
    points = report.points
    channels = points[0].loops["input"].channels if points else ()
    fig = Figure(figsize=(4.2 * max(1, len(channels)), 6.2))
    FigureCanvasAgg(fig)
    axes = fig.subplots(2, max(1, len(channels)), sharex="col", squeeze=False)
    for i, ch in enumerate(channels):
        mag, ph = axes[0, i], axes[1, i]
        lines = []
        for k, p in enumerate(points):
            lo = p.loops["input"]
            L = lo.response[:, i]
            color = f"C{k % 10}"
            label = f"{p.kind} t = {p.t:g} s"
            phase = np.degrees(np.unwrap(np.angle(L)))
            mag.loglog(lo.w, np.abs(L), color=color, lw=1.2, label=label)
            ph.semilogx(lo.w, phase, color=color, lw=1.2)
            c = lo.classical[i]
            if math.isfinite(c.crossover_radps):
                mag.plot([c.crossover_radps], [1.0], "o", color=color, ms=5)
                at_c = np.interp(c.crossover_radps, lo.w, phase)
                ph.plot([c.crossover_radps], [at_c], "o", color=color, ms=5)
            if math.isfinite(c.phase_crossover_radps):
                at_pc = np.interp(c.phase_crossover_radps, lo.w, np.abs(L))
                mag.plot([c.phase_crossover_radps], [at_pc], "s", color=color, ms=5, mfc="none")
            lines.append(f"GM {_fmt(c.gain_margin_db, 'dB')}, PM {_fmt(c.phase_margin_deg, 'deg')}, "
                         f"DM {_fmt(c.delay_margin_s, 'ms', 1e3)}, "
                         f"wc {_fmt(c.crossover_radps, 'rad/s', spec='.4g')}")
        mag.axhline(1.0, color="0.5", lw=0.8, ls="--")
        for y in (-180.0, -540.0, 180.0):
            ph.axhline(y, color="0.5", lw=0.8, ls="--")
        mag.set_title(f"{ch} (others closed)", fontsize=10)
        mag.set_ylabel("|L(jw)|")
        ph.set_ylabel("phase of L (deg)")
        ph.set_xlabel("w (rad/s)")
        mag.text(0.02, 0.02, "\n".join(lines), transform=mag.transAxes, fontsize=6.5, va="bottom")
        mag.grid(True, which="major", alpha=0.3)
        ph.grid(True, which="major", alpha=0.3)
    if points:
        axes[0, 0].legend(fontsize=7, loc="upper right")
        d = points[0].loops["input"]
        disk = d.disk
        title = (f"{report.case.name} ({report.case.law}): loop opened at the actuator inputs; "
                 f"o crossover, square phase crossover. {points[0].kind} t = {points[0].t:g} s: "
                 f"disk alpha {disk.alpha:.3g} "
                 f"(GM {_fmt(disk.gain_margin_db, 'dB')}, PM {_fmt(disk.phase_margin_deg, 'deg')}); "
                 f"same delay "
                 f"in every channel {_fmt(d.uniform_delay_s, 'ms', 1e3, '.4g')}")
        fig.suptitle(title, fontsize=9, wrap=True)
    fig.tight_layout(rect=(0, 0, 1, 0.93))
    return save_figure(fig, path, dpi=dpi)


__all__ = ["margins_figure"]
