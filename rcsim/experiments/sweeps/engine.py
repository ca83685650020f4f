"""The sweep engine: run a :class:`~rcsim.experiments.sweeps.plan.Plan` on an executor, journal
every finished run, write the sweep file atomically at the end.

Every run is ``simulate(build_case(config))`` followed by :func:`rcsim.sim.metrics.metrics`,
exactly what a single run computes; an exception inside a run becomes a ``failed`` record and
the sweep goes on.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from ...base.errors import InputError, SweepError
from ...base.validation import path_argument, type_argument
from ...io.config import Config
from ...io.lock import output_lock
from ...io.result import Status
from ...io.store import check_writable
from ...io.sweep_file import file_fingerprint
from ...sim.case import build_case
from ...sim.linear import stiffness
from ...sim.metrics import metrics
from ...sim.simulate import simulate
from ..executors import Executor, LocalExecutor
from .journal import Journal
from .plan import Plan
from .records import NAN_METRICS, RunRecord, read_records, write_records

MAX_CHUNK = 8
"""Largest number of runs sent to a worker at once (more amortises nothing: a run is >= 5 ms)."""
CHUNKS_PER_WORKER = 4
"""Aim for at least this many chunks per worker, so that uneven run costs balance out."""

RunTask = tuple[int, Config, bool]
"""``(run index, config, keep the time histories)``."""


def run_point(index: int, cfg: Config, keep_history: bool = False) -> RunRecord:
    """Run one config; any exception becomes a ``failed`` record carrying its text."""
    start = time.perf_counter()
    try:
        case = build_case(cfg, cfg.name or "<sweep run>")
        result = simulate(case)
    except Exception as exc:  # one bad run must not end the sweep
        return RunRecord(index, Status.FAILED, f"{type(exc).__name__}: {exc}", math.nan,
                         time.perf_counter() - start, 0, dict(NAN_METRICS))
    detail = result.status_detail
    try:
        # Targets passed explicitly: metrics() would otherwise re-parse the config YAML.
        m = metrics(result, cfg.targets.phi_star_deg, cfg.targets.alpha_star_deg)
    except Exception as exc:
        m, detail = dict(NAN_METRICS), f"{detail}; metrics failed: {type(exc).__name__}: {exc}"
    try:
        rho = stiffness(case)
    except Exception:  # noqa: BLE001 - the record says NaN; the run itself is recorded
        rho = math.nan
    return RunRecord(index, result.status, detail, float(result.t_stop), time.perf_counter() - start,
                     int(result.stats.get("nfev", 0)), m, result if keep_history else None, rho)


def run_chunk(tasks: Sequence[RunTask]) -> list[RunRecord]:
    """:func:`run_point` for every task (the unit of work sent to an executor)."""
    return [run_point(i, cfg, keep) for i, cfg, keep in tasks]


def warm_up(configs: Sequence[Config]) -> None:
    """Build, compile (or load from the disk cache) and run briefly the closed loop of every
    structure among ``configs`` in this process, so that forked workers inherit the loaded
    code and the built integrators, and no two processes compile the same code at once. The
    brief run covers two output intervals: what it builds does not depend on the duration."""
    seen: set = set()
    for cfg in configs:
        try:
            short = cfg.with_updates({"duration_s": min(cfg.duration_s, 2 * cfg.solver.output_dt_s)},
                                     "<warm-up>")
            case = build_case(short, "<warm-up>")
        except InputError:  # the run itself will report it
            continue
        if case.structure in seen:
            continue
        seen.add(case.structure)
        simulate(case)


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
    interrupted sweep's journal unless ``force``, and to write an ``out`` another process is
    writing (:mod:`rcsim.io.lock`: ``<out>.lock``; a stale lock is taken over); ``resume``
    continues from the journal. The executor defaults to
    :class:`~rcsim.experiments.executors.LocalExecutor` on every core.
    """
    start = time.perf_counter()
    type_argument(plan, Plan, "plan", "run_sweep", "a Plan (rcsim.gamma_plan, load_spec, load_campaign)")
    out = path_argument(out, "out", "run_sweep")
    check_writable(out, force=True)  # where: a writable directory, out not a directory
    journal = Journal(out)
    for path, directory, what in ((journal.dir, True, "a directory (the sweep keeps its journal there)"),
                                  (journal.path, False, "a file (the sweep's journal)")):
        if path.exists() and path.is_dir() != directory:
            raise SweepError(path, None, f"should be {what}; move it away")
    with output_lock(out):  # one writer at a time: a second one is refused before it reads the journal
        return _run_locked(plan, out, executor, resume, force, progress, start)


def _run_locked(plan: Plan, out: Path, executor: Executor | None, resume: bool, force: bool,
                progress: Callable[[SweepProgress], None] | None, start: float) -> SweepOutcome:
    journal = Journal(out)
    fp = plan.fingerprint
    if resume and out.exists():
        found = file_fingerprint(out)  # None: not a readable sweep file (check_writable below says so)
        if found == fp:
            journal.remove()
            return SweepOutcome(out, read_records(out), 0, plan.n_runs, time.perf_counter() - start, True)
        if found is not None and not force:
            raise SweepError(out, "fingerprint", "holds a different sweep (the spec, a config or a parameter "
                             "file changed since it was written); pass --force to overwrite it")
    if journal.exists() and not resume and not force:
        raise SweepError(out, None, f"an interrupted sweep's journal is in {journal.dir}; "
                         "pass --resume to continue it or --force to start over")
    check_writable(out, force)
    done = None
    if resume and journal.exists():
        try:
            done = journal.load(fp)
        except SweepError:
            if not force:
                raise
            # --resume --force: continue this sweep's own journal, start over on another's
    records = dict(done or {})
    resumed = len(records)
    todo = [i for i in range(plan.n_runs) if i not in records]
    keep = set(plan.histories)
    executor = executor if executor is not None else LocalExecutor()
    if todo:
        warm_up(plan.configs)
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
    write_records(out, plan, ordered, journal.history_path, force=force)
    journal.remove()
    return SweepOutcome(out, ordered, len(todo), resumed, time.perf_counter() - start)


__all__ = ["CHUNKS_PER_WORKER", "MAX_CHUNK", "RunTask", "SweepOutcome", "SweepProgress", "run_chunk",
           "run_point", "run_sweep", "warm_up"]
