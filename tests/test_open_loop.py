"""The paper's Fig. 1 case, HDF5 round trip, region exits."""

from __future__ import annotations

import h5py
import numpy as np
import pytest
from conftest import CONFIGS

import rcsim
from rcsim.io.result import Status
from rcsim.model.layout import PLANT_UNITS


@pytest.fixture(scope="module")
def fig1():
    return rcsim.run(CONFIGS / "fc1_open_loop.yaml")


def _oscillation_count(v):
    """Number of local extrema of a signal (sign changes of its increments)."""
    d = np.diff(v)
    d = d[np.abs(d) > 1e-12]
    return int(np.sum(np.sign(d[1:]) != np.sign(d[:-1])))


def test_fig1_completes_and_is_strongly_coupled(fig1):
    assert fig1.status is Status.COMPLETED and fig1.t[-1] == pytest.approx(10.0)
    beta, alpha = np.degrees(fig1["beta"]), np.degrees(fig1["alpha"])
    assert np.max(np.abs(beta)) > 5.0
    assert _oscillation_count(beta) >= 4 and _oscillation_count(alpha) >= 4
    # Inputs are what Fig. 1 states.
    np.testing.assert_allclose(np.degrees(fig1["delta_a"]), 20.0)
    np.testing.assert_allclose(np.degrees(fig1["delta_e"]), -3.1)
    np.testing.assert_allclose(fig1["delta_r"], 0.0)


def test_hdf5_round_trip(fig1, tmp_path):
    path = rcsim.write_result(fig1, tmp_path / "fig1.h5")
    back = rcsim.read_result(path)
    assert back.status is fig1.status and back.status_detail == fig1.status_detail
    assert set(back.signals) == set(fig1.signals)
    for k, v in fig1.signals.items():
        np.testing.assert_array_equal(back[k], v)
    assert back.config_yaml == fig1.config_yaml
    with h5py.File(path) as f:
        assert f.attrs["format"] == "rcsim-run/2"
        for k in ("rcsim_version", "status", "status_detail", "created", "config"):
            assert k in f.attrs
        units = {"t": "s", **PLANT_UNITS, "delta_a": "rad", "delta_r": "rad", "delta_e": "rad"}
        for name, unit in units.items():
            ds = f["signals"][name]
            assert ds.ndim == 1 and ds.compression == "gzip" and ds.attrs["units"] == unit
        assert (f["signals"]["phi"].attrs["role"] == "state"
                and f["signals"]["delta_a"].attrs["role"] == "deflection")
    assert back.specs == fig1.specs


def test_write_refuses_to_overwrite(fig1, tmp_path):
    path = rcsim.write_result(fig1, tmp_path / "a.h5")
    before = path.read_bytes()
    with pytest.raises(rcsim.OutputExistsError):
        rcsim.write_result(fig1, path)
    assert path.read_bytes() == before
    rcsim.write_result(fig1, path, force=True)


def test_a_crash_while_writing_leaves_no_file(fig1, tmp_path, monkeypatch):
    import rcsim.io.store as store

    def boom(*a, **k):
        raise RuntimeError("disk full")

    monkeypatch.setattr(store, "code_provenance", boom)
    with pytest.raises(RuntimeError):
        rcsim.write_result(fig1, tmp_path / "x.h5")
    assert list(tmp_path.iterdir()) == []


def test_long_pull_up_leaves_the_region():
    cfg = rcsim.load_config(CONFIGS / "fc1_open_loop.yaml").with_updates({
        "controller.delta_a_deg": 0.0, "controller.delta_e_deg": -10.0, "duration_s": 30.0,
    })
    res = rcsim.run(cfg)
    assert res.status is Status.LEFT_REGION
    assert "theta" in res.status_detail
    assert np.degrees(abs(res["theta"][-1])) == pytest.approx(85.0, abs=1e-6)
    assert res.t_stop < 30.0 and np.all(np.abs(np.degrees(res["theta"][:-1])) < 85.0)


@pytest.mark.parametrize("method", ["RK45", "LSODA"])
def test_region_exit_is_found_by_scipy_too(method):
    cfg = rcsim.load_config(CONFIGS / "fc1_open_loop.yaml").with_updates({
        "controller.delta_a_deg": 0.0, "controller.delta_e_deg": -10.0, "duration_s": 30.0,
        "solver.method": method,
    })
    ref = rcsim.run(cfg.with_updates({"solver.method": "cvodes"}))
    res = rcsim.run(cfg)
    assert res.status is Status.LEFT_REGION
    assert res.t_stop == pytest.approx(ref.t_stop, abs=1e-3)
