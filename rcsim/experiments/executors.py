"""Where the runs of a sweep execute: local processes (the default) or a dask.distributed cluster.

An executor is a context manager with one method, ``map_unordered(fn, tasks)``, that yields
``fn(task)`` for every task as the results come in (in completion order, not task order), and
a ``workers`` count the sweep engine uses to size its chunks. ``fn`` must be a module-level
function and tasks and results picklable. Neither executor knows anything about rcsim: the
engine (:mod:`rcsim.experiments.sweeps.engine`) sends chunks of runs and records what comes back.

- :class:`LocalExecutor` runs tasks in a :class:`concurrent.futures.ProcessPoolExecutor`. On
  Linux the workers are forked, so the compiled code the parent loaded before the pool starts is
  inherited and not compiled or loaded again. ``workers=1`` runs the tasks inline, in order,
  in the calling process (no pool): the simplest and most debuggable mode.
- :class:`DaskExecutor` submits tasks to a dask.distributed scheduler (``pip install
  'rcsim[dask]'``); dask is imported only when it is used. Without a scheduler address it
  starts a :class:`distributed.LocalCluster` of ``workers`` single-threaded processes.
"""

from __future__ import annotations

import contextlib
import ctypes
import multiprocessing
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from pathlib import Path
from types import TracebackType
from typing import Any, Protocol

from ..base.errors import InputError

EXECUTORS = ("local", "dask")
"""Names accepted by :func:`make_executor` (and ``rcsim sweep --executor``)."""

DASK_CONNECT_TIMEOUT = "10s"
"""How long to wait for a dask scheduler before giving up."""


class ExecutorError(InputError):
    """An executor that cannot be used: dask missing, scheduler unreachable, bad worker count."""


class Executor(Protocol):
    """What the sweep engine needs of an executor."""

    workers: int

    def __enter__(self) -> Executor: ...

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None: ...

    def map_unordered(self, fn: Callable[[Any], Any], tasks: Iterable[Any]) -> Iterator[Any]: ...


def available_cores() -> int:
    """Cores this process may run on (the CPU affinity mask on Linux)."""
    if hasattr(os, "sched_getaffinity"):
        return max(1, len(os.sched_getaffinity(0)))
    return max(1, os.cpu_count() or 1)


WORKERS_PER_CORE = 4
"""Most local worker processes per available core (more only queue for the cores: -j 1000
forked a thousand processes and took 24 s to start a 2-run sweep)."""


def _check_workers(workers: int | None) -> int:
    if workers is None:
        return available_cores()
    if workers < 1:
        raise ExecutorError("--workers", None, f"must be at least 1, got {workers}")
    most = WORKERS_PER_CORE * available_cores()
    if workers > most:
        raise ExecutorError("--workers", None,
                            f"at most {most} on this machine ({WORKERS_PER_CORE} per core), got {workers}")
    return workers


_DONE = object()


_OPENBLAS_SETTERS = ("openblas_set_num_threads", "openblas_set_num_threads64_",
                     "scipy_openblas_set_num_threads", "scipy_openblas_set_num_threads64_")


def limit_blas_threads(n: int = 1) -> int:
    """Best effort: make every OpenBLAS loaded in this process use ``n`` threads.

    Each worker already is one of the cores, and numpy's and scipy's bundled OpenBLAS each keep
    helper threads that spin after a call: with 2 workers on 2 cores they halved throughput
    (measured: a 100-run FC1 adaptive sweep took 4.0 s instead of 2.1 s). ``OPENBLAS_NUM_THREADS``
    cannot help once numpy is imported, so this calls OpenBLAS's own setter (found through
    ``/proc/self/maps``; Linux only, elsewhere a no-op). Returns the number of libraries set.
    """
    maps = Path("/proc/self/maps")
    if not maps.exists():
        return 0
    paths = {line.split()[-1] for line in maps.read_text().splitlines()
             if "openblas" in line.rsplit("/", 1)[-1].lower()}
    count = 0
    for path in sorted(paths):
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        setter = next((getattr(lib, s) for s in _OPENBLAS_SETTERS if hasattr(lib, s)), None)
        if setter is not None:
            setter(n)
            count += 1
    return count


PR_SET_PDEATHSIG = 1
"""Linux prctl option: the signal a process gets when its parent dies."""


def _die_with_parent(parent: int) -> None:
    """Make this worker exit when the process that started the pool dies, even by SIGKILL
    (which runs no cleanup in the parent): Linux's parent-death signal, and on any platform a
    daemon thread that notices the parent is gone (its pid no longer our parent's)."""
    with contextlib.suppress(OSError, AttributeError):  # not Linux: the thread below does it
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)
    if os.getppid() != parent:  # the parent died before prctl took effect
        os._exit(1)

    def watch() -> None:
        while True:
            time.sleep(1.0)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=watch, name="rcsim-parent-watch", daemon=True).start()


def _init_worker(parent: int) -> None:
    """Worker initializer: Ctrl-C is the parent's to handle (it records, then stops the pool);
    one BLAS thread per worker; exit when the parent dies (issue 11: orphaned workers)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _die_with_parent(parent)
    limit_blas_threads(1)


class LocalExecutor:
    """Tasks on this machine's cores: a process pool, or inline when ``workers == 1``."""

    def __init__(self, workers: int | None = None) -> None:
        self.workers = _check_workers(workers)
        self._pool: ProcessPoolExecutor | None = None

    def __enter__(self) -> LocalExecutor:
        if self.workers > 1:
            method = "fork" if sys.platform.startswith("linux") else "spawn"
            self._pool = ProcessPoolExecutor(
                max_workers=self.workers, mp_context=multiprocessing.get_context(method),
                initializer=_init_worker, initargs=(os.getpid(),),
            )
            # Start the workers now, before the caller starts threads of its own (a progress
            # bar): forking a process that runs other threads is best avoided.
            for fut in [self._pool.submit(os.getpid) for _ in range(self.workers)]:
                fut.result()
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if self._pool is not None:
            # On an error or Ctrl-C, drop the queued tasks; the runs in flight finish and are lost.
            self._pool.shutdown(wait=exc_type is None, cancel_futures=exc_type is not None)
            self._pool = None

    def map_unordered(self, fn: Callable[[Any], Any], tasks: Iterable[Any]) -> Iterator[Any]:
        """``fn(task)`` for every task, as they complete."""
        if self._pool is None:
            for task in tasks:
                yield fn(task)
            return
        # Keep at most 2 tasks per worker queued, so that an interrupt cancels little work
        # that was already pickled and the parent's memory stays flat for huge sweeps.
        pending: set[Future] = set()
        it = iter(tasks)
        limit = 2 * self.workers
        for task in it:
            pending.add(self._pool.submit(fn, task))
            if len(pending) >= limit:
                break
        while pending:
            done, pending = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                yield fut.result()
                nxt = next(it, _DONE)
                if nxt is not _DONE:
                    pending.add(self._pool.submit(fn, nxt))


def _check_address(address: str) -> None:
    """A dask scheduler address must name a host and a port (``tcp://host:8786``,
    ``host:8786``); a malformed one is an :class:`ExecutorError` before anything runs."""
    from distributed.comm.addressing import parse_address, parse_host_port

    try:
        scheme, location = parse_address(address)
        if scheme in ("tcp", "tls", "ws", "wss", "ucx"):
            parse_host_port(location)
    except ValueError as exc:
        raise ExecutorError("--scheduler", None, f"malformed address {address!r} ({exc}; expected "
                            "tcp://HOST:PORT)") from None


class DaskExecutor:
    """Tasks on a dask.distributed cluster: at ``scheduler`` (e.g. ``tcp://host:8786``), or a
    LocalCluster of ``workers`` processes when no address is given."""

    def __init__(self, scheduler: str | None = None, workers: int | None = None) -> None:
        try:
            import distributed  # noqa: F401
        except ImportError:
            raise ExecutorError(
                "--executor", "dask", "dask.distributed is not installed; pip install 'rcsim[dask]'"
            ) from None
        if scheduler is not None:
            _check_address(scheduler)
        self.scheduler = scheduler
        self._n_local = _check_workers(workers)
        self.workers = self._n_local
        self._client = None
        self._cluster = None

    def __enter__(self) -> DaskExecutor:
        from distributed import Client, LocalCluster

        if self.scheduler is None:
            self._cluster = LocalCluster(n_workers=self._n_local, threads_per_worker=1,
                                         processes=True, dashboard_address=None)
            self._client = Client(self._cluster)
        else:
            try:
                self._client = Client(self.scheduler, timeout=DASK_CONNECT_TIMEOUT)
            except (OSError, TimeoutError, ValueError) as exc:
                raise ExecutorError("--scheduler", None,
                                    f"cannot connect to {self.scheduler}: {exc}") from None
        self.workers = max(1, sum(self._client.nthreads().values()))
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if self._client is not None:
            self._client.close()
            self._client = None
        if self._cluster is not None:
            self._cluster.close()
            self._cluster = None

    def map_unordered(self, fn: Callable[[Any], Any], tasks: Iterable[Any]) -> Iterator[Any]:
        """``fn(task)`` for every task, as they complete on the cluster."""
        from distributed import as_completed

        futures = [self._client.submit(fn, task, pure=False) for task in tasks]
        try:
            for fut in as_completed(futures):
                yield fut.result()
        finally:
            self._client.cancel([f for f in futures if not f.done()])


EXECUTOR_FACTORIES: dict[str, Callable[..., Executor]] = {
    "local": lambda workers=None, scheduler=None: LocalExecutor(workers),
    "dask": lambda workers=None, scheduler=None: DaskExecutor(scheduler, workers),
}


def make_executor(name: str = "local", workers: int | None = None, scheduler: str | None = None) -> Executor:
    """The executor called ``name`` (see :data:`EXECUTORS`)."""
    if name not in EXECUTOR_FACTORIES:
        raise ExecutorError("--executor", None, f"unknown executor {name!r} (known: {', '.join(EXECUTORS)})")
    if scheduler is not None and name != "dask":
        raise ExecutorError("--scheduler", None, "only with --executor dask")
    return EXECUTOR_FACTORIES[name](workers=workers, scheduler=scheduler)


__all__ = ["EXECUTORS", "DaskExecutor", "Executor", "ExecutorError", "LocalExecutor", "available_cores",
           "limit_blas_threads", "make_executor"]
