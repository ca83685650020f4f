"""rcsim: adaptive sliding-mode and adaptive backstepping control of aircraft roll-coupled
maneuvers with an SDU-decomposed high-frequency gain matrix (Lee, Nambisan & Singh).

The data flow is one line: config (validated) -> case -> simulate -> result -> HDF5 -> plots.
Sweeps and campaigns (:func:`load_spec`, :func:`gamma_plan`, :func:`run_sweep`,
:func:`load_campaign`, :func:`run_campaign`) write one sweep file; :func:`read_sweep` reads it
back, ``.to_xarray()`` and ``.to_pandas()`` as labelled arrays.

Every name is imported on first use (:data:`_EXPORTS`): ``import rcsim`` itself loads nothing
heavy, so the command line starts fast and a command loads only what it needs.
"""

from __future__ import annotations

import importlib

_EXPORTS: dict[str, tuple[str, ...]] = {
    "rcsim.analysis": ("SteadyRolls", "linearise", "read_rolls", "roll_diagrams", "steady_rolls",
                       "steady_states", "trim", "write_rolls"),
    "rcsim.api": ("default_output", "load_case", "run"),
    "rcsim.base.errors": ("CampaignError", "ConfigError", "DecompositionError", "InputError",
                          "MissingExtraError", "OutputExistsError", "OutputLockedError", "OutputPathError",
                          "OutputWriteError", "ParameterFileError", "RcsimError", "ResultFileError",
                          "SweepError"),
    "rcsim.experiments.campaign": ("load_campaign", "run_campaign"),
    "rcsim.experiments.margins": ("loop_margins",),
    "rcsim.experiments.sweeps.engine": ("run_sweep",),
    "rcsim.experiments.sweeps.plan": ("gamma_plan", "load_spec"),
    "rcsim.io.config": ("Config", "load_config", "validate_config"),
    "rcsim.io.result": ("Result", "Status"),
    "rcsim.io.store": ("read_result", "write_result"),
    "rcsim.io.sweep_file": ("SweepFile", "read_sweep"),
    "rcsim.laws": ("Built", "Law", "get_law", "load_law_module", "register"),
    "rcsim.model.aircraft": ("Aircraft", "Coefficients", "flight_condition", "load_parameter_file"),
    "rcsim.model.layout": ("Role", "SignalSpec"),
    "rcsim.model.sdu": ("SDU", "sdu"),
    "rcsim.sim.case": ("Analysis", "Case", "build_case", "true_analysis"),
    "rcsim.sim.simulate": ("simulate",),
}
"""Module -> the public names it provides."""
_MODULE_OF = {name: module for module, names in _EXPORTS.items() for name in names}

__all__ = sorted(_MODULE_OF)


def __getattr__(name: str):
    module = _MODULE_OF.get(name)
    if module is None:
        raise AttributeError(f"module 'rcsim' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value  # once: later lookups are plain attribute reads
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})
