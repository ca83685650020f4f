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


def _one_error_line(r, text: str) -> None:
    """Exit 2, nothing on stdout, exactly one line on stderr: ``error: ...`` containing ``text``."""
    assert r.exit_code == 2, r.output
    assert r.stdout == "" and r.stderr.startswith("error: ") and r.stderr.count("\n") == 1, r.stderr
    assert text in r.stderr, r.stderr


def test_figures_are_named_after_their_files_and_never_replaced_without_force(stored, tmp_path, monkeypatch):
    """On main the figure was named after the run (its config's stem): results/fc1_avsc.h5 and
    results/fc1_avsc-2.h5 (``rcsim run`` twice) both drew fc1_avsc_response.png, the second
    replacing the first with exit 0, and ``plot`` had no --force."""
    import shutil

    import rcsim.plotting.runs

    first = shutil.copy(stored["fc1_avsc"], tmp_path / "fc1_avsc.h5")
    second = shutil.copy(stored["fc1_avsc"], tmp_path / "fc1_avsc-2.h5")  # the same run's name
    figs = tmp_path / "figs"
    for f in (first, second):
        r = runner.invoke(app, ["plot", str(f), "--panels", "b", "--out", str(figs)])
        assert r.exit_code == 0, r.output
    kept = figs / "fc1_avsc_response.png"
    assert sorted(p.name for p in figs.iterdir()) == ["fc1_avsc-2_response.png", kept.name]
    before = kept.read_bytes()

    def must_not_draw(*args, **kwargs):
        raise AssertionError("drew before refusing the existing figure")

    with monkeypatch.context() as m:
        m.setattr(rcsim.plotting.runs, "figure", must_not_draw)
        _one_error_line(runner.invoke(app, ["plot", str(first), "--panels", "b", "--out", str(figs)]),
                        f"{kept}: exists; pass --force to overwrite")
    assert kept.read_bytes() == before
    assert "--force" in runner.invoke(app, ["plot", "--help"]).output
    r = runner.invoke(app, ["plot", str(first), "--panels", "a", "--out", str(figs), "--force"])
    assert r.exit_code == 0 and r.output == f"wrote {kept}\n", r.output
    assert kept.read_bytes() != before
    assert not list(figs.glob(".*.tmp"))


def test_a_second_figure_that_exists_refuses_both(stored, tmp_path):
    """A run drawn as a response and an estimates figure: if either exists, neither is written."""
    figs = tmp_path / "figs"
    figs.mkdir()
    estimates = figs / "fc1_adaptive_gamma2_1_estimates.png"
    estimates.write_bytes(b"an earlier figure")
    _one_error_line(runner.invoke(app, ["plot", str(stored["fc1_adaptive_gamma2_1"]), "--out", str(figs)]),
                    f"{estimates}: exists")
    assert [p.name for p in figs.iterdir()] == [estimates.name]
    assert estimates.read_bytes() == b"an earlier figure"


def _rolls_file(path):
    from rcsim.analysis import roll_diagrams, write_rolls

    diagrams = roll_diagrams(rcsim.flight_condition("fc1"), [-0.05], parameter_range=(-0.2, 0.2))
    return write_rolls(diagrams, path)


@pytest.mark.parametrize("kind", ["sweep", "rolls"])
def test_sweep_and_rolls_figures_are_never_replaced_without_force(kind, tmp_path, monkeypatch):
    """The rule of run files holds for every kind ``rcsim plot`` draws: on main a sweep's and a
    rolls file's figures were replaced without a word."""
    from figure_helpers import NOISE_METRIC, synthetic_sweep

    import rcsim.plotting.rolls
    import rcsim.plotting.sweeps

    source = synthetic_sweep(tmp_path / "s.h5", 2, 2) if kind == "sweep" else _rolls_file(tmp_path / "r.h5")
    one_panel = ["--panels", NOISE_METRIC] if kind == "sweep" else []  # 1 heatmap, not 18
    args = ["plot", str(source), "--out", str(tmp_path / "figs"), *one_panel]
    r = runner.invoke(app, args)
    assert r.exit_code == 0, r.output
    (drawn,) = (tmp_path / "figs").iterdir()
    assert drawn.name == {"sweep": "s_heatmap.png", "rolls": "r_diagram.png"}[kind]
    before = drawn.read_bytes()

    def must_not_draw(*args, **kwargs):
        raise AssertionError("drew before refusing the existing figure")

    with monkeypatch.context() as m:
        m.setattr(rcsim.plotting.sweeps, "_heatmaps", must_not_draw)
        m.setattr(rcsim.plotting.rolls, "diagram_figure", must_not_draw)
        _one_error_line(runner.invoke(app, args), f"{drawn}: exists; pass --force to overwrite")
    assert drawn.read_bytes() == before
    r = runner.invoke(app, [*args, "--force"])
    assert r.exit_code == 0 and r.output == f"wrote {drawn}\n", r.output


def test_an_unknown_sweep_panel_names_the_option(tmp_path):
    """It said 'metrics: foo: unknown metric', naming neither the file nor the option."""
    from figure_helpers import synthetic_sweep

    source = synthetic_sweep(tmp_path / "s.h5", 1, 3)
    r = runner.invoke(app, ["plot", str(source), "--panels", "foo", "--out", str(tmp_path / "figs")])
    _one_error_line(r, "error: --panels: foo: unknown metric (known: ")
    assert not (tmp_path / "figs").exists()
