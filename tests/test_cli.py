"""The command line: runs, summaries, and bad input (exit 2, one line naming the key, no output)."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from conftest import CONFIGS, write_yaml
from typer.testing import CliRunner

from rcsim.cli import app

runner = CliRunner()

GOOD = (CONFIGS / "fc1_avsc.yaml").read_text()


def _run(*args):
    return runner.invoke(app, [str(a) for a in args])


def test_run_writes_the_result_and_prints_a_summary(tmp_path):
    cfg = shutil.copy(CONFIGS / "fc1_open_loop.yaml", tmp_path / "fig1.yaml")
    out = tmp_path / "fig1.h5"
    r = _run("run", cfg, "--out", out)
    assert r.exit_code == 0, r.output
    assert out.exists() and "completed" in r.output and "peak |beta|" in r.output and str(out) in r.output
    again = _run("run", cfg, "--out", out)
    assert again.exit_code == 2 and "--force" in again.output
    assert _run("run", cfg, "--out", out, "--force").exit_code == 0


def test_run_default_output_is_results_stem(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    cfg = shutil.copy(CONFIGS / "fc1_open_loop.yaml", tmp_path / "fig1.yaml")
    assert _run("run", cfg).exit_code == 0
    assert (tmp_path / "results" / "fig1.h5").exists()


def test_validate_accepts_every_shipped_config():
    for cfg in sorted(CONFIGS.glob("*.yaml")):
        r = _run("validate", cfg)
        assert r.exit_code == 0 and "ok" in r.output, (cfg, r.output)


PARAM_FILE_MISSING = """\
name: custom
V_ftps: 900.0
coefficients:
  l_beta: -9.99
"""

BAD_CASES = {
    "unknown_key": (GOOD.replace("  C2: 20.0", "  C2: 20.0\n  C3: 1.0"), "controller.C3", "unknown key"),
    "wrong_type": (GOOD.replace("  C1: 10.0", "  C1: ten"), "controller.C1", "number"),
    "negative_gain": (GOOD.replace("  C1: 10.0", "  C1: -10.0"), "controller.C1", "greater than 0"),
    "zero_eps": (GOOD.replace("eps_radps: 0.9", "eps_radps: 0.0"), "controller.eps_radps", "greater than 0"),
    "negative_gamma": (GOOD.replace("gamma: [0.5, 0.5, 0.1]", "gamma: [0.5, -0.5, 0.1]"),
                       "controller.gamma.1", "greater than 0"),
    "zero_duration": (GOOD.replace("duration_s: 10.0", "duration_s: 0"), "duration_s", "greater than 0"),
    "unknown_fc": (GOOD.replace("flight_condition: fc1", "flight_condition: fc3"), "flight_condition", "fc1"),
    "unknown_law": (GOOD.replace("law: avsc", "law: pid"), "controller", "unknown law"),
    "malformed": (GOOD.replace("  C1: 10.0", "  C1: [10.0"), None, "malformed YAML"),
    "missing_key": (GOOD.replace("  C2: 20.0\n", ""), "controller.C2", "missing"),
    "bad_param_file": (GOOD.replace("flight_condition: fc1", "parameter_file: custom.yaml"),
                       "coefficients.l_q", "missing coefficient"),
}


@pytest.mark.parametrize("case", sorted(BAD_CASES))
@pytest.mark.parametrize("command", ["run", "validate"])
def test_bad_input_exits_2_names_the_key_and_writes_nothing(case, command, tmp_path):
    text, key, reason = BAD_CASES[case]
    cfg = write_yaml(tmp_path / "bad.yaml", text)
    write_yaml(tmp_path / "custom.yaml", PARAM_FILE_MISSING)
    out = tmp_path / "out.h5"
    args = ["run", cfg, "--out", out] if command == "run" else ["validate", cfg]
    r = _run(*args)
    assert r.exit_code == 2, r.output
    line = r.output.strip()
    assert len(line.splitlines()) == 1, line
    assert str(cfg if case != "bad_param_file" else tmp_path / "custom.yaml") in line
    if key:
        assert key in line, line
    assert reason in line, line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.yaml", "custom.yaml"]


def test_missing_config_file(tmp_path):
    r = _run("run", tmp_path / "nope.yaml", "--out", tmp_path / "o.h5")
    assert r.exit_code == 2 and "file not found" in r.output and "nope.yaml" in r.output
    assert not (tmp_path / "o.h5").exists()


def test_parameter_file_is_resolved_relative_to_the_config(tmp_path):
    import yaml

    data = yaml.safe_load((Path(__file__).parents[1] / "rcsim" / "data" / "fc1.yaml").read_text())
    data["name"] = "my_fc1"
    write_yaml(tmp_path / "aircraft" / "my.yaml" if (tmp_path / "aircraft").mkdir() is None else None,
               yaml.safe_dump(data))
    cfg = write_yaml(tmp_path / "c.yaml", (CONFIGS / "fc1_open_loop.yaml").read_text().replace(
        "flight_condition: fc1", "parameter_file: aircraft/my.yaml"))
    r = _run("validate", cfg)
    assert r.exit_code == 0 and "my_fc1" in r.output, r.output


def test_coefficient_overrides_reach_the_plant_only(tmp_path):
    import rcsim

    cfg = rcsim.load_config(CONFIGS / "fc1_avsc.yaml")
    cfg = cfg.with_updates({"coefficient_overrides": {"l_da": -40.0}})
    case = rcsim.load_case(cfg)
    assert case.aircraft.coefficients.l_da == -40.0 and case.aircraft.label == "FC1 (perturbed)"
    assert case.analysis.sdu.B[0, 0] == -40.0  # the true B, for analysis
    bad = write_yaml(tmp_path / "bad.yaml", GOOD + "coefficient_overrides: {l_xx: 1.0}\n")
    r = _run("validate", bad)
    assert r.exit_code == 2 and "coefficient_overrides" in r.output and "l_xx" in r.output


def test_existing_outputs_and_damaged_files_are_one_line_errors(tmp_path):
    """Issue 11, item 10: the CLI message names --force (not the API's force=True); a truncated
    HDF5 file is called truncated or damaged, not "not an HDF5 file"."""
    cfg = write_yaml(tmp_path / "short.yaml", "flight_condition: fc1\nduration_s: 0.05\n"
                     "controller: {law: open_loop}\n")
    out = tmp_path / "r.h5"
    assert _run("run", cfg, "--out", out).exit_code == 0
    again = _run("run", cfg, "--out", out)
    assert again.exit_code == 2 and "exists; pass --force to overwrite" in again.output
    assert "force=True" not in again.output
    data = out.read_bytes()
    cut = tmp_path / "cut.h5"
    cut.write_bytes(data[: len(data) // 2])
    r = _run("plot", cut, "--out", tmp_path / "figs")
    assert r.exit_code == 2 and "truncated or damaged HDF5 file" in r.output
    junk = tmp_path / "junk.h5"
    junk.write_bytes(b"not hdf5 at all")
    r = _run("plot", junk, "--out", tmp_path / "figs")
    assert r.exit_code == 2 and "not an HDF5 file" in r.output
    assert not (tmp_path / "figs").exists()


def test_a_zero_minor_of_B_is_blamed_on_the_aircraft_data(tmp_path):
    """Issue 11, item 10: l_da = 0 in a parameter file makes Delta_1 = 0; the error names the
    parameter file and the coefficient, not controller.gamma."""
    from rcsim.io.config import packaged_configs_dir

    data = (packaged_configs_dir().parent / "fc1.yaml").read_text()
    assert "l_da: -45.83" in data
    params = write_yaml(tmp_path / "ac.yaml", data.replace("l_da: -45.83", "l_da: 0.0"))
    cfg = write_yaml(tmp_path / "c.yaml", (CONFIGS / "fc1_avsc.yaml").read_text().replace(
        "flight_condition: fc1", f"parameter_file: {params}"))
    r = _run("validate", cfg)
    assert r.exit_code == 2, r.output
    assert f"{params}: l_da: leading principal minor Delta_1 of B is zero" in r.output
    assert "controller.gamma" not in r.output


@pytest.mark.parametrize("args,built", [(["validate", "CFG"], 1), (["validate", "CFG", "--help"], 1),
                                        (["--help"], 11), (["valdate", "CFG"], 11)])
def test_the_command_line_builds_the_command_it_names_only(args, built, monkeypatch, capsys):
    """``app(args)`` (what the console script calls) builds only the command its first word
    names; the output and exit code are the whole group's (CliRunner builds the whole group)."""
    import typer.main

    args = [str(CONFIGS / "fc1_avsc.yaml") if a == "CFG" else a for a in args]
    real, calls = typer.main.get_command_from_info, []
    monkeypatch.setattr(typer.main, "get_command_from_info", lambda *a, **k: calls.append(1) or real(*a, **k))
    with pytest.raises(SystemExit) as done:
        app(args, prog_name="rcsim", terminal_width=80)  # CliRunner's name and width
    out = capsys.readouterr()
    assert len(calls) == built
    whole = runner.invoke(app, args)
    assert done.value.code == whole.exit_code and out.out + out.err == whole.output


def test_errors_under_a_progress_bar_are_exactly_one_line_on_stderr(tmp_path, monkeypatch):
    """On main ``reproduce`` and ``readings`` printed an empty line on stderr before the error
    line (rich's ``Progress.stop`` ends a display that is not on a terminal with a newline), and
    ``readings -j 0`` was refused only once the bar was shown and the output directory locked."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "emptydir").mkdir()
    r = _run("reproduce", "--configs", "emptydir", "--out", "rp")
    assert r.exit_code == 2 and r.stdout == ""
    assert r.stderr == "error: emptydir/fc1_open_loop.yaml: file not found\n", repr(r.stderr)
    r = _run("readings", "-j", "0", "--out", "rd")
    assert r.exit_code == 2 and r.stdout == ""
    assert r.stderr == "error: --workers: must be at least 1, got 0\n", repr(r.stderr)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["emptydir"]


def test_a_successful_reproduce_leaves_stderr_empty(tmp_path, monkeypatch):
    """On main a ``reproduce`` that succeeded left an empty line on stderr (its bar's last
    newline). The cases are not run: the reproduction advances the bar as the real one does."""
    from types import SimpleNamespace

    from rcsim.experiments import reproduce as rp

    def reproduce(out, configs, progress, force):
        for name in rp.CASES:
            progress(name)
        return SimpleNamespace(rows=[]), None, {}

    monkeypatch.setattr(rp, "reproduce", reproduce)
    r = _run("reproduce", "--out", tmp_path / "rp")
    assert r.exit_code == 0, r.output
    assert r.stderr == "" and "0 reported quantities" in r.stdout, repr(r.stderr)
