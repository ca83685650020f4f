"""Issue 18, group 10: the figures read as a control-paper reviewer reads them. beta has its own
axis; a line style has one meaning per figure; symbols are symbols; estimate panels are scaled
to the estimates; Fig. 1's steady rolls are not drawn as folds; sweeps over strings have
categorical axes; tuning colour bars carry their unit and are linear for a small spread;
campaign figures draw their success thresholds on a linear deflection axis. Read back from the
drawn Figure objects (artists, axis scales, line styles, texts); nothing here failed to be
drawn before, each test failed on what was drawn."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from figure_helpers import all_texts, legends_over_data, outside_figure, renderer_of, synthetic_result
from matplotlib.colors import LogNorm
from matplotlib.lines import Line2D

import rcsim
from rcsim.io.sweep_file import Param, read_sweep, write_sweep_file
from rcsim.plotting import runs, sweeps
from rcsim.sim.metrics import METRICS


def _lines(ax) -> list[Line2D]:
    return [line for line in ax.get_lines() if len(line.get_xdata()) > 2]


def _twin_of(fig, ax):
    """The right axis drawn over the panel ``ax`` (same position, another axes), if any."""
    others = [a for a in fig.axes if a is not ax and a.get_position().bounds == ax.get_position().bounds]
    return others[0] if others else None


def test_beta_has_its_own_axis_so_that_its_peak_is_read_off():
    """On main beta shared alpha's 0-10 deg axis: 0.008 deg of sideslip was a flat line."""
    res = synthetic_result("fig2")
    res.signals["alpha"] = np.radians(1.5 + 8.5 * (1 - np.exp(-res.t)))
    res.signals["beta"] = np.radians(0.008 * np.sin(res.t) * np.exp(-0.3 * res.t))
    fig = runs.figure([res], runs.RESPONSE)
    renderer_of(fig)
    angles = fig.axes[runs.RESPONSE.index("angles")]  # the panels come first, right axes after them
    twin = _twin_of(fig, angles)
    assert twin is not None and "beta" in twin.get_ylabel()
    beta = [line for line in _lines(twin) if np.allclose(line.get_ydata(), np.degrees(res["beta"]))]
    assert beta, "beta is drawn on the right axis"
    lo, hi = twin.get_ylim()
    peak = np.abs(np.degrees(res["beta"])).max()
    assert hi - lo < 4 * peak  # scaled to beta (about 0.01 deg), not to alpha's 10 deg
    assert not any(np.allclose(line.get_ydata(), np.degrees(res["beta"])) for line in _lines(angles))
    assert angles.get_ylim()[1] - angles.get_ylim()[0] > 5  # alpha keeps its degrees


def _kind(line: Line2D) -> tuple[str, ...]:
    """A line style as a reader names it: () solid, ('L',) dashed, ('S',) dotted, ('L', 'S')
    dash-dot, ('L', 'S', 'S') dash-dot-dot: the repeating unit of long (L) and short (S) dashes."""
    offset, seq = line._unscaled_dash_pattern
    if not seq:
        return ()
    unit = tuple("L" if on >= 2.5 else "S" for on in seq[::2])
    for n in range(1, len(unit) + 1):
        if len(unit) % n == 0 and unit[:n] * (len(unit) // n) == unit:
            return unit[:n]
    return unit


def test_a_line_style_has_one_meaning_per_figure():
    """On main dashed meant both 'the second signal' (beta, theta, q, delta_r in an overlay) and
    'the reference' (phi_ref, alpha_ref)."""
    a = synthetic_result("a", "left_region", 3.2, detail="left")
    fig = runs.figure([a, synthetic_result("b", scale=0.8)], runs.RESPONSE)
    renderer_of(fig)
    meanings: dict[tuple[str, ...], set[str]] = {}
    for ax in fig.axes[:len(runs.RESPONSE)]:
        legend = ax.get_legend()
        for n, (handle, text) in enumerate(zip(legend.legend_handles, legend.get_texts(), strict=True)):
            label = text.get_text()
            meaning = ("reference" if label.endswith("(ref)") else "stop" if label == "stopped"
                       else f"signal {n}")
            meanings.setdefault(_kind(handle), set()).add(meaning)
        for line in ax.get_lines():  # what is drawn, not only the keys
            if line.get_color() == runs.REF_STYLE["color"]:
                meanings.setdefault(_kind(line), set()).add("reference")
    for kind, what in meanings.items():
        assert len({m.split()[0] for m in what}) == 1, (kind, what)  # signals, references or stops
        if what and next(iter(what)).startswith("signal"):
            assert len(what) == 1, (kind, what)  # one signal position per style


MATH = re.compile(r"\$[^$]*\$")
BARE = re.compile(r"\b(phi|alpha|beta|theta|delta_[are])\b")


def _panel_texts(fig) -> list[str]:
    """The texts a panel draws: titles, axis labels, its legend (not the figure's title or the
    results legend, which name cases)."""
    out = []
    for ax in fig.axes:
        out += [ax.get_title(), ax.get_xlabel(), ax.get_ylabel()]
        if ax.get_legend() is not None:
            out += [t.get_text() for t in ax.get_legend().get_texts()]
    return [t for t in out if t]


def test_symbols_are_drawn_as_symbols():
    """On main the panels said 'alpha', 'beta', 'delta_a', 'w_a10 = s11*z_alpha' in words."""
    from rcsim.analysis.rolls import Branch, SteadyRolls
    from rcsim.plotting.rolls import diagram_figure

    fig = runs.figure([synthetic_result("a", adaptive=True)], runs.RESPONSE + runs.ESTIMATES)
    n = 20
    mu = np.linspace(-0.5, 0.5, n)
    branch = Branch(y=np.zeros((n, 5)), delta=np.column_stack([mu, np.zeros(n), np.full(n, -0.05)]), mu=mu,
                    s=mu, eigenvalues=-np.ones((n, 5), complex), stable=np.ones(n, bool),
                    point_type=np.zeros(n, np.int8), stops=("end", "end"), start=0)
    rolls = SteadyRolls(aircraft="fc1", label="FC1", provenance="test", alpha0=0.0, parameter="delta_a",
                        mu_range=(-0.5, 0.5), branches=(branch,), folds=(), changes=(), stats={"points": n})
    for figure in (fig, diagram_figure(rolls)):
        texts = _panel_texts(figure) + [t.get_text() for lg in figure.legends for t in lg.get_texts()]
        words = [t for t in texts if BARE.search(MATH.sub("", t))]
        assert words == [], words
        assert any("$" in t for t in texts)


def _adaptive(true_scale: float):
    res = synthetic_result("est", adaptive=True)
    res.attrs.update(w_a_true=true_scale * np.linspace(0.1, 1.0, 42), u_s1_true=0.5)
    res.true_values.update(w_a_hat=res.attrs["w_a_true"])
    return res


def test_estimate_panels_are_scaled_to_the_estimates_and_mark_the_true_values():
    """On main a true value far from the estimate set the scale: the estimates were a flat line
    at zero (Figs. 5 and 7)."""
    fig = runs.figure([_adaptive(500.0)], runs.ESTIMATES)
    renderer = renderer_of(fig)
    for ax, key in zip(fig.axes, runs.ESTIMATES, strict=False):
        (trace,) = [line for line in _lines(ax)]
        est = np.asarray(trace.get_ydata(), dtype=float)
        lo, hi = ax.get_ylim()
        assert lo <= est.min() and est.max() <= hi
        assert hi - lo <= 1.5 * (est.max() - est.min())  # the estimates fill the panel
        labels = [t.get_text() for t in ax.get_legend().get_texts()]
        if key == "u_s1":  # inside the range: a dashed line at the true value
            assert labels == ["estimate", "true"]
            dashed = [line for line in ax.get_lines() if line.get_linestyle() == "--"]
            assert any(np.allclose(line.get_ydata(), 0.5) for line in dashed)
        else:  # far outside: a triangle on the edge, the value in the legend
            assert labels[:2] == ["estimate", "true"] and labels[2].endswith("(off scale)")
            marks = [line for line in ax.get_lines() if line.get_marker() == "^"]
            assert marks and marks[0].get_ydata()[0] == 1.0  # on the top edge, pointing up
    assert legends_over_data(fig, renderer) == []
    assert outside_figure(all_texts(fig), fig, renderer) == []


def test_fig1_steady_rolls_are_not_drawn_as_folds():
    """On main the steady rolls at delta_a = 20 deg were open circles, the fold marker, without
    a legend entry: a reader saw five folds."""
    from rcsim.experiments.reproduction.fig1_rolls import fig1_rolls
    from rcsim.io.config import packaged_configs_dir
    from rcsim.plotting.rolls import FOLD_STYLE, jump_figure

    result = rcsim.run(packaged_configs_dir() / "fc1_open_loop.yaml")
    f = fig1_rolls(result, threshold=False)
    fig = jump_figure(f.diagram, result, f.analysis)
    renderer_of(fig)
    da = np.degrees(f.analysis.delta[0])
    at_run = [line for ax in fig.axes[:1] for line in ax.get_lines()
              if line.get_marker() not in ("None", "", None) and len(line.get_xdata()) == 1
              and np.isclose(line.get_xdata()[0], da) and line.get_marker() != "*"]
    assert len(at_run) == len(f.analysis.steady)
    assert all(line.get_marker() != FOLD_STYLE["marker"] for line in at_run)
    handles = {t.get_text(): h for lg in fig.legends
               for h, t in zip(lg.legend_handles, lg.get_texts(), strict=True)}
    keyed = [label for label, h in handles.items() if h.get_marker() == at_run[0].get_marker()]
    assert any("steady roll" in label for label in keyed)


def test_a_sweep_over_strings_has_a_categorical_axis(tmp_path):
    """On main ``flight_condition: [fc1, fc2]`` was drawn against run indices 0.0, 0.2, ... 1.0."""
    values = ["fc1", "fc2"]
    metrics = {name: (np.array([1.0, 2.0]), desc) for name, desc in METRICS.items()}
    runs_ = {"status": ["completed"] * 2, "status_detail": [""] * 2, "t_stop_s": [1.0] * 2,
             "wall_s": [0.1] * 2, "nfev": [10] * 2}
    path = write_sweep_file(tmp_path / "fc.h5", attrs={"name": "fc", "mode": "grid", "law": "avsc"},
                            shape=(2,), params=[Param("flight_condition", "flight_condition", "list", values,
                                                      values)],
                            runs=runs_, metrics=metrics, histories=[], history_path=lambda i: Path())
    fig = sweeps._lines(read_sweep(path), "flight_condition", list(METRICS)[:2])
    renderer_of(fig)
    for ax in [a for a in fig.axes if a.get_visible()]:
        assert [t.get_text() for t in ax.get_xticklabels()] == values
        assert list(ax.get_xticks()) == [0, 1]


def _tuning_panel(objective: np.ndarray):
    from rcsim.plotting.tuning import GridAxis, Panel

    g = GridAxis("gamma1", np.geomspace(0.1, 100.0, 4), log=True)
    c = GridAxis("C1", np.linspace(1.0, 4.0, 3))
    return Panel("avsc", (g, c), (4, 3), objective, np.ones(12, bool), keep=(0, 1), at=0,
                 objective_label="J (deg)", marks={"chosen": 5})


@pytest.mark.parametrize("spread, log", [((0.17, 0.19), False), ((0.1, 40.0), True)])
def test_tuning_colour_bars_have_their_unit_and_are_linear_for_a_small_spread(spread, log):
    """On main every landscape was log-scaled: 0.17-0.19 deg labelled its colour bar 10^-1 only."""
    from rcsim.plotting.tuning import draw_landscape

    fig = draw_landscape([_tuning_panel(np.linspace(*spread, 12))])
    renderer_of(fig)
    (bar,) = [ax for ax in fig.axes if hasattr(ax, "_colorbar")]
    assert bar.get_ylabel() == "J (deg)"
    mesh = fig.axes[0].collections[0]
    assert isinstance(mesh.norm, LogNorm) is log
    if not log:
        ticks = [t.get_text() for t in bar.get_yticklabels() if t.get_text()]
        assert len(ticks) >= 3 and not any("10^" in t or "times" in t for t in ticks)
        assert not bar.yaxis.get_offset_text().get_visible() or not bar.yaxis.get_offset_text().get_text()


def test_campaign_figures_draw_the_success_thresholds_on_a_linear_deflection_axis():
    """On main metrics.png had neither threshold and a log deflection axis over 12-22 deg."""
    rng = np.random.default_rng(1)
    tracking = {"avsc": rng.uniform(0.1, 0.3, 12), "vsc": rng.uniform(1.5, 2.5, 12)}
    deflection = {"avsc": rng.uniform(12, 22, 12), "vsc": rng.uniform(12, 22, 12)}
    fig = sweeps.campaign_metrics_figure(tracking, deflection, 12, "small", tracking_tol_deg=1.0,
                                         delta_limit_deg=30.0)
    renderer = renderer_of(fig)
    left, right = [ax for ax in fig.axes if ax.get_visible()]
    assert left.get_yscale() == "log" and right.get_yscale() == "linear"
    for ax, limit in ((left, 1.0), (right, 30.0)):
        flat = [line for line in ax.get_lines() if np.allclose(line.get_ydata(), limit)
                and line.get_linestyle() == "--"]
        assert flat and ax.get_ylim()[0] <= limit <= ax.get_ylim()[1]
    notes = [t.get_text() for lg in fig.legends for t in lg.get_texts()]
    assert any("1 deg" in n for n in notes) and any("30 deg" in n for n in notes)
    assert legends_over_data(fig, renderer) == []
