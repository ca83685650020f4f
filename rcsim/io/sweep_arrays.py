"""A sweep file as labelled arrays: an ``xarray.Dataset`` on the swept keys, a
``pandas.DataFrame`` of one row per run.

:func:`to_xarray`: a grid sweep is an N-D array whose dimensions are the swept keys (in the
sweep's order, first key slowest) with their values as coordinates; a zip sweep has one
dimension ``run`` with every swept key as a coordinate along it. Data variables: every metric
(attrs ``units``, ``description``), ``status``, ``detail``, ``t_stop_s``, ``wall_s``, ``nfev``,
``stiffness_per_s`` (files written before it had none);
the coordinate ``run`` gives each cell's run index. The file's root attributes become the
Dataset's.

:func:`to_pandas`: index ``run``; columns the swept keys, ``status``, ``detail``, ``t_stop_s``,
``wall_s``, ``nfev``, ``stiffness_per_s`` and the metrics (units in ``DataFrame.attrs["units"]``).

xarray and pandas are the optional ``analysis`` extra (``pip install 'rcsim[analysis]'``),
imported only here, when a conversion is asked for.
"""

from __future__ import annotations

import importlib
from collections.abc import Mapping
from typing import Any, Protocol

import numpy as np

from ..base.errors import MissingExtraError

EXTRA = "analysis"
"""The optional dependency group that provides xarray and pandas."""

_RUN_VARIABLES = (("status", "status"), ("detail", "status_detail"), ("t_stop_s", "t_stop_s"),
                  ("wall_s", "wall_s"), ("nfev", "nfev"), ("stiffness_per_s", "stiffness_per_s"))
"""(variable name, ``/runs`` dataset) of the per-run variables besides the metrics."""


class SweepTable(Protocol):
    """What the conversions read of a :class:`rcsim.io.sweep_file.SweepFile`."""

    attrs: Mapping[str, Any]
    axes: tuple[str, ...]
    shape: tuple[int, ...]
    params: Mapping[str, np.ndarray]
    param_attrs: Mapping[str, Mapping[str, Any]]
    runs: Mapping[str, np.ndarray]
    metrics: Mapping[str, np.ndarray]
    metric_attrs: Mapping[str, Mapping[str, Any]]

    @property
    def mode(self) -> str: ...

    @property
    def n_runs(self) -> int: ...

    def axis_values(self, key: str) -> np.ndarray: ...


def require(module: str, what: str) -> Any:
    """Import the optional ``module``; without it, a one-line :class:`MissingExtraError`."""
    try:
        return importlib.import_module(module)
    except ImportError:
        raise MissingExtraError(f"{what} needs {module}, which is not installed: "
                                f"pip install 'rcsim[{EXTRA}]'") from None


def _plain(values: Any) -> np.ndarray:
    """Strings as a unicode array (not object), numbers as they are."""
    a = np.asarray(values)
    return a.astype(str) if a.dtype.kind in "OS" else a


def _attrs(sf: SweepTable) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in sf.attrs.items():
        out[k] = v.tolist() if isinstance(v, np.ndarray) else v
    return out


def _per_run(sf: SweepTable) -> dict[str, tuple[np.ndarray, dict[str, Any]]]:
    """Every per-run variable: ``name -> (values (n_runs,), attrs)``, metrics last."""
    out = {name: (_plain(sf.runs[ds]), {}) for name, ds in _RUN_VARIABLES if ds in sf.runs}
    for name, values in sf.metrics.items():
        out[name] = (np.asarray(values, dtype=float), dict(sf.metric_attrs.get(name, {})))
    return out


def to_xarray(sf: SweepTable) -> Any:
    """The sweep as an ``xarray.Dataset`` (module docstring)."""
    xr = require("xarray", "to_xarray()")
    run = np.arange(sf.n_runs)
    if sf.mode == "grid" and sf.axes:
        dims = tuple(sf.axes)
        shape = tuple(sf.shape)
        coords: dict[str, Any] = {
            k: xr.Variable(k, _plain(sf.axis_values(k)), attrs=dict(sf.param_attrs[k])) for k in dims}
        coords["run"] = (dims, run.reshape(shape))
    else:
        dims, shape = ("run",), (sf.n_runs,)
        coords = {"run": run}
        for k in sf.axes:
            attrs = {a: v for a, v in sf.param_attrs[k].items() if a != "values"}
            coords[k] = xr.Variable("run", _plain(sf.params[k]), attrs=attrs)
    data = {name: xr.Variable(dims, values.reshape(shape), attrs=attrs)
            for name, (values, attrs) in _per_run(sf).items()}
    return xr.Dataset(data, coords=coords, attrs=_attrs(sf))


def to_pandas(sf: SweepTable) -> Any:
    """The sweep as a ``pandas.DataFrame``, one row per run (module docstring)."""
    pd = require("pandas", "to_pandas()")
    columns: dict[str, Any] = {k: _plain(sf.params[k]) for k in sf.axes}
    variables = _per_run(sf)
    columns.update({name: values for name, (values, _) in variables.items()})
    frame = pd.DataFrame(columns, index=pd.RangeIndex(sf.n_runs, name="run"))
    frame.attrs["units"] = {name: a["units"] for name, (_, a) in variables.items() if "units" in a}
    frame.attrs["name"] = sf.attrs.get("name", "")
    return frame


__all__ = ["EXTRA", "SweepTable", "require", "to_pandas", "to_xarray"]
