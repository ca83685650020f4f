"""rcsim: adaptive sliding-mode and adaptive backstepping control of aircraft roll-coupled
maneuvers with an SDU-decomposed high-frequency gain matrix (Lee, Nambisan & Singh).

The data flow is one line: config (validated) -> case -> simulate -> result -> HDF5 -> plots.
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
    ConfigError,
    DecompositionError,
    InputError,
    OutputExistsError,
    ParameterFileError,
    RcsimError,
    ResultFileError,
)
from .io.config import Config, load_config, validate_config
from .io.result import Result, Status
from .io.store import read_result, write_result
from .laws import Built, Law, get_law, load_law_module, register
from .model.aircraft import Aircraft, Coefficients, flight_condition, load_parameter_file
from .model.sdu import SDU, sdu
from .sim.case import Analysis, Case, build_case, true_analysis
from .sim.simulate import simulate

__all__ = [
    "Aircraft", "Analysis", "Case", "Coefficients", "Config", "ConfigError", "DecompositionError",
    "InputError", "OutputExistsError", "ParameterFileError", "RcsimError",
    "Result", "ResultFileError", "SDU", "Status", "build_case", "default_output",
    "flight_condition", "load_case", "load_config", "load_parameter_file", "read_result", "run",
    "sdu", "simulate", "true_analysis", "validate_config", "write_result",
    "Built", "Law", "get_law", "load_law_module", "register",
    "SteadyRolls", "linearise", "read_rolls", "roll_diagrams", "steady_rolls", "steady_states", "trim",
    "write_rolls",
]
