"""The comparison protocol (issue 17, item 5): the same Sobol search and number of runs for every
law, the per-axis cap, matched pairs on every axis, and a small end-to-end run."""

from __future__ import annotations

import json
import math
from pathlib import Path

import h5py
import numpy as np
import pytest
from conftest import CONFIGS
from typer.testing import CliRunner

import rcsim
from rcsim.cli import app
from rcsim.experiments.tuning.check import drifts, read_expected
from rcsim.experiments.tuning.protocol import _choose, matched_pair, sobol_points
from rcsim.io.sweep_file import read_sweep


def test_sobol_points_fill_the_log_ranges_reproducibly():
    ranges = {"controller.C2": [0.1, 100.0], "controller.K": [0.01, 1000.0]}
    a, b = sobol_points(ranges, 64, 3), sobol_points(ranges, 64, 3)
    assert a == b and len(a) == 64 and sobol_points(ranges, 64, 4) != a
    for key, (lo, hi) in ranges.items():
        v = np.log10([p[key] for p in a])
        assert np.all((v >= math.log10(lo)) & (v <= math.log10(hi)))
        # a (0, 2)-net in base 2: each half of each log range holds exactly half the points
        mid = 0.5 * (math.log10(lo) + math.log10(hi))
        assert np.sum(v < mid) == 32


def test_matched_pairs_are_within_the_factor_on_every_axis():
    bw = np.array([[100.0, 100.0, 100.0], [2000.0, 300.0, 1400.0], [1500.0, 250.0, 1000.0]])
    J = np.array([0.1, 0.5, 0.3])
    bw_ref = np.array([[2000.0, 280.0, 1400.0], [100.0, 90.0, 95.0]])
    J_ref = np.array([0.13, 0.4])
    ok, ok_ref = np.ones(3, bool), np.ones(2, bool)
    i, j = matched_pair(bw, J, ok, bw_ref, J_ref, ok_ref, 1.5)
    # matching pairs: (0, 1) with worse J 0.4, (1, 0) with 0.5, (2, 0) with 0.3: the last
    assert (i, j) == (2, 0)
    ratio = bw[i] / bw_ref[j]
    assert np.all((ratio <= 1.5) & (ratio >= 1 / 1.5))
    assert matched_pair(bw, J, ok, bw_ref, J_ref, ok_ref, 1.05) is None  # yaw 1.11 and 1.07 apart at best
    assert matched_pair(bw[:1], J[:1], ok[:1], bw_ref[:1], J_ref[:1], ok_ref[:1], 2.0) is None


def test_the_choice_is_the_gentlest_of_the_equally_good():
    J = np.array([0.500, 0.502, 0.40, 0.401])
    ok = np.array([True, True, False, True])
    bw = np.array([[10.0, 10, 10], [5.0, 5, 5], [1.0, 1, 1], [50.0, 50, 50]])
    assert _choose(J, ok, bw) == 3  # 0.401 is the best feasible, nothing within 1 % of it
    J[3] = 0.9
    assert _choose(J, ok, bw) == 1  # 0.500 and 0.502 are equal within 1 %: the slower one
    assert _choose(J, np.zeros(4, bool), bw) is None


def _protocol_file(tmp_path, budget=2):
    spec = {
        "name": "mini", "seed": 1, "budget": budget,
        "campaign": str(CONFIGS.parent / "campaigns" / "fc1_robustness.yaml"),
        "draws": 1, "cap": {"actuator_radps": 1e5, "factor": 1.0}, "fixed": {"duration_s": 1.0},
        "realistic": str(CONFIGS.parent / "profiles" / "realistic.yaml"),
        "frontiers": ["delay_s"], "frontier_rtol": 0.2,
        "match": {"factor": 100.0, "pairs": {"vsc_nominal": "avsc"}},
        "laws": {"avsc": {"base": str(CONFIGS / "fc1_avsc.yaml"), "ranges": {"controller.K": [0.1, 10.0]}},
                 "vsc_nominal": {"base": str(CONFIGS / "fc1_vsc_nominal.yaml"),
                                 "ranges": {"controller.K[0]": [100.0, 1e4], "controller.C2": [5.0, 50.0]}}},
    }
    path = tmp_path / "mini.yaml"
    path.write_text(json.dumps(spec))
    return path


def test_a_small_protocol_gives_every_law_the_same_runs(tmp_path):
    """The protocol end to end, through the CLI: the sweeps, margins, realistic-hardware runs,
    delay frontiers, chosen configs and tuned.json of two laws. Slow (about 10 s on the 2-core
    machine) because each piece is real: most of it is the delay bisections' 28 runs with the
    Pade states, kept because they are the only end-to-end check of frontiers on draws."""
    path = _protocol_file(tmp_path)
    out = tmp_path / "out"
    r = CliRunner().invoke(app, ["tune", str(path), "--out", str(out)])
    assert r.exit_code == 0, r.output
    data = json.loads((out / "report.json").read_text())
    runs = {label: v["runs"] for label, v in data["laws"].items()}
    assert runs == {"avsc": 4, "vsc_nominal": 4}  # 2 points x (nominal + 1 draw), for both
    for v in data["laws"].values():
        c = v["uncapped"]
        assert c is not None and set(c["bandwidth_radps"]) == {"roll", "yaw", "pitch"}
        assert c["realistic_success"].endswith("of 2") and c["disk_alpha"] > 0
        # the report's margins are those of rcsim margins at t = 0 for the written config
        assert c["same_delay_margin_s"] > 0
    assert (out / "fc1_avsc_protocol.yaml").is_file()
    sweeps = {label: read_sweep(out / f"sweep_{label}.h5").to_xarray() for label in runs}
    for label, v in data["laws"].items():
        c = v["chosen"]
        # each chosen point's delay frontier, nominal and over the draw, to the protocol's resolution
        # (1.2); the linear same-delay margin lies within it, to the factors the delay-margin
        # validation checks (bounded at 0.8x, not at 1.25x)
        fr = c["frontiers"]["delay_s"]
        assert fr["nominal"] < fr["nominal_failing"] <= 1.2 * fr["nominal"], fr
        margin = c["same_delay_margin_s"]
        assert 0.8 * margin < fr["nominal_failing"] and fr["nominal"] < 1.25 * margin, (label, fr, margin)
        assert fr["draws"] < fr["draws_failing"] <= 1.2 * fr["draws"], fr  # on the draw alone
        # the written config reproduces the chosen point's nominal-airframe J of the sweep
        name = f"{Path(v['base']).stem}_protocol.yaml" if "base" in v else None
        entry = next(e for n, e in json.loads((out / "tuned.json").read_text())["configs"].items()
                     if e["law"] == label and e["kind"] == "protocol")
        m = entry["metrics"]
        J = max(m["phi_err_peak_deg"], m["alpha_err_peak_deg"], m["beta_peak_abs_deg"])
        ds = sweeps[label].isel(point=c["index"], airframe=0)
        J_sweep = max(float(ds[k]) for k in ("phi_err_peak_deg", "alpha_err_peak_deg", "beta_peak_abs_deg"))
        assert abs(J - J_sweep) <= 1e-5 + 1e-4 * J_sweep, (label, J, J_sweep)
        assert name is None or (out / name).is_file()
    with h5py.File(out / "frontiers.h5") as f:
        assert sorted(f["frontier/delay_s"]) == ["avsc_capped", "vsc_nominal_capped"]  # capped = uncapped
    # rcsim tune --check's comparison: every written config reproduces what tuned.json recorded
    assert drifts(read_expected(out / "tuned.json"), out) == []
    assert "## The chosen points' hardware frontiers" in (out / "report.md").read_text()


def test_one_config_is_the_protocol_of_its_law(tmp_path):
    """``rcsim tune CONFIG --over KEY=LOW:HIGH`` is the protocol of that config alone: its Sobol
    points, and the choice the best nominal J among them (no draws, the cap not met here)."""
    base = tmp_path / "vsc.yaml"
    base.write_text((CONFIGS / "fc1_vsc_nominal.yaml").read_text())
    out = tmp_path / "o"
    args = ["--over", "controller.K=2:2000", "--budget", "4", "--seed", "5", "--set", "duration_s=0.5",
            "--no-frontiers", "--out", str(out), "-j", "1"]
    r = CliRunner().invoke(app, ["tune", str(base), *args])
    assert r.exit_code == 0, r.output
    data = json.loads((out / "report.json").read_text())
    law = data["laws"]["vsc"]
    assert law["runs"] == 4 and data["protocol"]["frontiers"] == []
    points = sobol_points({"controller.K": [2.0, 2000.0]}, 4, 5)
    ds = read_sweep(out / "sweep_vsc.h5").to_xarray()
    J = [max(float(ds[k].isel(point=i, airframe=0)) for k in ("phi_err_peak_deg", "alpha_err_peak_deg",
                                                               "beta_peak_abs_deg")) for i in range(4)]
    best = int(np.argmin(J))
    assert law["uncapped"]["gains"] == points[best] and law["uncapped"]["robust_objective_deg"] == J[best]
    tuned = rcsim.load_config(out / "vsc_protocol_uncapped.yaml")
    assert pytest.approx([points[best]["controller.K"]] * 3) == tuned.controller.K and tuned.duration_s == 0.5
    assert not (out / "frontiers.h5").exists() and "frontiers.h5" not in r.output
    # an earlier run's frontiers file is not left beside a --force rerun that computes none
    (out / "frontiers.h5").write_bytes(b"an earlier run's")
    again = CliRunner().invoke(app, ["tune", str(base), *args, "--force"])
    assert again.exit_code == 0, again.output
    assert not (out / "frontiers.h5").exists() and "frontiers.h5" not in again.output


def test_a_tuning_overwrites_nothing_it_did_not_write(tmp_path):
    """Chosen configs already in --configs-dir were replaced without --force, --resume into
    another tuning's directory replaced its reports, and a --configs-dir that is a file was
    found after the runs (exit 0, 0 and 4). Now all three are refused before the work, and a
    --resume of the same tuning goes on; tune --check with a configs directory that does not
    exist is one line (it reported every shipped config as a drift, exit 1)."""
    base = tmp_path / "vsc.yaml"
    base.write_text((CONFIGS / "fc1_vsc_nominal.yaml").read_text())
    out, cdir = tmp_path / "o", tmp_path / "cdir"
    args = ["--over", "controller.K=2:2000", "--budget", "4", "--seed", "5", "--set", "duration_s=0.5",
            "--no-frontiers", "-j", "1"]

    def tune(*extra):
        return CliRunner().invoke(app, ["tune", str(base), *args, *extra])

    cdir.mkdir()
    (cdir / "vsc_protocol_uncapped.yaml").write_text("precious: 1\n")
    r = tune("--out", str(out), "--configs-dir", str(cdir))
    assert r.exit_code == 2 and "vsc_protocol_uncapped.yaml: exists; pass --force" in r.output, r.output
    assert (cdir / "vsc_protocol_uncapped.yaml").read_text() == "precious: 1\n" and not out.exists()
    assert tune("--out", str(out)).exit_code == 0
    report = (out / "report.json").read_text()
    other = CliRunner().invoke(app, ["tune", str(base), *[a if a != "5" else "6" for a in args], "--out",
                                     str(out), "--resume"])
    assert other.exit_code == 2 and "holds another protocol's results" in other.output, other.output
    assert (out / "report.json").read_text() == report
    assert tune("--out", str(out), "--resume").exit_code == 0
    (tmp_path / "afile").write_text("x")
    r = tune("--out", str(tmp_path / "o2"), "--configs-dir", str(tmp_path / "afile"))
    assert r.exit_code == 2 and "is a file, not a directory" in r.output and not (tmp_path / "o2").exists()
    r = CliRunner().invoke(app, ["tune", "--check", "--configs-dir", str(tmp_path / "nonexist")])
    assert r.exit_code == 2 and r.output.strip().count("\n") == 0 and "does not exist" in r.output


def test_a_tuning_whose_report_cannot_be_written_keeps_its_sweeps_and_nothing_else(tmp_path, monkeypatch):
    """A write failing after the sweeps (a full disk at report.md) left the chosen configs and
    report.json under a line saying nothing was written. Now this call's files
    other than the sweeps are removed, the line says so, and --resume writes them from the
    sweeps."""
    import rcsim.experiments.tuning.protocol as protocol
    from rcsim.base.errors import OutputWriteError

    base = tmp_path / "vsc.yaml"
    base.write_text((CONFIGS / "fc1_vsc_nominal.yaml").read_text())
    out = tmp_path / "o"
    args = ["tune", str(base), "--over", "controller.K=2:2000", "--budget", "4", "--set", "duration_s=0.5",
            "--no-frontiers", "--out", str(out), "-j", "1"]
    real = protocol.write_bytes

    def full_at_report_md(path, *a, **kw):
        if Path(path).name == "report.md":
            raise OutputWriteError(path, "cannot write: no space left on the device; nothing was written")
        return real(path, *a, **kw)

    monkeypatch.setattr(protocol, "write_bytes", full_at_report_md)
    r = CliRunner().invoke(app, args)
    assert r.exit_code == 4 and "the sweeps are kept in" in r.output, r.output
    assert "--resume writes the rest" in r.output
    assert sorted(p.name for p in out.iterdir()) == ["sweep_vsc.h5"]
    monkeypatch.setattr(protocol, "write_bytes", real)
    again = CliRunner().invoke(app, [*args, "--resume"])
    assert again.exit_code == 0, again.output
    written = {p.name for p in out.iterdir()}
    assert {"report.md", "report.json", "tuned.json", "vsc_protocol_uncapped.yaml"} <= written


@pytest.mark.parametrize("change,reason", [({"budget": 3}, "power of two"),
                                           ({"laws": {"avsc": {"base": "x.yaml",
                                                               "ranges": {"controller.K": [2, 1]}}}},
                                            "0 < low < high"),
                                           # failed when writing the second one / bisected ~57 times
                                           ({"frontiers": ["delay_s", "delay_s"]}, "given twice"),
                                           ({"frontier_rtol": 1e-17}, "frontier_rtol: Input should be")])
def test_protocol_file_errors(tmp_path, change, reason):
    path = _protocol_file(tmp_path)
    spec = {**json.loads(path.read_text()), **change}
    path.write_text(json.dumps(spec))
    r = CliRunner().invoke(app, ["tune", str(path), "--out", str(tmp_path / "o")])
    assert r.exit_code == 2 and reason in r.output
    assert not (tmp_path / "o").exists()
