"""Zero-copy calls of CasADi functions on numpy arrays, interruptible.

Converting numpy arrays to CasADi matrices and back costs more than evaluating a small
compiled function (or a whole CVODES run's 2,000 output columns). :class:`Call` binds a
function's buffer (``casadi.Function.buffer``) to numpy arrays instead: CasADi reads the
inputs and writes the outputs in place. Arrays must be float64 and C-contiguous; CasADi's
matrices are column-major, so an (n, k) CasADi matrix is a numpy array of shape (k, n).

Signals: inside a long call (a CVODES run) CasADi checks for Python signals and runs their
handlers; an exception a handler raises there ends the call, but reaches Python only as a
``RuntimeError`` whose text names it. :func:`signals_through_casadi` makes Ctrl-C and SIGTERM
reach the caller as what their handlers raise: while it is active, a signal that arrives
during a call is recorded and the call abandoned, and the signal's own handler runs as soon
as the call has returned.

Messages: when a call fails, CasADi writes every input of every function on the failing call
stack to ``sys.stderr`` (``Function::operator()``'s error path: about 40,000 characters for a
sampled run whose integrator gives up), before raising the ``RuntimeError`` that says what
failed. A :class:`Call` in the main thread holds what CasADi writes to ``sys.stderr`` while
it runs: after a failure it is dropped (the exception carries the reason), after a success it
is passed on unchanged (a solver's warnings are the user's business). Calls in other threads
(dask's threaded workers) are not redirected: ``sys.stderr`` is shared by all threads.
"""

from __future__ import annotations

import contextlib
import io
import signal
import sys
import threading
from collections.abc import Iterator

import casadi as ca
import numpy as np

_SIGNALS = (signal.SIGINT, signal.SIGTERM)
_STATE = {"pending": None, "previous": None, "inside": False}
_HELD = io.StringIO()
"""What CasADi writes to ``sys.stderr`` during a main-thread :meth:`Call.run` (module docstring)."""


def _deliver(signum: int) -> None:
    """Run the handler ``signum`` had before :func:`signals_through_casadi`."""
    handler = _STATE["previous"][signum]
    if callable(handler):
        handler(signum, None)
    elif handler == signal.SIG_DFL:
        signal.signal(signum, signal.SIG_DFL)
        signal.raise_signal(signum)


def _on_signal(signum, frame) -> None:
    if _STATE["inside"]:
        _STATE["pending"] = signum
        raise KeyboardInterrupt  # makes CasADi abandon the call; the real handler runs after it
    _deliver(signum)


@contextlib.contextmanager
def signals_through_casadi() -> Iterator[None]:
    """Within this block, Ctrl-C and SIGTERM during a :class:`Call` end the call and then run
    their usual handlers (main thread only; elsewhere it does nothing). A signal the process
    ignores (``SIG_IGN``: a pool worker's SIGINT, a job a shell started in the background) stays
    ignored: taking it over would abandon the call for a signal whose handler then does nothing,
    and the run would end as failed by the integrator."""
    if threading.current_thread() is not threading.main_thread() or _STATE["previous"] is not None:
        yield
        return
    _STATE["previous"] = {s: signal.signal(s, _on_signal) for s in _SIGNALS
                          if signal.getsignal(s) is not signal.SIG_IGN}
    try:
        yield
    finally:
        previous, _STATE["previous"] = _STATE["previous"], None
        for s, handler in previous.items():
            signal.signal(s, handler)


def f64(a) -> np.ndarray:
    """``a`` as a C-contiguous float64 array (no copy if it already is one)."""
    return np.ascontiguousarray(a, dtype=float)


class Call:
    """``fn`` bound to numpy buffers: ``call({input index: array}, {output index: array})``."""

    def __init__(self, fn: ca.Function) -> None:
        self.fn = fn
        self.buf, self.trigger = fn.buffer()
        self._keep: list = []

    def __call__(self, args: dict[int, np.ndarray], res: dict[int, np.ndarray]) -> None:
        self.bind(args, res)
        self.run()

    def bind(self, args: dict[int, np.ndarray], res: dict[int, np.ndarray]) -> None:
        r"""Point the inputs and outputs at these arrays (kept alive here) until bound again:
        a caller that refills the same arrays binds once and then only :meth:`run`\ s."""
        self._keep = [*args.values(), *res.values()]  # the buffers hold pointers: keep the arrays alive
        for i, a in args.items():
            self.buf.set_arg(i, memoryview(a))
        for i, r in res.items():
            self.buf.set_res(i, memoryview(r))

    def run(self) -> None:
        """Evaluate on the bound arrays."""
        if threading.current_thread() is not threading.main_thread():
            self.trigger()  # signal handlers run in the main thread only: nothing to route here
            return
        _STATE["inside"] = True
        shown, sys.stderr = sys.stderr, _HELD
        try:
            self.trigger()
        except RuntimeError:
            _HELD.seek(0)
            _HELD.truncate()  # CasADi's dump of the failed call's inputs: the exception says what failed
            raise
        finally:
            _STATE["inside"] = False
            sys.stderr = shown
            held = _HELD.getvalue()
            if held:
                _HELD.seek(0)
                _HELD.truncate()
                shown.write(held)
            pending, _STATE["pending"] = _STATE["pending"], None
            if pending is not None:
                _deliver(pending)

    def stats(self) -> dict:
        """The function's statistics of the last call (an integrator's counts), or ``{}``."""
        try:
            return dict(self.buf.stats())
        except RuntimeError:
            return {}


__all__ = ["Call", "f64", "signals_through_casadi"]
