"""A law is one module: a law defined in a file under tests/ (law_proportional.py) registers
itself and runs end to end through the API and ``rcsim run``; the registry drives the config
schema, the state layout, the signals and their units."""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

import rcsim
from rcsim.cli import app
from rcsim.laws import laws

LAW_FILE = Path(__file__).with_name("law_proportional.py")
CONFIG = """\
flight_condition: fc1
duration_s: 2.0
controller: {law: proportional, C1: 4.0, C2: 4.0, k: [0.5, 1.0, 0.5]}
"""


@pytest.fixture(scope="module")
def law():
    return rcsim.load_law_module(LAW_FILE)[0]


def test_a_law_from_one_file_runs_through_the_api(law, tmp_path):
    assert law.name == "proportional" and law in laws()
    controller = {"law": "proportional", "C1": 4.0, "C2": 4.0, "k": [0.5, 1.0, 0.5]}
    cfg = rcsim.validate_config({"flight_condition": "fc1", "duration_s": 2.0, "controller": controller})
    r = rcsim.run(cfg)
    assert r.status is rcsim.Status.COMPLETED
    # its own block: elapsed' = 1, so elapsed(t) = t (initial value 0)
    np.testing.assert_allclose(r["elapsed"], r.t, rtol=0, atol=1e-9)
    assert r.units["elapsed"] == "s"
    # Step 1 is shared: the law's z1 is the tracking error plus K0 xs
    assert {"z1", "z2", "x2d", "xs", "lambda_hat", "phi_ref"} <= set(r.signals)
    np.testing.assert_allclose(r["z1"][:, 0], (r["phi"] - r["phi_ref"]) + r["xs"][:, 0], atol=1e-9)
    # delta = k z2 at every output sample
    np.testing.assert_allclose(r["delta_e"], 0.5 * r["z2"][:, 2], rtol=0, atol=1e-12)
    assert r.attrs["law"] == "proportional"


def test_a_law_from_one_file_runs_through_rcsim_run(law, tmp_path):
    cfg, out = tmp_path / "prop.yaml", tmp_path / "prop.h5"
    cfg.write_text(CONFIG)
    r = CliRunner().invoke(app, ["--law-module", str(LAW_FILE), "run", str(cfg), "--out", str(out)])
    assert r.exit_code == 0, r.output
    with h5py.File(out) as f:
        assert f["signals/elapsed"].attrs["units"] == "s"
        assert f.attrs["law"] == "proportional"
    back = rcsim.read_result(out)
    np.testing.assert_allclose(back["elapsed"], back.t, atol=1e-9)


def test_unknown_laws_and_bad_law_modules_are_one_line_errors(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(CONFIG.replace("proportional", "pid"))
    r = CliRunner().invoke(app, ["validate", str(bad)])
    assert r.exit_code == 2 and "unknown law 'pid'" in r.output and "proportional" in r.output
    empty = tmp_path / "empty_law.py"
    empty.write_text("x = 1\n")
    r = CliRunner().invoke(app, ["--law-module", str(empty), "validate", str(bad)])
    assert r.exit_code == 2 and "registered no law" in r.output
    r = CliRunner().invoke(app, ["--law-module", str(tmp_path / "missing.py"), "validate", str(bad)])
    assert r.exit_code == 2 and "law module not found" in r.output


def test_the_registry_builds_the_config_schema_and_layout(law):
    from rcsim.io.config import law_names

    assert set(law_names()) >= {"open_loop", "avsc", "adaptive", "backstepping_known", "vsc_nominal",
                                "adaptive_inverse", "proportional"}
    case = rcsim.load_case(rcsim.validate_config(
        {"flight_condition": "fc1", "duration_s": 1.0,
         "controller": {"law": "proportional", "C1": 4.0, "C2": 4.0, "k": [1.0, 1.0, 1.0]}}))
    assert case.layout.names == ("plant", "reference", "xs", "lambda_hat", "elapsed")
    assert case.law_spec is law
