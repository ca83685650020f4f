"""``rcsim plot``: panels drawn from stored results; bad files are exit 2."""

from __future__ import annotations

import h5py
import matplotlib.image as mpimg
import numpy as np
import pytest
from conftest import CONFIGS
from typer.testing import CliRunner

import rcsim
from rcsim.cli import app
from rcsim.plotting.runs import DPI, FIG_WIDTH_IN, ROW_HEIGHT_IN, parse_panels

runner = CliRunner()


@pytest.fixture(scope="module")
def stored(tmp_path_factory):
    d = tmp_path_factory.mktemp("res")
    out = {}
    for name in ("fc1_avsc", "fc1_adaptive_gamma2_1", "fc1_open_loop"):
        cfg = rcsim.load_config(CONFIGS / f"{name}.yaml").with_updates({"duration_s": 2.0})
        out[name] = rcsim.write_result(rcsim.run(cfg), d / f"{name}.h5")
    return out


def _png_size(path):
    img = mpimg.imread(path)
    assert img.size > 0 and np.ptp(img) > 0  # not blank
    return img.shape[1], img.shape[0]


def test_plot_writes_the_response_and_estimate_figures(stored, tmp_path):
    r = runner.invoke(app, ["plot", str(stored["fc1_adaptive_gamma2_1"]), "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    files = sorted(p.name for p in tmp_path.iterdir())
    assert files == ["fc1_adaptive_gamma2_1_estimates.png", "fc1_adaptive_gamma2_1_response.png"]
    for f in files:
        assert _png_size(tmp_path / f) == (round(FIG_WIDTH_IN * DPI), round((2 * ROW_HEIGHT_IN + 0.5) * DPI))


def test_overlay_and_formats(stored, tmp_path):
    r = runner.invoke(app, ["plot", str(stored["fc1_avsc"]), str(stored["fc1_adaptive_gamma2_1"]),
                            "--panels", "b,d", "--format", "svg", "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    (svg,) = tmp_path.iterdir()
    text = svg.read_text()
    assert svg.suffix == ".svg" and "fc1_avsc" in text and "fc1_adaptive_gamma2_1" in text


def test_open_loop_default_is_the_fig1_panel(stored, tmp_path):
    r = runner.invoke(app, ["plot", str(stored["fc1_open_loop"]), "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    (png,) = tmp_path.iterdir()
    assert _png_size(png) == (round((FIG_WIDTH_IN / 2 + 0.5) * DPI), round((ROW_HEIGHT_IN + 0.5) * DPI))


def test_panel_parsing(stored):
    res = [rcsim.read_result(stored["fc1_avsc"])]
    assert parse_panels("a,b,deflections", res) == ("rates", "angles", "deflections")
    assert parse_panels(None, res) == ("rates", "angles", "attitude", "deflections")
    with pytest.raises(rcsim.InputError, match="adaptive"):
        parse_panels("estimates", res)


@pytest.mark.parametrize("kind", ["missing", "not_hdf5", "foreign_hdf5"])
def test_bad_files_exit_2_and_write_nothing(kind, tmp_path):
    path = tmp_path / "x.h5"
    if kind == "not_hdf5":
        path.write_text("hello")
    elif kind == "foreign_hdf5":
        with h5py.File(path, "w") as f:
            f["data"] = np.arange(3)
    out = tmp_path / "figs"
    r = runner.invoke(app, ["plot", str(path), "--out", str(out)])
    assert r.exit_code == 2, r.output
    assert str(path) in r.output and len(r.output.strip().splitlines()) == 1
    assert not out.exists()
