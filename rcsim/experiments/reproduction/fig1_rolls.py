"""The paper's Fig. 1 read through its steady rolls: the diagram at Fig. 1's elevator, the jump
analysis of the run (:mod:`rcsim.analysis.jump`), and the aileron at which the same open-loop
run starts to jump (bisection on reruns of its config). This module runs simulations (through
:func:`rcsim.api.run`); it writes nothing except in :func:`reproduce_addendum`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from ...analysis import continuation as cont
from ...analysis.jump import JumpAnalysis, analyse_jump, describe
from ...analysis.rolls import SteadyRolls, steady_rolls
from ...io.result import Result


@dataclass(frozen=True)
class Fig1Rolls:
    """The diagram (rad), the jump analysis of the run, and the bracket (rad) of aileron
    settings between which the rerun switches from no jump to a jump (None if not found)."""

    diagram: SteadyRolls
    analysis: JumpAnalysis
    threshold: tuple[float, float] | None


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
    return Fig1Rolls(diagram=diagram, analysis=analysis, threshold=bracket)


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
                 "threshold.")
    return text


def reproduce_addendum(fig1: Result, out_dir: Path) -> str:
    """For ``rcsim reproduce``: write ``fig1_rolls.png`` (the run over its steady rolls) into
    ``out_dir`` and return the report's note."""
    from ...plotting.rolls import jump_figure, save_rolls_figure

    f = fig1_rolls(fig1)
    save_rolls_figure(jump_figure(f.diagram, fig1, f.analysis), Path(out_dir) / "fig1_rolls.png")
    return "Fig. 1 as steady rolls (docs/rolls.md, fig1_rolls.png): " + note(f)
