"""Hardware frontiers (issue 17, item 3): the bisection on predicates with a known threshold,
the stop bounds that leave every verdict unchanged, the nonlinear delay frontier against the
linear delay margin, and the command's bad input."""

from __future__ import annotations

import math

import pytest
from conftest import CONFIGS
from typer.testing import CliRunner

import rcsim
from rcsim.base.errors import InputError
from rcsim.cli import app
from rcsim.experiments.campaign import Success, succeeded
from rcsim.experiments.frontier import MIN_RTOL, bisect, frontiers, stopped
from rcsim.experiments.margins import margins
from rcsim.experiments.sweeps.engine import run_point
from rcsim.sim.case import build_case


@pytest.mark.parametrize("threshold", [13.7, 950.0, 4321.0])
def test_bisection_brackets_a_known_threshold(threshold):
    calls = []

    def passes(v):  # more is easier: passes above the threshold
        calls.append(v)
        return v >= threshold

    b = bisect(passes, 20000.0, 10.0, rtol=0.05)
    assert b.within and b.failing < threshold <= b.value <= b.failing * 1.05
    assert calls[0] == 10.0  # the hard end first; the easy end is never needed here
    assert 20000.0 not in calls
    assert len(calls) <= 2 + math.ceil(math.log2(math.log(2000.0) / math.log(1.05)))


@pytest.mark.parametrize("rtol", [1e-17, 1e-300, 0.0])
def test_bisection_ends_at_neighbouring_floats(rtol):
    """A resolution finer than the floats resolve: the midpoint of neighbouring ends is one of
    them, and the bisection went on forever."""
    calls = []

    def passes(v):
        calls.append(v)
        if len(calls) > 200:
            raise AssertionError("the bisection does not end")
        return v <= 2.3e-4

    b = bisect(passes, 1e-5, 0.2, rtol=rtol)
    assert b.value == 2.3e-4 and b.failing == math.nextafter(2.3e-4, 1.0)  # the finest bracket there is
    assert len(calls) < 80


def test_bisection_meets_the_finest_resolution_the_command_takes():
    b = bisect(lambda v: v <= 2.3e-4, 1e-5, 0.2, rtol=MIN_RTOL)
    assert b.value <= 2.3e-4 < b.failing <= b.value * (1 + MIN_RTOL)


def test_bisection_outside_the_bracket():
    assert bisect(lambda v: True, 1e4, 10.0).value == 10.0  # passes at the hard end: beyond
    none = bisect(lambda v: False, 1e4, 10.0)
    assert none.value is None and none.failing == 1e4  # fails even at the easy end
    low = bisect(lambda v: v <= 3e-4, 1e-5, 0.2, rtol=0.02)  # less is easier (a delay)
    assert low.value <= 3e-4 < low.failing <= low.value * 1.02


@pytest.mark.parametrize("update", [{"actuators.delay_s": 1.8e-4}, {"actuators.delay_s": 2.9e-4},
                                    {"actuators.sample_rate_hz": 1000.0},
                                    {"actuators.lag_s": [0.2, 0.2, 0.2]}])
def test_stop_bounds_leave_the_verdict_unchanged(update):
    """A frontier point's stop bounds end a failing run early and never change its verdict.
    Slow (up to about 3 s a case): each case is flown twice, once without the bounds (a failing
    run then integrates to its end)."""
    cfg = rcsim.load_config(CONFIGS / "fc1_avsc.yaml").with_updates({**update, "duration_s": 3.0})
    s = Success()
    plain, bounded = run_point(0, cfg), run_point(0, stopped(cfg, s))
    assert succeeded(plain, s) == succeeded(bounded, s)
    if not succeeded(plain, s):
        assert bounded.t_stop_s <= plain.t_stop_s


def test_the_delay_frontier_agrees_with_the_linear_delay_margin():
    """Slow (about 3 s): the margins at three instants, then the frontier's bisection in the
    delay at its default resolution (5 %)."""
    cfg = rcsim.load_config(CONFIGS / "fc1_avsc.yaml")
    points = margins(build_case(cfg), (0.0, 2.5, 5.0)).points
    predicted = min(p.loops["input"].uniform_delay_s for p in points)
    report = frontiers({"avsc": cfg}, ["delay_s"])  # the default resolution, 5 %
    b = report.frontiers[0].nominal
    assert b.within
    # the nonlinear threshold lies within 5 % of the linear prediction (Fig. 2: 0.2337 ms)
    assert 0.95 * predicted <= b.failing and b.value <= 1.05 * predicted


@pytest.mark.parametrize("args,reason", [
    (["--over", "sample_rate"], "unknown quantity"),
    (["--over", "delay_s", "--rtol", "2"], "--rtol"),
    (["--over", "delay_s", "--profile", "missing.yaml"], "missing.yaml"),
])
def test_frontier_cli_bad_input_writes_nothing(tmp_path, args, reason):
    out = tmp_path / "f.h5"
    r = CliRunner().invoke(app, ["frontier", str(CONFIGS / "fc1_avsc.yaml"), *args, "--out", str(out)])
    assert r.exit_code == 2 and reason in r.output
    assert not out.exists() and not out.with_suffix(".png").exists()


def _no_work(*args, **kwargs):
    raise AssertionError("the command did work before refusing its input")


@pytest.mark.parametrize("args,name,reason", [
    (["--over", "delay_s", "--over", "delay_s"], "f.h5", "--over: 'delay_s' given twice"),
    (["--over", "delay_s", "--over", "sample_rate_hz", "--over", "delay_s"], "f.h5", "'delay_s' given twice"),
    (["--over", "delay_s", "--rtol", "1e-17"], "f.h5", "--rtol"),  # the bisection never ended
    (["--over", "delay_s", "--rtol", "1e-300"], "f.h5", "--rtol"),
    (["--over", "delay_s", "--rtol", "0"], "f.h5", "--rtol"),
    (["--over", "delay_s"], "f.png", "would be"),  # the figure beside the HDF5 is the HDF5 itself
    (["--over", "delay_s"], "f.PNG", "would be"),
    (["--over", "delay_s"], "f.pdf", "names a figure"),
])
def test_frontier_cli_refuses_before_any_work(tmp_path, monkeypatch, args, name, reason):
    """A repeated --over ran every bisection and then crashed writing the second group of the
    same name (exit 1); a tiny --rtol hung; --out f.png wrote the figure over the result. Each
    is one line, exit 2, before any run, nothing written."""
    monkeypatch.setattr("rcsim.experiments.frontier.frontiers", _no_work)
    out = tmp_path / name
    r = CliRunner().invoke(app, ["frontier", str(CONFIGS / "fc1_avsc.yaml"), *args, "--duration", "0.5",
                                 "--out", str(out)])
    assert r.exit_code == 2, r.output
    assert reason in r.output and len(r.output.strip().splitlines()) == 1, r.output
    assert not list(tmp_path.iterdir())


def test_frontier_cli_takes_the_finest_rtol_and_an_h5(tmp_path, monkeypatch):
    """The bounds are not stricter than they say: --rtol 1e-12 with an .h5 reaches the work."""
    class ReachedError(Exception):
        pass

    def reached(*args, **kwargs):
        raise ReachedError(kwargs["rtol"])

    monkeypatch.setattr("rcsim.experiments.frontier.frontiers", reached)
    r = CliRunner().invoke(app, ["frontier", str(CONFIGS / "fc1_avsc.yaml"), "--over", "delay_s",
                                 "--rtol", "1e-12", "--out", str(tmp_path / "f.h5")])
    assert isinstance(r.exception, ReachedError) and r.exception.args == (1e-12,), r.output


def test_frontiers_refuse_a_quantity_twice():
    cfg = rcsim.load_config(CONFIGS / "fc1_avsc.yaml")
    with pytest.raises(InputError, match="--over: 'delay_s' given twice"):
        frontiers({"avsc": cfg}, ["delay_s", "delay_s"])
