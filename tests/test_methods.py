"""The integration of the closed loop (rcsim.sim.integrate) and its compiled code
(rcsim.sim.codegen): results that do not depend on the integrator (SPEC 11), evaluation counts
that stay capped (a regression in efficiency fails here, as in scipy's tests), a region exit
located to 1e-9 s against an analytic crossing time, chunks, and the compiled-code cache."""

from __future__ import annotations

import math
import os
import subprocess
import sys
import warnings

import numpy as np
import pytest
from conftest import CONFIGS

import rcsim
from rcsim.experiments import reproduce as rp
from rcsim.io.config import load_config
from rcsim.sim import codegen, integrate
from rcsim.sim.simulate import compiled_loop

TIGHT = {"solver.rtol": 1e-11, "solver.atol": 1e-13, "solver.max_steps": 200_000}
COMPARED = ("phi", "alpha", "beta", "p", "q", "r", "theta", "delta_a", "delta_r", "delta_e")


def _case_config(name):
    cd = rp.CASES[name]
    cfg = load_config(CONFIGS / cd.config)
    return cfg.with_updates(dict(cd.overrides)) if cd.overrides else cfg


def _deviation(a, b) -> float:
    n = min(len(a.t), len(b.t))
    return max(float(np.max(np.abs(a[k][:n] - b[k][:n]))) for k in COMPARED)


@pytest.mark.parametrize("name", list(rp.CASES))
def test_every_paper_case_agrees_across_sundials_methods_at_tight_tolerances(name):
    """CVODES (the ODE) against IDAS (the same ODE as a DAE, another BDF implementation), both
    at rtol 1e-11: every state and deflection within 1e-6 rad."""
    cfg = _case_config(name).with_updates(TIGHT)
    a = rcsim.run(cfg.with_updates({"solver.method": "cvodes"}))
    b = rcsim.run(cfg.with_updates({"solver.method": "idas"}))
    assert a.status is b.status
    assert a.t_stop == pytest.approx(b.t_stop, abs=1e-6)
    assert _deviation(a, b) <= 1e-6


@pytest.mark.parametrize("config", ["fc1_avsc.yaml", "fc1_adaptive_gamma2_1.yaml"])
def test_cvodes_agrees_with_scipys_radau(config):
    """An independent method: scipy's Radau IIA (with the exact Jacobian) at rtol 1e-10
    against CVODES at the default tolerances: within 1e-6 rad (the default's accuracy is
    ~1e-8 rad, docs/solvers.md; Radau's own error at 1e-10 is smaller still)."""
    cfg = load_config(CONFIGS / config)
    ref = rcsim.run(cfg.with_updates({"solver.method": "Radau", "solver.rtol": 1e-10, "solver.atol": 1e-12}))
    got = rcsim.run(cfg)
    assert ref.status is got.status is rcsim.Status.COMPLETED
    assert _deviation(got, ref) <= 1e-6


@pytest.mark.parametrize("config,cap", [("fc1_avsc.yaml", 600), ("fc2_avsc.yaml", 600),
                                        ("fc1_adaptive.yaml", 1000), ("fc1_open_loop.yaml", 1500)])
def test_evaluation_counts_stay_capped(config, cap):
    """At the default tolerances CVODES took 421 (FC1 AVSC), 409 (FC2 AVSC), 728 (FC1
    adaptive) and 1,104 (open loop) evaluations when this was written; the numba core's radau5
    took 2,145 and 4,828 for the first and third."""
    r = rcsim.run(CONFIGS / config)
    assert r.status is rcsim.Status.COMPLETED
    assert 0 < r.stats["nfev"] <= cap
    assert r.stats["njev"] <= r.stats["nsteps"] and r.stats["nsteps"] > 0


def test_sgn_switching_without_sampling_is_refused_up_front():
    cfg = load_config(CONFIGS / "fc1_avsc.yaml")
    with pytest.raises(rcsim.ConfigError, match="controller.switching: sgn without actuators.sample_rate_hz"):
        cfg.with_updates({"controller.switching": "sgn"})
    sampled = cfg.with_updates({"controller.switching": "sgn", "actuators.sample_rate_hz": 5000.0,
                                "duration_s": 0.2})
    assert rcsim.run(sampled).status is rcsim.Status.COMPLETED


def test_the_former_methods_are_refused_with_their_replacement():
    cfg = load_config(CONFIGS / "fc1_avsc.yaml")
    with pytest.raises(rcsim.ConfigError, match="method 'radau5' was rcsim's own solver.*use 'cvodes'"):
        cfg.with_updates({"solver.method": "radau5"})


# --- the region exit, against an analytic crossing time ------------------------------------------

# Every coefficient zero but mbar_de = -1 (1/s^2): with the open loop's constant elevator, from
# trim, p = r = phi = 0 for ever and q' = mbar_de delta_e exactly, so theta = q' t^2 / 2 and
# |theta| reaches theta_max at t* = sqrt(2 theta_max / |q'|).
ZERO = {k: 0.0 for k in rcsim.Coefficients._fields[:29]}
PULL_UP = {"flight_condition": "fc1", "duration_s": 6.0, "coefficient_overrides": {**ZERO, "mbar_de": -1.0},
           "controller": {"law": "open_loop", "delta_e_deg": -10.0}}


def _crossing_time(theta_max_deg: float = 85.0) -> float:
    return math.sqrt(2 * math.radians(theta_max_deg) / math.radians(10.0))


@pytest.mark.parametrize("method", ["cvodes", "idas"])
@pytest.mark.parametrize("sampled", [False, True])
def test_a_region_exit_is_located_to_1e_9_s(method, sampled):
    """Located on the integrated trajectory to 1e-10 s; the trajectory's own error moves the
    crossing by about rtol |theta| / theta', so the check against t* runs at rtol 1e-12
    (at the default 1e-8 the crossing is 4e-8 s early). A sampled run restarts CVODES at each
    of its 1,237 samples, and the restarts' errors add up: 4e-9 s at rtol 1e-12."""
    extra = {"solver": {"method": method, "rtol": 1e-12, "atol": 1e-14}}
    if sampled:
        extra["actuators"] = {"sample_rate_hz": 300.0}
    r = rcsim.run(rcsim.validate_config({**PULL_UP, **extra}))
    assert r.status is rcsim.Status.LEFT_REGION and "theta" in r.status_detail
    assert abs(r.t_stop - _crossing_time()) <= (1e-8 if sampled else 1e-9)
    assert r.t[-1] == r.t_stop and np.degrees(abs(r["theta"][-1])) == pytest.approx(85.0, abs=1e-7)
    assert np.all(np.abs(np.degrees(r["theta"][:-1])) < 85.0)


@pytest.mark.parametrize("update", [{"solver.method": m} for m in ("cvodes", "idas", "Radau", "LSODA")]
                         + [{"actuators.sample_rate_hz": 5000.0}], ids=lambda u: str(next(iter(u.values()))))
def test_a_run_that_starts_outside_the_region_stops_there_before_integrating(update):
    """Every method checks the initial state first and names the margin. Before, CVODES and
    IDAS integrated the first chunk and then reported 'failed' with integrator advice, and the
    scipy methods never checked it (a 1 s run completed, 201 rows)."""
    cfg = load_config(CONFIGS / "fc1_avsc.yaml").with_updates({"duration_s": 1.0, "region.det_G1_min": 1e3,
                                                               **update})
    r = rcsim.run(cfg)
    assert r.status is rcsim.Status.LEFT_REGION and len(r.t) == 1 and r.t_stop == 0.0
    assert r.status_detail.startswith("the initial state is outside the region: |det G1|")
    assert r.stats.get("nfev", 0) == 0 and r.stats.get("chunks", 0) == 0  # nothing integrated


def test_a_failed_call_is_said_to_be_uncounted_not_called_sampled():
    """CasADi reports no counts for an integrator call that fails. The run table said
    'evaluations not counted (sampled-data run)' for such a continuous run."""
    from rcsim.cli.main import _evaluations

    r = rcsim.run(load_config(CONFIGS / "fc1_avsc.yaml").with_updates(
        {"duration_s": 0.05, "solver.max_step_s": 1e-6, "solver.max_steps": 1999}))
    assert r.status is rcsim.Status.FAILED and r.stats["failed_calls"] == 1
    assert _evaluations(r) == "0 evaluations (and 1 failed call, not counted)"
    sampled = rcsim.run(load_config(CONFIGS / "fc1_avsc.yaml").with_updates(
        {"duration_s": 0.01, "actuators.sample_rate_hz": 5000.0}))
    assert _evaluations(sampled) == "evaluations not counted (sampled-data run)"


def test_sample_intervals_by_adams_converge_and_are_no_less_accurate_than_bdf():
    """Between samples CVODES runs as Adams-Moulton without a Jacobian (solver.sampled: adams,
    the default): against a BDF run at rtol 1e-12, both methods' errors fall as the tolerance
    does, Adams's by more than 100x from rtol 1e-8 to 1e-11, and at each tolerance it is no
    less accurate than BDF (AVSC at 4 kHz: its sampling frontier is 3.4 kHz). Slow (about 3 s):
    five 1 s runs sampled at 4 kHz, one of them at rtol 1e-12."""
    base = load_config(CONFIGS / "fc1_avsc.yaml").with_updates({"actuators.sample_rate_hz": 4000.0,
                                                                  "duration_s": 1.0})
    ref = rcsim.run(base.with_updates({"solver.sampled": "bdf", "solver.rtol": 1e-12, "solver.atol": 1e-14}))

    def error(mode: str, rtol: float) -> float:
        r = rcsim.run(base.with_updates({"solver.sampled": mode, "solver.rtol": rtol,
                                         "solver.atol": rtol / 100}))
        assert r.status is rcsim.Status.COMPLETED and r.stats.get("bdf_chunks", 0) == 0
        return max(float(np.max(np.abs(r[k] - ref[k]))) for k in ("phi", "alpha", "beta"))

    errors = {(m, rtol): error(m, rtol) for m in ("adams", "bdf") for rtol in (1e-8, 1e-11)}
    assert errors["adams", 1e-11] < errors["adams", 1e-8] / 100
    assert errors["bdf", 1e-11] < errors["bdf", 1e-8]
    for rtol in (1e-8, 1e-11):
        assert errors["adams", rtol] <= errors["bdf", rtol], errors


def test_max_step_s_bounds_every_step_in_seconds():
    """``solver.max_step_s`` is in seconds. The loop is integrated in scaled time, a segment per
    call, and the bound used to be handed to CVODES unscaled, so that every run took 1 /
    max_step_s steps whatever its length (0.5 s and 2 s runs at 1e-4: 10,000 steps each) and a
    sampled run's bound was its sample interval times smaller. Now a run of T seconds takes at
    least T / max_step_s steps, and not many more than that and the unbounded run's steps, whole
    and in chunks; a sampled run at 4 kHz with a bound of 1/5 of its interval keeps its Adams
    integrator (5 steps an interval; the unscaled bound needed 20,000, past ADAMS_MAX_STEPS)."""
    base = load_config(CONFIGS / "fc1_avsc.yaml")
    for T in (0.5, 2.0):
        free = rcsim.run(base.with_updates({"duration_s": T}))
        for chunks in ({}, {"solver.chunk_s": 0.1}):
            r = rcsim.run(base.with_updates({"duration_s": T, "solver.max_step_s": 1e-4, **chunks}))
            assert r.status is rcsim.Status.COMPLETED
            assert T / 1e-4 <= r.stats["nsteps"] <= 1.01 * T / 1e-4 + free.stats["nsteps"], (T, chunks)
    sampled = rcsim.run(base.with_updates({"duration_s": 0.05, "actuators.sample_rate_hz": 4000.0,
                                           "solver.max_step_s": 5e-5}))
    assert sampled.status is rcsim.Status.COMPLETED and sampled.stats["bdf_chunks"] == 0


def test_a_chunk_adams_cannot_integrate_is_done_by_bdf():
    """AVSC sampled at 500 Hz diverges within its first chunk: Adams fails there, the chunk (here
    the whole run) is integrated by BDF, and the run is the BDF run to the bit (CVODES gives up
    36 ms in; max_steps keeps that short)."""
    base = load_config(CONFIGS / "fc1_avsc.yaml").with_updates({
        "actuators.sample_rate_hz": 500.0, "duration_s": 2.0, "solver.max_steps": 2000})
    adams, bdf = (rcsim.run(base.with_updates({"solver.sampled": m})) for m in ("adams", "bdf"))
    assert adams.stats["bdf_chunks"] == adams.stats["chunks"] >= 1 and "bdf_chunks" not in bdf.stats
    assert adams.status is bdf.status is rcsim.Status.FAILED and adams.t_stop == bdf.t_stop
    assert all(np.array_equal(adams.signals[k], v) for k, v in bdf.signals.items())


def test_a_sampled_run_that_fails_mid_chunk_stops_where_it_fails():
    """A failed call of the sampled map returns none of its intervals; the chunk is then done
    again one interval per call. AVSC sampled at 1 kHz diverges and CVODES gives up 18 ms in:
    the run in chunks of 2,000 intervals and the run one interval per call (chunk_s = 1 ms)
    stop at the same instant for the same reason (before the fix the first stopped in its first
    interval, at t = 0.001 s, on |det G1|)."""
    base = load_config(CONFIGS / "fc1_avsc.yaml").with_updates({
        "actuators.sample_rate_hz": 1000.0, "duration_s": 0.5, "solver.max_steps": 2000,
        "solver.sampled": "bdf"})
    whole, single = (rcsim.run(base.with_updates({"solver.chunk_s": c})) for c in (None, 0.001))
    assert whole.status is single.status is rcsim.Status.FAILED
    assert whole.t_stop == single.t_stop and whole.t_stop > 0.01
    assert whole.status_detail == single.status_detail and "max_steps" in whole.status_detail


SINGULAR = ("demo_sdu_adaptive_inverse", {"solver": {"max_steps": 5000}})
"""The inversion whose estimate of B becomes singular at t = 0.9251 s: past that point every
trial integration fails (max_steps, a trial's full budget, keeps the unbudgeted search short)."""


@pytest.mark.parametrize("case", ["region exit", "singular"])
def test_the_exit_search_budget_never_moves_an_exit(case, monkeypatch):
    """The step budget of the exit search (integrate.REFINE_*) only makes failing trials
    cheaper: with no budget, the default one and a budget of one step (every trial fails on
    it first, so the search must repeat with the full budget), the stop is the same to the bit;
    and past the singularity the default budget takes under half of the unbudgeted steps.
    Slow (about 3 s for the singular case): the same run three times, once without a budget."""
    cfg = (rcsim.validate_config(PULL_UP) if case == "region exit"
           else load_config(CONFIGS / f"{SINGULAR[0]}.yaml").with_updates(SINGULAR[1]))
    trials: list[tuple[int, int]] = []  # (budget, steps) of every trial
    real = integrate._trial

    def counted(*args, **kwargs):
        x, steps = real(*args, **kwargs)
        trials.append((min(kwargs.get("max_steps", args[-1]), cfg.solver.max_steps), steps))
        return x, steps

    monkeypatch.setattr(integrate, "_trial", counted)

    def run(first: int, factor: int, least: int, most: int):
        monkeypatch.setattr(integrate, "REFINE_FIRST_STEPS", first)
        monkeypatch.setattr(integrate, "REFINE_STEP_FACTOR", factor)
        monkeypatch.setattr(integrate, "REFINE_MIN_STEPS", least)
        monkeypatch.setattr(integrate, "REFINE_MAX_STEPS", most)
        trials.clear()
        r = rcsim.run(cfg)
        return r, list(trials)

    full = cfg.solver.max_steps  # a trial's full budget
    unbudgeted, t_none = run(full, 10 ** 9, full, full)
    default, t_default = run(1_000, 10, 200, 5_000)
    tight, t_tight = run(1, 1, 1, 1)
    expected = rcsim.Status.LEFT_REGION if case == "region exit" else rcsim.Status.FAILED
    for r in (unbudgeted, default, tight):
        assert r.status is expected
        assert r.t_stop == unbudgeted.t_stop
        assert all(np.array_equal(r.signals[k][-1], v[-1]) for k, v in unbudgeted.signals.items())
    assert any(b == 1 for b, _ in t_tight) and t_tight[-1][0] == full  # the repeat ran
    if case == "singular":
        assert "singular" in default.status_detail
        assert sum(s for _, s in t_default) < 0.5 * sum(s for _, s in t_none)


def test_an_exit_or_a_failure_past_the_search_budget_is_where_the_full_budget_puts_it():
    """The exit search's trials used to stop at REFINE_MAX_STEPS (5,000 steps) whatever
    solver.max_steps: an output interval that needs more (7,143 steps of 7 us in 50 ms here) had
    its region exit reported as a non-finite state, and a max_steps failure was placed where
    5,000 steps end. Now the exit is the one of the run without the step bound (to the two
    trajectories' difference), and with max_steps 6,000 and 1 us steps the run fails 6,000 steps
    (6 ms) into its first interval. Slow (about 2 s): the failure's search bisects with trials
    that take max_steps steps each."""
    base = load_config(CONFIGS / "fc1_avsc.yaml").with_updates({
        "duration_s": 0.55, "region.deflection_max_deg": 10.0, "solver.output_dt_s": 0.05})
    free, bounded = (rcsim.run(base.with_updates(u)) for u in ({}, {"solver.max_step_s": 7e-6}))
    assert free.status is bounded.status is rcsim.Status.LEFT_REGION and "deflection" in bounded.status_detail
    assert 0.45 < free.t_stop < 0.5 and abs(bounded.t_stop - free.t_stop) < 1e-5
    failing = rcsim.run(base.with_updates({"duration_s": 0.2, "solver.output_dt_s": 0.1,
                                           "solver.max_step_s": 1e-6, "solver.max_steps": 6_000}))
    assert failing.status is rcsim.Status.FAILED and "max_steps" in failing.status_detail
    assert failing.t_stop == pytest.approx(6_000 * 1e-6, rel=0.01)


def test_the_main_calls_step_budget_never_moves_a_stop(monkeypatch):
    """A main integrator call gets integrate.MAIN_STEP_BUDGET steps per output interval first.
    Where the budget ends it and a margin is crossed (the inversion's estimate of B turning
    singular), the run stops there: the same stop to the bit as with the full budget, which
    takes all its steps into the singularity first. Where none is crossed (a budget of 3 steps
    ends the first call), that chunk and the later ones are integrated with the full budget (a
    budget ended once without a crossing is not tried again): the run is the unbudgeted run to
    the bit, whole or in chunks. Slow (about 2 s): the singular run once with
    the full budget, 20,000 steps into the singularity (the shipped 50,000 took 2.5-4 s)."""
    singular = load_config(CONFIGS / "demo_sdu_adaptive_inverse.yaml").with_updates(
        {"solver.max_steps": 20_000})
    budget = integrate.MAIN_STEP_BUDGET
    assert budget < 20_000
    runs = {}
    for b in (budget, 10 ** 9):  # 10**9: no budget below max_steps, the plain call
        monkeypatch.setattr(integrate, "MAIN_STEP_BUDGET", b)
        runs[b] = rcsim.run(singular)
    cut, whole = runs[budget], runs[10 ** 9]
    assert cut.status is whole.status is rcsim.Status.FAILED and "singular" in cut.status_detail
    assert cut.t_stop == whole.t_stop and cut.status_detail == whole.status_detail
    assert all(np.array_equal(cut.signals[k], v) for k, v in whole.signals.items())
    assert "budget_ended" not in whole.stats and cut.stats["budget_ended"] == 1
    base = load_config(CONFIGS / "fc1_avsc.yaml").with_updates({"duration_s": 1.0})
    for chunk in (None, 0.2):
        cfg = base.with_updates({"solver.chunk_s": chunk})
        monkeypatch.setattr(integrate, "MAIN_STEP_BUDGET", 10 ** 9)
        plain = rcsim.run(cfg)
        monkeypatch.setattr(integrate, "MAIN_STEP_BUDGET", 3)
        redone = rcsim.run(cfg)
        assert plain.status is redone.status is rcsim.Status.COMPLETED
        calls = 1 if chunk is None else 4  # chunks of 1, 2, 4, 8, ... intervals up to 0.2 s
        # the first call the budget ends, none crossed: it and every later chunk in full
        assert redone.stats["budget_ended"] == 1 and redone.stats["chunks"] == plain.stats["chunks"] >= calls
        assert all(np.array_equal(redone.signals[k], v) for k, v in plain.signals.items())


@pytest.mark.parametrize("sampled", [False, True])
def test_a_failed_integration_says_why_in_one_line_without_casadis_dump(sampled, capsys):
    """When CVODES gives up, CasADi writes every input of every function on the failing call
    stack to stderr (for a sampled run about 40,000 characters) before raising; the run's
    status detail says what failed and nothing else reaches stderr."""
    extra = {"solver.max_steps": 10, "duration_s": 0.5}
    if sampled:
        extra["actuators.sample_rate_hz"] = 200.0
    r = rcsim.run(load_config(CONFIGS / "fc1_avsc.yaml").with_updates(extra))
    assert r.status is rcsim.Status.FAILED and "max_steps" in r.status_detail
    err = capsys.readouterr().err
    assert "Input 0" not in err and err == ""


def test_chunks_give_the_same_run(monkeypatch):
    """A run cut into chunks (CVODES restarted at each) equals the one-call run to the solver's
    accuracy, and ``between_chunks`` runs between them."""
    case = rcsim.load_case(CONFIGS / "fc1_avsc.yaml")
    whole = rcsim.simulate(case)
    monkeypatch.setattr(integrate, "CHUNK_INTERVALS", 300)
    calls = []
    cut = rcsim.simulate(case, between_chunks=lambda: calls.append(1))
    assert whole.stats["chunks"] == 1 and cut.stats["chunks"] == 7 and len(calls) == 6
    assert _deviation(whole, cut) <= 1e-6


# --- the compiled code and its cache -------------------------------------------------------------

RUN = ("import json, sys, warnings, rcsim\n"
       "warnings.simplefilter('always')\n"
       "r = rcsim.run(sys.argv[1])\n"
       "print(json.dumps({'compiled': r.attrs['compiled'], 'build_s': r.stats['build_s'],"
       " 'phi': float(r['phi'][-1])}))\n")


def _run_fresh(env_extra: dict, config=CONFIGS / "fc1_avsc.yaml") -> tuple[dict, str]:
    """``rcsim.run`` in a fresh process (the rcsim this test imports: ``-P``)."""
    import json

    env = {**os.environ, **env_extra}
    out = subprocess.run([sys.executable, "-P", "-c", RUN, str(config)], capture_output=True, text=True,
                         env=env, timeout=300)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1]), out.stderr


@pytest.mark.skipif(codegen.compiler() is None, reason="no C compiler")
def test_a_second_process_loads_the_compiled_loop_from_the_cache(tmp_path):
    env = {"RCSIM_CACHE_DIR": str(tmp_path)}
    first, _ = _run_fresh(env)
    files = sorted(tmp_path.rglob("*.so"))
    assert first["compiled"] and len(files) == 1
    stamp = files[0].stat().st_mtime_ns
    second, err = _run_fresh(env)
    assert (second["compiled"] and files[0].stat().st_mtime_ns == stamp
            and sorted(tmp_path.rglob("*.so")) == files)
    assert second["build_s"] < 0.5 * first["build_s"]  # loading, not compiling (same test, same machine)
    assert second["phi"] == first["phi"] and "Warning" not in err


@pytest.mark.skipif(codegen.compiler() is None, reason="no C compiler")
def test_an_unusable_cache_costs_one_warning_line_not_the_run(tmp_path):
    blocker = tmp_path / "not_a_directory"
    blocker.write_text("")
    r, err = _run_fresh({"RCSIM_CACHE_DIR": str(blocker)})
    assert r["compiled"] and r["phi"] == pytest.approx(6.2829, abs=1e-3)
    lines = [s for s in err.splitlines() if "CompileWarning" in s]
    assert len(lines) == 1 and "cannot use the cache" in lines[0]


@pytest.mark.skipif(codegen.compiler() is None, reason="no C compiler")
def test_a_damaged_cache_file_is_compiled_again(tmp_path):
    """Slow (about 3 s): two fresh processes, each compiling the AVSC loop into a cache without
    a usable object (the second finds the damaged one)."""
    env = {"RCSIM_CACHE_DIR": str(tmp_path)}
    first, _ = _run_fresh(env)
    so = next(tmp_path.rglob("*.so"))
    so.write_bytes(b"not a shared object")
    second, err = _run_fresh(env)
    assert second["compiled"] and second["phi"] == first["phi"]
    assert "damaged" in err and so.read_bytes()[:4] == b"\x7fELF"


def test_without_compiled_code_the_same_functions_run_in_casadis_virtual_machine():
    cfg = load_config(CONFIGS / "fc1_avsc.yaml").with_updates({"duration_s": 2.0})
    vm = rcsim.run(cfg.with_updates({"solver.jit": "off"}))
    assert not vm.attrs["compiled"]
    if codegen.compiler() is not None:
        c = rcsim.run(cfg.with_updates({"solver.jit": "on"}))
        assert c.attrs["compiled"] and _deviation(vm, c) <= 1e-10  # the C compiler may reorder sums


def test_one_build_serves_every_parameter_value():
    """Gains, gamma_i, targets and airframe are parameters: one compiled loop for all."""
    base = load_config(CONFIGS / "fc1_avsc.yaml")
    loops = {id(compiled_loop(rcsim.build_case(base.with_updates(u)))) for u in (
        {}, {"controller.gamma": [1.0, 2.0, 3.0]}, {"controller.C2": 5.0}, {"targets.phi_star_deg": 90.0},
        {"flight_condition": "fc2"}, {"coefficient_overrides": {"l_da": -40.0}})}
    assert len(loops) == 1
    other = compiled_loop(rcsim.build_case(base.with_updates({"plant": "design"})))
    assert id(other) not in loops


def test_compile_warnings_are_warnings_not_errors():
    assert issubclass(codegen.CompileWarning, UserWarning)
    with warnings.catch_warnings():
        warnings.simplefilter("error", codegen.CompileWarning)
        assert rcsim.run(CONFIGS / "fc1_open_loop.yaml").status is rcsim.Status.COMPLETED


def test_a_compile_is_announced_once_per_process(tmp_path, monkeypatch, caplog):
    """A first run that compiles logs one line (the CLI prints it on stderr); a second run of
    the same structure, and a second structure compiled in the same process, log nothing more
    than one line each."""
    import logging

    if codegen.compiler() is None:
        pytest.skip("no C compiler")
    monkeypatch.setenv("RCSIM_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(codegen, "NOTICE_AFTER_S", 0.0)
    monkeypatch.setattr(codegen, "_CACHE", {})
    cfg = load_config(CONFIGS / "fc1_open_loop.yaml").with_updates({"duration_s": 0.1})
    with caplog.at_level(logging.INFO, logger="rcsim.compile"):
        rcsim.run(cfg)
        rcsim.run(cfg)
    lines = [r.getMessage() for r in caplog.records if r.name == "rcsim.compile"]
    assert len(lines) == 1 and lines[0].startswith("compiling the open_loop closed loop, once")


def test_compiling_ahead_runs_the_compilers_together_and_the_runs_load_their_objects(tmp_path, monkeypatch):
    """compile_ahead (reproduce's and the test suite's first step) runs two compilers at once on
    a cold cache; the runs after it load the shared objects and compile nothing; a second call
    finds nothing to do."""
    import time

    from rcsim.sim.simulate import compile_ahead

    if codegen.compiler() is None:
        pytest.skip("no C compiler")
    monkeypatch.setenv("RCSIM_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(codegen, "_CACHE", {})
    cases = [rcsim.load_case(CONFIGS / name) for name in ("fc1_open_loop.yaml", "fc1_avsc.yaml")]
    spans: list[tuple[float, float]] = []
    compile_ = codegen._compile

    def timed(text, target, cc):
        start = time.monotonic()
        compile_(text, target, cc)
        spans.append((start, time.monotonic()))

    monkeypatch.setattr(codegen, "_compile", timed)
    compile_ahead(cases, jobs=2)
    assert len(spans) == 2 and max(a for a, _ in spans) < min(b for _, b in spans)  # they overlapped
    assert len(list(codegen.cache_dir().glob("*.so"))) == 2
    spans.clear()
    for case in cases:
        compiled_loop(case)
    compile_ahead(cases)
    assert spans == []


@pytest.mark.skipif(codegen.compiler() is None, reason="no C compiler")
def test_a_cached_object_is_found_by_the_graph_without_generating_the_source(tmp_path, monkeypatch):
    """The cache key is a hash of the functions' serialized graphs: a run whose object is cached
    never generates the C source (a third of a warm run's build for the adaptive loop); the
    same structure built again (as in another process) finds the same file, and another
    structure another one."""
    monkeypatch.setenv("RCSIM_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(codegen, "_CACHE", {})
    monkeypatch.setattr(codegen, "_KEYS", {})
    cfg = load_config(CONFIGS / "fc1_open_loop.yaml").with_updates({"duration_s": 0.1})
    first = rcsim.run(cfg)
    [so] = tmp_path.rglob("*.so")

    def no_source(loop):
        raise AssertionError("the source was generated for a cached object")

    monkeypatch.setattr(codegen, "source", no_source)
    monkeypatch.setattr(codegen, "_CACHE", {})
    monkeypatch.setattr(codegen, "_KEYS", {})
    again = rcsim.run(cfg)  # built anew: the same graph, the same key
    assert again.attrs["compiled"] and np.array_equal(again["phi"], first["phi"])
    assert list(tmp_path.rglob("*.so")) == [so]
    cc = codegen.compiler()
    other = rcsim.build_case(load_config(CONFIGS / "fc1_avsc.yaml")).loop
    assert codegen._cached_object(other, cc) != so
    assert codegen._cached_object(rcsim.build_case(cfg).loop, cc) == so


def test_the_method_table_is_the_one_place_a_method_is_named():
    """solver.method's choices, the SUNDIALS-only check and the docs' table all come from
    rcsim.solvers.METHODS: a method in the table is accepted by a config and listed in the docs;
    a name outside it is refused."""
    import typing

    from rcsim import solvers
    from rcsim.io.config import Solver

    assert typing.get_args(Solver.model_fields["method"].annotation) == solvers.NAMES
    assert Solver().method == "cvodes" == solvers.NAMES[0]
    assert solvers.CASADI == ("cvodes", "idas")
    for name in solvers.NAMES:
        assert Solver(method=name).method == name
    with pytest.raises(ValueError, match="cvodes"):
        Solver(method="euler")
    from pathlib import Path

    docs = (Path(__file__).parents[1] / "docs" / "solvers.md").read_text()
    table = docs[docs.index("## The methods"):docs.index("## What a run does")]
    assert all(f"`{name}`" in table for name in solvers.NAMES)
