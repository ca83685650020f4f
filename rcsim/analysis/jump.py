"""Is an open-loop maneuver a jump between steady-roll branches? (the paper's Fig. 1)

A **jump** (Schy & Hannah 1977) is a maneuver that ends on a steady roll other than the one
reached by moving the controls slowly from trim: the branch through trim folds before the
final controls, or the trajectory is captured by another branch. :func:`analyse_jump` takes an
open-loop run (constant controls from a trimmed start) and the diagram at its elevator and
rudder, and compares

- the **quasi-static** steady roll: the trim branch (branch 0 of the diagram, started at
  delta_a = 0) followed from trim to the run's aileron, ``None`` if a fold comes first;
- every steady roll at the run's controls (:func:`~rcsim.analysis.trim.steady_states`);
- the run's late-time mean of (alpha, beta, p, r, q) over the last ``window_fraction`` of it
  (the full model keeps the gravity terms, so the run oscillates about a steady roll rather
  than settling on one).

Pure: no I/O, no printing.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..io.result import Result
from ..model.aircraft import Aircraft
from . import continuation as cont
from .rolls import SteadyRolls, steady_rolls
from .trim import RATE_STATES, SteadyState, steady_states, trim


@dataclass(frozen=True)
class JumpAnalysis:
    """The comparison (rad, rad/s). ``late`` and ``late_min``/``late_max`` are (5,) in
    :data:`RATE_STATES` order over ``window`` (s); ``steady`` every steady roll at the run's
    controls ``delta`` (3,), ``nearest`` the index of the one nearest the late mean and
    ``distance`` that distance (Euclidean in rad, rad/s); ``quasi_static`` the trim branch's
    steady roll at the run's aileron (None if ``fold_before``, the aileron of a fold met first,
    rad); ``beta_min``, ``t_beta_min``: the run's sideslip minimum and when."""

    delta: np.ndarray
    window: tuple[float, float]
    late: np.ndarray
    late_min: np.ndarray
    late_max: np.ndarray
    steady: tuple[SteadyState, ...]
    nearest: int
    distance: float
    quasi_static: SteadyState | None
    fold_before: float | None
    beta_min: float
    t_beta_min: float

    @property
    def captured(self) -> SteadyState:
        """The steady roll the run ends about."""
        return self.steady[self.nearest]

    @property
    def jump(self) -> bool:
        """Whether the run ends about another steady roll than the quasi-static one."""
        if self.quasi_static is None:
            return True
        return float(np.linalg.norm(self.captured.y - self.quasi_static.y)) > 1e-6


def quasi_static(diagram: SteadyRolls, c, delta: np.ndarray) -> tuple[SteadyState | None, float | None]:
    """Follow branch 0 of an aileron diagram from its start (trim) towards ``delta[0]``: the
    steady roll there, or ``(None, aileron of the first fold met)``."""
    b = diagram.branches[0]
    target = float(delta[0])
    step = 1 if target >= b.mu[b.start] else -1
    i = b.start
    while 0 <= i + step < len(b):
        j = i + step
        if b.point_type[j] == cont.FOLD and (b.mu[j] - target) * step < 0:
            return None, float(b.mu[j])
        if (b.mu[j] - target) * step >= 0:
            frac = (target - b.mu[i]) / (b.mu[j] - b.mu[i])
            return trim(c, delta, b.y[i] + frac * (b.y[j] - b.y[i])), None
        i = j
    return None, None


def analyse_jump(result: Result, aircraft: Aircraft, diagram: SteadyRolls | None = None,
                 window_fraction: float = 0.3) -> JumpAnalysis:
    """Compare an open-loop run with the steady rolls at its controls (see the module
    docstring). ``diagram``: the aileron diagram at the run's elevator and rudder (computed
    over +-40 deg if not given)."""
    s = result.signals
    t = s["t"]
    delta = np.array([float(s[k][-1]) for k in ("delta_a", "delta_r", "delta_e")])
    c = aircraft.coefficients
    if diagram is None:
        diagram = steady_rolls(aircraft, delta_r=delta[1], delta_e=delta[2], seek_values=0)
    window = (float(t[-1] - window_fraction * (t[-1] - t[0])), float(t[-1]))
    w = t >= window[0]
    traj = np.column_stack([s[k][w] for k in RATE_STATES])
    late = traj.mean(axis=0)
    steady = steady_states(c, delta)
    dist = [float(np.linalg.norm(st.y - late)) for st in steady]
    qs, fold = quasi_static(diagram, c, delta)
    k = int(np.argmin(s["beta"]))
    return JumpAnalysis(delta=delta, window=window, late=late, late_min=traj.min(axis=0),
                        late_max=traj.max(axis=0), steady=steady, nearest=int(np.argmin(dist)),
                        distance=min(dist), quasi_static=qs, fold_before=fold,
                        beta_min=float(s["beta"][k]), t_beta_min=float(t[k]))


def high_rate_roll(steady: tuple[SteadyState, ...], near: SteadyState) -> SteadyState | None:
    """The steady roll of largest roll rate on ``near``'s side (same sign of p) other than
    ``near`` itself: the isolated high-roll-rate branch's roll, where an open loop past its jump
    threshold is captured (None if there is none)."""
    side = [st for st in steady if np.sign(st.p) == np.sign(near.p) and abs(st.p) > abs(near.p)]
    return max(side, key=lambda st: abs(st.p)) if side else None


def linger(result: Result, near: SteadyState, away: SteadyState,
           smooth_s: float = 1.0) -> tuple[float, float] | None:
    """When an open-loop run is about ``near`` rather than ``away`` (two steady rolls at its
    controls, told apart by their roll rates): the first and the last time (s) at which the
    run's roll rate, averaged over ``smooth_s`` (centred), is nearer ``near.p`` than ``away.p``;
    None if it never is. The averaging keeps the oscillation about a steady roll from
    counting as leaving it."""
    t, p = result.signals["t"], result.signals["p"]
    if t.size < 2:
        return None
    n = min(t.size, max(1, int(round(smooth_s / float(np.median(np.diff(t)))))))
    box = np.ones(n)
    mean = np.convolve(p, box, mode="same") / np.convolve(np.ones(p.size), box, mode="same")  # ends: fewer
    inside = np.flatnonzero(np.abs(mean - near.p) < np.abs(mean - away.p))
    return (float(t[inside[0]]), float(t[inside[-1]])) if inside.size else None


def _deg(x: float) -> str:
    return f"{np.degrees(x):.1f}"


def describe(a: JumpAnalysis, diagram: SteadyRolls, paper_beta_deg: float = -20.0) -> str:
    """One paragraph: is the run a jump, and does a steady roll explain a sideslip of
    ``paper_beta_deg`` (the paper's Fig. 1 value)?"""
    cap = a.captured
    side = np.sign(a.delta[0]) or 1.0
    fold = [f.mu for f in diagram.folds if f.branch == 0 and np.sign(f.mu) == side]
    hopf = [h.mu for h in diagram.changes if h.branch == 0 and h.kind == "hopf" and np.sign(h.mu) == side]
    where = []
    if fold:
        where.append(f"its first fold at delta_a = {_deg(min(fold, key=abs))} deg")
    if hopf:
        where.append(f"it loses stability at a Hopf point at {_deg(min(hopf, key=abs))} deg")
    verdict = ("is a jump: it ends about another steady roll than the one reached from trim"
               if a.jump else "is not a jump between branches: it ends about the steady roll reached "
               "from trim along the trim branch")
    near = min(a.steady, key=lambda st: abs(np.degrees(st.beta) - paper_beta_deg))
    gap = abs(np.degrees(near.beta) - paper_beta_deg)
    explains = (f"no steady roll at these controls has a sideslip within {gap:.0f} deg of "
                f"{paper_beta_deg:g} deg, so the diagram does not explain the paper's {paper_beta_deg:g} deg"
                if gap > 2.0 else
                f"the {'stable' if near.stable else 'unstable'} steady roll with beta = "
                f"{_deg(near.beta)} deg is near the paper's {paper_beta_deg:g} deg")
    return (
        f"At delta_a = {_deg(a.delta[0])} deg, delta_e = {_deg(a.delta[2])} deg the rate model has "
        f"{len(a.steady)} steady rolls (beta = {', '.join(_deg(st.beta) for st in a.steady)} deg), "
        f"{sum(st.stable for st in a.steady)} of them stable. The run's last "
        f"{a.window[1] - a.window[0]:.0f} s average p = {_deg(a.late[2])} deg/s, alpha = {_deg(a.late[0])} "
        f"deg, beta = {_deg(a.late[1])} deg; the nearest steady roll, "
        f"{'stable' if cap.stable else 'unstable'}, has p = {_deg(cap.p)} deg/s, alpha = "
        f"{_deg(cap.alpha)} deg, beta = {_deg(cap.beta)} deg"
        + (f" and lies on the trim branch ({'; '.join(where)})" if not a.jump and where else "")
        + f". The maneuver {verdict}. Its sideslip minimum, {_deg(a.beta_min)} deg at t = "
        f"{a.t_beta_min:.2f} s, is a transient; {explains}."
    )
