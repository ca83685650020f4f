"""Steady rolls of the airframe: trim, linearisation, continuation, folds and stability, and
what they say about the paper's Fig. 1 (docs/rolls.md).

- :mod:`.trim`: the rate model (Eq. 1 without the gravity terms), Newton trim, every steady
  state at fixed controls, analytic A and B of the full and rate models, stability;
- :mod:`.continuation`: generic pseudo-arclength continuation with fold and stability-change
  location (knows nothing of aircraft);
- :mod:`.rolls`: the aircraft driver, a frozen :class:`~.rolls.SteadyRolls` record;
- :mod:`.rolls_store`: its HDF5 file (``rcsim-rolls/1``);
- :mod:`.jump`: is an open-loop maneuver a jump between branches? (Fig. 1 read through it:
  :mod:`rcsim.experiments.reproduction.fig1_rolls`)
"""

from .rolls import Branch, Point, SteadyRolls, merge, roll_diagrams, steady_rolls, with_alpha0
from .rolls_store import is_rolls_file, read_rolls, write_rolls
from .trim import (
    Linearisation,
    OptionalDependencyError,
    SteadyState,
    SteadyStateError,
    full_jacobians,
    linearise,
    rate_jacobians,
    rate_model,
    steady_states,
    trim,
)

__all__ = [
    "Branch", "Linearisation", "OptionalDependencyError", "Point", "SteadyRolls", "SteadyState",
    "SteadyStateError", "full_jacobians", "is_rolls_file", "linearise", "merge", "rate_jacobians",
    "rate_model", "read_rolls", "roll_diagrams", "steady_rolls", "steady_states", "trim", "with_alpha0",
    "write_rolls",
]
