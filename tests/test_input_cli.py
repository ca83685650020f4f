"""Bad input files through the command line: every command that reads YAML (run, validate,
sweep, campaign, and parameter files through a config) ends in one line on stderr naming the
file and the reason, exit code 2, and writes nothing."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import ALIAS_BOMB, CONFIGS, write_yaml
from typer.testing import CliRunner

from rcsim.cli import app

runner = CliRunner()

GOOD = (CONFIGS / "fc1_avsc.yaml").read_text()
FC1_DATA = Path(__file__).parents[1] / "rcsim" / "data" / "fc1.yaml"
LATIN1 = "# Qualité du modèle\n".encode("latin-1")


def _run(*args):
    return runner.invoke(app, [str(a) for a in args])


def _listing(root: Path) -> list[str]:
    return sorted(str(p.relative_to(root)) for p in root.rglob("*"))


def _fails_with_one_line(r, *parts: str) -> str:
    assert r.exit_code == 2, r.output
    line = r.output.strip()
    assert len(line.splitlines()) == 1 and line.startswith("error: "), r.output
    for part in parts:
        assert part in line, line
    return line


@pytest.fixture
def files(tmp_path, monkeypatch):
    """A working directory holding a good config, sweep spec, campaign and parameter file."""
    monkeypatch.chdir(tmp_path)
    cfg = write_yaml(tmp_path / "good.yaml", GOOD.replace("duration_s: 10.0", "duration_s: 0.5"))
    spec = write_yaml(tmp_path / "sweep.yaml", f"base: {cfg}\nvary:\n  controller.C1: [5, 10]\n")
    camp = write_yaml(tmp_path / "camp.yaml", f"seed: 1\ndraws: 2\ncontrollers: {{a: {cfg}}}\n")
    params = write_yaml(tmp_path / "params.yaml", FC1_DATA.read_text())
    pcfg = write_yaml(tmp_path / "pcfg.yaml",
                      GOOD.replace("flight_condition: fc1", f"parameter_file: {params}"))
    return {"config": cfg, "sweep": spec, "campaign": camp, "params": params, "pcfg": pcfg, "dir": tmp_path}


def _commands(f: dict, target: Path) -> dict[str, list]:
    """How each kind of file is read from the command line."""
    return {"config": ["run", target, "--out", f["dir"] / "out.h5"],
            "validate": ["validate", target],
            "sweep": ["sweep", target, "--out", f["dir"] / "out.h5"],
            "gamma": ["sweep", "gamma", target, "--gamma1", "1,2", "--out", f["dir"] / "out.h5"],
            "campaign": ["campaign", target, "--out", f["dir"] / "out"]}


@pytest.mark.parametrize("kind", ["config", "validate", "sweep", "gamma", "campaign"])
def test_a_directory_is_refused_in_one_line(files, kind):
    before = _listing(files["dir"])
    d = files["dir"] / "adir"
    d.mkdir()
    _fails_with_one_line(_run(*_commands(files, d)[kind]), f"{d}: is a directory")
    assert _listing(files["dir"]) == sorted([*before, "adir"])


@pytest.mark.parametrize("kind", ["config", "validate", "sweep", "gamma", "campaign"])
@pytest.mark.parametrize("encoding", ["latin-1", "utf-16", "random"])
def test_files_that_are_not_utf8_are_refused(files, kind, encoding):
    source = {"config": "config", "validate": "config", "gamma": "config"}.get(kind, kind)
    path = files[source]
    text = path.read_text()
    raw = {"latin-1": LATIN1 + text.encode("latin-1"), "utf-16": text.encode("utf-16"),
           "random": bytes((i * 151 + 7) % 256 for i in range(4096))}[encoding]
    path.write_bytes(raw)
    before = _listing(files["dir"])
    _fails_with_one_line(_run(*_commands(files, path)[kind]), f"{path}: not UTF-8 text")
    assert _listing(files["dir"]) == before


def test_a_parameter_file_that_is_not_utf8_is_refused(files):
    files["params"].write_bytes(LATIN1 + files["params"].read_bytes())
    before = _listing(files["dir"])
    for args in (["run", files["pcfg"], "--out", files["dir"] / "o.h5"], ["validate", files["pcfg"]]):
        _fails_with_one_line(_run(*args), f"{files['params']}: not UTF-8 text (byte 0xe9 at line 1)")
    assert _listing(files["dir"]) == before
    # and a good one still works
    files["params"].write_text(files["params"].read_text(encoding="latin-1").split("\n", 1)[1])
    assert _run("validate", files["pcfg"]).exit_code == 0


def _line_of(path: Path, prefix: str, nth: int = 1) -> int:
    hits = [n for n, s in enumerate(path.read_text().splitlines(), 1) if s.strip().startswith(prefix)]
    return hits[nth - 1]


@pytest.mark.parametrize("kind, old, new, key", [
    ("config", "  C2: 20.0\n", "  C2: 20.0\n  C1: 3.0\n", "C1"),
    ("sweep", "vary:\n", "vary:\n  controller.C1: [2]\n", "controller.C1"),
    ("campaign", "draws: 2\n", "draws: 2\nseed: 3\n", "seed"),
    ("params", "coefficients:\n", "coefficients:\n  l_beta: 1.0\n", "l_beta"),
])
def test_duplicate_keys_are_named_with_their_line(files, kind, old, new, key):
    path = files[kind]
    path.write_text(path.read_text().replace(old, new, 1))
    line = _line_of(path, f"{key}:", 2)
    before = _listing(files["dir"])
    args = ["validate", files["pcfg"]] if kind == "params" else _commands(files, path)[kind]
    _fails_with_one_line(_run(*args), f"{path}: duplicate key '{key}' at line {line}")
    assert _listing(files["dir"]) == before


def test_an_alias_bomb_under_controller_is_refused_quickly(files):
    """Refused at its first anchor (the line named): nothing of it was expanded."""
    bomb = "  " + ALIAS_BOMB.replace("\n", "\n  ").rstrip() + "\n"
    cfg = write_yaml(files["dir"] / "bomb.yaml", GOOD.replace("controller:\n", "controller:\n" + bomb))
    before = _listing(files["dir"])
    _fails_with_one_line(_run("run", cfg, "--out", files["dir"] / "o.h5"),
                         f"{cfg}: YAML anchor or alias at line {_line_of(cfg, 'a: &a')}")
    assert _listing(files["dir"]) == before


def test_dev_zero_as_a_config_is_refused_by_the_size_limit(files):
    """An endless file is read up to the limit, then refused (a reader without the limit never
    returns)."""
    before = _listing(files["dir"])
    for args in (["run", "/dev/zero"], ["validate", "/dev/zero"], ["sweep", "/dev/zero"],
                 ["campaign", "/dev/zero"]):
        _fails_with_one_line(_run(*args), "/dev/zero: larger than 10 MB")
    assert _listing(files["dir"]) == before


def test_floats_without_a_decimal_point_are_numbers(files):
    cfg = write_yaml(files["dir"] / "tol.yaml", GOOD + "solver:\n  rtol: 1e-9\n  atol: 1E-11\n")
    r = _run("validate", cfg)
    assert r.exit_code == 0, r.output
    spec = write_yaml(files["dir"] / "tol_sweep.yaml",
                      f"base: {cfg}\nfixed:\n  solver.rtol: 1e-8\nvary:\n  controller.C1: [1e1, 2e1]\n")
    from rcsim.experiments.sweeps.plan import load_spec

    plan = load_spec(spec)
    assert plan.base.solver.rtol == 1e-8 and plan.axes[0].values == (10.0, 20.0)


def test_a_missing_law_is_one_line(files):
    cfg = write_yaml(files["dir"] / "nolaw.yaml", GOOD.replace("  law: avsc\n", ""))
    before = _listing(files["dir"])
    for args in (["run", cfg], ["validate", cfg]):
        _fails_with_one_line(_run(*args), f"{cfg}: controller.law: required key is missing (one of: ")
    spec = write_yaml(files["dir"] / "s.yaml", f"base: {cfg}\nvary:\n  controller.C1: [1]\n")
    _fails_with_one_line(_run("sweep", spec, "--out", files["dir"] / "o.h5"),
                         "controller.law: required key is missing")
    assert _listing(files["dir"]) == sorted([*before, "s.yaml"])


def test_non_finite_values_are_one_line(files):
    cfg = write_yaml(files["dir"] / "nan.yaml", GOOD.replace("duration_s: 10.0", "duration_s: .inf"))
    _fails_with_one_line(_run("run", cfg), f"{cfg}: duration_s: not a finite number")
    camp = write_yaml(files["dir"] / "c.yaml", "seed: 1\ndraws: 2\ncontrollers: {a: good.yaml}\n"
                      "scatter: {default: {relative: .nan}}\n")
    _fails_with_one_line(_run("campaign", camp), f"{camp}: scatter.default.relative: not a finite number")
    assert not (files["dir"] / "results").exists()


@pytest.mark.parametrize("value, reason", [
    ("0", "must be > 0, got 0.0"),
    ("-0.0", "must be > 0, got -0.0"),
    ("-5", "must be > 0, got -5.0"),
    (".nan", "must be finite, got nan"),
    (".inf", "must be finite, got inf"),
    ("1e-320", "too small, got 1e-320 (g0/V overflows)"),
])
def test_a_speed_that_is_not_positive_and_finite_is_one_line_on_V_ftps(files, value, reason):
    """V = 0 divided by zero (g0/V); NaN was reported on ``V``, a subnormal V on ``gV``: every
    command reading the file names the key the user wrote."""
    text = files["params"].read_text()
    assert "V_ftps: 933.2\n" in text
    files["params"].write_text(text.replace("V_ftps: 933.2\n", f"V_ftps: {value}\n"))
    before = _listing(files["dir"])
    for args in (["validate", files["pcfg"]], ["run", files["pcfg"], "--out", files["dir"] / "o.h5"],
                 ["rolls", files["params"], "--delta-e-deg", "0", "--out", files["dir"] / "r.h5"]):
        _fails_with_one_line(_run(*args), f"{files['params']}: V_ftps: {reason}")
    assert _listing(files["dir"]) == before


@pytest.mark.parametrize("old, new, key, reason", [
    ("approximate: false", "approximate: maybe", "approximate", "must be true or false, got 'maybe'"),
    ("approximate: false", "approximate: 1", "approximate", "must be true or false, got 1"),
    ("name: FC1", "name: [1]", "name", "must be a string, got [1]"),
    ("name: FC1", "name: 7", "name", "must be a string, got 7"),
    ("alpha0_deg: 1.5", "alpha0_deg: .nan", "alpha0_deg", "must be finite, got nan"),
    ("  l_beta: -9.99", "  l_beta: .inf", "coefficients.l_beta", "must be finite, got inf"),
])
def test_wrong_types_in_a_parameter_file_are_one_line(files, old, new, key, reason):
    """``approximate: maybe`` was labelled approximate and ``name: [1]`` named the aircraft "[1]"."""
    text = files["params"].read_text()
    assert old in text
    files["params"].write_text(text.replace(old, new, 1))
    _fails_with_one_line(_run("validate", files["pcfg"]), f"{files['params']}: {key}: {reason}")


FC2_DATA = FC1_DATA.with_name("fc2.yaml")


@pytest.mark.parametrize("old, new, key, reason", [
    ("derived_from: fc1", "derived_from: fc3", "derived_from", "unknown flight condition 'fc3'"),
    ("derived_from: fc1", "derived_from: [1]", "derived_from", "unknown flight condition [1]"),
    ("V_to_ftps: 781.5", "V_to_ftps: .nan", "scaling.V_to_ftps", "must be finite, got nan"),
    ("V_to_ftps: 781.5", "V_to_ftps: 1.0e+200", "scaling", "out of range"),
])
def test_a_bad_derived_parameter_file_is_one_line_naming_it(files, old, new, key, reason):
    """An unknown base was reported under its own name (not the file's), an overflowing scaling
    raised OverflowError, a NaN scaling was blamed on a derived coefficient."""
    text = FC2_DATA.read_text()
    assert old in text
    files["params"].write_text(text.replace(old, new, 1))
    _fails_with_one_line(_run("validate", files["pcfg"]), f"{files['params']}: {key}: {reason}")


@pytest.mark.parametrize("rate, needed", [("1.0e12", "10000000000011 sample instants"),
                                          ("1.0e6", "10000001 sample instants"),
                                          ("1.0e300", "1e+301 sample instants")])
def test_a_sample_rate_beyond_the_sample_limit_is_refused_when_validated(files, rate, needed):
    """1e12 Hz passed validation, then ``run`` blamed solver.output_dt_s for running out of memory
    and margins or sweeps tried to allocate the merged sample grid (37 GiB)."""
    text = GOOD + f"actuators:\n  sample_rate_hz: {rate}\n"
    cfg = write_yaml(files["dir"] / "fast.yaml", text)
    before = _listing(files["dir"])
    for args in (["validate", cfg], ["run", cfg, "--out", files["dir"] / "o.h5"]):
        _fails_with_one_line(_run(*args),
                             f"{cfg}: actuators.sample_rate_hz: duration_s 10 s at sample_rate_hz",
                             f"would need {needed}, more than the limit of 10000000",
                             "use sample_rate_hz <= 999000 Hz")
    assert _listing(files["dir"]) == before
    ok = write_yaml(files["dir"] / "ok.yaml", GOOD + "actuators:\n  sample_rate_hz: 999000\n")
    assert _run("validate", ok).exit_code == 0


@pytest.mark.parametrize("old, new, key, reason", [
    ("bandwidth_radps: [28.3, 28.3, 28.3]", "bandwidth_radps: [28.3, 0, 28.3]", "actuators.bandwidth_radps.1",
     "Input should be greater than 0"),
    ("sample_rate_hz: 100.0", "sample_rate_hz: -1.0", "actuators.sample_rate_hz",
     "Input should be greater than 0"),
    ("delay_s: 0.01", "delay_s: .nan", "actuators.delay_s", "not a finite number"),
    ("noise: {angles_deg: 0.01,", "noise: {angles_deg: -0.01,", "actuators.noise.angles_deg",
     "Input should be greater than or equal to 0"),
    ("sample_rate_hz: 100.0", "delay_pade_order: 3", "actuators", "noise needs sample_rate_hz"),
])
def test_a_profiles_errors_name_the_full_key_as_a_config_does(files, old, new, key, reason):
    """An element was reported as a bare index (``1: Input should be greater than 0``) and every
    key without ``actuators.``; a config names ``actuators.bandwidth_radps.1``."""
    text = (Path(__file__).parents[1] / "profiles" / "realistic.yaml").read_text()
    assert old in text
    profile = write_yaml(files["dir"] / "p.yaml", text.replace(old, new, 1))
    before = _listing(files["dir"])
    _fails_with_one_line(_run("run", files["config"], "--profile", profile, "--out", files["dir"] / "o.h5"),
                         f"{profile}: {key}: {reason}")
    assert _listing(files["dir"]) == before
