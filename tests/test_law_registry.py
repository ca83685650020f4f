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
PID_FILE = Path(__file__).with_name("law_pid.py")
CONFIG_FILE = Path(__file__).parents[1] / "configs" / "fc1_avsc.yaml"
PID = {"law": "pid", "kp": [0.35, 2.0, 1.0], "kd": [0.12, 0.5, 0.15], "ki_a": 0.05, "ki_e": 1.0}
CONFIG = """\
flight_condition: fc1
duration_s: 2.0
controller: {law: proportional, C1: 4.0, C2: 4.0, k: [0.5, 1.0, 0.5]}
"""


@pytest.fixture(scope="module")
def law():
    return rcsim.load_law_module(LAW_FILE)[0]


@pytest.fixture(scope="module")
def pid():
    return rcsim.load_law_module(PID_FILE)[0]


@pytest.fixture(scope="module")
def pid_run(pid):
    return rcsim.run(rcsim.validate_config({"flight_condition": "fc1", "duration_s": 10.0,
                                            "controller": PID}))


def test_a_pid_law_is_a_law_like_any_other(pid_run):
    """A law that is not backstepping: its own state, its own signals; the closed loop gives it
    the references (by role), and every metric is computed from the roles (none NaN)."""
    from rcsim.model.layout import Role
    from rcsim.sim.metrics import metrics

    r = pid_run
    assert r.status is rcsim.Status.COMPLETED
    assert {"e", "e_int", "phi_ref", "alpha_ref"} <= set(r.signals) and "z1" not in r.signals
    np.testing.assert_allclose(r["e"][:, 0], r["phi"] - r["phi_ref"], atol=1e-12)
    np.testing.assert_allclose(r.reference_of("alpha"), r["alpha_ref"])
    assert [s.name for s in r.with_role(Role.TRACKING_ERROR)] == ["e"]
    m = metrics(r)
    assert not [k for k, v in m.items() if not np.isfinite(v)]
    # the integral state is the integral of the error (trapezoid on the output grid)
    from scipy.integrate import cumulative_trapezoid

    np.testing.assert_allclose(r["e_int"][:, 1], cumulative_trapezoid(r["e"][:, 1], r.t, initial=0.0),
                               atol=1e-5)


def test_a_pid_run_plots_every_panel_that_has_data(pid_run, tmp_path):
    """The response panels with the references found by role (the open loop, which has none,
    gets the angles panel only); no estimate panels: the PID estimates nothing."""
    from rcsim.plotting.runs import RESPONSE, figure, parse_panels, plot_results

    assert parse_panels(None, [pid_run]) == RESPONSE
    fig = figure([pid_run], RESPONSE)
    refs = [line for ax in fig.axes for line in ax.get_lines() if line.get_linestyle() == "--"
            and line.get_color() == "0.35"]
    assert len(refs) == 2  # phi_ref and alpha_ref, drawn dashed
    assert [p.name for p in plot_results([pid_run], tmp_path, stem="pid")] == ["pid_response.png"]


def test_an_error_in_a_laws_code_is_one_line_naming_its_file_and_line(tmp_path):
    path = tmp_path / "broken_law.py"
    path.write_text(PID_FILE.read_text().replace('name="pid"', 'name="broken"').replace(
        'Literal["pid"]', 'Literal["broken"]').replace(
        "    e = inp.x1 - inp.ref.x1r\n", "    e = inp.x1 - inp.ref.x1r\n    e = e @ e.T @ inp.x\n"))
    rcsim.load_law_module(path)
    cfg = rcsim.validate_config({"flight_condition": "fc1", "duration_s": 1.0,
                                 "controller": {**PID, "law": "broken"}})
    with pytest.raises(rcsim.InputError) as info:
        rcsim.run(cfg)
    text = str(info.value)
    line = next(i for i, s in enumerate(path.read_text().splitlines(), 1) if "e @ e.T" in s)
    assert str(path) in text and f"line {line}:" in text and "\n" not in text


def test_a_built_in_laws_name_cannot_be_taken(tmp_path):
    path = tmp_path / "impostor.py"
    path.write_text(PID_FILE.read_text().replace('name="pid"', 'name="avsc"'))
    with pytest.raises(rcsim.InputError, match="already taken by a built-in law"):
        rcsim.load_law_module(path)
    assert rcsim.get_law("avsc").source.endswith("avsc.py")


def test_a_law_module_that_calls_sys_exit_is_one_line(tmp_path):
    path = tmp_path / "exits.py"
    path.write_text("import sys\nsys.exit(3)\n")
    with pytest.raises(rcsim.InputError, match="line 2: the law module called sys.exit"):
        rcsim.load_law_module(path)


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
    assert r.specs["z1"].role.value == "tracking_error" and r.true_values["lambda_hat"] == (-1.0, -0.196)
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
    bad.write_text(CONFIG.replace("proportional", "no_such_law"))
    r = CliRunner().invoke(app, ["validate", str(bad)])
    assert r.exit_code == 2 and "unknown law 'no_such_law'" in r.output and "proportional" in r.output
    empty = tmp_path / "empty_law.py"
    empty.write_text("x = 1\n")
    r = CliRunner().invoke(app, ["--law-module", str(empty), "validate", str(bad)])
    assert r.exit_code == 2 and "registered no law" in r.output
    r = CliRunner().invoke(app, ["--law-module", str(tmp_path / "missing.py"), "validate", str(bad)])
    assert r.exit_code == 2 and "law module not found" in r.output


@pytest.mark.parametrize("name", ["law.txt", "law", "law.yaml"])
def test_a_law_module_that_is_not_a_python_file_is_one_line(tmp_path, name):
    """A file importlib has no loader for crashed with AttributeError ('NoneType' object has no
    attribute 'loader')."""
    path = tmp_path / name
    path.write_text(PID_FILE.read_text())
    with pytest.raises(rcsim.InputError, match=r"not a Python module \(\.py\)$"):
        rcsim.load_law_module(path)
    r = CliRunner().invoke(app, ["--law-module", str(path), "validate", str(CONFIG_FILE)])
    assert r.exit_code == 2, r.output
    assert r.output.strip() == f"error: {path}: not a Python module (.py)"


def test_a_directory_as_a_law_module_is_one_line(tmp_path):
    d = tmp_path / "laws.py"
    d.mkdir()
    r = CliRunner().invoke(app, ["--law-module", str(d), "validate", str(CONFIG_FILE)])
    assert r.exit_code == 2, r.output
    assert r.output.strip() == f"error: {d}: is a directory, not a Python file"


def test_the_registry_builds_the_config_schema_and_layout(law):
    from rcsim.io.config import law_names

    assert set(law_names()) >= {"open_loop", "avsc", "adaptive", "backstepping_known", "vsc_nominal",
                                "adaptive_inverse", "proportional"}
    case = rcsim.load_case(rcsim.validate_config(
        {"flight_condition": "fc1", "duration_s": 1.0,
         "controller": {"law": "proportional", "C1": 4.0, "C2": 4.0, "k": [1.0, 1.0, 1.0]}}))
    assert case.layout.names == ("plant", "reference", "xs", "lambda_hat", "elapsed")
    assert case.law_spec is law


def test_registering_a_law_builds_a_new_config_model_and_leaves_the_old_one_alone(tmp_path):
    """No hidden state: a config validated before a law was registered keeps its model (its
    controller union unchanged), the new law gets a model of its own, and configs of either
    model survive pickling (sweep workers receive them so)."""
    import pickle

    from rcsim.io.config import Config, config_model

    before = config_model()
    annotation = before.model_fields["controller"].annotation
    cfg = rcsim.load_config(Path(__file__).parents[1] / "configs" / "fc1_avsc.yaml")
    path = tmp_path / "law_renamed.py"
    path.write_text(PID_FILE.read_text().replace('"pid"', '"pid_renamed"'))
    rcsim.load_law_module(path)
    after = config_model()
    assert after is not before and before.model_fields["controller"].annotation is annotation
    assert config_model() is after  # built once per set of laws
    assert isinstance(cfg, Config) and type(cfg) is before
    assert Config.model_fields["controller"].annotation is rcsim.io.config.Model  # the base untouched
    new = rcsim.validate_config({"flight_condition": "fc1", "duration_s": 1.0,
                                 "controller": dict(PID, law="pid_renamed")})
    for c in (cfg, new):
        back = pickle.loads(pickle.dumps(c))
        assert back == c and type(back) is type(c)
    with pytest.raises(ValueError, match="pid_renamed"):
        before.model_validate({"flight_condition": "fc1", "duration_s": 1.0,
                               "controller": dict(PID, law="pid_renamed")})


def test_the_base_config_class_refuses_to_validate():
    """Config's controller is only a placeholder: validating with it would accept no law, so it
    says which function to use instead."""
    from rcsim.io.config import Config

    with pytest.raises(TypeError, match="validate_config"):
        Config.model_validate({"flight_condition": "fc1", "duration_s": 1.0, "controller": {}})
