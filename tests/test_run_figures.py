"""Run figures (rcsim.plotting.runs): the fixed layout keeps legends beside the axes, an
overlay names its results once, and a refilled figure is the picture a new one would be."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import CONFIGS
from matplotlib.backends.backend_agg import FigureCanvasAgg

import rcsim
from rcsim.plotting import runs


@pytest.fixture(scope="module")
def results():
    out = {}
    for name in ("fc1_avsc", "fc2_avsc", "fc1_adaptive", "fc1_adaptive_gamma2_1"):
        cfg = rcsim.load_config(CONFIGS / f"{name}.yaml").with_updates({"duration_s": 1.0})
        out[name] = rcsim.run(cfg)
    return out


def _pixels(fig):
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba()).copy(), canvas.get_renderer()


@pytest.mark.parametrize("panels,first,second", [
    (runs.RESPONSE, ["fc1_avsc"], ["fc2_avsc"]),
    (runs.ESTIMATES, ["fc1_adaptive", "fc1_adaptive_gamma2_1"], ["fc1_adaptive_gamma2_1", "fc1_adaptive"]),
])
def test_a_refilled_figure_is_a_new_one(results, panels, first, second):
    a, b = [results[k] for k in first], [results[k] for k in second]
    new, _ = _pixels(runs.figure(b, panels, title="B", labels=["x", "y"][:len(b)]))
    fig = runs.figure(a, panels, title="A", labels=["u", "v"][:len(a)])
    _pixels(fig)
    refilled, _ = _pixels(runs.refill(fig, b, panels, title="B", labels=["x", "y"][:len(b)]))
    assert np.array_equal(new, refilled)
    with pytest.raises(ValueError, match="same panels"):
        runs.refill(fig, b, panels[:2])


def test_legends_sit_beside_the_axes_and_overlays_name_results_once(results):
    rs = [results["fc1_adaptive"], results["fc1_adaptive_gamma2_1"]]
    fig = runs.figure(rs, runs.RESPONSE, title="t", labels=["printed", "gamma2 = 1"])
    _, renderer = _pixels(fig)
    for ax in runs.panel_axes(fig):
        legend = ax.get_legend()
        box, frame = legend.get_window_extent(renderer), ax.get_window_extent(renderer)
        assert box.x0 >= frame.x1 - 1  # beside the axes, never over a trace
        assert box.x1 <= fig.bbox.x1 + 1  # and inside the figure
        assert all("(" not in t.get_text() or "ref" in t.get_text() for t in legend.get_texts())
    (names,) = fig.legends
    assert [t.get_text() for t in names.get_texts()] == ["printed", "gamma2 = 1"]
    assert names.get_window_extent(renderer).y0 >= max(ax.get_window_extent(renderer).y1
                                                       for ax in runs.panel_axes(fig))


def test_the_reproduction_png_writer_keeps_every_pixel(results, tmp_path):
    import io

    from PIL import Image

    from rcsim.plotting.png import png_bytes, save_png

    fig = runs.figure([results["fc1_avsc"]], runs.RESPONSE, title="t")
    runs.save(fig, tmp_path / "matplotlib.png")
    save_png(fig, tmp_path / "rcsim.png", runs.DPI)
    ours = Image.open(tmp_path / "rcsim.png")
    theirs = Image.open(tmp_path / "matplotlib.png")
    size = (round(runs.FIG_WIDTH_IN * runs.DPI), round((2 * runs.ROW_HEIGHT_IN + 0.5) * runs.DPI))
    assert ours.size == theirs.size == size
    assert np.array_equal(np.asarray(ours.convert("RGBA")), np.asarray(theirs.convert("RGBA")))
    assert ours.info["dpi"] == pytest.approx((runs.DPI, runs.DPI), abs=1e-3)
    noise = np.random.default_rng(1).integers(0, 256, size=(7, 5, 4), dtype=np.uint8)
    assert np.array_equal(np.asarray(Image.open(io.BytesIO(png_bytes(noise)))), noise)
    with pytest.raises(ValueError, match="RGBA"):
        png_bytes(noise[..., :3])
