"""Parameter sweeps: a base config, the keys to vary, many runs, one HDF5 file.

A sweep is planned once, up front (:func:`load_spec`, :func:`gamma_plan`): the base config is
loaded, every varied value and every run's config is validated, so a bad spec fails before any
run starts. :func:`run_sweep` then executes the runs on an executor (:mod:`rcsim.experiments.executors`),
records each finished run in an append-only journal, and writes the sweep file atomically at
the end.

Sweep spec (YAML, every key but ``base`` and ``vary`` optional)::

    base: ../configs/fc1_avsc.yaml    # the base config, relative to this file
    name: avsc_gamma                  # default: the spec file's stem
    description: ""
    mode: grid                        # grid (cartesian product, first key slowest) or zip
    fixed:                            # overrides applied to every run
      duration_s: 5.0
    vary:                             # dotted config keys; key[i] is element i (0-based)
      controller.gamma[0]: 0.1:100:log:9      # start:stop:lin|log:n
      controller.gamma[1]: [0.5, 1.0, 2.0]    # a list (numbers or strings)
      controller.C1: 10.0                     # one value
    save_histories: [0, 4]            # run indices whose time histories are kept, or all

Journal (``<out>.partial/``, removed once the sweep file is written): ``journal.jsonl`` holds a
header line (format ``rcsim-sweep-journal/1``, the sweep's fingerprint, the run count) and one
JSON line per finished run, appended and fsync'd as results arrive; ``histories/<i>.h5`` holds
kept time histories (format ``rcsim-run/1``), written before the run's journal line. A crash
loses at most the runs in flight; ``resume=True`` reads the journal and runs only the rest.

Sweep file layout (format ``rcsim-sweep/1``)::

    /                     attrs: format, name, description, created, rcsim_version,
                                 git_commit (when known), fingerprint, base_config (resolved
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
    /metrics/<name>       (n_runs,) one dataset per :data:`rcsim.sim.metrics.METRICS` entry,
                          attrs units, description; NaN where a run produced no result
    /histories/<i>        kept runs, each group laid out as an ``rcsim-run/1`` file's root

Run ``i`` of a grid has the multi-index ``numpy.unravel_index(i, shape)``.
"""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
import math
import re
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from ..base.errors import ConfigError
from ..io.config import Config, config_to_yaml, load_config
from ..io.result import Status
from ..io.store import check_writable
from ..sim.case import build_case
from ..sim.metrics import metrics
from ..sim.simulate import simulate
from .executors import Executor, LocalExecutor
from .sweep_store import (  # re-exported: the sweep API in one place
    FORMAT,
    NAN_METRICS,
    Journal,
    RunRecord,
    SweepError,
    SweepFile,
    _file_fingerprint,
    is_sweep_file,
    metric_units,
    partial_dir,
    read_records,
    read_sweep,
    write_sweep_file,
)

MODES = ("grid", "zip")
GAMMA_KEYS = {1: "controller.gamma[0]", 2: "controller.gamma[1]", 3: "controller.gamma[2]"}
"""The paper's gamma_i (1-based) and the config element it is."""

MAX_CHUNK = 8
"""Largest number of runs sent to a worker at once (more amortises nothing: a run is >= 5 ms)."""
CHUNKS_PER_WORKER = 4
"""Aim for at least this many chunks per worker, so that uneven run costs balance out."""

_KEY = re.compile(r"^(?P<path>[A-Za-z_]\w*(?:\.[A-Za-z_]\w*)*)(?:\[(?P<index>\d+)\])?$")
_RANGE = re.compile(r"^(?P<start>[^:]+):(?P<stop>[^:]+):(?P<spacing>[a-z]+):(?P<n>[^:]+)$")


# ---------------------------------------------------------------------------------- values


def parse_values(text: str) -> tuple[tuple[float, ...], str]:
    """``start:stop:lin|log:n`` -> n values, ``a,b,c`` -> a list, ``a`` -> one value.

    Returns ``(values, spacing)`` with spacing ``lin``, ``log`` or ``list``. Raises
    ``ValueError`` with the reason (the caller names the key).
    """
    s = text.strip()
    if not s:
        raise ValueError("empty value")
    if ":" in s:
        m = _RANGE.match(s)
        if m is None or m["spacing"] not in ("lin", "log"):
            raise ValueError(f"malformed range {text!r} (expected start:stop:lin|log:n)")
        try:
            start, stop, n = float(m["start"]), float(m["stop"]), int(m["n"])
        except ValueError:
            raise ValueError(f"malformed range {text!r} (start and stop numbers, n an integer)") from None
        if n < 1:
            raise ValueError(f"empty range {text!r} (n = {n})")
        if m["spacing"] == "log":
            if start <= 0 or stop <= 0:
                raise ValueError(f"log range {text!r} needs start and stop > 0")
            return tuple(float(v) for v in np.geomspace(start, stop, n)), "log"
        return tuple(float(v) for v in np.linspace(start, stop, n)), "lin"
    items = [x.strip() for x in s.split(",")]
    if any(not x for x in items):
        raise ValueError(f"empty item in list {text!r}")
    try:
        return tuple(float(x) for x in items), "list"
    except ValueError:
        raise ValueError(f"malformed list {text!r} (expected numbers separated by commas, "
                         "or start:stop:lin|log:n)") from None


def looks_log_spaced(values: Sequence[float]) -> bool:
    """Whether positive ``values`` (3 or more) have a constant ratio and no constant step."""
    v = np.asarray(values, dtype=float)
    if v.size < 3 or not np.all(v > 0):
        return False
    ratios = v[1:] / v[:-1]
    steps = np.diff(v)
    return bool(np.allclose(ratios, ratios[0], rtol=1e-6) and not np.allclose(steps, steps[0], rtol=1e-6))


def axis_label(key: str) -> str:
    """A short label for a varied key: ``controller.gamma[1]`` -> ``gamma2`` (the paper's
    1-based gamma_i), ``controller.C1`` -> ``C1``."""
    for k, v in GAMMA_KEYS.items():
        if key == v:
            return f"gamma{k}"
    m = _KEY.match(key)
    if m is None:
        return key
    leaf = m["path"].rsplit(".", 1)[-1]
    return f"{leaf}[{m['index']}]" if m["index"] is not None else leaf


# ------------------------------------------------------------------------------------ spec


class SweepSpec(BaseModel):
    """A sweep file, validated (unknown keys are errors)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    base: str
    name: str | None = None
    description: str = ""
    mode: Literal["grid", "zip"] = "grid"
    fixed: dict[str, Any] = Field(default_factory=dict)
    vary: dict[str, Any] = Field(min_length=1)
    save_histories: list[int] | Literal["all"] = Field(default_factory=list)


@dataclass(frozen=True)
class Axis:
    """One varied key and its values (numbers or strings)."""

    key: str
    values: tuple[Any, ...]
    spacing: str

    @property
    def label(self) -> str:
        return axis_label(self.key)


@dataclass(frozen=True)
class Plan:
    """A validated sweep: every run's config, built and checked before anything runs.

    ``configs[i]`` is run ``i``; ``points[i]`` its varied values (key -> value); ``meta`` the
    base case's law and flight condition (root attributes of the sweep file).
    """

    name: str
    description: str
    source: str
    base_path: Path
    base: Config
    spec_yaml: str
    mode: str
    axes: tuple[Axis, ...]
    points: tuple[dict[str, Any], ...]
    configs: tuple[Config, ...]
    histories: tuple[int, ...]
    meta: Mapping[str, Any] = field(default_factory=dict)

    @property
    def n_runs(self) -> int:
        return len(self.configs)

    @property
    def shape(self) -> tuple[int, ...]:
        """Grid: one length per axis (run ``i`` is ``unravel_index(i, shape)``); zip: (n_runs,)."""
        return tuple(len(a.values) for a in self.axes) if self.mode == "grid" else (self.n_runs,)

    @property
    def base_yaml(self) -> str:
        return config_to_yaml(self.base)

    @property
    def fingerprint(self) -> str:
        """A hash of what the runs compute (base config, points, kept histories): a journal or a
        finished file belongs to this sweep only if the fingerprints agree."""
        blob = json.dumps({"base": self.base_yaml, "mode": self.mode,
                           "axes": [[a.key, list(a.values)] for a in self.axes],
                           "histories": list(self.histories)}, sort_keys=True)
        return hashlib.sha256(blob.encode()).hexdigest()[:32]

    def describe(self, index: int) -> str:
        """``gamma1=0.1, gamma2=1`` for run ``index``."""
        return ", ".join(f"{axis_label(k)}={v:g}" if isinstance(v, float) else f"{axis_label(k)}={v}"
                         for k, v in self.points[index].items())


def _split_key(key: str) -> tuple[str, int | None]:
    m = _KEY.match(key)
    if m is None:
        raise ValueError("malformed key (expected a dotted config key such as controller.C1, "
                         "or controller.gamma[0] for one element)")
    return m["path"], (int(m["index"]) if m["index"] is not None else None)


def _lookup(dump: Mapping[str, Any], path: str) -> Any:
    node: Any = dump
    for part in path.split("."):
        if not isinstance(node, Mapping) or part not in node:
            return None
        node = node[part]
    return node


def _apply(base: Config, point: Mapping[str, Any], source: str) -> Config:
    """``base`` with the (possibly indexed) keys of ``point`` replaced; raises ConfigError."""
    dump = base.model_dump()
    updates: dict[str, Any] = {}
    for key, value in point.items():
        path, index = _split_key(key)
        if index is None:
            updates[path] = value
            continue
        vec = updates.get(path)
        if vec is None:
            current = _lookup(dump, path)
            if not isinstance(current, list):
                raise ConfigError(source, key, "unknown key" if current is None else "not a list")
            vec = list(current)
        if index >= len(vec):
            raise ConfigError(source, key, f"index {index} out of range (the list has {len(vec)} entries)")
        vec[index] = value
        updates[path] = vec
    return base.with_updates(updates, source)


def _axis_values(raw: Any) -> tuple[tuple[Any, ...], str]:
    if isinstance(raw, str):
        return parse_values(raw)
    if isinstance(raw, bool):
        raise ValueError(f"values must be numbers or strings, got {raw!r}")
    if isinstance(raw, int | float):
        return (raw,), "list"
    if not isinstance(raw, list):
        raise ValueError("expected a list of values, a range start:stop:lin|log:n, or one value")
    if not raw:
        raise ValueError("empty list of values")
    for v in raw:
        if isinstance(v, bool) or not isinstance(v, int | float | str):
            raise ValueError(f"values must be numbers or strings, got {v!r}")
    numeric = not any(isinstance(v, str) for v in raw)
    return tuple(raw), ("log" if numeric and looks_log_spaced(raw) else "list")


def _spec_error(source: str, exc: ValidationError) -> SweepError:
    err = exc.errors()[0]
    key = ".".join(str(p) for p in err["loc"]) or None
    known = {"extra_forbidden": "unknown key", "missing": "required key is missing"}
    reason = known.get(err["type"], err["msg"])
    if err["type"] == "too_short" and key == "vary":
        reason = "nothing to vary (empty mapping)"
    return SweepError(source, key, reason)


def _fix(base: Config, fixed: Mapping[str, Any], source: str, prefix: str) -> Config:
    for key, value in fixed.items():
        try:
            base = _apply(base, {key: value}, source)
        except (ConfigError, ValueError) as exc:
            raise SweepError(source, f"{prefix}{key}", getattr(exc, "reason", str(exc))) from None
    return base


def _build(spec: SweepSpec, source: str, base_path: Path,
           origins: Mapping[str, tuple[str, str]] | None = None,
           overrides: Mapping[str, Any] | None = None) -> Plan:
    """The plan of ``spec``; ``origins`` maps a vary key to the ``(source, key)`` errors name;
    ``overrides`` (``--set``) are applied after the spec's ``fixed`` and recorded in it."""
    origins = dict(origins or {})
    if not base_path.is_file():
        raise SweepError(source, "base", f"base config not found: {base_path}")
    base = _fix(load_config(base_path), spec.fixed, source, "fixed.")
    if overrides:
        base = _fix(base, overrides, "--set", "")
        spec = spec.model_copy(update={"fixed": {**spec.fixed, **overrides}})
    axes: list[Axis] = []
    for key, raw in spec.vary.items():
        src, where = origins.get(key, (source, f"vary.{key}"))
        try:
            _split_key(key)
            if key.split("[")[0] in ("name", "description"):
                raise ValueError("cannot vary the config's name or description")
            values, spacing = _axis_values(raw)
        except ValueError as exc:
            raise SweepError(src, where, str(exc)) from None
        for v in values:
            try:
                _apply(base, {key: v}, src)
            except ConfigError as exc:
                if exc.reason == "unknown key":
                    raise SweepError(src, where, "unknown config key") from None
                raise SweepError(src, where, f"value {v!r}: {exc.reason}") from None
        axes.append(Axis(key, values, spacing))
    if spec.mode == "zip" and len({len(a.values) for a in axes}) > 1:
        lens = ", ".join(f"{a.key}: {len(a.values)}" for a in axes)
        raise SweepError(source, "vary", f"zip mode needs equally many values per key ({lens})")
    combos = (itertools.product(*(a.values for a in axes)) if spec.mode == "grid"
              else zip(*(a.values for a in axes), strict=True))
    points = tuple({a.key: v for a, v in zip(axes, combo, strict=True)} for combo in combos)
    name = spec.name or Path(source).stem
    configs = []
    for i, point in enumerate(points):
        try:
            configs.append(_apply(base, {**point, "name": f"{name}_run{i}"}, source))
        except ConfigError as exc:
            desc = ", ".join(f"{k}={v!r}" for k, v in point.items())
            raise SweepError(source, f"run {i} ({desc})", f"{exc.key}: {exc.reason}") from None
    n = len(configs)
    if spec.save_histories == "all":
        histories: tuple[int, ...] = tuple(range(n))
    else:
        bad = [i for i in spec.save_histories if not 0 <= i < n]
        if bad:
            raise SweepError(source, "save_histories", f"run index {bad[0]} out of range (0..{n - 1})")
        histories = tuple(sorted(set(spec.save_histories)))
    case = build_case(base, str(base_path))
    ac = case.aircraft
    meta = {"law": case.law, "plant": base.plant, "flight_condition": ac.name,
            "flight_condition_label": ac.label, "approximate": bool(ac.approximate)}
    spec_yaml = yaml.safe_dump(spec.model_dump(mode="json"), sort_keys=False)
    return Plan(name=name, description=spec.description, source=source, base_path=base_path, base=base,
                spec_yaml=spec_yaml, mode=spec.mode, axes=tuple(axes), points=points,
                configs=tuple(configs), histories=histories, meta=meta)


def parse_histories(text: str | None) -> list[int] | Literal["all"] | None:
    """``--save-histories``: ``all`` or comma-separated run indices (None: not given)."""
    if text is None:
        return None
    if text.strip() == "all":
        return "all"
    try:
        return [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise SweepError("--save-histories", None,
                         f"expected 'all' or run indices such as 0,3,5, got {text!r}") from None


def parse_overrides(items: Sequence[str] | None) -> dict[str, Any]:
    """``--set KEY=VALUE`` options: the value is read as JSON (numbers, lists) or else a string."""
    out: dict[str, Any] = {}
    for item in items or ():
        key, sep, text = item.partition("=")
        if not sep or not key.strip():
            raise SweepError("--set", None, f"expected KEY=VALUE, got {item!r}")
        try:
            out[key.strip()] = json.loads(text)
        except json.JSONDecodeError:
            out[key.strip()] = text
    return out


def load_spec(path: str | Path, save_histories: list[int] | Literal["all"] | None = None,
              overrides: Mapping[str, Any] | None = None) -> Plan:
    """Read, validate and plan a sweep file; ``save_histories`` overrides the file's and
    ``overrides`` (dotted key -> value) are applied to every run after its ``fixed``."""
    p = Path(path)
    try:
        data = yaml.safe_load(p.read_text())
    except FileNotFoundError:
        raise SweepError(p, None, "file not found") from None
    except OSError as exc:
        raise SweepError(p, None, f"cannot read: {exc.strerror or exc}") from None
    except yaml.YAMLError as exc:
        raise SweepError(p, None, f"malformed YAML: {str(exc).splitlines()[0]}") from None
    if not isinstance(data, dict):
        raise SweepError(p, None, "a sweep spec must be a YAML mapping")
    if save_histories is not None:
        data = {**data, "save_histories": save_histories}
    try:
        spec = SweepSpec.model_validate(data)
    except ValidationError as exc:
        raise _spec_error(str(p), exc) from None
    base = Path(spec.base)
    return _build(spec, str(p), base if base.is_absolute() else p.parent / base, overrides=overrides)


def gamma_plan(base_config: str | Path, gammas: Mapping[int, str | None], name: str | None = None,
               save_histories: list[int] | Literal["all"] | None = None,
               overrides: Mapping[str, Any] | None = None) -> Plan:
    """The plan of ``rcsim sweep gamma``: ``gammas`` maps i (1, 2, 3) to the values of
    gamma_i as text (``0.1:100:log:9``, ``0.1,1,10`` or one value); None keeps the base's.
    ``overrides`` (dotted key -> value) are applied to every run."""
    base_path = Path(base_config)
    vary = {GAMMA_KEYS[i]: text for i, text in sorted(gammas.items()) if text is not None}
    if not vary:
        raise SweepError("rcsim sweep gamma", None, "give at least one of --gamma1, --gamma2, --gamma3")
    controller = load_config(base_path).controller
    if "gamma" not in type(controller).model_fields:
        raise SweepError(base_path, "controller.law", f"law {controller.law} has no gamma; vary its "
                         "parameters with a sweep spec instead")
    origins = {GAMMA_KEYS[i]: (f"--gamma{i}", GAMMA_KEYS[i]) for i in gammas}
    spec = SweepSpec(base=str(base_path.resolve()), name=name or f"{base_path.stem}_gamma", vary=vary,
                     save_histories=save_histories or [])
    return _build(spec, str(base_path), base_path, origins, overrides)


def default_sweep_output(plan: Plan, results_dir: str | Path = "results") -> Path:
    """``results/sweep_<name>.h5``."""
    return Path(results_dir) / f"sweep_{plan.name}.h5"


# ------------------------------------------------------------------------------------ runs
RunTask = tuple[int, Config, bool]
"""``(run index, config, keep the time histories)``."""


def run_point(index: int, cfg: Config, keep_history: bool = False) -> RunRecord:
    """Run one config; any exception becomes a ``failed`` record carrying its text."""
    start = time.perf_counter()
    try:
        result = simulate(build_case(cfg, cfg.name or "<sweep run>"))
    except Exception as exc:  # one bad run must not end the sweep
        return RunRecord(index, Status.FAILED, f"{type(exc).__name__}: {exc}", math.nan,
                         time.perf_counter() - start, 0, dict(NAN_METRICS))
    detail = result.status_detail
    try:
        # Targets passed explicitly: metrics() would otherwise re-parse the config YAML.
        m = metrics(result, cfg.targets.phi_star_deg, cfg.targets.alpha_star_deg)
    except Exception as exc:
        m, detail = dict(NAN_METRICS), f"{detail}; metrics failed: {type(exc).__name__}: {exc}"
    return RunRecord(index, result.status, detail, float(result.t_stop), time.perf_counter() - start,
                     int(result.stats.get("nfev", 0)), m, result if keep_history else None)


def run_chunk(tasks: Sequence[RunTask]) -> list[RunRecord]:
    """:func:`run_point` for every task (the unit of work sent to an executor)."""
    return [run_point(i, cfg, keep) for i, cfg, keep in tasks]


def warm_up(cfg: Config) -> None:
    """Compile (or load from the cache) the closed loop by running ``cfg`` for one sample, so
    that forked workers inherit the machine code."""
    short = cfg.with_updates({"duration_s": cfg.solver.output_dt_s})
    simulate(build_case(short, "<warm-up>"))


# ---------------------------------------------------------------------------------- engine


@dataclass(frozen=True)
class SweepProgress:
    """Where a running sweep stands (passed to the ``progress`` callback)."""

    done: int
    total: int
    failed: int
    left_region: int
    resumed: int


@dataclass(frozen=True)
class SweepOutcome:
    """What :func:`run_sweep` did: ``records`` in run order, ``ran`` runs executed now,
    ``resumed`` taken from the journal; ``already_complete`` if ``path`` held the sweep."""

    path: Path
    records: tuple[RunRecord, ...]
    ran: int
    resumed: int
    wall_s: float
    already_complete: bool = False

    def count(self, status: Status) -> int:
        return sum(r.status is status for r in self.records)


def _chunks(items: Sequence[int], size: int) -> list[list[int]]:
    return [list(items[k:k + size]) for k in range(0, len(items), size)]


def _progress_of(records: Mapping[int, RunRecord], total: int, resumed: int) -> SweepProgress:
    st = [r.status for r in records.values()]
    return SweepProgress(done=len(st), total=total, failed=st.count(Status.FAILED),
                         left_region=st.count(Status.LEFT_REGION), resumed=resumed)


def run_sweep(plan: Plan, out: str | Path, *, executor: Executor | None = None, resume: bool = False,
              force: bool = False, progress: Callable[[SweepProgress], None] | None = None) -> SweepOutcome:
    """Run every run of ``plan`` and write the sweep file ``out`` (atomically, at the end).

    Refuses (before running anything) to replace an existing ``out`` or discard an
    interrupted sweep's journal unless ``force``; ``resume`` continues from the journal. The
    executor defaults to :class:`~rcsim.experiments.executors.LocalExecutor` on every core.
    """
    start = time.perf_counter()
    out = Path(out)
    journal = Journal(out)
    fp = plan.fingerprint
    if resume and out.exists() and _file_fingerprint(out) == fp:
        journal.remove()
        return SweepOutcome(out, read_records(out), 0, plan.n_runs, time.perf_counter() - start, True)
    if journal.exists() and not resume and not force:
        raise SweepError(out, None, f"an interrupted sweep's journal is in {journal.dir}; "
                         "pass --resume to continue it or --force to start over")
    check_writable(out, force)
    done = journal.load(fp) if resume and journal.exists() else None
    records = dict(done or {})
    resumed = len(records)
    todo = [i for i in range(plan.n_runs) if i not in records]
    keep = set(plan.histories)
    executor = executor if executor is not None else LocalExecutor()
    if todo:
        warm_up(plan.base)
    with executor:
        # Only once the executor is up (a scheduler may be unreachable) is anything written.
        if done is None:
            journal.start(fp, plan.n_runs)
        if progress is not None:
            progress(_progress_of(records, plan.n_runs, resumed))
        size = max(1, min(MAX_CHUNK, len(todo) // (executor.workers * CHUNKS_PER_WORKER)))
        tasks = ([(i, plan.configs[i], i in keep) for i in chunk] for chunk in _chunks(todo, size))
        for batch in executor.map_unordered(run_chunk, tasks):
            journal.append(batch)
            for r in batch:
                records[r.index] = dataclasses.replace(r, result=None)
            if progress is not None:
                progress(_progress_of(records, plan.n_runs, resumed))
    ordered = tuple(records[i] for i in range(plan.n_runs))
    write_sweep_file(out, plan, ordered, journal.history_path, force=force)
    journal.remove()
    return SweepOutcome(out, ordered, len(todo), resumed, time.perf_counter() - start)


__all__ = [
    "FORMAT", "GAMMA_KEYS", "Axis", "Journal", "Plan", "RunRecord", "SweepError", "SweepFile",
    "SweepOutcome", "SweepProgress", "SweepSpec", "axis_label", "default_sweep_output", "gamma_plan",
    "is_sweep_file", "load_spec", "looks_log_spaced", "metric_units", "parse_histories", "parse_overrides",
    "parse_values",
    "partial_dir", "read_records", "read_sweep", "run_chunk", "run_point", "run_sweep", "warm_up",
    "write_sweep_file",
]
