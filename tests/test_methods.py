"""The closed loop under rcsim's solver methods: ``auto`` picks the stiff method where the loop
is stiff, every paper case agrees with the explicit method at tight tolerances, and the
evaluation counts stay capped (a regression in efficiency fails here, as in scipy's tests)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import CONFIGS

import rcsim
from rcsim.experiments import reproduce as rp
from rcsim.io.config import load_config

TIGHT = {"solver.rtol": 1e-11, "solver.atol": 1e-13}
COMPARED = ("phi", "alpha", "beta", "p", "q", "r", "theta", "delta_a", "delta_r", "delta_e")


def _case_config(name):
    cd = rp.CASES[name]
    cfg = load_config(CONFIGS / cd.config)
    return cfg.with_updates(dict(cd.overrides)) if cd.overrides else cfg


@pytest.mark.parametrize("name", list(rp.CASES))
def test_every_paper_case_agrees_across_methods_at_tight_tolerances(name):
    """SPEC 11: results must not depend on the integrator. auto (radau5 on the stiff loops)
    against dopri5, both at rtol 1e-11: every state and deflection within 1e-6 rad."""
    cfg = _case_config(name).with_updates(TIGHT)
    auto = rcsim.run(cfg.with_updates({"solver.method": "auto"}))
    explicit = rcsim.run(cfg.with_updates({"solver.method": "dopri5"}))
    assert auto.status is explicit.status
    assert auto.t_stop == pytest.approx(explicit.t_stop, abs=1e-6)
    n = min(len(auto.t), len(explicit.t))
    for key in COMPARED:
        assert np.max(np.abs(auto[key][:n] - explicit[key][:n])) <= 1e-6, key


@pytest.mark.parametrize("config,method", [
    ("fc1_avsc.yaml", "radau5"), ("fc2_avsc.yaml", "radau5"), ("fc1_adaptive.yaml", "radau5"),
    ("fc1_open_loop.yaml", "dopri5"),
])
def test_auto_picks_the_stiff_method_where_the_loop_is_stiff(config, method):
    r = rcsim.run(CONFIGS / config)
    assert r.attrs["solver_method"] == method
    assert r.attrs["solver_method_requested"] == "auto"
    assert "stiffness estimate" in r.stats["method_reason"]


def test_stiffness_estimate_is_the_z2_loop_eigenvalue():
    """The FC1 AVSC loop's fastest mode is the q-channel z2 loop: |lambda| ~ 6,700 1/s
    (a finite-difference Jacobian's eigenvalues give -6707.5 along the whole run)."""
    r = rcsim.run(CONFIGS / "fc1_avsc.yaml")
    assert r.stats["stiffness_per_s"] == pytest.approx(6707.5, rel=1e-3)


@pytest.mark.parametrize("config,cap", [("fc1_avsc.yaml", 3000), ("fc2_avsc.yaml", 3000),
                                        ("fc1_adaptive.yaml", 7000)])
def test_evaluation_counts_stay_capped(config, cap):
    """At the default tolerances: FC1 AVSC took ~2,100 evaluations and FC1 adaptive ~4,800
    when this was written (dopri5 needs 135,000 and 24,800: the caps are far below both)."""
    r = rcsim.run(CONFIGS / config)
    assert r.status is rcsim.Status.COMPLETED
    assert r.stats["nfev"] <= cap


def test_sgn_switching_without_sampling_is_refused_up_front():
    cfg = load_config(CONFIGS / "fc1_avsc.yaml")
    with pytest.raises(rcsim.ConfigError, match="controller.switching: sgn without actuators.sample_rate_hz"):
        cfg.with_updates({"controller.switching": "sgn"})
    sampled = cfg.with_updates({"controller.switching": "sgn", "actuators.sample_rate_hz": 5000.0,
                                "duration_s": 0.2})
    assert rcsim.run(sampled).status is rcsim.Status.COMPLETED


def test_compile_time_is_not_solver_time():
    r = rcsim.run(CONFIGS / "fc1_avsc.yaml")
    assert r.stats["compile_s"] == 0.0  # compiled by an earlier test of this process
    assert r.stats["wall_s"] > 0.0


def test_a_fresh_process_loads_the_bound_solvers_from_numba_cache():
    """The kernels take the vector field as an argument; bound in small cached functions they
    are still cached on disk (a function receiving another as a value would not be)."""
    import subprocess
    import sys

    rcsim.run(CONFIGS / "fc1_avsc.yaml")  # compiled (and cached) here if no earlier test did
    rcsim.run(CONFIGS / "fc1_open_loop.yaml")
    code = (
        "import rcsim; from rcsim.sim import closedloop as cl\n"
        f"rcsim.run({str(CONFIGS / 'fc1_avsc.yaml')!r}); rcsim.run({str(CONFIGS / 'fc1_open_loop.yaml')!r})\n"
        "for f in (cl.advance_radau5, cl.advance_dopri5, cl.stiffness, cl.outputs):\n"
        "    print(f.__name__, sum(f.stats.cache_hits.values()), sum(f.stats.cache_misses.values()))\n"
    )
    out = subprocess.run([sys.executable, "-P", "-c", code], capture_output=True, text=True, timeout=600,
                         check=True)
    for line in out.stdout.splitlines():
        name, hits, misses = line.split()
        assert int(hits) >= 1 and int(misses) == 0, line
