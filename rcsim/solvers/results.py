"""How an integration ended: one table of outcome codes and their messages (as diffrax's
``RESULTS``). The kernels return a code; :data:`RESULTS` says what it means and what to try.

The solvers know nothing of aircraft: ``EVENT`` means the vector field's margin function
changed sign (the state left the region where the model is valid); the closed loop says which
edge (:func:`rcsim.sim.closedloop.exit_kind`).
"""

from __future__ import annotations

from typing import NamedTuple

SUCCESSFUL = 0
"""Reached the end of the requested interval."""
EVENT = 1
"""The margin function became negative; the step was cut at the crossing."""
NONFINITE = 2
"""The state or its rate became non-finite."""
MAX_STEPS = 3
"""The step budget ``max_steps`` of the whole run was exhausted."""
STEP_UNDERFLOW = 4
"""The step size fell below the resolution of t (error test or Newton iteration failing)."""
BUDGET = 5
"""This call's step budget ran out before the end; call again to continue (chunked runs)."""
STIFF = 6
"""The explicit method detected stiffness (``Options.stiff_switch``); continue with an implicit one."""


class Outcome(NamedTuple):
    """One row of :data:`RESULTS`."""

    name: str
    message: str
    advice: str


RESULTS: dict[int, Outcome] = {
    SUCCESSFUL: Outcome("successful", "reached the end of the interval", ""),
    EVENT: Outcome("event", "the state crossed the boundary of its region", ""),
    NONFINITE: Outcome("nonfinite", "the state became non-finite",
                       "the closed loop diverges; check the gains and the region bounds"),
    MAX_STEPS: Outcome("max_steps", "solver.max_steps reached",
                       "raise solver.max_steps, or use solver.method: auto or radau5 (stiff loops); a "
                       "discontinuous law (switching: sgn) needs actuators.sample_rate_hz"),
    STEP_UNDERFLOW: Outcome("step_underflow", "step size underflow",
                            "the state diverges, or the right-hand side is discontinuous "
                            "(switching: sgn needs actuators.sample_rate_hz)"),
    BUDGET: Outcome("budget", "paused after this call's step budget", ""),
    STIFF: Outcome("stiff", "the explicit method detected stiffness", ""),
}
"""Every code a kernel can return, with its message and what to try."""

__all__ = ["BUDGET", "EVENT", "MAX_STEPS", "NONFINITE", "Outcome", "RESULTS", "STEP_UNDERFLOW", "STIFF",
           "SUCCESSFUL"]
