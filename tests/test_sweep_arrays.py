"""Sweep and campaign files as labelled arrays: rcsim.read_sweep(path).to_xarray() / .to_pandas()."""

from __future__ import annotations

import sys

import numpy as np
import pytest
from conftest import CONFIGS, write_yaml

import rcsim
from rcsim.experiments.executors import LocalExecutor
from rcsim.experiments.sweeps.records import read_records
from rcsim.sim.metrics import METRICS

ADAPTIVE = CONFIGS / "fc1_adaptive.yaml"
GAMMA1, STEPS = "controller.gamma[1]", "solver.max_steps"

xr = pytest.importorskip("xarray")
pd = pytest.importorskip("pandas")


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("arrays")
    fixed = "fixed:\n  duration_s: 0.5\n"
    specs = {
        # max_steps 10: those runs fail, so statuses differ across the grid
        "grid": fixed + "vary:\n  controller.gamma[1]: 1:100:log:3\n  solver.max_steps: [5000000, 10]\n",
        "zip": "mode: zip\n" + fixed + "vary:\n  controller.C1: [3, 4, 5]\n"
               "  solver.method: [cvodes, idas, cvodes]\n",
    }
    out = {}
    for name, body in specs.items():
        spec = write_yaml(d / f"{name}.yaml", f"base: {ADAPTIVE}\n{body}")
        out[name] = rcsim.run_sweep(rcsim.load_spec(spec), d / f"{name}.h5", executor=LocalExecutor(1)).path
    camp = write_yaml(d / "camp.yaml", f"seed: 3\ndraws: 2\ncontrollers:\n  adaptive: {ADAPTIVE}\n"
                      f"  avsc: {CONFIGS / 'fc1_avsc.yaml'}\nfixed: {{duration_s: 0.3}}\n"
                      "scatter: {default: {relative: 0.1}}\n")
    rcsim.run_campaign(rcsim.load_campaign(camp), d / "camp", executor=LocalExecutor(1))
    out["campaign"] = d / "camp" / "campaign.h5"
    return out


def test_a_grid_sweep_is_an_n_d_array_on_the_swept_keys(files):
    sf = rcsim.read_sweep(files["grid"])
    ds = sf.to_xarray()
    assert ds.sizes == {GAMMA1: 3, STEPS: 2}
    np.testing.assert_allclose(ds[GAMMA1].values, [1.0, 10.0, 100.0])
    assert list(ds[STEPS].values) == [5000000, 10] and ds[STEPS].attrs["label"] == "max_steps"
    assert ds[GAMMA1].attrs["label"] == "gamma2" and ds[GAMMA1].attrs["spacing"] == "log"
    records = read_records(files["grid"])
    for name in METRICS:
        assert ds[name].dims == (GAMMA1, STEPS)
        assert ds[name].attrs["units"] == sf.metric_attrs[name]["units"]
        np.testing.assert_array_equal(ds[name].values.ravel(), [r.metrics[name] for r in records])
    assert ds["beta_peak_abs_deg"].attrs["units"] == "deg" and ds["switch_rate_hz"].attrs["units"] == "Hz"
    assert list(ds["status"].values.ravel()) == [r.status.value for r in records]
    assert ds["status"].sel({STEPS: 10}).values.tolist() == ["failed"] * 3
    assert ds["status"].sel({STEPS: 5000000}).values.tolist() == ["completed"] * 3
    assert list(ds["detail"].values.ravel()) == [r.status_detail for r in records]
    assert ds["run"].values.tolist() == [[0, 1], [2, 3], [4, 5]]
    # a cell by its coordinates is the run at that grid point
    cell = ds.sel({GAMMA1: 10.0, STEPS: 5000000})
    assert int(cell["run"]) == 2
    r = records[int(cell["run"])]
    assert float(cell["beta_peak_abs_deg"]) == r.metrics["beta_peak_abs_deg"]
    assert ds.attrs["name"] == "grid" and ds.attrs["law"] == "adaptive" and ds.attrs["mode"] == "grid"


def test_a_zip_sweep_has_one_run_dimension_with_the_keys_along_it(files):
    ds = rcsim.read_sweep(files["zip"]).to_xarray()
    assert ds.sizes == {"run": 3}
    assert ds["controller.C1"].dims == ("run",) and list(ds["controller.C1"].values) == [3, 4, 5]
    assert list(ds["solver.method"].values) == ["cvodes", "idas", "cvodes"]
    assert ds["beta_peak_abs_deg"].dims == ("run",)
    records = read_records(files["zip"])
    np.testing.assert_array_equal(ds["effort_deg2s"].values, [r.metrics["effort_deg2s"] for r in records])


def test_to_pandas_has_one_row_per_run(files):
    for key in ("grid", "zip"):
        sf = rcsim.read_sweep(files[key])
        df = sf.to_pandas()
        records = read_records(files[key])
        assert len(df) == sf.n_runs and df.index.name == "run" and list(df.index) == list(range(sf.n_runs))
        assert list(df.columns[:len(sf.axes)]) == list(sf.axes)
        assert {"status", "detail", *METRICS} <= set(df.columns)
        assert list(df["status"]) == [r.status.value for r in records]
        np.testing.assert_array_equal(df["beta_peak_abs_deg"],
                                      [r.metrics["beta_peak_abs_deg"] for r in records])
        assert df.attrs["units"]["p_peak_abs_degps"] == "deg/s"
    df = rcsim.read_sweep(files["grid"]).to_pandas()
    assert list(zip(df[GAMMA1], df[STEPS], strict=True))[:3] == [(1.0, 5000000), (1.0, 10), (10.0, 5000000)]


def test_a_campaign_file_reads_as_controller_by_draw(files):
    sf = rcsim.read_sweep(files["campaign"])
    ds = sf.to_xarray()
    assert ds.sizes == {"controller": 2, "draw": 2}
    assert list(ds["controller"].values) == ["adaptive", "avsc"] and list(ds["draw"].values) == [0, 1]
    assert ds.attrs["law"] == "campaign"
    records = read_records(files["campaign"])
    np.testing.assert_array_equal(ds["phi_err_peak_deg"].sel(controller="avsc").values,
                                  [r.metrics["phi_err_peak_deg"] for r in records[2:]])
    df = sf.to_pandas()
    assert len(df) == 4 and list(df["controller"]) == ["adaptive", "adaptive", "avsc", "avsc"]


@pytest.mark.parametrize("module, method", [("xarray", "to_xarray"), ("pandas", "to_pandas")])
def test_a_missing_extra_is_named_in_one_line(files, monkeypatch, module, method):
    sf = rcsim.read_sweep(files["zip"])
    monkeypatch.setitem(sys.modules, module, None)  # import fails as if not installed
    with pytest.raises(rcsim.MissingExtraError) as exc:
        getattr(sf, method)()
    assert str(exc.value) == (f"{method}() needs {module}, which is not installed: "
                              "pip install 'rcsim[analysis]'")
    assert isinstance(exc.value, ImportError)
