"""``rcsim sweep`` through the command line (exit codes, messages, files)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import CONFIGS, ROOT, write_yaml
from typer.testing import CliRunner

import rcsim
from rcsim.cli import app
from rcsim.experiments.sweeps.engine import run_sweep
from rcsim.experiments.sweeps.journal import partial_dir
from rcsim.experiments.sweeps.plan import load_spec
from rcsim.io.sweep_file import read_sweep

runner = CliRunner()

ADAPTIVE = CONFIGS / "fc1_adaptive.yaml"


def _run(*args):
    return runner.invoke(app, [str(a) for a in args])


@pytest.fixture
def short_base(tmp_path) -> Path:
    text = ADAPTIVE.read_text().replace("duration_s: 10.0", "duration_s: 0.5")
    return write_yaml(tmp_path / "base.yaml", text)


def test_gamma_sweep_writes_the_file_and_refuses_to_overwrite(short_base, tmp_path):
    out = tmp_path / "g.h5"
    r = _run("sweep", "gamma", short_base, "--gamma1", "0.5,1", "--gamma2", "1:100:log:3", "--out", out,
             "--workers", "1", "--save-histories", "0,5")
    assert r.exit_code == 0, r.output
    assert f"wrote {out}: 6 runs (6 completed" in r.output
    sf = read_sweep(out)
    assert sf.shape == (2, 3) and sf.histories == (0, 5) and sf.name == "base_gamma"
    again = _run("sweep", "gamma", short_base, "--gamma1", "0.5,1", "--out", out)
    assert again.exit_code == 2 and "--force" in again.output
    forced = _run("sweep", "gamma", short_base, "--gamma1", "0.5", "--out", out, "--force", "-j", "1")
    assert forced.exit_code == 0
    assert read_sweep(out).n_runs == 1


def test_default_output_is_results_sweep_name(short_base, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    s = write_yaml(tmp_path / "gains.yaml", f"base: {short_base}\nvary:\n  controller.C1: [3, 4]\n")
    r = _run("sweep", s, "-j", "1")
    assert r.exit_code == 0, r.output
    assert (tmp_path / "results" / "sweep_gains.h5").exists()


BAD = {
    "unknown_key": ("vary:\n  controller.Cx: [1]\n", "vary.controller.Cx: unknown config key"),
    "empty_range": ("vary:\n  controller.C1: 1:2:lin:0\n", "vary.controller.C1: empty range"),
    "negative_gamma": ("vary:\n  controller.gamma[2]: [-0.1]\n", "vary.controller.gamma[2]: value -0.1"),
    "malformed_range": ("vary:\n  controller.C1: 1:2:lin\n", "vary.controller.C1: malformed range"),
    "missing_base": ("vary:\n  controller.C1: [1]\n", "base: base config not found"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_specs_exit_2_with_one_line_and_no_output(short_base, tmp_path, case):
    body, expected = BAD[case]
    base = tmp_path / "absent.yaml" if case == "missing_base" else short_base
    s = write_yaml(tmp_path / "bad.yaml", f"base: {base}\n{body}")
    out = tmp_path / "out.h5"
    r = _run("sweep", s, "--out", out)
    assert r.exit_code == 2
    lines = r.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {s}: ") and expected in lines[0], r.output
    assert not out.exists() and not partial_dir(out).exists()


@pytest.mark.parametrize("args, expected", [
    (("gamma",), "BASE_CONFIG is required"),
    (("gamma", "{base}"), "at least one of --gamma1"),
    (("gamma", "{base}", "--gamma1", "0.1:1:log:0"), "--gamma1: controller.gamma[0]: empty range"),
    (("gamma", "{base}", "--gamma3", "-1"), "--gamma3: controller.gamma[2]: value -1.0"),
    (("gamma", "{base}", "--gamma1", "1", "--save-histories", "x"), "--save-histories"),
    (("gamma", "{base}", "--gamma1", "1", "--save-histories", "4"),
     "error: --save-histories: run index 4 out of range"),  # the option, not the config (issue 18)
    (("gamma", "{base}", "--gamma1", "1", "--scheduler", "tcp://h:1"), "only with --executor dask"),
    (("gamma", "{base}", "--gamma1", "1", "--workers", "0"), "--workers: must be at least 1"),
    (("{spec}", "--gamma1", "1"), "--gamma1: only with 'rcsim sweep gamma"),
    (("gamma", "{tmp}/nope.yaml", "--gamma1", "1"), "nope.yaml: file not found"),
])
def test_bad_options_exit_2(short_base, tmp_path, args, expected):
    s = write_yaml(tmp_path / "s.yaml", f"base: {short_base}\nvary:\n  controller.C1: [1]\n")
    fmt = {"base": short_base, "spec": s, "tmp": tmp_path}
    r = _run("sweep", *(a.format(**fmt) for a in args), "--out", tmp_path / "o.h5")
    assert r.exit_code == 2 and expected in r.output, r.output
    assert not (tmp_path / "o.h5").exists()


def test_resume_from_the_cli(short_base, tmp_path):
    s = write_yaml(tmp_path / "s.yaml", f"base: {short_base}\nvary:\n  controller.C1: [2, 3, 4]\n")
    out = tmp_path / "s.h5"

    def stop(p):
        if p.done >= 1:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_sweep(load_spec(s), out, progress=stop)
    r = _run("sweep", s, "--out", out)
    assert r.exit_code == 2 and "--resume" in r.output
    r = _run("sweep", s, "--out", out, "--resume")
    assert r.exit_code == 0 and "1 from the journal" in r.output, r.output
    assert read_sweep(out).n_runs == 3
    r = _run("sweep", s, "--out", out, "--resume")
    assert r.exit_code == 0 and "already complete" in r.output


def test_failures_are_listed_in_the_summary(short_base, tmp_path):
    s = write_yaml(tmp_path / "s.yaml", f"base: {short_base}\nvary:\n  solver.max_steps: [10, 1000000]\n")
    r = _run("sweep", s, "--out", tmp_path / "s.h5", "-j", "1")
    assert r.exit_code == 0
    assert "1 completed, 0 left region, 1 failed" in r.output
    assert "run 0 (max_steps=10): failed: the integrator took solver.max_steps steps" in r.output


def test_the_plain_casadi_benchmark_script_is_an_independent_implementation():
    """benchmarks/plain_casadi.py, written from the paper's equations (not from rcsim's code),
    agrees with rcsim on Figs. 2 and 4 (gamma2 = 1.00) at equal tolerances: the states and the
    deflections at every output sample within 1e-9 rad, and the benchmark compares like with like."""
    import sys

    sys.path.insert(0, str(ROOT / "benchmarks"))
    import plain_casadi

    for law, config in (("avsc", "fc1_avsc.yaml"), ("adaptive", "fc1_adaptive_gamma2_1.yaml")):
        Y, D = plain_casadi.build("fc1", law, jit=False).run()
        r = rcsim.run(CONFIGS / config)
        for i, k in enumerate(("phi", "alpha", "beta")):
            assert np.max(np.abs(Y[:, i] - r[k][1:])) <= 1e-9, (law, k)
        for i, k in enumerate(("delta_a", "delta_r", "delta_e")):
            assert np.max(np.abs(D[:, i] - r[k][1:])) <= 1e-9, (law, k)


def test_set_overrides_every_run_and_is_recorded(short_base, tmp_path):
    out = tmp_path / "s.h5"
    r = _run("sweep", "gamma", short_base, "--gamma1", "1,2", "--set", "solver.rtol=1e-9",
             "--set", "description=tuned", "--out", out, "-j", "1")
    assert r.exit_code == 0, r.output
    sf = read_sweep(out)
    base = yaml.safe_load(sf.attrs["base_config"])
    assert base["solver"]["rtol"] == 1e-9
    assert yaml.safe_load(sf.attrs["spec"])["fixed"] == {"solver.rtol": 1e-9, "description": "tuned"}
    bad = _run("sweep", "gamma", short_base, "--gamma1", "1", "--set", "solver.rtol=-1",
               "--out", tmp_path / "b.h5")
    assert bad.exit_code == 2 and "--set: solver.rtol: Input should be greater than 0" in bad.output
    assert not (tmp_path / "b.h5").exists()
