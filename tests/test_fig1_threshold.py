"""Fig. 1 near the open loop's jump threshold (rcsim.experiments.reproduction.fig1_threshold,
rcsim.analysis.jump.linger): the pieces on synthetic signals with known answers, then the
open loop itself, whose 10 s runs past the threshold end about the high-roll-rate roll while
their 60 s runs return from it (docs/rolls.md)."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

import rcsim
from rcsim.analysis.jump import high_rate_roll, linger
from rcsim.experiments.readings import base_configs
from rcsim.experiments.report import Tolerance
from rcsim.experiments.reproduction import fig1_threshold as ft


def _run(value: float, jump: bool, **kw) -> ft.Run:
    base = dict(duration_s=10.0, status="completed", t_stop_s=10.0, beta_min_deg=-10.0, t_beta_min_s=1.0,
                theta_min_deg=-20.0, late_p_degps=-130.0, captured_p_degps=-130.0, high_p_degps=-380.0,
                linger_s=None)
    return ft.Run(value=value, jump=jump, **{**base, **kw})


def test_linger_is_the_stretch_nearer_the_other_roll():
    """p steps from the trim branch's -130 deg/s to the high-rate -380 at 2 s and back at 20 s,
    with a 50 deg/s oscillation of period 0.5 s: the centred 1 s mean crosses the midway rate at
    the steps (to the output step), and a run that never gets there has no linger."""
    t = np.arange(0.0, 30.0 + 1e-9, 0.005)
    wobble = np.radians(50.0) * np.sin(2 * np.pi * t / 0.5)
    p = np.where((t >= 2.0) & (t < 20.0), np.radians(-380.0), np.radians(-130.0)) + wobble
    near, away = SimpleNamespace(p=np.radians(-380.0)), SimpleNamespace(p=np.radians(-130.0))
    got = linger(SimpleNamespace(signals={"t": t, "p": p}), near, away)
    assert got == pytest.approx((2.0, 20.0), abs=0.02)
    calm = SimpleNamespace(signals={"t": t, "p": np.radians(-130.0) + wobble})
    assert linger(calm, near, away) is None


def test_high_rate_roll_is_the_fastest_on_the_same_side():
    rolls = [SimpleNamespace(p=v) for v in (-377.0, -170.0, -132.0, 163.0, 310.0)]
    assert high_rate_roll(rolls, rolls[2]).p == -377.0
    assert high_rate_roll(rolls, rolls[3]).p == 310.0
    assert high_rate_roll(rolls, rolls[0]) is None


def test_ranges_and_the_threshold_of_a_synthetic_curve():
    assert ft.ranges([1, 2, 3, 4, 5, 6], [False, True, True, False, True, True]) == [(2, 3), (5, 6)]
    assert ft.ranges([1, 2], [False, False]) == []
    runs = [_run(v, jump=v >= 21.1) for v in (19.0, 20.0, 21.0, 21.1, 22.0)]
    runs += [_run(v, jump=v >= 22.0, duration_s=60.0) for v in (19.0, 20.0, 21.0, 21.1, 22.0)]
    c = ft.Curve("delta_a_deg", 20.0, math.radians(1.0), tuple(runs), diagram=None)
    assert c.durations == (10.0, 60.0)
    assert c.threshold(10.0) == (21.0, 21.1) and c.threshold(60.0) == (21.1, 22.0)
    never = ft.Curve("delta_a_deg", 20.0, 1.0, tuple(_run(v, False) for v in (19.0, 20.0)), diagram=None)
    assert never.threshold(10.0) is None


@pytest.fixture(scope="module")
def near_threshold():
    cfg = base_configs()["fig1"]
    aircraft = rcsim.load_case(cfg).aircraft
    return ft.curve(cfg, "delta_a_deg", [20.0, 21.1], [10.0, 60.0], aircraft)


def test_the_ten_second_window_hides_the_return(near_threshold):
    """At 21.1 deg (past the 10 s threshold) the 10 s run ends about the high-roll-rate roll, a
    'jump'; the same open loop run for 60 s leaves that roll after the 10 s and ends about the
    trim branch's stable roll, with a deeper sideslip on the way. Fig. 1's own 20 deg is no
    jump in either, and over 60 s theta falls to the model's bound (region.theta_max_deg)."""
    c = near_threshold
    short, long_ = (next(r for r in c.window(d) if r.value == 21.1) for d in (10.0, 60.0))
    assert short.jump and not long_.jump
    assert short.linger_s is not None and short.linger_s[1] == pytest.approx(10.0, abs=0.01)
    assert long_.linger_s is not None and long_.linger_s[1] > 10.0  # the return is after the window
    assert abs(long_.late_p_degps - long_.high_p_degps) > abs(long_.late_p_degps - long_.captured_p_degps)
    assert long_.beta_min_deg < short.beta_min_deg and long_.t_beta_min_s > 10.0
    own10, own60 = (next(r for r in c.window(d) if r.value == 20.0) for d in (10.0, 60.0))
    assert not own10.jump and not own60.jump and own10.linger_s is None
    # the same run (to the integration error: the 60 s run takes other steps): the minimum comes early
    assert own60.beta_min_deg == pytest.approx(own10.beta_min_deg, abs=1e-6)
    theta_max = base_configs()["fig1"].region.theta_max_deg
    assert own60.status == "left_region" and own60.theta_min_deg == pytest.approx(-theta_max, abs=1e-6)
    text = ft.describe_curve(c, -20.0, Tolerance("abs", 2.0, 5.0, "deg"))
    assert "from 21.1 on" in text and "return to the stable roll" in text
