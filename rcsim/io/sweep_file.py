"""The sweep file (format ``rcsim-sweep/1``): one HDF5 file for all the runs of a sweep or a
campaign, written atomically, read back as per-run arrays or labelled arrays (xarray, pandas).

Layout::

    /                     attrs: format, name, description, created, rcsim_version,
                                 git_commit and git_dirty (from a source checkout only),
                                 fingerprint, base_config (resolved
                                 YAML, after ``fixed``), base_config_path, spec (YAML), mode,
                                 axes (the varied keys, in order), shape (grid: one length per
                                 axis; zip: (n_runs,)), n_runs, histories (kept run indices),
                                 law, plant, flight_condition, flight_condition_label,
                                 approximate
    /params/<key>         (n_runs,) the key's value in each run; attrs label, spacing
                          (lin, log or list), values (the axis values)
    /runs/status          (n_runs,) completed, left_region or failed
    /runs/status_detail   (n_runs,) what happened and when (the exception text for a crash)
    /runs/t_stop_s, /runs/wall_s, /runs/nfev    (n_runs,)
    /runs/stiffness_per_s (n_runs,) largest |eigenvalue| of the closed loop's Jacobian at t = 0
                          (NaN if it could not be computed, and in files written before it)
    /metrics/<name>       (n_runs,) one dataset per metric, attrs units, description; NaN
                          where a run produced no result
    /histories/<i>        kept runs, each group laid out as an ``rcsim-run/1`` file's root

Run ``i`` of a grid has the multi-index ``numpy.unravel_index(i, shape)``. This module knows
the file, not the sweeps that make it (:mod:`rcsim.experiments.sweeps` plans and runs them):
plots and analyses read it without importing the experiments layer.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from ..base.clock import utc_now_iso
from ..base.errors import InputError, MissingExtraError, ResultFileError
from ..base.validation import path_argument
from .result import Result
from .store import (
    attach_time_scale,
    code_provenance,
    open_rcsim_file,
    read_dataset,
    read_group,
    read_run_group,
    reading,
    write_hdf5,
)

FORMAT = "rcsim-sweep/1"
RUN_COLUMNS = ("status", "status_detail", "t_stop_s", "wall_s", "nfev", "stiffness_per_s")
"""The datasets of ``/runs``."""

_UNITS = (("_deg2s", "deg^2 s"), ("_degps", "deg/s"), ("_deg", "deg"), ("_hz", "Hz"), ("_s", "s"))


def metric_units(name: str) -> str:
    """The unit a metric's name ends in (``_deg``, ``_degps``, ``_s``, ``_deg2s``, ``_hz``)."""
    for suffix, unit in _UNITS:
        if name.endswith(suffix):
            return unit
    return ""


EXTRA = "analysis"
"""The optional dependency group that provides xarray and pandas (:meth:`SweepFile.to_xarray`,
:meth:`SweepFile.to_pandas`), imported only when a conversion is asked for."""

_RUN_VARIABLES = (("status", "status"), ("detail", "status_detail"), ("t_stop_s", "t_stop_s"),
                  ("wall_s", "wall_s"), ("nfev", "nfev"), ("stiffness_per_s", "stiffness_per_s"))
"""(variable name, ``/runs`` dataset) of the per-run variables besides the metrics."""


def _require(module: str, what: str) -> Any:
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


@dataclass(frozen=True)
class Param:
    """One varied key as the file stores it: its label, spacing, axis values and the value it
    took in each run."""

    key: str
    label: str
    spacing: str
    values: Sequence[Any]
    column: Sequence[Any]


def _column(values: Sequence[Any]) -> np.ndarray:
    if any(isinstance(v, str) for v in values):
        return np.array([str(v) for v in values], dtype=h5py.string_dtype())
    if all(isinstance(v, int) for v in values):
        return np.array(values, dtype=np.int64)
    return np.array(values, dtype=np.float64)


def _strings(values: Sequence[str]) -> np.ndarray:
    return np.array(list(values), dtype=h5py.string_dtype())


def write_sweep_file(path: str | Path, *, attrs: Mapping[str, Any], shape: Sequence[int],
                     params: Sequence[Param], runs: Mapping[str, Sequence[Any]],
                     metrics: Mapping[str, tuple[Sequence[float], str]], histories: Sequence[int],
                     history_path: Callable[[int], Path], force: bool = False) -> Path:
    """Write a sweep file atomically (layout in the module docstring).

    ``attrs`` are the root attributes the sweep supplies (name, description, fingerprint,
    base_config, base_config_path, spec, mode, law, ...); ``runs`` the :data:`RUN_COLUMNS`;
    ``metrics`` maps a name to its per-run values and description. Kept histories are copied
    from the ``rcsim-run/1`` files ``history_path(i)``.
    """

    def write(f: h5py.File) -> None:
        a = f.attrs
        a["format"] = FORMAT
        a["created"] = utc_now_iso()
        a.update(code_provenance())
        for k, v in attrs.items():
            a[k] = v
        a["axes"] = _strings([p.key for p in params])
        a["shape"] = np.array(shape, dtype=np.int64)
        a["n_runs"] = len(runs["status"])
        a["histories"] = np.array(histories, dtype=np.int64)
        g = f.create_group("params")
        for p in params:
            ds = g.create_dataset(p.key, data=_column(list(p.column)))
            ds.attrs["label"] = p.label
            ds.attrs["spacing"] = p.spacing
            ds.attrs["values"] = _column(list(p.values))
        g = f.create_group("runs")
        g.create_dataset("status", data=_strings(runs["status"]))
        g.create_dataset("status_detail", data=_strings(runs["status_detail"]))
        for k in ("t_stop_s", "wall_s"):
            g.create_dataset(k, data=np.array(runs[k], dtype=np.float64))
        g.create_dataset("nfev", data=np.array(runs["nfev"], dtype=np.int64))
        if "stiffness_per_s" in runs:
            g.create_dataset("stiffness_per_s", data=np.array(runs["stiffness_per_s"], dtype=np.float64))
        g = f.create_group("metrics")
        for name, (values, description) in metrics.items():
            ds = g.create_dataset(name, data=np.array(values, dtype=np.float64))
            ds.attrs["units"] = metric_units(name)
            ds.attrs["description"] = description
        h = f.create_group("histories")
        for i in histories:
            dst = h.create_group(str(i))
            with h5py.File(history_path(i), "r") as src:
                for k, v in src.attrs.items():
                    dst.attrs[k] = v
                for member in src:
                    src.copy(src[member], dst, name=member)
            if "signals" in dst:
                attach_time_scale(dst["signals"])  # the copy lost the references to t

    return write_hdf5(path, write, force)


@dataclass(frozen=True)
class SweepFile:
    """A sweep file read back: per-run arrays (n_runs,) keyed by name, root ``attrs``.

    :meth:`to_xarray` and :meth:`to_pandas` give the same data as labelled arrays (the
    ``analysis`` extra: ``pip install 'rcsim[analysis]'``).
    """

    path: Path
    attrs: Mapping[str, Any]
    axes: tuple[str, ...]
    shape: tuple[int, ...]
    params: Mapping[str, np.ndarray]
    param_attrs: Mapping[str, Mapping[str, Any]]
    runs: Mapping[str, np.ndarray]
    metrics: Mapping[str, np.ndarray]
    metric_attrs: Mapping[str, Mapping[str, Any]]
    histories: tuple[int, ...]

    @property
    def name(self) -> str:
        return str(self.attrs.get("name", self.path.stem))

    @property
    def mode(self) -> str:
        return str(self.attrs.get("mode", "grid"))

    @property
    def n_runs(self) -> int:
        return int(self.attrs.get("n_runs", 0))

    def axis_values(self, key: str) -> np.ndarray:
        """The values of the varied ``key`` (its axis, not its per-run column)."""
        return np.atleast_1d(self.param_attrs[key].get("values", np.unique(self.params[key])))

    def label(self, key: str) -> str:
        """A short label of the varied ``key`` (``gamma1``, ``C1``), as the sweep stored it."""
        return str(self.param_attrs[key].get("label", key))

    def is_log(self, key: str) -> bool:
        """Whether the sweep found the values of ``key`` log-spaced."""
        return self.axis_values(key).dtype.kind in "fi" and self.param_attrs[key].get("spacing") == "log"

    def history(self, index: int) -> Result:
        """The kept time histories of run ``index`` (``--save-histories``) as a
        :class:`~rcsim.io.result.Result`, read from ``/histories/<index>``; a run whose histories
        were not kept is an :class:`~rcsim.base.errors.InputError` naming the kept ones."""
        if isinstance(index, bool) or not isinstance(index, int | np.integer):
            raise TypeError(f"history(index): index must be a run index (int), got {type(index).__name__}")
        if int(index) not in self.histories:
            kept = ", ".join(map(str, self.histories)) or "none; run the sweep with --save-histories"
            raise InputError(self.path, f"histories/{index}",
                             f"run {index} has no kept histories (kept: {kept})")
        with open_rcsim_file(self.path, FORMAT, "sweep") as f:
            kept = read_group(f, "histories", self.path)
            return read_run_group(read_group(kept, str(int(index)), self.path), self.path)

    def _per_run(self) -> dict[str, tuple[np.ndarray, dict[str, Any]]]:
        """Every per-run variable: ``name -> (values (n_runs,), attrs)``, metrics last."""
        out = {name: (_plain(self.runs[ds]), {}) for name, ds in _RUN_VARIABLES if ds in self.runs}
        for name, values in self.metrics.items():
            out[name] = (np.asarray(values, dtype=float), dict(self.metric_attrs.get(name, {})))
        return out

    def to_xarray(self) -> Any:
        """The sweep as an ``xarray.Dataset``. A grid sweep is an N-D array whose dimensions are
        the swept keys (in the sweep's order, first key slowest) with their values as
        coordinates; a zip sweep has one dimension ``run`` with every swept key as a coordinate
        along it. Data variables: every metric (attrs ``units``, ``description``), ``status``,
        ``detail``, ``t_stop_s``, ``wall_s``, ``nfev``, ``stiffness_per_s`` (files written
        before it had none); the coordinate ``run`` gives each cell's run index; the file's root
        attributes become the Dataset's. Needs the ``analysis`` extra."""
        xr = _require("xarray", "to_xarray()")
        run = np.arange(self.n_runs)
        if self.mode == "grid" and self.axes:
            dims, shape = tuple(self.axes), tuple(self.shape)
            coords: dict[str, Any] = {
                k: xr.Variable(k, _plain(self.axis_values(k)), attrs=dict(self.param_attrs[k])) for k in dims}
            coords["run"] = (dims, run.reshape(shape))
        else:
            dims, shape = ("run",), (self.n_runs,)
            coords = {"run": run}
            for k in self.axes:
                attrs = {a: v for a, v in self.param_attrs[k].items() if a != "values"}
                coords[k] = xr.Variable("run", _plain(self.params[k]), attrs=attrs)
        data = {name: xr.Variable(dims, values.reshape(shape), attrs=attrs)
                for name, (values, attrs) in self._per_run().items()}
        attrs = {k: v.tolist() if isinstance(v, np.ndarray) else v for k, v in self.attrs.items()}
        return xr.Dataset(data, coords=coords, attrs=attrs)

    def to_pandas(self) -> Any:
        """The sweep as a ``pandas.DataFrame``: index ``run``; columns the swept keys,
        ``status``, ``detail``, ``t_stop_s``, ``wall_s``, ``nfev``, ``stiffness_per_s`` and the
        metrics (units in ``DataFrame.attrs["units"]``). Needs the ``analysis`` extra."""
        pd = _require("pandas", "to_pandas()")
        columns: dict[str, Any] = {k: _plain(self.params[k]) for k in self.axes}
        variables = self._per_run()
        columns.update({name: values for name, (values, _) in variables.items()})
        frame = pd.DataFrame(columns, index=pd.RangeIndex(self.n_runs, name="run"))
        frame.attrs["units"] = {name: a["units"] for name, (_, a) in variables.items() if "units" in a}
        frame.attrs["name"] = self.attrs.get("name", "")
        return frame


def _decode(v: Any) -> Any:
    if isinstance(v, bytes):
        return v.decode()
    if isinstance(v, np.ndarray) and v.dtype.kind in "OS":
        return np.array([x.decode() if isinstance(x, bytes) else str(x) for x in v.ravel()],
                        dtype=object).reshape(v.shape)
    if isinstance(v, np.generic):
        return v.item()
    return v


def is_sweep_file(path: str | Path) -> bool:
    """Whether ``path`` is an HDF5 file in the ``rcsim-sweep`` format (False if missing)."""
    try:
        with h5py.File(path, "r") as f:
            found = _decode(f.attrs.get("format", ""))
            return isinstance(found, str) and found == FORMAT
    except (OSError, ValueError):
        return False


def read_sweep(path: str | Path) -> SweepFile:
    """Read a sweep (or campaign) file; a missing, foreign, incomplete or damaged file is a
    :class:`~rcsim.base.errors.ResultFileError`."""
    path = path_argument(path, "path", "read_sweep")
    with open_rcsim_file(path, FORMAT, "sweep") as f, reading(path):
        attrs = {k: _decode(v) for k, v in f.attrs.items()}
        axes = tuple(str(k) for k in np.atleast_1d(attrs.get("axes", ())))
        groups = {name: read_group(f, name, path) for name in ("params", "runs", "metrics")}

        def read(group: str, key: str) -> Any:
            return _decode(read_dataset(groups[group], key, path))

        params = {k: read("params", k) for k in axes}
        param_attrs = {k: {a: _decode(v) for a, v in groups["params"][k].attrs.items()} for k in axes}
        runs = {k: read("runs", k) for k in groups["runs"]}
        mets = {k: read_dataset(groups["metrics"], k, path) for k in groups["metrics"]}
        met_attrs = {k: {a: _decode(v) for a, v in ds.attrs.items()} for k, ds in groups["metrics"].items()}
        if "status" not in runs:
            raise ResultFileError(path, "runs/status", "missing")
        return SweepFile(path=path, attrs=attrs, axes=axes,
                         shape=tuple(int(n) for n in np.atleast_1d(attrs.get("shape", ()))),
                         params=params, param_attrs=param_attrs, runs=runs, metrics=mets,
                         metric_attrs=met_attrs,
                         histories=tuple(int(i) for i in np.atleast_1d(attrs.get("histories", ()))))


def file_fingerprint(path: str | Path) -> str | None:
    """The ``fingerprint`` attribute of the sweep file ``path`` (None if unreadable)."""
    try:
        with h5py.File(path, "r") as f:
            return _decode(f.attrs.get("fingerprint"))
    except OSError:
        return None


__all__ = ["FORMAT", "RUN_COLUMNS", "Param", "SweepFile", "file_fingerprint", "is_sweep_file", "metric_units",
           "read_sweep", "write_sweep_file"]
