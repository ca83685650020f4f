"""Sweeps: planning and validation, agreement with single runs, failures, resume, executors, plots."""

from __future__ import annotations

import math
from pathlib import Path

import h5py
import numpy as np
import pytest
import yaml
from conftest import CONFIGS, write_yaml
from hypothesis import given
from hypothesis import strategies as st

import rcsim
from rcsim.base.errors import ResultFileError, SweepError
from rcsim.experiments.executors import ExecutorError, LocalExecutor, limit_blas_threads, make_executor
from rcsim.experiments.sweeps.engine import run_point, run_sweep
from rcsim.experiments.sweeps.journal import partial_dir
from rcsim.experiments.sweeps.plan import gamma_plan, load_spec
from rcsim.experiments.sweeps.values import axis_label, parse_values
from rcsim.io.config import load_config, validate_config
from rcsim.io.result import Status
from rcsim.io.store import write_result
from rcsim.io.sweep_file import FORMAT, is_sweep_file, read_sweep
from rcsim.plotting.sweeps import plot_sweep
from rcsim.sim.case import build_case
from rcsim.sim.metrics import METRICS, metrics
from rcsim.sim.simulate import simulate

AVSC = CONFIGS / "fc1_avsc.yaml"
ADAPTIVE = CONFIGS / "fc1_adaptive.yaml"

# Issue 5's agreement with single runs at tight tolerances: 1e-3 deg (deg/s) for angles and
# rates, 0.1 % for the efforts; times to reach are sampled on the output grid, so one sample.
TIGHT = {"solver.rtol": 1e-11, "solver.atol": 1e-13}
ABS_TOL_DEG = 1e-3
REL_TOL_EFFORT = 1e-3
EFFORTS = ("effort_deg2s", "tv_delta_deg")
# The sweep runs each config at its own tolerances; these meet the bounds above (the shipped
# default rtol 1e-7 misses them by up to ~6e-3 deg at gamma 0.1: see docs/sweeps.md).
ACCURATE = "  solver.rtol: 1.0e-9\n  solver.atol: 1.0e-11\n"


def spec(tmp_path: Path, body: str, base: Path = AVSC, name: str = "sweep.yaml") -> Path:
    return write_yaml(tmp_path / name, f"base: {base}\n{body}")


def same(a: float, b: float) -> bool:
    return a == b or (math.isnan(a) and math.isnan(b))


def assert_close_to_tight(sweep_metrics: dict, cfg, dt: float) -> None:
    tight = metrics(simulate(build_case(cfg.with_updates(TIGHT))))
    for k in METRICS:
        a, b = sweep_metrics[k], tight[k]
        assert math.isfinite(a) and math.isfinite(b), (k, a, b)
        if k in EFFORTS:
            assert abs(a - b) <= REL_TOL_EFFORT * abs(b), (k, a, b)
        elif k.endswith("_s"):
            assert abs(a - b) <= dt * 1.001, (k, a, b)
        else:
            assert abs(a - b) <= ABS_TOL_DEG, (k, a, b)


def h5_content(path: Path, skip=("wall_s", "integration_s", "build_s", "created")) -> dict:
    """Every dataset and attribute of an HDF5 file but timings and creation stamps."""
    out: dict = {}

    def attrs(name, obj):
        for k, v in obj.attrs.items():
            if k == "DIMENSION_LIST":  # object references differ between files: compare the scales' names
                v = np.array([[scale.name for scale in dim.values()] for dim in obj.dims], dtype=object)
            if k not in skip and k != "REFERENCE_LIST":  # REFERENCE_LIST: the inverse of DIMENSION_LIST
                out[f"{name}@{k}"] = v

    def visit(name, obj):
        attrs(name, obj)
        if isinstance(obj, h5py.Dataset) and name.rsplit("/", 1)[-1] not in skip:
            out[name] = obj[()]

    with h5py.File(path, "r") as f:
        attrs("/", f)
        f.visititems(visit)
    return out


def assert_same_content(a: Path, b: Path) -> None:
    ca, cb = h5_content(a), h5_content(b)
    assert sorted(ca) == sorted(cb)
    for k in ca:
        va, vb = np.asarray(ca[k]), np.asarray(cb[k])
        assert va.shape == vb.shape and va.dtype.kind == vb.dtype.kind, k
        if va.dtype.kind == "f":
            np.testing.assert_array_equal(va, vb, err_msg=k)  # NaN == NaN here
        else:
            assert np.array_equal(va, vb), k


# --------------------------------------------------------------------------- values, labels


def test_parse_values_ranges_lists_and_single_values():
    v, s = parse_values("0.1:100:log:4")
    assert s == "log" and v[0] == 0.1 and v[-1] == 100.0 and len(v) == 4
    np.testing.assert_allclose(np.diff(np.log10(v)), 1.0, rtol=1e-12)
    assert parse_values("1:2:lin:3") == ((1.0, 1.5, 2.0), "lin")
    assert parse_values("0.1, 1,10") == ((0.1, 1.0, 10.0), "list")
    assert parse_values("0.5") == ((0.5,), "list")
    assert parse_values("2:2:lin:1") == ((2.0,), "lin")


@pytest.mark.parametrize("text, reason", [
    ("0.1:100:log:0", "empty range"),
    ("0.1:100:log", "malformed range"),
    ("0.1:100:cubic:4", "malformed range"),
    ("a:100:lin:4", "malformed range"),
    ("0:100:log:4", "needs start and stop > 0"),
    ("1:10:lin:1", "one value for two ends"),  # both ends included cannot hold: it gave [1]
    ("1,,2", "empty item"),
    ("1,x", "malformed list"),
    ("", "empty"),
])
def test_parse_values_rejects(text, reason):
    with pytest.raises(ValueError, match=reason):
        parse_values(text)


@given(st.floats(-1e3, 1e3), st.floats(-1e3, 1e3), st.integers(2, 50))
def test_lin_ranges_have_n_values_and_exact_endpoints(start, stop, n):
    v, _ = parse_values(f"{start!r}:{stop!r}:lin:{n}")
    assert len(v) == n and v[0] == start and v[-1] == stop


def test_axis_labels_use_the_papers_gamma_numbering():
    assert axis_label("controller.gamma[0]") == "gamma1"
    assert axis_label("controller.gamma[2]") == "gamma3"
    assert axis_label("controller.C1") == "C1"
    assert axis_label("controller.K[1]") == "K[1]"


# ---------------------------------------------------------------------------------- planning


def test_grid_plan_is_the_cartesian_product_first_key_slowest(tmp_path):
    plan = load_spec(spec(tmp_path, "vary:\n  controller.gamma[0]: 0.5:5:log:3\n  controller.C1: [5, 10]\n"))
    assert plan.shape == (3, 2) and plan.n_runs == 6
    for i, cfg in enumerate(plan.configs):
        a, b = np.unravel_index(i, plan.shape)
        assert cfg.controller.gamma[0] == plan.axes[0].values[a]
        assert plan.axes[1].values[b] == cfg.controller.C1
        assert cfg.controller.gamma[1:] == load_config(AVSC).controller.gamma[1:]


def test_zip_plan_pairs_values(tmp_path):
    plan = load_spec(spec(tmp_path, "mode: zip\nvary:\n  controller.C1: [5, 10]\n"
                               "  controller.C2: [20, 40]\n"))
    assert plan.shape == (2,)
    assert [(c.controller.C1, c.controller.C2) for c in plan.configs] == [(5.0, 20.0), (10.0, 40.0)]


def test_gamma_plan_keeps_omitted_gammas_and_fixes_single_values():
    plan = gamma_plan(ADAPTIVE, {1: "0.5,2", 2: "1", 3: None})
    assert plan.shape == (2, 1)
    assert [c.controller.gamma for c in plan.configs] == [[0.5, 1.0, 0.2], [2.0, 1.0, 0.2]]


BAD_SPECS = {
    "unknown_key": ("vary:\n  controller.gammma[0]: [1, 2]\n", "vary.controller.gammma[0]",
                    "unknown config key"),
    "unknown_top_key": ("modee: grid\nvary:\n  controller.C1: [1]\n", "modee", "unknown key"),
    "empty_range": ("vary:\n  controller.gamma[0]: 0.1:10:log:0\n", "vary.controller.gamma[0]",
                    "empty range"),
    "empty_list": ("vary:\n  controller.gamma[0]: []\n", "vary.controller.gamma[0]", "empty list"),
    "negative_gamma": ("vary:\n  controller.gamma[1]: [0.5, -1.0]\n", "vary.controller.gamma[1]",
                       "value -1.0: Input should be greater than 0"),
    "malformed_range": ("vary:\n  controller.gamma[0]: 0.1:10:log\n", "vary.controller.gamma[0]",
                        "malformed range"),
    "index_out_of_range": ("vary:\n  controller.gamma[3]: [1]\n", "vary.controller.gamma[3]", "out of range"),
    "nothing_to_vary": ("vary: {}\n", "vary", "nothing to vary"),
    "zip_unequal": ("mode: zip\nvary:\n  controller.C1: [1, 2]\n  controller.C2: [1]\n", "vary",
                    "equally many values"),
    "bad_fixed": ("fixed:\n  solver.rtol: -1\nvary:\n  controller.C1: [1]\n", "fixed.solver.rtol",
                  "greater than 0"),
    "histories_out_of_range": ("vary:\n  controller.C1: [1, 2]\nsave_histories: [2]\n", "save_histories",
                               "out of range"),
    # the name names results/sweep_<name>.h5: '../../x' wrote outside results/
    "name_a_path": ("name: ../../escape\nvary:\n  controller.C1: [1, 2]\n", "name", "plain name"),
    "name_a_dir": ("name: a/b\nvary:\n  controller.C1: [1, 2]\n", "name", "plain name"),
}


@pytest.mark.parametrize("case", sorted(BAD_SPECS))
def test_bad_specs_fail_before_any_run_naming_file_and_key(tmp_path, case, monkeypatch):
    body, key, reason = BAD_SPECS[case]
    path = spec(tmp_path, body)
    monkeypatch.setattr("rcsim.experiments.sweeps.engine.simulate", lambda case: pytest.fail("a run started"))
    with pytest.raises(SweepError) as exc:
        load_spec(path)
    assert str(exc.value).startswith(f"{path}: {key}: ") and reason in str(exc.value)
    assert "\n" not in str(exc.value)


def test_missing_base_config_is_named(tmp_path):
    path = spec(tmp_path, "vary:\n  controller.C1: [1]\n", base=Path("nowhere.yaml"))
    with pytest.raises(SweepError, match=r"sweep.yaml: base: base config not found: .*nowhere.yaml"):
        load_spec(path)


def test_base_config_is_relative_to_the_spec(tmp_path):
    (tmp_path / "cfg").mkdir()
    (tmp_path / "cfg" / "b.yaml").write_text(AVSC.read_text())
    (tmp_path / "sweeps").mkdir()
    path = write_yaml(tmp_path / "sweeps" / "s.yaml", "base: ../cfg/b.yaml\nvary:\n  controller.C1: 2\n")
    plan = load_spec(path)
    assert plan.base.name == "b" and plan.name == "s"


def test_gamma_plan_errors_name_the_option():
    with pytest.raises(SweepError, match=r"^--gamma2: controller.gamma\[1\]: value -0.5: .*greater than 0"):
        gamma_plan(AVSC, {1: "1", 2: "-0.5", 3: None})
    with pytest.raises(SweepError, match="at least one of --gamma1"):
        gamma_plan(AVSC, {1: None, 2: None, 3: None})
    with pytest.raises(SweepError, match="law open_loop has no gamma"):
        gamma_plan(CONFIGS / "fc1_open_loop.yaml", {1: "1", 2: None, 3: None})


# ----------------------------------------------------------------------- agreement with runs


def test_gamma_sweep_reproduces_single_runs(tmp_path):
    """A 3 x 2 gamma sweep on two worker processes: every run equals running its config alone
    (bit for bit), and each is within the issue's bounds of a tight-tolerance single run."""
    # A quick 90 deg roll, so that both times to reach fall inside the 3 s.
    plan = load_spec(spec(tmp_path, "fixed:\n  duration_s: 3.0\n  targets.phi_star_deg: 90.0\n"
                          "  targets.lambda_r: 4.0\n" + ACCURATE + "vary:\n"
                          "  controller.gamma[0]: 0.1:10:log:3\n  controller.gamma[1]: [0.5, 5.0]\n"))
    out = run_sweep(plan, tmp_path / "s.h5", executor=LocalExecutor(2))
    sf = read_sweep(out.path)
    assert sf.shape == (3, 2) and sf.n_runs == 6 and sf.attrs["format"] == FORMAT
    assert validate_config(yaml.safe_load(sf.attrs["base_config"])) == plan.base
    assert yaml.safe_load(sf.attrs["spec"])["vary"]["controller.gamma[0]"] == "0.1:10:log:3"
    dt = plan.base.solver.output_dt_s
    for i, cfg in enumerate(plan.configs):
        assert sf.params["controller.gamma[0]"][i] == cfg.controller.gamma[0]
        assert sf.params["controller.gamma[1]"][i] == cfg.controller.gamma[1]
        alone = metrics(simulate(build_case(cfg)))
        stored = {k: float(sf.metrics[k][i]) for k in METRICS}
        assert all(same(stored[k], alone[k]) for k in METRICS), (stored, alone)
        assert sf.runs["status"][i] == "completed"
        assert_close_to_tight(stored, cfg, dt)


def test_failing_and_region_leaving_runs_are_recorded_and_the_sweep_goes_on(tmp_path):
    plan = load_spec(spec(tmp_path, "mode: zip\nfixed:\n  duration_s: 2.0\n  controller.gamma: [1, 1, 1]\n"
                          "vary:\n  solver.max_steps: [5000000, 10, 5000000]\n"
                          "  region.theta_max_deg: [85.0, 85.0, 0.5]\n"))
    out = run_sweep(plan, tmp_path / "s.h5", executor=LocalExecutor(1))
    sf = read_sweep(out.path)
    assert list(sf.runs["status"]) == ["completed", "failed", "left_region"]
    assert "max_steps" in sf.runs["status_detail"][1] and "theta" in sf.runs["status_detail"][2]
    assert out.count(Status.FAILED) == 1 and out.count(Status.LEFT_REGION) == 1


def test_an_exception_in_one_run_is_recorded_as_failed(tmp_path, monkeypatch):
    import rcsim.experiments.sweeps.engine as sweep_mod

    plan = load_spec(spec(tmp_path, "fixed:\n  duration_s: 1.0\nvary:\n  controller.gamma[0]: [1, 2, 3]\n"))
    real = sweep_mod.simulate

    def flaky(case):
        if case.config.controller.gamma[0] == 2:
            raise ZeroDivisionError("injected")
        return real(case)

    monkeypatch.setattr(sweep_mod, "simulate", flaky)
    out = run_sweep(plan, tmp_path / "s.h5", executor=LocalExecutor(1))
    sf = read_sweep(out.path)
    assert list(sf.runs["status"]) == ["completed", "failed", "completed"]
    assert sf.runs["status_detail"][1] == "ZeroDivisionError: injected"
    assert all(math.isnan(sf.metrics[k][1]) for k in METRICS)
    assert not math.isnan(sf.metrics["beta_peak_abs_deg"][2])


def test_run_point_keeps_histories_only_on_request():
    cfg = load_config(ADAPTIVE).with_updates({"duration_s": 0.5})
    assert run_point(0, cfg).result is None
    kept = run_point(3, cfg, keep_history=True)
    assert kept.index == 3 and kept.result is not None and kept.result.t[-1] == pytest.approx(0.5)


# ------------------------------------------------------------------------------ resume, output

FAST = "fixed:\n  duration_s: 1.0\nvary:\n  controller.gamma[0]: [1, 2, 4]\n  controller.gamma[1]: [1, 3]\n"


class Interrupt(KeyboardInterrupt):
    pass


def interrupt_after(k: int):
    def progress(p):
        if p.done >= k:
            raise Interrupt

    return progress


@pytest.mark.parametrize("where,make", [("s.h5.partial", "file"), ("s.h5.partial/journal.jsonl", "dir"),
                                        ("s.h5.lock", "dir")])
def test_a_sweeps_scratch_paths_of_the_wrong_kind_are_one_line_errors(tmp_path, where, make):
    """A file where the journal's directory goes, a directory where the journal or the lock file
    goes: tracebacks (NotADirectoryError, IsADirectoryError) before; now one line naming it,
    before any run, the path left as it was."""
    from rcsim.base.errors import InputError

    plan = load_spec(spec(tmp_path, FAST, base=ADAPTIVE))
    path = tmp_path / where
    if make == "file":
        path.write_text("mine")
    else:
        path.mkdir(parents=True)
    with pytest.raises(InputError, match="move it away") as exc:
        run_sweep(plan, tmp_path / "s.h5", executor=LocalExecutor(1), resume=True)
    assert str(exc.value).startswith(str(path)) and "\n" not in str(exc.value)
    assert (path.read_text() == "mine") if make == "file" else path.is_dir()
    assert not (tmp_path / "s.h5").exists()


def test_local_workers_are_bounded_by_the_cores():
    """-j had no upper bound: -j 1000 forked a thousand processes for a 2-run sweep (24 s)."""
    from rcsim.experiments.executors import WORKERS_PER_CORE, available_cores

    most = WORKERS_PER_CORE * available_cores()
    assert LocalExecutor(most).workers == most
    with pytest.raises(ExecutorError, match=f"at most {most} on this machine"):
        LocalExecutor(most + 1)


def test_resume_after_an_interrupt_equals_an_uninterrupted_sweep(tmp_path):
    plan = load_spec(spec(tmp_path, FAST + "save_histories: [0, 5]\n", base=ADAPTIVE))
    whole = run_sweep(plan, tmp_path / "whole.h5", executor=LocalExecutor(1)).path
    target = tmp_path / "resumed.h5"
    with pytest.raises(Interrupt):
        run_sweep(plan, target, executor=LocalExecutor(1), progress=interrupt_after(2))
    assert not target.exists() and partial_dir(target).exists()
    # A crash mid-write leaves half a line: it is dropped and that run redone.
    with open(partial_dir(target) / "journal.jsonl", "a") as f:
        f.write('{"index": 4, "status": "comp')
    with pytest.raises(SweepError, match="--resume"):
        run_sweep(plan, target, executor=LocalExecutor(1))
    out = run_sweep(plan, target, executor=LocalExecutor(1), resume=True)
    assert (out.resumed, out.ran) == (2, 4)
    assert not partial_dir(target).exists()
    assert_same_content(whole, target)
    assert read_sweep(target).histories == (0, 5)
    again = run_sweep(plan, target, resume=True)
    assert again.already_complete and again.ran == 0


def test_resume_refuses_a_journal_of_another_sweep(tmp_path):
    plan = load_spec(spec(tmp_path, FAST, base=ADAPTIVE))
    target = tmp_path / "s.h5"
    with pytest.raises(Interrupt):
        run_sweep(plan, target, executor=LocalExecutor(1), progress=interrupt_after(1))
    other = load_spec(spec(tmp_path, FAST.replace("[1, 3]", "[1, 5]"), base=ADAPTIVE, name="other.yaml"))
    with pytest.raises(SweepError, match="different sweep"):
        run_sweep(other, target, executor=LocalExecutor(1), resume=True)
    # --resume --force: this sweep's own journal is continued, another's replaced (it was refused)
    run_sweep(other, target, executor=LocalExecutor(1), resume=True, force=True)
    assert read_sweep(target).params["controller.gamma[1]"].max() == 5.0


def test_the_fingerprint_covers_every_runs_config_and_its_parameter_file(tmp_path):
    """A resume reuses a journal or a finished file only for the same runs. The fingerprint
    hashed the base config and the axes: a campaign's second controller, a protocol's Sobol
    points (its axes are indices) and a parameter file's contents could change unseen, and the
    old results came back as the new ones (a campaign whose nominal VSC went from K = 2 to 5,000
    reported the K = 2 runs). Now every run's config and the parameter files' contents count,
    and a finished file of another sweep is refused, not returned."""
    from rcsim.experiments.sweeps.plan import Axis, Plan, points_of

    base = load_config(CONFIGS / "fc1_avsc.yaml")
    axes = (Axis("point", (0, 1), "list"),)

    def plan(configs):
        return Plan.build(name="p", description="", source="s", base_path=CONFIGS / "fc1_avsc.yaml",
                          base=base, spec=base, mode="grid", axes=axes, points=points_of(axes, "grid"),
                          configs=configs)

    same = plan([base, base.with_updates({"controller.C1": 4.0})])
    assert same.fingerprint == plan([base, base.with_updates({"controller.C1": 4.0})]).fingerprint
    assert same.fingerprint != plan([base, base.with_updates({"controller.C1": 5.0})]).fingerprint
    data = tmp_path / "air.yaml"
    data.write_text((Path(rcsim.__file__).parent / "data" / "fc1.yaml").read_text())
    on_file = base.with_updates({"flight_condition": None, "parameter_file": str(data)})
    before = plan([on_file, on_file]).fingerprint
    data.write_text(data.read_text().replace("l_p: -3.933", "l_p: -4.0", 1))
    assert "l_p: -4.0" in data.read_text()
    assert plan([on_file, on_file]).fingerprint != before
    # a finished file of another sweep is refused on --resume, kept, and replaced with --force
    first = load_spec(spec(tmp_path, FAST, base=ADAPTIVE))
    target = run_sweep(first, tmp_path / "s.h5", executor=LocalExecutor(1)).path
    other = load_spec(spec(tmp_path, FAST.replace("[1, 3]", "[1, 5]"), base=ADAPTIVE, name="other.yaml"))
    with pytest.raises(SweepError, match="holds a different sweep"):
        run_sweep(other, target, executor=LocalExecutor(1), resume=True)
    assert read_sweep(target).params["controller.gamma[1]"].max() == 3.0


def test_existing_output_is_not_overwritten_without_force(tmp_path):
    plan = load_spec(spec(tmp_path, "fixed:\n  duration_s: 0.5\nvary:\n  controller.C1: [4]\n",
                          base=ADAPTIVE))
    target = tmp_path / "s.h5"
    target.write_bytes(b"precious")
    with pytest.raises(FileExistsError, match="exists; not overwritten"):
        run_sweep(plan, target, executor=LocalExecutor(1))
    assert target.read_bytes() == b"precious" and not partial_dir(target).exists()
    run_sweep(plan, target, executor=LocalExecutor(1), force=True)
    assert is_sweep_file(target)


# --------------------------------------------------------------------------------- executors


def test_dask_executor_matches_the_local_one(tmp_path):
    distributed = pytest.importorskip("distributed")
    from rcsim.experiments.executors import DaskExecutor

    plan = load_spec(spec(tmp_path, FAST, base=ADAPTIVE))
    local = run_sweep(plan, tmp_path / "local.h5", executor=LocalExecutor(2)).path
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                                  dashboard_address=None) as cluster:
        remote = run_sweep(plan, tmp_path / "dask.h5",
                           executor=DaskExecutor(scheduler=cluster.scheduler_address)).path
    assert_same_content(local, remote)


def test_an_executor_that_cannot_start_leaves_nothing_behind(tmp_path):
    class Unreachable:
        workers = 1

        def __enter__(self):
            raise ExecutorError("--scheduler", None, "cannot connect")

        def __exit__(self, *exc):
            return None

    plan = load_spec(spec(tmp_path, "fixed:\n  duration_s: 0.5\nvary:\n  controller.C1: [4]\n",
                          base=ADAPTIVE))
    with pytest.raises(ExecutorError):
        run_sweep(plan, tmp_path / "s.h5", executor=Unreachable())
    assert not (tmp_path / "s.h5").exists() and not partial_dir(tmp_path / "s.h5").exists()


def test_make_executor_rejects_bad_choices():
    with pytest.raises(ExecutorError, match="unknown executor"):
        make_executor("slurm")
    with pytest.raises(ExecutorError, match="only with --executor dask"):
        make_executor("local", scheduler="tcp://x:1")
    with pytest.raises(ExecutorError, match="at least 1"):
        LocalExecutor(0)
    assert limit_blas_threads(1) >= 0


# ------------------------------------------------------------------------------------ plots


@pytest.fixture(scope="module")
def sweep_files(tmp_path_factory):
    d = tmp_path_factory.mktemp("sweeps")
    varies = {
        "one": "  controller.gamma[1]: 1:100:log:3\n",
        "two": "  controller.gamma[0]: [1, 2]\n  controller.gamma[1]: 1:100:log:3\n",
        "three": "  controller.gamma[0]: [1, 2]\n  controller.gamma[1]: [1, 10]\n"
                 "  controller.gamma[2]: [0.2, 0.4]\n",
    }
    files = {}
    for name, vary in varies.items():
        path = spec(d, "fixed:\n  duration_s: 0.5\nvary:\n" + vary, base=ADAPTIVE, name=f"{name}.yaml")
        plan = load_spec(path)
        files[name] = run_sweep(plan, d / f"{name}.h5", executor=LocalExecutor(1)).path
    return files


def test_plot_sweep_draws_lines_heatmaps_and_pairs(sweep_files, tmp_path):
    """One, two and three swept keys give lines, a heatmap and a heatmap per pair. Slow (about
    7 s): five multi-panel figures rendered by matplotlib, one per kind the command draws."""
    assert [p.name for p in plot_sweep(sweep_files["one"], tmp_path)] == ["one_lines.png"]
    two = plot_sweep(sweep_files["two"], tmp_path, fmt="svg", metrics=["effort_deg2s", "t_reach_phi_s"])
    assert [p.name for p in two] == ["two_heatmap.svg"]
    three = plot_sweep(sweep_files["three"], tmp_path, metrics=["beta_peak_abs_deg"])
    assert [p.name for p in three] == ["three_heatmap_gamma1_gamma2.png", "three_heatmap_gamma1_gamma3.png",
                                       "three_heatmap_gamma2_gamma3.png"]
    assert all(p.stat().st_size > 0 for p in three)


def test_a_log_spaced_key_gets_a_log_axis_with_minor_ticks_at_2_and_5(sweep_files):
    """gamma2 over 1:100:log:3: a log x-axis whose minor ticks are 2 and 5 of each decade
    (LOG_MINOR: matplotlib's default 2 to 9 cost a quarter of the figure's drawing)."""
    from rcsim.plotting import sweeps as sweep_plots

    sf = read_sweep(sweep_files["one"])
    (key,) = sf.axes
    fig = sweep_plots._lines(sf, key, ["beta_peak_abs_deg"])
    ax = fig.axes[0]
    assert ax.get_xscale() == "log"
    minor = ax.xaxis.get_minorticklocs()
    inside = minor[(minor >= 1.0) & (minor <= 100.0)]
    np.testing.assert_allclose(inside, [2.0, 5.0, 20.0, 50.0])


def test_plot_sweep_rejects_foreign_files(sweep_files, tmp_path):
    run_file = write_result(simulate(build_case(load_config(ADAPTIVE).with_updates({"duration_s": 0.1}))),
                            tmp_path / "run.h5")
    junk = tmp_path / "junk.h5"
    junk.write_text("not hdf5")
    assert is_sweep_file(sweep_files["one"]) and not is_sweep_file(run_file) and not is_sweep_file(junk)
    assert not is_sweep_file(tmp_path / "missing.h5")
    for path, reason in ((run_file, "not an rcsim sweep file"), (junk, "not an HDF5 file"),
                         (tmp_path / "missing.h5", "file not found")):
        with pytest.raises(ResultFileError, match=reason) as exc:
            plot_sweep(path, tmp_path)
        assert str(exc.value).startswith(str(path))
    with pytest.raises(ValueError, match="unknown metric"):
        plot_sweep(sweep_files["one"], tmp_path, metrics=["beta"])
