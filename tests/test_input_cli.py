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
