"""Test problems for the compiled solvers (tests/test_solvers.py), bound to the kernels once.

Each kernel binding costs 5-30 s of numba compilation, so every test problem is one branch
of a single vector field selected by ``Problem.kind`` and the three kernels are bound to it
once (as :mod:`rcsim.sim.closedloop` binds the closed loop): ``BINDING`` serves every test.

The bindings are cached on disk only in rcsim's own numba cache directory, which is keyed by a
hash of rcsim's sources (:mod:`rcsim.base.jit`), so an edit of the kernels starts a fresh cache;
numba itself would only check this file's time stamp. With an explicit ``NUMBA_CACHE_DIR``
(not keyed so) they are compiled afresh in every process.

Problems (``y`` the state, ``d`` the held values, ``p`` a :class:`Problem`):

- ``LINEAR``: ``y' = A y`` (``p.A``);
- ``VDP``: Van der Pol in the Test Set's scaled form, ``y1' = y2``,
  ``y2' = ((1 - y1^2) y2 - y1) / eps`` (``eps = p.a``);
- ``ROBER``: Robertson's chemical kinetics (rates 0.04, 1e4, 3e7);
- ``HIRES``: the 8-species "High Irradiance RESponse" problem;
- ``BALLISTIC``: height and velocity under gravity ``g = p.a``;
- ``HELD``: ``y' = d[0]``, where ``sample`` holds ``d[0] = cos(p.b t)`` and counts its calls
  in ``d[1]``;
- ``RAMP``: Prothero-Robinson with a growing stiffness, ``y' = -k(t) (y - cos t) - sin t``,
  ``k(t) = p.a exp(p.b t)``, exact solution ``y = cos t`` from ``y(0) = 1``;
- ``BLOWUP``: ``y' = y^2`` (from ``y(0) = 1`` it is ``1 / (1 - t)``).

The margin is ``p.m_sign (y[0] - p.m_level)`` if ``p.m_sign != 0`` (else ``+inf``).
The right-hand sides of ROBER, HIRES and VDP are transcribed from the Test Set for IVP
Solvers (Mazzia & Magherini, release 2.4, University of Bari, http://www.dm.uniba.it/~testset/,
files ``rober.f``, ``hires.f``, ``vdpol.f``).
"""

from __future__ import annotations

import os
from typing import NamedTuple

import numba
import numpy as np

from rcsim.solvers import dopri5, radau5
from rcsim.solvers.common import initial_step, spectral_radius
from rcsim.solvers.driver import Binding

LINEAR, VDP, ROBER, HIRES, BALLISTIC, HELD, RAMP, BLOWUP = range(8)
njit = numba.njit(cache=not os.environ.get("NUMBA_CACHE_DIR"))


class Problem(NamedTuple):
    kind: int
    A: np.ndarray
    a: float = 0.0
    b: float = 0.0
    m_sign: float = 0.0
    m_level: float = 0.0


NO_MATRIX = np.zeros((1, 1))


def problem(kind: int, A: np.ndarray = NO_MATRIX, a: float = 0.0, b: float = 0.0, m_sign: float = 0.0,
            m_level: float = 0.0) -> Problem:
    """A :class:`Problem` with numba-stable field types (the matrix always C-contiguous float)."""
    return Problem(int(kind), np.ascontiguousarray(A, dtype=float), float(a), float(b), float(m_sign),
                   float(m_level))


@njit
def rhs(t, y, d, p):
    kind = p.kind
    out = np.empty(y.size)
    if kind == LINEAR:
        A = p.A
        for i in range(y.size):
            acc = 0.0
            for j in range(y.size):
                acc += A[i, j] * y[j]
            out[i] = acc
    elif kind == VDP:
        out[0] = y[1]
        out[1] = ((1.0 - y[0] ** 2) * y[1] - y[0]) / p.a
    elif kind == ROBER:
        out[0] = -0.04 * y[0] + 1.0e4 * y[1] * y[2]
        out[1] = 0.04 * y[0] - 1.0e4 * y[1] * y[2] - 3.0e7 * y[1] ** 2
        out[2] = 3.0e7 * y[1] ** 2
    elif kind == HIRES:
        out[0] = -1.71 * y[0] + 0.43 * y[1] + 8.32 * y[2] + 0.0007
        out[1] = 1.71 * y[0] - 8.75 * y[1]
        out[2] = -10.03 * y[2] + 0.43 * y[3] + 0.035 * y[4]
        out[3] = 8.32 * y[1] + 1.71 * y[2] - 1.12 * y[3]
        out[4] = -1.745 * y[4] + 0.43 * (y[5] + y[6])
        out[5] = -280.0 * y[5] * y[7] + 0.69 * y[3] + 1.71 * y[4] - 0.43 * y[5] + 0.69 * y[6]
        out[6] = 280.0 * y[5] * y[7] - 1.81 * y[6]
        out[7] = -out[6]
    elif kind == BALLISTIC:
        out[0] = y[1]
        out[1] = -p.a
    elif kind == HELD:
        out[0] = d[0]
    elif kind == RAMP:
        out[0] = -p.a * np.exp(p.b * t) * (y[0] - np.cos(t)) - np.sin(t)
    else:  # BLOWUP
        out[0] = y[0] * y[0]
    return out


@njit
def sample(t, y, d, p):
    if p.kind == HELD:
        d[0] = np.cos(p.b * t)
        d[1] += 1.0


@njit
def margin(y, p):
    if p.m_sign != 0.0:
        return p.m_sign * (y[0] - p.m_level)
    return np.inf


@njit
def advance_dopri5(p, t_out, Y, D, y, d, st, opts):
    return dopri5.advance(rhs, sample, margin, p, t_out, Y, D, y, d, st, opts)


@njit
def advance_radau5(p, t_out, Y, D, y, d, st, opts):
    return radau5.advance(rhs, sample, margin, p, t_out, Y, D, y, d, st, opts)


@njit
def stiffness(t, y, d, p, iterations):
    return spectral_radius(rhs, t, y, d, p, rhs(t, y, d, p), iterations)


@njit
def first_step(t, y, d, p, order, rtol, atol, h_max):
    """:func:`rcsim.solvers.common.initial_step` for these problems."""
    return initial_step(rhs, t, y, d, p, rhs(t, y, d, p), order, rtol, atol, h_max)


BINDING = Binding(dopri5=advance_dopri5, radau5=advance_radau5, stiffness=stiffness)
