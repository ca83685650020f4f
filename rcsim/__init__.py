"""rcsim: adaptive sliding-mode and adaptive backstepping control of aircraft roll-coupled
maneuvers with an SDU-decomposed high-frequency gain matrix (Lee, Nambisan & Singh).

The data flow is one line: config (validated) -> case -> simulate -> result -> HDF5 -> plots.
Sweeps and campaigns (:func:`load_spec`, :func:`gamma_plan`, :func:`run_sweep`,
:func:`load_campaign`, :func:`run_campaign`) write one sweep file; :func:`read_sweep` reads it
back, ``.to_xarray()`` and ``.to_pandas()`` as labelled arrays.
"""

from .analysis import (  # steady rolls (issue 12, docs/rolls.md)
    SteadyRolls,
    linearise,
    read_rolls,
    roll_diagrams,
    steady_rolls,
    steady_states,
    trim,
    write_rolls,
)
from .api import default_output, load_case, run
from .base.errors import (
    CampaignError,
    ConfigError,
    DecompositionError,
    InputError,
    MissingExtraError,
    OutputExistsError,
    OutputLockedError,
    OutputPathError,
    OutputWriteError,
    ParameterFileError,
    RcsimError,
    ResultFileError,
    SweepError,
)
from .experiments.sweeps.engine import run_sweep
from .experiments.sweeps.plan import gamma_plan, load_spec
from .io.config import Config, load_config, validate_config
from .io.result import Result, Status
from .io.store import read_result, write_result
from .io.sweep_file import SweepFile, read_sweep
from .laws import Built, Law, get_law, load_law_module, register
from .model.aircraft import Aircraft, Coefficients, flight_condition, load_parameter_file
from .model.layout import Role, SignalSpec
from .model.sdu import SDU, sdu
from .sim.case import Analysis, Case, build_case, true_analysis
from .sim.simulate import simulate

__all__ = [
    "Aircraft", "Analysis", "Case", "Coefficients", "Config", "ConfigError", "DecompositionError",
    "InputError", "OutputExistsError", "OutputLockedError", "OutputPathError", "OutputWriteError",
    "ParameterFileError",
    "RcsimError",
    "Result", "ResultFileError", "Role", "SDU", "SignalSpec", "Status", "build_case", "default_output",
    "flight_condition", "load_case", "load_config", "load_parameter_file", "read_result", "run",
    "sdu", "simulate", "true_analysis", "validate_config", "write_result",
    "Built", "Law", "get_law", "load_law_module", "register",
    "SteadyRolls", "linearise", "read_rolls", "roll_diagrams", "steady_rolls", "steady_states", "trim",
    "write_rolls",
    "CampaignError", "MissingExtraError", "SweepError", "SweepFile", "gamma_plan", "load_campaign",
    "load_spec", "read_sweep", "run_campaign", "run_sweep",
]


def __getattr__(name: str):
    """``load_campaign`` and ``run_campaign``, imported on first use: a campaign draws its
    figures with matplotlib, which ``import rcsim`` (so every ``rcsim`` command) need not load."""
    if name in ("load_campaign", "run_campaign"):
        from .experiments import campaign

        return getattr(campaign, name)
    raise AttributeError(f"module 'rcsim' has no attribute {name!r}")
