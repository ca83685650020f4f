"""Fig. 1 near the open loop's jump threshold (``rcsim readings``, docs/rolls.md): the sideslip
minimum of the paper's open-loop run against the aileron (delta_a) and against the aileron's
power (l_da), in runs of the report's length (10 s) and longer (60 s), with what each run ends
about, when it lingers near the isolated high-roll-rate steady roll, and how far theta drifts;
and the steady-roll branches over the same parameter, which the figure
(:func:`rcsim.plotting.rolls.threshold_figure`) draws them over.

Near the threshold the sideslip minimum is extremely sensitive; and a 10 s run cannot tell a
capture by the high-roll-rate branch from a long linger near it. This module runs simulations
(through :func:`rcsim.api.run`) and the continuation; it writes nothing.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ...analysis.jump import analyse_jump, high_rate_roll, linger
from ...analysis.rolls import SteadyRolls, steady_rolls
from ...io.config import Config
from ..report import Tolerance

PARAMETERS = {
    "delta_a_deg": ("delta_a (deg)", "delta_a in deg"),
    "l_da_scale": ("l_da / FC1's l_da", "l_da as a factor on FC1's"),
}
"""The parameters a curve can run over: their axis labels and their names in the prose."""


@dataclass(frozen=True)
class Run:
    """One open-loop run of a curve (deg, deg/s, s)."""

    value: float
    """The parameter's value: delta_a (deg) or the factor on the airframe's l_da."""
    duration_s: float
    status: str
    t_stop_s: float
    beta_min_deg: float
    t_beta_min_s: float
    theta_min_deg: float
    late_p_degps: float
    """The run's late-time mean roll rate (its last 30 %, as :func:`~rcsim.analysis.jump.analyse_jump`)."""
    captured_p_degps: float
    """The roll rate of the steady roll nearest that late mean."""
    jump: bool
    """It ends about another steady roll than the trim branch's (the quasi-static one)."""
    high_p_degps: float | None
    """The roll rate of the high-roll-rate steady roll at these controls (None if there is none)."""
    linger_s: tuple[float, float] | None
    """First and last time the run is about that roll rather than the trim branch's roll."""


@dataclass(frozen=True)
class Curve:
    """The runs of one parameter at each duration, and the steady rolls over it."""

    parameter: str
    current: float
    """The case's own value (Fig. 1: 20 deg; a factor of 1)."""
    base: float
    """What the diagram's parameter is divided by to give the curve's values (1 rad -> deg for
    delta_a; FC1's l_da for the factor)."""
    runs: tuple[Run, ...]
    diagram: SteadyRolls

    @property
    def label(self) -> str:
        return PARAMETERS[self.parameter][0]

    @property
    def name(self) -> str:
        return PARAMETERS[self.parameter][1]

    @property
    def durations(self) -> tuple[float, ...]:
        return tuple(sorted({r.duration_s for r in self.runs}))

    def window(self, duration_s: float) -> list[Run]:
        """The runs of one duration, by value."""
        return sorted((r for r in self.runs if r.duration_s == duration_s), key=lambda r: r.value)

    def threshold(self, duration_s: float) -> tuple[float, float] | None:
        """The first pair of neighbouring values, going away from the case's own, between which
        the jump verdict of the runs of ``duration_s`` flips (None if it never does)."""
        runs = self.window(duration_s)
        start = min(range(len(runs)), key=lambda i: abs(runs[i].value - self.current))
        for step in (1, -1):
            i = start
            while 0 <= i + step < len(runs):
                if runs[i + step].jump != runs[start].jump:
                    return tuple(sorted((runs[i].value, runs[i + step].value)))
                i += step
        return None


def rerun(cfg: Config, value: float, parameter: str, duration_s: float, l_da: float, diagram=None) -> Run:
    """The open loop ``cfg`` with ``parameter`` at ``value`` for ``duration_s``, analysed;
    ``l_da``: the airframe's own aileron power (for ``l_da_scale``); ``diagram``: its aileron
    diagram at the run's elevator (for ``delta_a_deg``; traced here if None)."""
    from ...api import load_case
    from ...sim.simulate import simulate

    updates: dict = {"duration_s": duration_s}
    if parameter == "delta_a_deg":
        updates["controller.delta_a_deg"] = value
    else:
        updates["coefficient_overrides"] = {**cfg.coefficient_overrides, "l_da": value * l_da}
        diagram = None  # another airframe: analyse_jump traces its own trim branch
    case = load_case(cfg.with_updates(updates))
    result = simulate(case)
    a = analyse_jump(result, case.aircraft, diagram)
    s, deg = result.signals, math.degrees
    near = a.quasi_static if a.quasi_static is not None else a.captured
    high = high_rate_roll(a.steady, near)
    return Run(
        value=float(value),
        duration_s=float(duration_s),
        status=result.status.value,
        t_stop_s=float(s["t"][-1]),
        beta_min_deg=deg(a.beta_min),
        t_beta_min_s=a.t_beta_min,
        theta_min_deg=float(np.degrees(np.min(s["theta"]))),
        late_p_degps=deg(a.late[2]),
        captured_p_degps=deg(a.captured.p),
        jump=a.jump,
        high_p_degps=None if high is None else deg(high.p),
        linger_s=None if high is None else linger(result, high, near),
    )


def curve(
    cfg: Config, parameter: str, values: Sequence[float], durations_s: Sequence[float], aircraft
) -> Curve:
    """The open loop ``cfg`` (Fig. 1's) at each of ``values`` of ``parameter`` (a key of
    :data:`PARAMETERS`) for each of ``durations_s``; ``aircraft``: the airframe it flies (for
    the steady rolls, over the range of ``values``)."""
    if parameter not in PARAMETERS:
        raise ValueError(f"unknown parameter {parameter!r} (known: {', '.join(PARAMETERS)})")
    c = aircraft.coefficients
    de, dr, da = (math.radians(getattr(cfg.controller, f"delta_{k}_deg")) for k in ("e", "r", "a"))
    lo, hi = min(values), max(values)
    if parameter == "delta_a_deg":
        # the trim branch from delta_a = 0 (the quasi-static path of analyse_jump) and the others
        diagram = steady_rolls(aircraft, delta_e=de, delta_r=dr)
        current, base, jump_diagram = cfg.controller.delta_a_deg, math.radians(1.0), diagram
    else:
        ends = sorted((lo * c.l_da, hi * c.l_da))
        diagram = steady_rolls(
            aircraft, delta_a=da, delta_e=de, delta_r=dr, parameter="l_da", parameter_range=(ends[0], ends[1])
        )
        current, base, jump_diagram = 1.0, c.l_da, None
    runs = tuple(rerun(cfg, v, parameter, d, c.l_da, jump_diagram) for d in durations_s for v in values)
    return Curve(parameter, float(current), float(base), runs, diagram)


@dataclass(frozen=True)
class Threshold:
    """The curves of the readings search (parameter -> :class:`Curve`), with the paper's Fig. 1
    sideslip and the report's tolerance for it."""

    curves: dict[str, Curve]
    paper_beta_deg: float
    tolerance: Tolerance


def ranges(values: Sequence[float], ok: Sequence[bool]) -> list[tuple[float, float]]:
    """The runs of consecutive ``values`` (sorted) where ``ok`` holds, as (first, last)."""
    out: list[tuple[float, float]] = []
    start = None
    for i, (v, good) in enumerate(zip(values, ok, strict=True)):
        if good and start is None:
            start = v
        if start is not None and (not good or i == len(values) - 1):
            out.append((start, v if good else values[i - 1]))
            start = None
    return out


def _span(xs: Sequence[float], fmt: str = ".1f") -> str:
    lo, hi = min(xs), max(xs)
    return f"{lo:{fmt}}" if f"{lo:{fmt}}" == f"{hi:{fmt}}" else f"{lo:{fmt}} to {hi:{fmt}}"


def _values(rs: Sequence[tuple[float, float]], fmt: str) -> str:
    return ", ".join(f"{a:{fmt}}" if a == b else f"{a:{fmt}}-{b:{fmt}}" for a, b in rs)


def describe_curve(c: Curve, paper_beta_deg: float, tolerance: Tolerance) -> str:
    """One paragraph on a curve: the sideslip minimum, where it matches the paper's, the jump
    threshold of each run length, and what the longer runs show that the shorter hide."""
    fmt = ".4g"
    short, long_ = min(c.durations), max(c.durations)
    runs = c.window(short)
    values = [r.value for r in runs]
    own = min(runs, key=lambda r: abs(r.value - c.current))
    lo, hi = min(runs, key=lambda r: r.beta_min_deg), max(runs, key=lambda r: r.beta_min_deg)
    match = ranges(values, [tolerance.verdict(paper_beta_deg, r.beta_min_deg) == "matches" for r in runs])
    text = (
        f"Against {c.name}, {len(runs)} values from {values[0]:{fmt}} to {values[-1]:{fmt}} (the case's own "
        f"{c.current:{fmt}} gives {own.beta_min_deg:.2f} deg): in the {short:g} s runs the sideslip minimum "
        f"runs from {hi.beta_min_deg:.2f} deg (at {hi.value:{fmt}}) to {lo.beta_min_deg:.2f} deg (at "
        f"{lo.value:{fmt}}); it matches the paper's {paper_beta_deg:g} deg (the report's tolerance: "
        f"{tolerance.describe()}) at " + (f"{_values(match, fmt)}" if match else "no value") + "."
    )
    th = c.threshold(short)
    if th is None:
        return text + f" No {short:g} s run of the grid ends about another steady roll than Fig. 1's."
    past = [
        r
        for r in c.window(long_)
        if (r.value - c.current) * (th[1] - c.current) > 0
        and abs(r.value - c.current) >= abs(th[1] - c.current)
    ]
    text += (
        f" The {short:g} s runs end about the isolated high-roll-rate steady roll (a jump, by the report's "
        f"analysis) from {th[1]:{fmt}} on (the verdict flips between {th[0]:{fmt}} and {th[1]:{fmt}})."
    )
    if not past:
        return text
    lingered = [r for r in past if r.linger_s is not None]
    back = [r for r in lingered if not r.jump]
    stuck = [r for r in past if r.jump]
    text += f" The {long_:g} s runs past that threshold ({len(past)})"
    if lingered:
        text += (
            f" are about that roll (p {_span([r.high_p_degps for r in lingered], '.0f')} deg/s, unstable) "
            f"from t = {_span([r.linger_s[0] for r in lingered])} s on"
        )
    if back:
        text += (
            f"; {len(back)} of them leave it at t = {_span([r.linger_s[1] for r in back])} s and return to "
            f"the stable roll of the trim branch (late mean p {_span([r.late_p_degps for r in back], '.0f')} "
            f"deg/s), their sideslip reaching {_span([r.beta_min_deg for r in back])} deg on the way (at t = "
            f"{_span([r.t_beta_min_s for r in back])} s)"
        )
    if stuck:
        text += (
            f"; {len(stuck)} are still about it when the run stops (at t = "
            f"{_span([r.t_stop_s for r in stuck])} s; "
            f"{sum(r.status == 'left_region' for r in stuck)} of them on the model's region)"
        )
    first = min(past, key=lambda r: abs(r.value - th[1]))
    text += (
        f". At {first.value:{fmt}} the {long_:g} s run is about the high-roll-rate roll "
        + (f"from t = {first.linger_s[0]:.1f} to {first.linger_s[1]:.1f} s" if first.linger_s else "never")
        + f", its sideslip minimum is {first.beta_min_deg:.1f} deg at t = {first.t_beta_min_s:.1f} s, and it "
        + (
            "ends about the high-roll-rate roll."
            if first.jump
            else "ends about the trim branch's stable roll."
        )
    )
    th_long = c.threshold(long_)
    if th_long is None:
        return text + f" No {long_:g} s run of the grid is a jump."
    jumps = [r for r in c.window(long_) if r.jump]
    stopped = all(r.status == "left_region" for r in jumps)
    return text + (
        f" Judged the same way, the {long_:g} s runs flip between {th_long[0]:{fmt}} and {th_long[1]:{fmt}}"
        + (
            ", and every one judged a jump is a run that stopped on the model's region while still about the "
            "high-roll-rate roll, not one seen to settle there."
            if stopped
            else "."
        )
    )


def describe_drift(c: Curve) -> str:
    """theta's drift in the longest runs (the gravity terms of the full model)."""
    long_ = max(c.durations)
    runs = c.window(long_)
    own = min(runs, key=lambda r: abs(r.value - c.current))
    stopped = [r for r in runs if r.status == "left_region"]
    text = (
        f"Over {long_:g} s theta keeps falling: the run at the case's own {c.current:g} reaches theta = "
        f"{own.theta_min_deg:.1f} deg and "
        + (
            f"stops on the model's region (theta_max) at t = {own.t_stop_s:.1f} s"
            if own.status == "left_region"
            else "completes"
        )
        + "; "
    )
    return text + (
        f"{len(stopped)} of the {len(runs)} runs against {c.name} stop there (at t = "
        f"{_span([r.t_stop_s for r in stopped])} s)."
        if stopped
        else f"none of the {len(runs)} runs against {c.name} stops."
    )


def describe(th: Threshold) -> str:
    """The readings report's section on Fig. 1 near its threshold (paragraphs, blank-line separated)."""
    paras = [describe_curve(c, th.paper_beta_deg, th.tolerance) for c in th.curves.values()]
    first = next(iter(th.curves.values()))
    paras.append(describe_drift(first))
    return "\n\n".join(paras)


__all__ = [
    "PARAMETERS",
    "Curve",
    "Run",
    "Threshold",
    "curve",
    "describe",
    "describe_curve",
    "describe_drift",
    "ranges",
    "rerun",
]
