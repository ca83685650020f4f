"""Figures that say what happened (issue 11, item 13), read back from the drawn Figure objects:
a run that stopped early is marked where it stopped and states its status, a run without
samples says so; sweep heatmaps keep their tick labels, titles and colour bars legible at 20 x 10
and 40 x 40 cells (text extents from the Agg renderer) and explain failed cells; legends never
cover data; reproduce's legends name cases by title; the campaign's metrics.png says what it
shows. Synthetic data only: nothing is simulated."""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np
import pytest
from figure_helpers import (
    NOISE_METRIC,
    all_texts,
    legends_over_data,
    outside_figure,
    overlapping_pairs,
    renderer_of,
    synthetic_result,
    synthetic_sweep,
    tick_labels,
)
from matplotlib.lines import Line2D

from rcsim.io.sweep_file import read_sweep
from rcsim.plotting import runs, sweeps

LEFT = "|det G1| fell to region.det_G1_min = 0.05 at t = 3.21 s"


def _vertical_lines_at(ax, t: float) -> list[Line2D]:
    """The vertical lines of ``ax`` at time ``t`` (axvline: x data [t, t])."""
    out = []
    for line in ax.get_lines():
        x = np.asarray(line.get_xdata(), dtype=float)
        if x.size == 2 and np.allclose(x, t) and line.get_linestyle() not in ("None", "none", ""):
            out.append(line)
    return out


def _x_marks_at(ax, t: float) -> list[Line2D]:
    return [line for line in ax.get_lines() if line.get_marker() == "x"
            and np.allclose(np.asarray(line.get_xdata(), dtype=float), t)]


def _texts(fig) -> list[str]:
    return [t.get_text() for t in all_texts(fig)]


# --------------------------------------------------------------------------- runs that stopped

@pytest.mark.parametrize("overlay", [False, True])
def test_a_run_that_left_the_region_is_marked_where_it_stopped_and_says_so(overlay):
    stopped = synthetic_result("a", "left_region", 3.21, detail=LEFT, adaptive=True)
    completed = synthetic_result("b", adaptive=True, scale=0.8)
    results = [stopped, completed] if overlay else [stopped]
    fig = runs.figure(results, runs.RESPONSE + runs.ESTIMATES,
                      labels=["printed gamma", "gamma2 reading"] if overlay else None)
    renderer = renderer_of(fig)
    status = [t for t in _texts(fig) if t.startswith("left region at t = 3.21 s")]
    assert status == ["left region at t = 3.21 s: |det G1| fell to region.det_G1_min = 0.05"]
    for ax in runs.panel_axes(fig):
        assert _vertical_lines_at(ax, 3.21), ax.get_title()  # the stop on every panel
        assert not _vertical_lines_at(ax, 5.0)  # the completed run has none
    for ax in fig.axes[:4]:  # an x at the end of every trace of the stopped run
        drawn = [line for line in ax.get_lines() if len(line.get_xdata()) == len(stopped.t)
                 and np.array_equal(line.get_xdata(), stopped.t)
                 and line.get_color() != runs.REF_STYLE["color"]]  # the traces, not the references
        assert len(_x_marks_at(ax, stopped.t[-1])) == len(drawn) > 0
    assert overlapping_pairs(all_texts(fig), renderer, pad=-1) == []
    assert legends_over_data(fig, renderer) == []
    assert outside_figure(all_texts(fig), fig, renderer) == []


def test_a_failed_run_without_samples_says_so_in_every_panel():
    failed = synthetic_result("f", "failed", 0.0, n=0, detail="the law's matrix G1 is singular at t = 0 s",
                              adaptive=True)
    fig = runs.figure([failed], runs.RESPONSE + runs.ESTIMATES)
    renderer_of(fig)
    for ax in runs.panel_axes(fig):
        notes = " ".join(t.get_text() for t in ax.texts)
        assert "failed at t = 0 s" in notes and "G1 is singular" in notes, ax.get_title()
        assert _vertical_lines_at(ax, 0.0)
    assert any(t.startswith("failed at t = 0 s (no samples)") for t in _texts(fig))


def test_reused_figures_redraw_the_stop_and_a_new_layout_gets_a_new_figure(tmp_path):
    from rcsim.experiments.reproduction.render import FigureTask, draw_figures

    a = synthetic_result("a", "left_region", 3.21, detail=LEFT)
    b = synthetic_result("b", "failed", 2.5, detail="the integrator failed at t = 2.5 s")
    ok = synthetic_result("ok")
    fig = runs.figure([a], runs.RESPONSE)
    runs.refill(fig, [b], runs.RESPONSE)
    panels = runs.panel_axes(fig)
    assert all(_vertical_lines_at(ax, 2.5) and not _vertical_lines_at(ax, 3.21) for ax in panels)
    assert any(t.startswith("failed at t = 2.5 s: the integrator failed") for t in _texts(fig))
    tasks = [FigureTask(tmp_path / f"{r.name}.png", (r,), runs.RESPONSE, r.name, (r.name,))
             for r in (ok, a, ok)]
    assert [p.name for p in draw_figures(tasks)] == ["ok.png", "a.png", "ok.png"]


# --------------------------------------------------------------------------- sweep heatmaps

@pytest.fixture(scope="module", params=[(20, 10), (40, 40)], ids=["20x10", "40x40"])
def heatmap(request, tmp_path_factory):
    ny, nx = request.param
    path = synthetic_sweep(tmp_path_factory.mktemp("sweep") / f"s{ny}x{nx}.h5", ny, nx, failed=(3, 17))
    sf = read_sweep(path)
    fig = sweeps._heatmaps(sf, (0, 1), list(sweeps.METRICS))
    return path, fig, renderer_of(fig)


def test_heatmap_tick_labels_and_titles_neither_overlap_nor_leave_the_figure(heatmap):
    _, fig, renderer = heatmap
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            labels = tick_labels(axis)
            assert overlapping_pairs(labels, renderer, pad=-3) == [], ax.get_title()  # 3 px apart at least
    texts = all_texts(fig)
    assert overlapping_pairs(texts, renderer, pad=-1) == []  # titles, labels, colour bars, notes
    assert outside_figure(texts, fig, renderer) == []
    assert fig.get_suptitle().startswith("sweep s")
    titles = [ax.get_title().replace("\n", " ") for ax in fig.axes if ax.get_title()]
    assert titles == list(sweeps.METRICS.values())


def test_a_laid_out_sheet_is_saved_as_laid_out_without_a_second_layout(tmp_path, monkeypatch):
    """declutter leaves the heatmaps laid out; save_figure writes exactly that layout's pixels
    and runs no constrained-layout pass of its own (savefig would: 2.8 of its 6.7 s for the
    18-panel sheet of `heatmap`; this test draws two panels). Once the figure has changed
    (stale), it lays the figure out again."""
    from matplotlib.image import imread
    from matplotlib.layout_engine import ConstrainedLayoutEngine

    from rcsim.plotting.files import save_figure

    sf = read_sweep(synthetic_sweep(tmp_path / "s.h5", 20, 10, failed=(3,)))
    fig = sweeps._heatmaps(sf, (0, 1), ["effort_deg2s", "t_reach_phi_s"])
    passes = []
    execute = ConstrainedLayoutEngine.execute
    monkeypatch.setattr(ConstrainedLayoutEngine, "execute",
                        lambda self, f: passes.append(1) or execute(self, f))
    saved = imread(save_figure(fig, tmp_path / "sheet.png"))
    assert passes == [] and isinstance(fig.get_layout_engine(), ConstrainedLayoutEngine)
    engine = fig.get_layout_engine()
    fig.set_layout_engine("none")
    try:
        fig.canvas.draw()  # the figure as laid out, drawn by Agg at its own dpi
        drawn = np.asarray(fig.canvas.buffer_rgba()).copy()
    finally:
        fig.set_layout_engine(engine)
    np.testing.assert_array_equal(np.round(saved * 255).astype(np.uint8), drawn)
    fig.stale = True
    save_figure(fig, tmp_path / "again.png")
    assert passes, "a changed figure must be laid out again"


def test_heatmap_colour_bars_have_units_no_offset_and_name_solver_noise(heatmap):
    path, fig, _ = heatmap
    bars = {ax.get_ylabel().split("\n")[0]: ax for ax in fig.axes if hasattr(ax, "_colorbar")}
    assert len(bars) == len(sweeps.METRICS)
    for ax in fig.axes:
        assert ax.yaxis.get_offset_text().get_text() == "" or not ax.yaxis.get_offset_text().get_visible()
        assert ax.xaxis.get_offset_text().get_text() == ""
    assert "switch_rate_hz (Hz)" in bars
    assert "effort_deg2s (deg^2 s)" in bars
    (noise,) = [ax for label, ax in bars.items() if label.startswith(NOISE_METRIC)]
    assert "constant: 7.155 (spread " in noise.get_ylabel()
    with h5py.File(path) as f:
        assert f["metrics/switch_rate_hz"].attrs["units"] == "Hz"


def test_failed_cells_are_marked_and_explained(heatmap):
    _, fig, renderer = heatmap
    heat = [ax for ax in fig.axes if ax.get_visible() and not hasattr(ax, "_colorbar") and ax.collections]
    for ax in heat:
        (marks,) = [line for line in ax.get_lines() if line.get_marker() == "x"]
        cells = sorted(zip(marks.get_ydata() - 0.5, marks.get_xdata() - 0.5, strict=True))
        nx = int(ax.collections[0].get_array().shape[1])
        assert cells == sorted((i // nx, i % nx) for i in (3, 17))
    notes = [t.get_text() for legend in fig.legends for t in legend.get_texts()]
    assert any("did not complete (2 of" in n for n in notes)
    assert legends_over_data(fig, renderer) == []


# --------------------------------------------------------------------------- legends

def _tuning_figure():
    from rcsim.plotting.tuning import GridAxis, Panel, draw_landscape

    g = GridAxis("gamma1", np.geomspace(0.1, 100.0, 12), log=True)
    c = GridAxis("C1", np.linspace(0.5, 20.0, 9))
    rng = np.random.default_rng(3)
    obj = rng.uniform(0.5, 40.0, g.values.size * c.values.size)
    feasible = rng.uniform(size=obj.size) > 0.3
    heat = Panel("avsc", (g, c), (12, 9), obj, feasible, keep=(0, 1), at=0,
                 marks={"chosen": 0, "runner-up": 107})
    line = Panel("adaptive", (g, c), (12, 9), obj, feasible, keep=(0,), at=4, marks={"chosen": 4})
    return draw_landscape([heat, line], suptitle="tuning")


def _sweep_lines_figure(tmp_path):
    path = synthetic_sweep(tmp_path / "line.h5", 1, 240, failed=(5, 30, 55, 200), scattered=True)
    return sweeps._lines(read_sweep(path), "controller.C1", list(sweeps.METRICS)[:4])


@pytest.mark.parametrize("kind", ["sweep lines", "tuning landscape"])
def test_legends_never_cover_data(kind, tmp_path):
    fig = {"sweep lines": lambda: _sweep_lines_figure(tmp_path), "tuning landscape": _tuning_figure}[kind]()
    renderer = renderer_of(fig)
    legends = [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None] + list(fig.legends)
    assert legends, "the figure has its legend"
    assert legends_over_data(fig, renderer) == []
    assert outside_figure([t for lg in legends for t in lg.get_texts()], fig, renderer) == []


def test_reproduction_legends_name_cases_by_their_titles(tmp_path):
    from rcsim.experiments.reproduce import figure_tasks
    from rcsim.experiments.reproduction.tables import load_tables
    from rcsim.experiments.reproduction.templates import render

    tables = load_tables()
    measured = {c: {"gamma": (1.0, 1.0, 50.0), "delta_a_peak_deg": 10.0, "delta_e_peak_deg": 2.0}
                for c in tables.cases}
    tasks = figure_tasks({c: None for c in tables.cases}, measured, tmp_path, tables=tables)
    for task, (name, f) in zip(tasks, tables.figures.items(), strict=True):
        assert list(task.labels) == [render(tables.cases[c].title, measured[c]) for c in f.cases], name
        assert not any(label.startswith(f"{c}:") or label == c for label, c in zip(task.labels, f.cases,
                                                                                   strict=True))
    assert "printed gamma (1, 1, 50)" in tasks[3].labels[0]


# --------------------------------------------------------------------------- campaign

def test_campaign_metrics_figure_says_which_campaign_and_which_error(tmp_path):
    from rcsim.experiments.campaign import DEFLECTIONS, TRACKING, _largest_of
    from rcsim.plotting.sweeps import campaign_figures, campaign_metrics_figure

    rng = np.random.default_rng(0)
    tracking = {"avsc": rng.lognormal(size=30), "adaptive": rng.lognormal(size=25)}
    deflection = {"avsc": rng.lognormal(size=30), "adaptive": rng.lognormal(size=25)}
    fig = campaign_metrics_figure(tracking, deflection, 30, "robust", _largest_of(TRACKING),
                                  _largest_of(DEFLECTIONS))
    renderer = renderer_of(fig)
    assert fig.get_suptitle().startswith("Campaign robust: tracking error")
    left, right = fig.axes
    assert "peak |phi - phi_ref|" in left.get_title() and "peak |beta|" in left.get_title().replace("\n", " ")
    assert "peak |delta_a|" in right.get_title()
    assert left.get_ylabel() == "tracking error per run (deg)"
    assert right.get_ylabel() == "deflection per run (deg)"
    assert overlapping_pairs(all_texts(fig), renderer, pad=-1) == []
    assert outside_figure(all_texts(fig), fig, renderer) == []
    written = campaign_figures({"avsc": 80.0, "adaptive": 60.0}, tracking, deflection, 30, tmp_path,
                               name="robust", tracking_label=_largest_of(TRACKING))
    assert [Path(p).name for p in written] == ["success.png", "metrics.png"]


def test_sweep_lines_mark_failed_runs_that_have_no_value(tmp_path):
    path = synthetic_sweep(tmp_path / "line.h5", 1, 30, failed=(5, 20))
    fig = sweeps._lines(read_sweep(path), "controller.C1", ["switch_rate_hz"])
    renderer_of(fig)
    ax = fig.axes[0]
    c1 = np.linspace(0.1, 37.5, 30)
    marks = [line for line in ax.get_lines() if line.get_marker() == "x"]
    drawn = [(x, y) for line in marks for x, y in zip(line.get_xdata(), line.get_ydata(), strict=True)
             if np.isfinite(y)]  # NaN metrics are not drawn: such a mark sits on the axis
    assert sorted(x for x, _ in drawn) == pytest.approx(c1[[5, 20]])
    assert ax.get_ylabel() == "switch_rate_hz (Hz)"
    assert any("did not complete (2 of 30)" in t.get_text() for lg in fig.legends for t in lg.get_texts())


def test_steady_roll_diagram_legend_is_off_the_branches():
    import math

    import rcsim
    from rcsim.analysis.rolls import steady_rolls
    from rcsim.plotting.rolls import comparison_figure, diagram_figure

    rolls = steady_rolls(rcsim.flight_condition("fc1"), delta_e=math.radians(-3.1))  # about a second
    for fig in (diagram_figure(rolls), comparison_figure([rolls, rolls], ["a", "b"])):
        renderer = renderer_of(fig)
        assert fig.legends and legends_over_data(fig, renderer) == []
        assert outside_figure(all_texts(fig), fig, renderer) == []


def test_tuning_heatmap_tick_labels_do_not_touch():
    from rcsim.plotting.tuning import GridAxis, Panel, draw_landscape

    g = GridAxis("gamma1", np.geomspace(0.01234, 987.6, 40), log=True)
    c = GridAxis("C1", np.geomspace(0.001234, 37.5, 40), log=True)
    obj = np.random.default_rng(5).uniform(0.5, 40.0, 1600)
    fig = draw_landscape([Panel("avsc", (g, c), (40, 40), obj, obj > 5, keep=(0, 1), at=0)])
    renderer = renderer_of(fig)
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            assert overlapping_pairs(tick_labels(axis), renderer, pad=-3) == []
    assert outside_figure(all_texts(fig), fig, renderer) == []


def test_an_overlay_of_stored_runs_tells_them_apart_by_their_gains():
    import dataclasses

    a = dataclasses.replace(synthetic_result("fig4"), config_text="controller:\n  gamma: [1.0, 100.0, 0.2]\n")
    b = dataclasses.replace(synthetic_result("fig4_appendix", scale=0.5),
                            config_text="controller:\n  gamma: [100.0, 1.0, 0.2]\n")
    fig = runs.figure([a, b], runs.RESPONSE)
    renderer = renderer_of(fig)
    (legend,) = fig.legends
    names = [t.get_text() for t in legend.get_texts()]
    assert names[0].endswith("gamma (1, 100, 0.2)") and names[1].endswith("gamma (100, 1, 0.2)")
    assert legends_over_data(fig, renderer) == []


def test_fig1_jump_figure_legend_is_off_the_data():
    """The Fig. 1 addendum (the open-loop run over its steady-roll diagram) keeps its legend
    off the branches, the trajectory and the time histories, and no text leaves the figure."""
    import rcsim
    from rcsim.experiments.reproduction.fig1_rolls import fig1_rolls
    from rcsim.io.config import packaged_configs_dir
    from rcsim.plotting.rolls import jump_figure

    result = rcsim.run(packaged_configs_dir() / "fc1_open_loop.yaml")
    f = fig1_rolls(result, threshold=False)
    fig = jump_figure(f.diagram, result, f.analysis)
    renderer = renderer_of(fig)
    assert fig.legends and legends_over_data(fig, renderer) == []
    assert outside_figure(all_texts(fig), fig, renderer) == []


def test_campaign_figures_are_the_pixels_savefig_draws(tmp_path):
    """The campaign's PNGs go through rcsim's faster writer (rcsim.plotting.png): the same
    pixels and resolution as matplotlib's own savefig."""
    import io

    from PIL import Image

    from rcsim.plotting.sweeps import CAMPAIGN_DPI, campaign_figures, campaign_metrics_figure

    rng = np.random.default_rng(3)
    laws = ("adaptive", "avsc", "adaptive_inverse", "vsc_nominal")
    tracking = {k: rng.uniform(0.0, 5.0, 100) for k in laws}
    deflection = {k: rng.uniform(0.0, 30.0, 100) for k in laws}
    paths = campaign_figures({k: 50.0 for k in laws}, tracking, deflection, 100, tmp_path, name="c",
                             tracking_label="a", deflection_label="b")
    ours = Image.open(tmp_path / "metrics.png")
    buf = io.BytesIO()
    campaign_metrics_figure(tracking, deflection, 100, "c", "a", "b").savefig(buf, format="png",
                                                                             dpi=CAMPAIGN_DPI)
    theirs = Image.open(buf)
    assert [p.name for p in paths] == ["success.png", "metrics.png"]
    assert ours.size == theirs.size
    assert np.array_equal(np.asarray(ours.convert("RGBA")), np.asarray(theirs.convert("RGBA")))
    assert ours.info["dpi"] == pytest.approx((CAMPAIGN_DPI, CAMPAIGN_DPI), abs=1e-3)
