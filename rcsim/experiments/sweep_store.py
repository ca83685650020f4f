"""Storage of sweeps: the per-run record, the crash-safe journal and the sweep file.

Run records are what a sweep keeps of each run (status, detail, wall time, evaluations, every
metric). The journal (``<out>.partial/journal.jsonl``) receives them as they arrive, fsync'd,
so that a crash loses at most the runs in flight; the sweep file (format ``rcsim-sweep/1``,
layout in :mod:`rcsim.experiments.sweep`) is written from them atomically at the end.
"""

from __future__ import annotations

import datetime as _dt
import json
import math
import os
import shutil
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import h5py
import numpy as np

from ..base.errors import InputError, ResultFileError
from ..io.result import Result, Status
from ..io.store import atomic_write, git_commit, open_rcsim_file, rcsim_version, write_result
from ..sim.metrics import METRICS

if TYPE_CHECKING:  # only for annotations: rcsim.experiments.sweep imports this module
    from .sweep import Plan

FORMAT = "rcsim-sweep/1"
JOURNAL_FORMAT = "rcsim-sweep-journal/1"
NAN_METRICS = {k: math.nan for k in METRICS}


class SweepError(InputError):
    """An invalid sweep spec, sweep option or sweep output state."""



@dataclass(frozen=True)
class RunRecord:
    """How one run of a sweep ended and its metrics; ``result`` when its histories are kept."""

    index: int
    status: Status
    status_detail: str
    t_stop_s: float
    wall_s: float
    nfev: int
    metrics: Mapping[str, float]
    result: Result | None = field(default=None, compare=False)

    def to_json(self) -> str:
        return json.dumps({"index": self.index, "status": self.status.value, "detail": self.status_detail,
                           "t_stop_s": self.t_stop_s, "wall_s": self.wall_s, "nfev": self.nfev,
                           "metrics": dict(self.metrics), "history": self.result is not None})

    @classmethod
    def from_json(cls, line: str) -> RunRecord:
        d = json.loads(line)
        return cls(index=int(d["index"]), status=Status(d["status"]), status_detail=d["detail"],
                   t_stop_s=float(d["t_stop_s"]), wall_s=float(d["wall_s"]), nfev=int(d["nfev"]),
                   metrics={k: float(d["metrics"][k]) for k in METRICS})


# --------------------------------------------------------------------------------- journal


def partial_dir(out: str | Path) -> Path:
    """Where an unfinished sweep writing ``out`` keeps its journal: ``<out>.partial/``."""
    out = Path(out)
    return out.with_name(out.name + ".partial")


class Journal:
    """The append-only record of finished runs of the sweep writing ``out``."""

    def __init__(self, out: str | Path) -> None:
        self.dir = partial_dir(out)
        self.path = self.dir / "journal.jsonl"
        self.histories = self.dir / "histories"

    def exists(self) -> bool:
        return self.path.exists()

    def history_path(self, index: int) -> Path:
        return self.histories / f"{index}.h5"

    def start(self, fingerprint: str, n_runs: int) -> None:
        """A fresh journal (any previous one is discarded)."""
        self.remove()
        self.histories.mkdir(parents=True)
        header = {"format": JOURNAL_FORMAT, "fingerprint": fingerprint, "n_runs": n_runs,
                  "created": _now()}
        with open(self.path, "w") as f:
            f.write(json.dumps(header) + "\n")
            f.flush()
            os.fsync(f.fileno())

    def load(self, fingerprint: str) -> dict[int, RunRecord]:
        """The finished runs. A last line cut short by a crash is dropped (and cut from the
        file); a run whose kept histories are missing counts as not finished."""
        raw = self.path.read_bytes()
        end = raw.rfind(b"\n") + 1
        if end < len(raw):
            with open(self.path, "r+b") as f:
                f.truncate(end)
        lines = raw[:end].decode().splitlines()
        try:
            header = json.loads(lines[0]) if lines else {}
        except json.JSONDecodeError:
            header = {}
        if header.get("format") != JOURNAL_FORMAT:
            raise SweepError(self.path, None, "not an rcsim sweep journal; pass --force to start over")
        if header.get("fingerprint") != fingerprint:
            raise SweepError(self.path, "fingerprint", "the journal belongs to a different sweep (the "
                             "spec or the base config changed); pass --force to start over")
        done: dict[int, RunRecord] = {}
        for n, line in enumerate(lines[1:], start=2):
            try:
                rec = RunRecord.from_json(line)
                keep = json.loads(line)["history"]
            except (json.JSONDecodeError, KeyError, TypeError, ValueError):
                raise SweepError(self.path, f"line {n}", "corrupt; pass --force to start over") from None
            if not keep or self.history_path(rec.index).exists():
                done[rec.index] = rec
        return done

    def append(self, records: Iterable[RunRecord]) -> None:
        """Record finished runs: kept histories first, then one line each, then one fsync."""
        records = list(records)
        for r in records:
            if r.result is not None:
                write_result(r.result, self.history_path(r.index), force=True)
        with open(self.path, "a") as f:
            for r in records:
                f.write(r.to_json() + "\n")
            f.flush()
            os.fsync(f.fileno())

    def remove(self) -> None:
        if self.dir.exists():
            shutil.rmtree(self.dir)


def _now() -> str:
    return _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")


# ------------------------------------------------------------------------------ sweep file


def metric_units(name: str) -> str:
    """The unit a metric's name ends in (``_deg``, ``_degps``, ``_s``, ``_deg2s``)."""
    for suffix, unit in (("_deg2s", "deg^2 s"), ("_degps", "deg/s"), ("_deg", "deg"), ("_s", "s")):
        if name.endswith(suffix):
            return unit
    return ""


def _column(values: Sequence[Any]) -> np.ndarray:
    if any(isinstance(v, str) for v in values):
        return np.array([str(v) for v in values], dtype=h5py.string_dtype())
    if all(isinstance(v, int) for v in values):
        return np.array(values, dtype=np.int64)
    return np.array(values, dtype=np.float64)


def _strings(values: Sequence[str]) -> np.ndarray:
    return np.array(list(values), dtype=h5py.string_dtype())


def write_sweep_file(path: str | Path, plan: Plan, records: Sequence[RunRecord],
                     history_path: Callable[[int], Path], force: bool = False) -> Path:
    """Write the sweep file (layout in the module docstring) atomically; kept histories are
    copied from the ``rcsim-run/1`` files ``history_path(i)``."""

    def write(tmp: Path) -> None:
        with h5py.File(tmp, "w") as f:
            a = f.attrs
            a["format"] = FORMAT
            a["name"] = plan.name
            a["description"] = plan.description
            a["created"] = _now()
            a["rcsim_version"] = rcsim_version()
            commit = git_commit()
            if commit:
                a["git_commit"] = commit
            a["fingerprint"] = plan.fingerprint
            a["base_config"] = plan.base_yaml
            a["base_config_path"] = str(plan.base_path)
            a["spec"] = plan.spec_yaml
            a["mode"] = plan.mode
            a["axes"] = _strings([ax.key for ax in plan.axes])
            a["shape"] = np.array(plan.shape, dtype=np.int64)
            a["n_runs"] = plan.n_runs
            a["histories"] = np.array(plan.histories, dtype=np.int64)
            for k, v in plan.meta.items():
                a[k] = v
            g = f.create_group("params")
            for ax in plan.axes:
                ds = g.create_dataset(ax.key, data=_column([p[ax.key] for p in plan.points]))
                ds.attrs["label"] = ax.label
                ds.attrs["spacing"] = ax.spacing
                ds.attrs["values"] = _column(ax.values)
            g = f.create_group("runs")
            g.create_dataset("status", data=_strings([r.status.value for r in records]))
            g.create_dataset("status_detail", data=_strings([r.status_detail for r in records]))
            g.create_dataset("t_stop_s", data=np.array([r.t_stop_s for r in records]))
            g.create_dataset("wall_s", data=np.array([r.wall_s for r in records]))
            g.create_dataset("nfev", data=np.array([r.nfev for r in records], dtype=np.int64))
            g = f.create_group("metrics")
            for name, description in METRICS.items():
                ds = g.create_dataset(name, data=np.array([r.metrics[name] for r in records]))
                ds.attrs["units"] = metric_units(name)
                ds.attrs["description"] = description
            h = f.create_group("histories")
            for i in plan.histories:
                dst = h.create_group(str(i))
                with h5py.File(history_path(i), "r") as src:
                    for k, v in src.attrs.items():
                        dst.attrs[k] = v
                    for member in src:
                        src.copy(src[member], dst, name=member)

    return atomic_write(path, write, force)


@dataclass(frozen=True)
class SweepFile:
    """A sweep file read back: per-run arrays (n_runs,) keyed by name, root ``attrs``."""

    path: Path
    attrs: Mapping[str, Any]
    axes: tuple[str, ...]
    shape: tuple[int, ...]
    params: Mapping[str, np.ndarray]
    param_attrs: Mapping[str, Mapping[str, Any]]
    runs: Mapping[str, np.ndarray]
    metrics: Mapping[str, np.ndarray]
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


def _decode(v: Any) -> Any:
    if isinstance(v, bytes):
        return v.decode()
    if isinstance(v, np.ndarray) and v.dtype.kind in "OS":
        return np.array([x.decode() if isinstance(x, bytes) else str(x) for x in v.ravel()],
                        dtype=object).reshape(v.shape)
    if isinstance(v, np.generic):
        return v.item()
    return v


def _open_sweep(path: Path) -> h5py.File:
    return open_rcsim_file(path, FORMAT, "sweep")


def is_sweep_file(path: str | Path) -> bool:
    """Whether ``path`` is an HDF5 file in the ``rcsim-sweep`` format (False if missing)."""
    try:
        with h5py.File(path, "r") as f:
            return _decode(f.attrs.get("format", "")) == FORMAT
    except (OSError, ValueError):
        return False


def read_sweep(path: str | Path) -> SweepFile:
    """Read a sweep file; a missing, foreign or incomplete file is a ResultFileError."""
    path = Path(path)
    with _open_sweep(path) as f:
        try:
            attrs = {k: _decode(v) for k, v in f.attrs.items()}
            axes = tuple(str(k) for k in np.atleast_1d(attrs.get("axes", ())))
            params = {k: _decode(f["params"][k][()]) for k in axes}
            param_attrs = {k: {a: _decode(v) for a, v in f["params"][k].attrs.items()} for k in axes}
            runs = {k: _decode(ds[()]) for k, ds in f["runs"].items()}
            mets = {k: ds[()] for k, ds in f["metrics"].items()}
        except KeyError as exc:
            raise ResultFileError(path, None, f"incomplete sweep file: {exc}") from None
        return SweepFile(path=path, attrs=attrs, axes=axes,
                         shape=tuple(int(n) for n in np.atleast_1d(attrs.get("shape", ()))),
                         params=params, param_attrs=param_attrs, runs=runs, metrics=mets,
                         histories=tuple(int(i) for i in np.atleast_1d(attrs.get("histories", ()))))


def _file_fingerprint(path: Path) -> str | None:
    try:
        with h5py.File(path, "r") as f:
            return _decode(f.attrs.get("fingerprint"))
    except OSError:
        return None


def read_records(path: str | Path) -> tuple[RunRecord, ...]:
    """The run records of a sweep file (without histories)."""
    sf = read_sweep(path)
    r = sf.runs
    return tuple(
        RunRecord(index=i, status=Status(r["status"][i]), status_detail=str(r["status_detail"][i]),
                  t_stop_s=float(r["t_stop_s"][i]), wall_s=float(r["wall_s"][i]), nfev=int(r["nfev"][i]),
                  metrics={k: float(v[i]) for k, v in sf.metrics.items()})
        for i in range(sf.n_runs)
    )


__all__ = ["FORMAT", "JOURNAL_FORMAT", "NAN_METRICS", "Journal", "RunRecord", "SweepError", "SweepFile",
           "is_sweep_file", "metric_units", "partial_dir", "read_records", "read_sweep", "write_sweep_file"]
