"""The integration methods (``solver.method``): one table, one entry per method.

An entry names the method, the CasADi integrator plugin that runs it (None: scipy's
``solve_ivp`` method of that name, over the same compiled vector field), what it is, and its
plugin options from the solver settings. The config's choices, the integrator builder and the
docs' list read this table, so adding or removing a method is one entry here (and, for a new
kind of integrator, its branch in :mod:`rcsim.sim.integrate`). Pure data: no CasADi here.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Method:
    """One integration method: its ``name`` (``solver.method``), the CasADi plugin (or None
    for scipy's), what it is, its CasADi options from the solver settings, and whether it
    takes the exact Jacobian."""

    name: str
    plugin: str | None
    description: str
    options: Callable[[Any], dict] = lambda s: {}
    jacobian: bool = True


def sundials_options(s) -> dict:
    """CVODES and IDAS options from the solver settings (docs/solvers.md)."""
    return {"reltol": s.rtol, "abstol": s.atol, "max_num_steps": s.max_steps,
            "disable_internal_warnings": True,
            **({"max_step_size": s.max_step_s} if s.max_step_s is not None else {})}


METHODS: dict[str, Method] = {m.name: m for m in (
    Method("cvodes", "cvodes", "SUNDIALS CVODES: variable-order BDF, Newton with the exact Jacobian (AD)",
           sundials_options),
    Method("idas", "idas", "SUNDIALS IDAS: variable-order BDF for DAEs, the ODE as a DAE, exact Jacobian",
           sundials_options),
    *(Method(n, None, f"scipy.integrate.solve_ivp {n} over the same compiled vector field (a cross-check)",
             jacobian=n not in ("RK45", "DOP853"))
      for n in ("RK45", "DOP853", "Radau", "BDF", "LSODA")),
)}
"""``solver.method`` -> :class:`Method`: the one place a method is declared."""


NAMES: tuple[str, ...] = tuple(METHODS)
"""Every ``solver.method``, the default first."""
CASADI: tuple[str, ...] = tuple(n for n, m in METHODS.items() if m.plugin is not None)
"""The methods CasADi integrates (sampled controllers and noise need one of them)."""
REMOVED: dict[str, str] = {"auto": "cvodes", "radau5": "cvodes", "dopri5": "cvodes"}
"""Methods of rcsim's former own solvers (before 0.2) -> what replaces them."""

__all__ = ["CASADI", "METHODS", "NAMES", "REMOVED", "Method", "sundials_options"]
