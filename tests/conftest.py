"""Shared fixtures. Figures are closed after every test (python-control's habit)."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np
import pytest

# Any pyplot (a test's, a library's) draws off screen, here and in every process a test starts.
# Set by the environment, not matplotlib.use: pytest's main process then starts the test workers
# without importing matplotlib (0.15-0.4 s here).
os.environ["MPLBACKEND"] = "Agg"

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = ROOT / "configs"
DATA = Path(__file__).resolve().parent / "data"
"""Test fixtures: small files with an independent provenance (each says where it comes from)."""
ALIAS_BOMB = "".join(f"{c}: &{c} [{', '.join(['*' + p] * 9 if p else ['x'] * 9)}]\n"
                     for p, c in zip(["", *"abcdefgh"], "abcdefghi", strict=True))
"""A YAML alias bomb: nine levels of nine aliases each, 9^9 (387 million) leaves once expanded."""


@pytest.fixture(scope="session", autouse=True)
def _compiled_closed_loops(tmp_path_factory):
    """Compile (or load from the on-disk cache) the closed loop of every shipped config and
    every paper case before the first test. On a fresh machine the first run of each law
    prints a compile notice; tests that count the lines a command prints must not depend on
    whether an earlier test happened to compile that law first. Under pytest-xdist the first
    worker compiles and the others wait on the lock and load the cache."""
    import fcntl

    import rcsim
    from rcsim.experiments.reproduce import load_cases
    from rcsim.sim.simulate import compile_ahead, compiled_loop

    lock = tmp_path_factory.getbasetemp().parent / "rcsim-compile.lock"
    with open(lock, "w") as f:
        fcntl.flock(f, fcntl.LOCK_EX)
        cases = [*(rcsim.load_case(p) for p in sorted(CONFIGS.glob("*.yaml"))), *load_cases().values()]
        compile_ahead(cases)  # a cold cache: both cores compile (the other worker waits on the lock)
        for case in cases:
            compiled_loop(case)
        fcntl.flock(f, fcntl.LOCK_UN)


@pytest.fixture(autouse=True)
def _close_figures():
    """pyplot's figures closed after each test, if anything imported pyplot (rcsim does not:
    its figures are plain ``Figure`` objects, freed with the test's references)."""
    yield
    pyplot = sys.modules.get("matplotlib.pyplot")
    if pyplot is not None:
        pyplot.close("all")


@pytest.fixture(autouse=True)
def _signal_handlers_restored(request):
    """No test leaves the process's SIGINT or SIGTERM handler changed: a child process inherits
    an ignored signal (test_signals.py's child once behaved as if it had inherited SIGINT
    ignored under the full suite; this check has not found a test that leaves it so)."""
    import signal

    before = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    yield
    after = {s: signal.getsignal(s) for s in before}
    assert after == before, f"{request.node.nodeid} left the signal handlers changed: {before} -> {after}"


@pytest.fixture
def rng():
    return np.random.default_rng(20261214)


def random_plant_states(rng, n, alpha0):
    """States inside the model's region: |theta| <= 60 deg, moderate angles and rates."""
    x = np.empty((n, 7))
    x[:, 0] = rng.uniform(-np.pi, np.pi, n)  # phi
    x[:, 1] = alpha0 + rng.uniform(-0.2, 0.4, n)  # alpha
    x[:, 2] = rng.uniform(-0.2, 0.2, n)  # beta
    x[:, 3:6] = rng.uniform(-2.0, 2.0, (n, 3))  # p, r, q
    x[:, 6] = rng.uniform(-1.0, 1.0, n)  # theta
    return x


def write_yaml(path: Path, text: str) -> Path:
    path.write_text(text)
    return path
