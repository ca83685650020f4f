"""``rcsim tune``: the selection on landscapes whose answer is known by construction, the tuning
file's validation (one-line errors, nothing written), a tiny end-to-end tuning, and the shipped
tuned configs against the metrics their tuning recorded (``--check``)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import CONFIGS, ROOT, write_yaml
from typer.testing import CliRunner

from rcsim.cli import app
from rcsim.experiments.reproduce import EXPECTED_ATOL, EXPECTED_RTOL
from rcsim.experiments.sweeps.engine import run_point
from rcsim.experiments.sweeps.records import RunRecord
from rcsim.experiments.tuning import engine
from rcsim.experiments.tuning.check import (
    check_tuned,
    drifts,
    expected_tuned_path,
    read_expected,
    update_expected,
)
from rcsim.experiments.tuning.plan import read_tuning
from rcsim.experiments.tuning.select import (
    Constraint,
    Landscape,
    Measure,
    NoFeasiblePointError,
    Procedure,
    band,
    select,
)
from rcsim.io.config import load_config
from rcsim.io.sweep_file import read_sweep
from rcsim.sim.case import build_case

runner = CliRunner()


def _run(*args):
    return runner.invoke(app, [str(a) for a in args])


def _files(root: Path) -> list[str]:
    return sorted(str(p.relative_to(root)) for p in root.rglob("*"))


# ------------------------------------------------------------------ selection on toy landscapes

def _grid(x, y, **values) -> Landscape:
    """A 2-D landscape over x (slow) and y; ``values`` are functions of the meshgrid."""
    X, Y = np.meshgrid(np.asarray(x, float), np.asarray(y, float), indexing="ij")
    cols = {k: f(X, Y).ravel() for k, f in values.items()}
    done = cols.pop("completed", np.ones(X.size, bool))
    return Landscape.from_columns(("x", "y"), X.shape, {"x": X.ravel(), "y": Y.ravel()}, cols, done)


def _procedure(*constraints: Constraint, near: float = 0.0, prefer=()) -> Procedure:
    return Procedure(objective=Measure(worst_of=["phi_err_peak_deg", "alpha_err_peak_deg"]),
                     constraints=list(constraints), near_optimal=near, prefer=list(prefer))


BOWL = {"phi_err_peak_deg": lambda X, Y: 0.1 + (np.log10(X) - 1.0) ** 2 + (Y - 0.5) ** 2,
        "alpha_err_peak_deg": lambda X, Y: 0.05 + 0 * X}
"""A quadratic bowl in (log10 x, y) with its minimum 0.1 at x = 10, y = 0.5 (both on the grid)."""
X_GRID, Y_GRID = np.geomspace(0.01, 1e4, 13), np.linspace(-1.0, 2.0, 7)


def test_select_finds_the_known_optimum_of_a_bowl():
    land = _grid(X_GRID, Y_GRID, **BOWL, tv_delta_deg=lambda X, Y: 40 + 0 * X)
    sel = select(land, _procedure())
    assert sel.chosen.point == {"x": pytest.approx(10.0), "y": pytest.approx(0.5)}
    assert sel.chosen.objective == pytest.approx(0.1)
    assert sel.n_feasible == sel.n_points == 13 * 7
    # the runner-up is a neighbour one grid step away: half a decade in x or 0.5 in y
    assert sel.runner_up.objective == pytest.approx(0.1 + 0.25)


def test_the_objective_is_the_worst_of_its_quantities():
    land = _grid(X_GRID, Y_GRID, **{**BOWL, "alpha_err_peak_deg": lambda X, Y: 0.3 + 0 * X})
    sel = select(land, _procedure())
    assert sel.chosen.objective == pytest.approx(0.3)  # the alpha floor dominates near the bowl's bottom
    assert sel.best_objective == pytest.approx(0.3)


def test_a_violated_constraint_moves_the_choice_to_the_best_feasible_point():
    # surface travel grows with x: tv = 20 x^0.5 <= 40 holds for x <= 4 only, so the bowl's bottom
    # (x = 10) is infeasible and the best feasible point is the largest x below it on the grid.
    land = _grid(X_GRID, Y_GRID, **BOWL, tv_delta_deg=lambda X, Y: 20 * np.sqrt(X))
    tv = Constraint(worst_of=["tv_delta_deg"], max=40.0)
    sel = select(land, _procedure(tv))
    best_x = max(x for x in X_GRID if 20 * math.sqrt(x) <= 40.0)
    assert sel.chosen.point["x"] == pytest.approx(best_x) and sel.chosen.point["y"] == pytest.approx(0.5)
    (label, text, value, margin), = sel.chosen.constraints
    assert text == "tv_delta_deg <= 40" and value == pytest.approx(20 * math.sqrt(best_x))
    assert margin == pytest.approx(40.0 - value) and margin >= 0
    assert not sel.feasible[np.argmin(BOWL["phi_err_peak_deg"](*np.meshgrid(X_GRID, Y_GRID, indexing="ij")))]


def test_runs_that_did_not_complete_are_never_chosen():
    bottom = lambda X, Y: ~((np.isclose(X, 10.0)) & (np.isclose(Y, 0.5)))  # noqa: E731
    land = _grid(X_GRID, Y_GRID, **BOWL, completed=bottom)
    sel = select(land, _procedure())
    assert sel.chosen.point != {"x": 10.0, "y": 0.5} and sel.chosen.objective == pytest.approx(0.35)


def test_among_equally_good_points_the_gentlest_is_chosen():
    # a flat objective (within 1 %), bandwidth growing with x: the smallest x wins; without the
    # tolerance the strict minimum (the largest x) does
    flat = {"phi_err_peak_deg": lambda X, Y: 0.2 + 1e-5 / X + 0 * Y, "alpha_err_peak_deg": lambda X, Y: 0 * X}
    land = _grid(X_GRID, Y_GRID, **flat, stiffness_per_s=lambda X, Y: 100 * X + Y,
                 tv_delta_deg=lambda X, Y: 41 + Y)
    gentle = select(land, _procedure(near=0.01, prefer=["stiffness_per_s"]))
    assert gentle.chosen.point == {"x": pytest.approx(0.01), "y": pytest.approx(-1.0)}
    assert gentle.n_near_optimal == 13 * 7
    strict = select(land, _procedure(near=0.0, prefer=["stiffness_per_s"]))
    assert strict.chosen.point["x"] == pytest.approx(1e4)


def test_estimation_noise_in_a_preferred_quantity_does_not_decide():
    # the bandwidth is the same up to the last digits (noise falling with x), the surface travel
    # grows with x: among equally good points the least travel (smallest x) wins, not the noise
    flat = {"phi_err_peak_deg": lambda X, Y: 0.3 + 0 * X, "alpha_err_peak_deg": lambda X, Y: 0 * X}
    land = _grid(X_GRID, Y_GRID, **flat, stiffness_per_s=lambda X, Y: 581.0 - 1e-9 * np.log10(X) + 0 * Y,
                 tv_delta_deg=lambda X, Y: 40 + np.log10(X) + 0.1 * Y)
    sel = select(land, _procedure(near=0.01, prefer=["stiffness_per_s", "tv_delta_deg"]))
    assert sel.chosen.point == {"x": pytest.approx(0.01), "y": pytest.approx(-1.0)}


def test_a_band_selects_within_it():
    land = _grid(X_GRID, Y_GRID, **BOWL, stiffness_per_s=lambda X, Y: 3.0 * X + 0 * Y)
    sel = select(land, _procedure(), extra=(band(300.0, 1.5),))  # 200 <= 3x <= 450: x = 100 only
    assert sel.chosen.point["x"] == pytest.approx(100.0) and sel.chosen.point["y"] == pytest.approx(0.5)


def test_no_feasible_point_is_a_clear_error():
    land = _grid(X_GRID, Y_GRID, **BOWL, tv_delta_deg=lambda X, Y: 100 + X)
    with pytest.raises(NoFeasiblePointError) as info:
        select(land, _procedure(Constraint(worst_of=["tv_delta_deg"], max=80.0)), what="toy")
    msg = str(info.value)
    assert msg.startswith("toy: no feasible point among 91 (91 completed)") and "\n" not in msg
    assert "x=0.01" in msg and "tv_delta_deg <= 80 (tv_delta_deg = 100)" in msg  # the least violating point
    none_done = _grid(X_GRID, Y_GRID, **BOWL, completed=lambda X, Y: np.zeros(X.shape, bool))
    with pytest.raises(NoFeasiblePointError, match="none of the 91 runs completed"):
        select(none_done, _procedure())


def test_landscape_from_an_xarray_dataset_equals_the_columns():
    xr = pytest.importorskip("xarray")
    X, Y = np.meshgrid(X_GRID, Y_GRID, indexing="ij")
    status = np.where(X > 1e3, "failed", "completed")
    ds = xr.Dataset({"phi_err_peak_deg": (("x", "y"), BOWL["phi_err_peak_deg"](X, Y)),
                     "alpha_err_peak_deg": (("x", "y"), 0.05 + 0 * X), "status": (("x", "y"), status)},
                    coords={"x": X_GRID, "y": Y_GRID})
    land = Landscape.from_dataset(ds)
    assert land.axes == ("x", "y") and land.shape == (13, 7)
    assert int(land.completed.sum()) == int((X <= 1e3).sum())
    sel = select(land, _procedure())
    assert sel.chosen.point == {"x": pytest.approx(10.0), "y": pytest.approx(0.5)}


# ------------------------------------------------------------------ the tuning file and the CLI

BASE = (CONFIGS / "fc1_vsc_nominal.yaml").resolve()


def _spec(body: str) -> str:
    return f"name: toy\nfixed: {{duration_s: 1.0}}\nlaws:\n{body}"


GOOD_LAW = f"  vsc:\n    base: {BASE}\n    free: {{controller.K: [2, 200]}}\n"

BAD_SPECS = {
    "unknown_top_key": (_spec(GOOD_LAW) + "objectiv: {worst_of: [phi_err_peak_deg]}\n",
                        "objectiv: unknown key"),
    "unknown_metric": (_spec(GOOD_LAW) + "objective: {worst_of: [phi_err_max_deg]}\n",
                       "objective.worst_of.0"),
    "no_bound": (_spec(GOOD_LAW) + "constraints: [{worst_of: [tv_delta_deg]}]\n", "give max, min or both"),
    "no_laws": ("name: toy\nlaws: {}\n", "laws: "),
    "unknown_config_key": (_spec(f"  vsc:\n    base: {BASE}\n    free: {{controller.Kx: [1, 2]}}\n"),
                           "laws.vsc.free.controller.Kx: unknown config key"),
    "bad_value": (_spec(f"  vsc:\n    base: {BASE}\n    free: {{controller.K: [-1, 2]}}\n"),
                  "laws.vsc.free.controller.K: value -1"),
    "bad_range": (_spec(f"  vsc:\n    base: {BASE}\n    free: {{controller.K: 1:10:log}}\n"),
                  "laws.vsc.free.controller.K: malformed range"),
    "missing_base": (_spec("  vsc:\n    base: nowhere.yaml\n    free: {controller.K: [1]}\n"),
                     "laws.vsc.base: base config not found"),
    "unknown_reference": (_spec(GOOD_LAW + "    match: {reference: avsc}\n"),
                          "laws.vsc.match.reference: unknown law 'avsc'"),
    "self_reference": (_spec(GOOD_LAW + "    match: {reference: vsc}\n"), "cannot be its own reference"),
    "vary_overlaps": (_spec(GOOD_LAW + "    match: {reference: vsc, vary: {controller.K: [1]}}\n"),
                      "match.vary: controller.K is already a free gain"),
    "small_factor": (_spec(GOOD_LAW + "    match: {reference: vsc, factor: 1.0}\n"), "match.factor"),
}


@pytest.mark.parametrize("case", sorted(BAD_SPECS))
def test_a_bad_tuning_file_is_one_line_exit_2_nothing_written(tmp_path, case):
    text, expected = BAD_SPECS[case]
    spec = write_yaml(tmp_path / "t.yaml", text)
    before = _files(tmp_path)
    r = _run("tune", spec, "--out", tmp_path / "out", "--configs-dir", tmp_path / "cfg", "-j", "1")
    assert r.exit_code == 2, r.output
    lines = r.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {spec}") and expected in lines[0], lines
    assert _files(tmp_path) == before


@pytest.mark.parametrize(("args", "expected"), [
    ((BASE,), "--over: give the free gains"),
    ((BASE, "--grid"), "--over: give the free gains"),
    ((BASE, "--over", "controller.K"), "--over: expected KEY=VALUES"),
    ((BASE, "--grid", "--over", "controller.Kx=1,2"), "--over: controller.Kx: unknown config key"),
    ((BASE, "--over", "controller.Kx=1:2"), "--over: controller.Kx: unknown config key"),
    ((BASE, "--over", "controller.K=1,2"), "--over: controller.K: the protocol searches a log range"),
    ((BASE, "--over", "controller.K=1:10:log:4"), "a grid of values is the grid procedure: add --grid"),
    ((BASE, "--over", "controller.K=10:1"), "0 < LOW < HIGH"),
    ((BASE, "--over", "controller.K=1:10", "--budget", "3"), "power of two"),
    ((BASE, "--over", "controller.K=1:10", "--draws", "2"), "the draws are a campaign's"),
    ((BASE, "--grid", "--over", "controller.K=1,2", "--budget", "4"), "--budget: only with a config and the "
     "protocol (not with --grid)"),
    ((BASE, "--grid", "--over", "controller.K=1,2", "--over", "controller.K=3"),
     "--over: controller.K: given twice"),
    ((ROOT / "campaigns" / "fc1_tuning.yaml", "--over", "controller.K=1,2"), "--over: only with a config"),
    ((ROOT / "campaigns" / "fc1_tuning.yaml", "--grid"), "--grid: only with a config"),
    ((ROOT / "campaigns" / "fc1_protocol.yaml", "--seed", "3"), "--seed: only with a config"),
    ((ROOT / "campaigns" / "fc1_robustness.yaml",), "neither a tuning file"),
    (("nowhere.yaml",), "nowhere.yaml"),
    ((), "give a tuning file"),
    (("--check", BASE), "--check: takes no TARGET"),
])
def test_bad_options_are_one_line_exit_2(tmp_path, args, expected):
    r = _run("tune", *args, "--out", tmp_path / "out", "--configs-dir", tmp_path / "cfg")
    assert r.exit_code == 2, r.output
    assert len(r.output.strip().splitlines()) == 1 and expected in r.output, r.output
    assert _files(tmp_path) == []


def test_the_shipped_procedure_is_the_default_one():
    """``rcsim tune CONFIG --grid --over ...`` applies the shipped tuning file's procedure."""
    spec = read_tuning(ROOT / "campaigns" / "fc1_tuning.yaml")
    assert spec.procedure() == Procedure()
    assert set(spec.laws) == {"avsc", "adaptive", "vsc_nominal", "adaptive_inverse"}


# ------------------------------------------------------------------ end to end (1 s runs)

def test_a_tiny_tuning_end_to_end(tmp_path):
    """The grid procedure through the CLI: sweeps, selection, report, landscapes, tuned configs.
    Slow (about 4 s): three sweeps of 1 s runs and three landscape figures, the smallest tuning
    file with a matched law."""
    base = write_yaml(tmp_path / "vsc.yaml", BASE.read_text())
    ref = write_yaml(tmp_path / "avsc.yaml", (CONFIGS / "fc1_avsc.yaml").read_text())
    spec = write_yaml(tmp_path / "tune.yaml", f"""\
name: toy
fixed: {{duration_s: 1.0}}
laws:
  vsc:
    base: {base.name}
    free: {{controller.K: [2, 200], controller.eps_radps: [0.5, 0.9]}}
    match: {{reference: avsc, factor: 5.0, vary: {{controller.C2: [20, 2000]}}}}
  avsc:
    base: {ref.name}
    free: {{controller.K: [2]}}
""")
    out, cfg = tmp_path / "out", tmp_path / "cfg"
    r = _run("tune", spec, "--out", out, "--configs-dir", cfg, "-j", "1")
    assert r.exit_code == 0, r.output
    for name in ("report.md", "report.json", "tuned.json", "sweep_vsc.h5", "sweep_vsc_matched.h5",
                 "sweep_avsc.h5", "landscape_vsc.png", "landscape_avsc.png", "landscapes.png"):
        assert (out / name).is_file(), name
    report = json.loads((out / "report.json").read_text())
    vsc = report["laws"]["vsc"]
    assert vsc["points"] == 4 and read_sweep(out / "sweep_vsc.h5").shape == (2, 2)
    # the choice follows from the stored sweep file alone (pure selection on its labelled arrays)
    again = select(Landscape.from_dataset(read_sweep(out / "sweep_vsc.h5").to_xarray()), Procedure())
    assert again.chosen.point == vsc["chosen"]["gains"]
    # with K = 200 the 1 s tracking error is far smaller than with K = 2 (docs/baselines.md: K/eps adds to C2)
    assert vsc["chosen"]["gains"]["controller.K"] == 200
    tuned = yaml.safe_load((cfg / "vsc_tuned.yaml").read_text())
    assert tuned["controller"]["K"] == [200, 200, 200] and tuned["duration_s"] == 1.0
    header = (cfg / "vsc_tuned.yaml").read_text().split("\ndescription")[0]
    assert "rcsim tune" in header and "Command: rcsim tune" in header and "Date: " in header
    # the matched choice lies in its band around the reference's bandwidth
    m = vsc["matched"]
    lo, hi = m["band_per_s"]
    assert m["reference_stiffness_per_s"] == report["laws"]["avsc"]["chosen"]["values"]["stiffness_per_s"]
    assert lo <= m["selection"]["chosen"]["values"]["stiffness_per_s"] <= hi
    assert (cfg / "vsc_matched.yaml").is_file() and (cfg / "avsc_tuned.yaml").is_file()
    # the tuned configs reproduce the sweep points they were chosen from
    assert drifts(read_expected(out / "tuned.json"), cfg) == []
    # a second tuning refuses to overwrite; nothing changes
    before = {p: p.stat().st_mtime_ns for p in out.iterdir()}
    r2 = _run("tune", spec, "--out", out, "--configs-dir", cfg, "-j", "1")
    assert r2.exit_code == 2 and "--force" in r2.output
    assert {p: p.stat().st_mtime_ns for p in out.iterdir()} == before


def test_one_config_over_its_gains(tmp_path):
    base = write_yaml(tmp_path / "vsc.yaml", BASE.read_text())
    r = _run("tune", base, "--grid", "--over", "controller.K=2,200", "--set", "duration_s=1.0", "--out",
             tmp_path / "o", "-j", "1")
    assert r.exit_code == 0, r.output
    assert load_config(tmp_path / "o" / "vsc_tuned.yaml").controller.K == [200.0] * 3  # in the output
    assert "--grid --over controller.K=2,200" in (tmp_path / "o" / "vsc_tuned.yaml").read_text()
    assert not (tmp_path / "vsc_tuned.yaml").exists()


def test_no_feasible_point_exits_1_and_keeps_the_sweep(tmp_path):
    base = write_yaml(tmp_path / "vsc.yaml", BASE.read_text())
    spec = write_yaml(tmp_path / "t.yaml", """\
fixed: {duration_s: 1.0}
constraints: [{worst_of: [tv_delta_deg], max: 0.001}]
laws:
  vsc: {base: vsc.yaml, free: {controller.K: [2, 20]}}
""")
    r = _run("tune", spec, "--out", tmp_path / "o", "--configs-dir", tmp_path / "c", "-j", "1")
    assert r.exit_code == 1, r.output
    assert "vsc: no feasible point among 2 (2 completed)" in r.output
    assert (tmp_path / "o" / "sweep_vsc.h5").is_file() and not (tmp_path / "c").exists()
    assert base.is_file()


# ------------------------------------------------------------------ the stiffness a sweep records

def test_a_sweep_records_the_single_runs_stiffness():
    """The largest |eigenvalue| of the closed loop's Jacobian at t = 0: AD's Jacobian against
    central differences of the vector field."""
    from laws_helpers import rhs

    from rcsim.sim.linear import stiffness

    cfg = load_config(CONFIGS / "fc1_avsc.yaml").with_updates({"duration_s": 0.5})
    rec = run_point(0, cfg)
    case = build_case(cfg)
    assert rec.stiffness_per_s == stiffness(case)
    y0, n = case.y0, case.y0.size
    fd = np.column_stack([(rhs(y0 + h * e, case) - rhs(y0 - h * e, case)) / (2 * h)
                          for e, h in ((np.eye(n)[k], 1e-6) for k in range(n))])
    assert rec.stiffness_per_s == pytest.approx(np.max(np.abs(np.linalg.eigvals(fd))), rel=1e-6)
    assert rec.stiffness_per_s == pytest.approx(6707.5, rel=1e-4)  # the Fig. 2 q-channel z2 loop
    assert RunRecord.from_json(rec.to_json()).stiffness_per_s == rec.stiffness_per_s
    old = json.loads(rec.to_json())
    del old["stiffness_per_s"]  # a journal line written before the column existed
    assert math.isnan(RunRecord.from_json(json.dumps(old)).stiffness_per_s)


# ------------------------------------------------------------------ --check: the shipped tuned configs

def test_the_shipped_tuned_configs_reproduce_their_recorded_metrics():
    """``rcsim/data/tuned.json`` holds what the tuning's sweep measured at each chosen grid
    point; rerunning the config file the tuning wrote must give the same numbers."""
    expected = read_expected(expected_tuned_path())
    assert (expected["rtol"], expected["atol"]) == (EXPECTED_RTOL, EXPECTED_ATOL) == (
        engine.EXPECTED_RTOL, engine.EXPECTED_ATOL)
    names = set(expected["configs"])
    assert {"fc1_vsc_nominal_tuned.yaml", "fc1_adaptive_inverse_tuned.yaml", "fc1_avsc_tuned.yaml",
            "fc1_adaptive_gamma2_1_tuned.yaml"} <= names
    # and the comparison protocol's choices (campaigns/fc1_protocol.yaml), under the cap and without
    assert {"fc1_avsc_protocol.yaml", "fc1_avsc_protocol_uncapped.yaml",
            "fc1_vsc_nominal_protocol_uncapped.yaml", "fc1_adaptive_inverse_protocol_uncapped.yaml"} <= names
    for name in names:
        text = (CONFIGS / name).read_text()
        first = "# Chosen by the comparison protocol" if "_protocol" in name else "# Tuned by rcsim tune"
        assert text.startswith(first) and "Command: rcsim tune" in text, name
    assert check_tuned() == []


def test_updating_the_expected_file_merges_by_config(tmp_path):
    """``--update-expected`` replaces the entries of the configs a tuning wrote and keeps the
    others, each with the command that made it."""
    shipped = read_expected(expected_tuned_path())
    target = tmp_path / "expected.json"
    target.write_text(json.dumps(shipped))
    name = "fc1_avsc_protocol.yaml"
    new = {"rtol": EXPECTED_RTOL, "atol": EXPECTED_ATOL, "command": "rcsim tune x.yaml", "created": "now",
           "configs": {name: {**shipped["configs"][name], "objective": 1.0},
                       "extra.yaml": {"law": "avsc", "metrics": {}}}}
    (tmp_path / "tuned.json").write_text(json.dumps(new))
    update_expected(tmp_path / "tuned.json", target)
    merged = read_expected(target)["configs"]
    assert set(merged) == set(shipped["configs"]) | {"extra.yaml"}
    assert merged[name]["objective"] == 1.0 and merged[name]["command"] == "rcsim tune x.yaml"
    kept = "fc1_avsc_tuned.yaml"
    assert merged[kept]["metrics"] == shipped["configs"][kept]["metrics"]
    assert merged[kept]["command"] == shipped["configs"][kept]["command"]


def test_check_reports_a_drift_with_exit_1(tmp_path):
    data = read_expected(expected_tuned_path())
    name = "fc1_vsc_nominal_tuned.yaml"
    data["configs"] = {name: data["configs"][name]}
    data["configs"][name]["metrics"]["tv_delta_deg"] *= 1.001
    bad = tmp_path / "tuned.json"
    bad.write_text(json.dumps(data))
    r = _run("tune", "--check", "--expected", bad)
    assert r.exit_code == 1 and f"drift: {name}.tv_delta_deg" in r.output, r.output


def test_the_tuned_campaign_extends_the_untuned_one():
    """``fc1_robustness_tuned.yaml`` is ``fc1_robustness.yaml`` with the tuned laws added: the same
    draws, success criterion and untuned configs, so its untuned rows reproduce the original."""
    from rcsim.experiments.campaign import load_campaign

    old, new = (load_campaign(ROOT / "campaigns" / f)
                for f in ("fc1_robustness.yaml", "fc1_robustness_tuned.yaml"))
    same = ("seed", "draws", "fixed", "scatter", "sign_flips", "success")
    assert {k: getattr(old.campaign, k) for k in same} == {k: getattr(new.campaign, k) for k in same}
    assert old.draws == new.draws
    renamed = {"adaptive": "adaptive_paper", "avsc": "avsc_paper",
               "adaptive_inverse": "adaptive_inverse_untuned", "vsc_nominal": "vsc_nominal_untuned"}
    for label, path in old.campaign.controllers.items():
        assert Path(new.campaign.controllers[renamed[label]]) == Path(path)
    for label, path in new.campaign.controllers.items():
        tuned = path.endswith(("_tuned.yaml", "_matched.yaml")) or "_protocol" in Path(path).stem
        assert label.endswith(("_paper", "_untuned")) or tuned, label
