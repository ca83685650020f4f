"""Compiled ODE solvers that know nothing of aircraft.

- :mod:`~rcsim.solvers.common`: the vector-field signature, options, the resumable state,
  the error norm, the initial step, finite-difference Jacobians;
- :mod:`~rcsim.solvers.tableau`: Butcher tableaus as self-checking records;
- :mod:`~rcsim.solvers.dopri5`: Dormand-Prince 5(4), explicit, with stiffness detection;
- :mod:`~rcsim.solvers.radau5`: Radau IIA order 5, implicit and L-stable, for stiff loops;
- :mod:`~rcsim.solvers.linalg`: the small dense LU factorisations radau5 needs;
- :mod:`~rcsim.solvers.results`: the outcome codes and their messages;
- :mod:`~rcsim.solvers.driver`: method choice (``auto``), chunked runs, compile notice.
"""

from .driver import METHODS, Binding, Settings, Solution, solve
from .results import RESULTS

__all__ = ["METHODS", "RESULTS", "Binding", "Settings", "Solution", "solve"]
