"""The paper's Fig. 1 read through its steady rolls: the diagram at Fig. 1's elevator, the jump
analysis of the run (:mod:`rcsim.analysis.jump`), and the aileron at which the same open-loop
run starts to jump (bisection on reruns of its config). This module runs simulations (through
:func:`rcsim.api.run`) and writes nothing (the reproduction draws its figure:
:func:`rcsim.experiments.reproduction.render.steady_rolls_note`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import yaml

from ...analysis import continuation as cont
from ...analysis.jump import JumpAnalysis, analyse_jump, describe
from ...analysis.rolls import SteadyRolls, steady_rolls
from ...io.result import Result
from .fig1_threshold import Run, rerun

LONG_RUN_S = 60.0
"""How long the rerun at the jump threshold runs, to see what the run's own length hides."""


@dataclass(frozen=True)
class Fig1Rolls:
    """The diagram (rad), the jump analysis of the run, the bracket (rad) of aileron settings
    between which the rerun switches from no jump to a jump (None if not found), and the
    rerun at the bracket's jumping end for :data:`LONG_RUN_S` (None without a bracket)."""

    diagram: SteadyRolls
    analysis: JumpAnalysis
    threshold: tuple[float, float] | None
    long_run: Run | None = None


def _config(result: Result):
    from ...io.config import validate_config

    return validate_config(yaml.safe_load(result.config_yaml), f"{result.name} (stored config)")


def jump_threshold(result: Result, aircraft, diagram: SteadyRolls, step_deg: float = 2.0,
                   limit_deg: float = 40.0, tol_deg: float = 0.1) -> tuple[float, float] | None:
    """Rerun ``result``'s open-loop config with other aileron settings, stepping away from its
    own by ``step_deg`` until the jump verdict flips, then bisect to ``tol_deg``: the bracket
    (rad), or None if no flip before ``limit_deg``."""
    from ...api import run

    cfg = _config(result)
    da0 = float(np.degrees(result.signals["delta_a"][-1]))

    def jumps(da_deg: float) -> bool:
        return analyse_jump(run(cfg.with_updates({"controller.delta_a_deg": da_deg})), aircraft, diagram).jump

    base = jumps(da0)
    direction = -1.0 if base else 1.0  # towards a jump if there is none, away from it otherwise
    a, b = da0, da0 + direction * step_deg
    while abs(b) <= limit_deg and jumps(b) == base:
        a, b = b, b + direction * step_deg
    if abs(b) > limit_deg:
        return None
    while abs(b - a) > tol_deg:
        mid = 0.5 * (a + b)
        if jumps(mid) == base:
            a = mid
        else:
            b = mid
    lo, hi = sorted((a, b))
    return float(np.radians(lo)), float(np.radians(hi))


def fig1_rolls(result: Result, aircraft=None, threshold: bool = True) -> Fig1Rolls:
    """Diagram, jump analysis and (if ``threshold``) jump threshold of an open-loop run."""
    if aircraft is None:
        from ...api import load_case

        aircraft = load_case(_config(result)).aircraft
    de, dr = (float(result.signals[k][-1]) for k in ("delta_e", "delta_r"))
    diagram = steady_rolls(aircraft, delta_e=de, delta_r=dr)
    analysis = analyse_jump(result, aircraft, diagram)
    bracket = jump_threshold(result, aircraft, diagram) if threshold else None
    long_run = None
    if bracket is not None:
        jumping = bracket[1] if not analysis.jump else bracket[0]
        long_run = rerun(_config(result), float(np.degrees(jumping)), "delta_a_deg", LONG_RUN_S,
                         aircraft.coefficients.l_da, diagram)
    return Fig1Rolls(diagram=diagram, analysis=analysis, threshold=bracket, long_run=long_run)


def note(f: Fig1Rolls, paper_beta_deg: float = -20.0) -> str:
    """The report's note on Fig. 1: :func:`~rcsim.analysis.jump.describe`, where the trim
    branch's sideslip reaches the paper's value, and the jump threshold."""
    text = describe(f.analysis, f.diagram, paper_beta_deg)
    side = np.sign(f.analysis.delta[0]) or 1.0
    folds = [p for p in f.diagram.folds if p.branch == 0 and np.sign(p.mu) == side]
    b = f.diagram.branches[0]
    stable_side = b.stable & (b.point_type != cont.FOLD) & (np.sign(b.mu) == side)
    if folds and stable_side.any():
        fold = min(folds, key=lambda p: abs(p.mu))
        text += (f" On its stable part the trim branch's sideslip stays within "
                 f"{np.degrees(np.max(np.abs(b['beta'][stable_side]))):.1f} deg; it reaches "
                 f"{np.degrees(fold['beta']):.1f} deg only at its fold (delta_a = "
                 f"{np.degrees(fold.mu):.1f} deg).")
    if f.threshold is not None:
        lo, hi = np.degrees(f.threshold)
        da0 = np.degrees(f.analysis.delta[0])
        word, rel = ("starts to jump", "short of") if not f.analysis.jump else ("stops jumping", "past")
        gap = min(abs(lo - da0), abs(hi - da0))
        text += (f" Rerun with other aileron settings, the same open loop {word} between delta_a = "
                 f"{lo:.1f} and {hi:.1f} deg: the run's {da0:g} deg is {gap:.1f} deg {rel} rcsim's jump "
                 f"threshold, over the run's {f.analysis.window[1]:g} s.")
    r = f.long_run
    if r is not None:
        text += (f" Over {r.duration_s:g} s the same open loop at {r.value:.2f} deg is "
                 + ("a jump too" if r.jump else "no jump") + ": ")
        if r.linger_s is not None:
            text += (f"it is about the unstable high-roll-rate steady roll (p = {r.high_p_degps:.0f} deg/s) "
                     f"from t = {r.linger_s[0]:.1f} to {r.linger_s[1]:.1f} s, then ")
        text += ("ends about it" if r.jump else "ends about the stable roll of the trim branch") + (
            f", its sideslip reaching {r.beta_min_deg:.1f} deg at t = {r.t_beta_min_s:.1f} s and theta "
            f"{r.theta_min_deg:.0f} deg" + (f" (the run stops on the model's region at {r.t_stop_s:.1f} s)"
                                            if r.status == "left_region" else "")
            + "; the readings search maps this over delta_a and l_da (docs/rolls.md).")
    return text
