"""The Python API: everything the CLI does, callable from a notebook.

>>> import rcsim
>>> result = rcsim.run("configs/fc1_avsc.yaml")          # load, build, simulate
>>> result.summary()["beta_peak_abs_deg"]
>>> rcsim.write_result(result, "results/fc1_avsc.h5")
"""

from __future__ import annotations

from pathlib import Path

from .base.validation import path_argument
from .io.config import Config, load_config
from .io.result import Result
from .io.store import check_writable, write_result
from .sim.case import Case, build_case
from .sim.simulate import simulate


def load_case(config: str | Path | Config, source: str | None = None) -> Case:
    """A :class:`Case` from a config path or an already validated :class:`Config`."""
    if isinstance(config, Config):
        return build_case(config, source or (config.name or "<config>"))
    path = path_argument(config, "config", "load_case")
    return build_case(load_config(path), str(path))


def run(
    config: str | Path | Config,
    out: str | Path | None = None,
    force: bool = False,
    number: bool = False,
) -> Result:
    """Load ``config`` (a path or a :class:`Config`), simulate it, and optionally write the
    result to ``out`` (HDF5, atomically; refuses to overwrite unless ``force``; with ``number``
    an existing ``out`` is kept and the result goes to ``NAME-2.h5``, ...)."""
    if not isinstance(config, Config):
        path_argument(config, "config", "run")
    if out is not None:
        out = path_argument(out, "out", "run")
    case = load_case(config)
    if out is not None:
        check_writable(out, force or number)  # fail before the simulation, not after it
    result = simulate(case)
    if out is not None:
        write_result(result, out, force=force, number=number)
    return result


def default_output(config_path: str | Path, results_dir: str | Path = "results") -> Path:
    """``results/<config-stem>.h5``."""
    return Path(results_dir) / f"{Path(config_path).stem}.h5"
