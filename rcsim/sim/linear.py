"""The closed loop linearised: exact Jacobians from CasADi's AD.

- :func:`jacobian` is ``A = d f / d x`` of the closed-loop vector field at any state;
  :func:`stiffness` its largest ``|eigenvalue|`` at the start of a run (the fastest closed-loop
  mode: for the backstepping laws the z2 loop, about ``S_ii C2 gamma_i``-scaled; SPEC 11), which
  sweeps record as ``stiffness_per_s`` and tuning compares.
- :func:`linearise` is the loop **opened** at the actuator inputs (the law's three commands) or
  at the measured outputs (the seven plant states the law sees): ``(A, B, C, D)`` of
  :func:`rcsim.sim.closedloop.broken`, with the loop ``L(s) = -(C (sI - A)^-1 B + D)`` in the
  negative-feedback convention (closing the loop is ``v = y``, i.e. ``(I + L) v = 0``), ready
  for :mod:`rcsim.sim.margins` or python-control (:meth:`LinearLoop.statespace`).
- :func:`operating_points` are the states of a run at chosen instants; :func:`trim_point` the
  closed loop's equilibrium at the end of the maneuver (the targets held), by Newton's method
  from the run's final state.

A sampled controller's loop is analysed as its continuous-time loop, without the sample-and-
hold (:func:`rcsim.sim.closedloop.unsampled`): under the hold the command is memory.

The broken loops run in CasADi's virtual machine (no compile): the simulation path is untouched.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..base.buffers import f64
from ..model.layout import PLANT_ENTRIES, SURFACES
from .case import Case
from .closedloop import ClosedLoop, broken, unsampled
from .integrate import cached_call
from .simulate import compiled_loop


def jacobian(loop: ClosedLoop, p: np.ndarray, t: float, x: np.ndarray,
             u: np.ndarray | None = None) -> np.ndarray:
    """``d f / d x`` (n, n) of the closed loop with parameters ``p`` at ``(t, x)`` (memory ``u``)."""
    jac = loop.functions.jacobian
    sp = jac.sparsity_out(1)
    nz = np.empty(sp.nnz())
    u = np.zeros(loop.memory.n) if u is None else f64(u)
    cached_call(jac)({0: np.array([float(t)]), 1: f64(x), 3: np.concatenate([p, [0.0, 1.0]]), 4: u}, {1: nz})
    rows, cols = sp.get_triplet()
    A = np.zeros((loop.n, loop.n))
    A[rows, cols] = nz
    return A


def stiffness(case: Case) -> float:
    """The largest ``|eigenvalue|`` (1/s) of the closed loop's Jacobian at ``t = 0`` (of the
    continuous-time loop for a sampled controller, as :func:`vector_field`)."""
    _, jac = vector_field(case)
    return float(np.max(np.abs(np.linalg.eigvals(jac(case.t_out[0], case.y0)))))


def vector_field(case: Case) -> tuple[Callable[[float, np.ndarray], np.ndarray],
                                      Callable[[float, np.ndarray], np.ndarray]]:
    """``f(t, x)`` and ``df/dx (t, x)`` of the case's closed loop in real time, as the linear
    analysis sees it: the compiled loop's, or for a sampled controller the continuous-time loop
    without its sample-and-hold (:func:`rcsim.sim.closedloop.unsampled`; with the hold the
    command is memory, and ``df/dx`` of the sampled loop lacks the law's feedback)."""
    if case.structure.hardware.zoh:
        fn = unsampled(case.structure)
        p = f64(case.p)
        return (lambda t, x: np.array(fn(float(t), f64(x), p)[0], dtype=float).ravel(),
                lambda t, x: np.array(fn(float(t), f64(x), p)[1], dtype=float))
    loop = compiled_loop(case)
    p_seg, u, out = np.concatenate([case.p, [0.0, 1.0]]), np.zeros(loop.memory.n), np.empty(loop.n)

    def f(t: float, x: np.ndarray) -> np.ndarray:
        cached_call(loop.functions.ode)({0: np.array([float(t)]), 1: f64(x), 3: p_seg, 4: u}, {0: out})
        return out.copy()

    return f, lambda t, x: jacobian(loop, case.p, t, x)


@dataclass(frozen=True)
class LinearLoop:
    """The closed loop opened at ``at`` (``input``: the actuator inputs; ``output``: the measured
    outputs), linearised at ``(t, x)``: ``x' = A x + B v``, ``y = C x + D v``; closing ``v = y``
    gives the closed loop back. ``channels`` name ``v`` and ``y``; ``states`` the state's entries.
    The loop transfer is ``L(s) = -(C (sI - A)^-1 B + D)`` (negative feedback)."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    at: str
    channels: tuple[str, ...]
    states: tuple[str, ...]
    t: float
    x: np.ndarray

    @property
    def closed(self) -> np.ndarray:
        """The closed loop's state matrix ``A + B (I - D)^-1 C`` (the Jacobian of the loop)."""
        m = self.D.shape[0]
        return self.A + self.B @ np.linalg.solve(np.eye(m) - self.D, self.C)

    def response(self, w: np.ndarray) -> np.ndarray:
        """``L(j w)`` (k, m, m)."""
        from .margins import loop_response

        return loop_response(self.A, self.B, self.C, self.D)(w)

    def channel(self, i: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Channel ``i`` with the others closed (:func:`rcsim.sim.margins.loop_at_a_time`)."""
        from .margins import loop_at_a_time

        return loop_at_a_time(self.A, self.B, self.C, self.D, i)

    def statespace(self, i: int | None = None):
        """The loop ``L`` (or channel ``i``'s, the others closed) as a ``control.StateSpace``
        (negative-feedback convention: ``control.feedback(L, I)`` is the closed loop). Needs
        the ``control`` extra (``pip install 'rcsim[control]'``)."""
        from ..base.errors import MissingExtraError

        try:
            import control
        except ImportError:
            raise MissingExtraError("the loop as a python-control StateSpace needs python-control: "
                                    "pip install 'rcsim[control]'") from None
        A, B, C, D = (self.A, self.B, self.C, self.D) if i is None else self.channel(i)
        names = list(self.channels) if i is None else [self.channels[i]]
        name = f"L_{self.at}" + ("" if i is None else f"_{names[0]}")
        return control.ss(A, B, -C, -D, inputs=[f"{n}_in" for n in names],
                          outputs=[f"{n}_out" for n in names], states=list(self.states), name=name)


def state_names(loop: ClosedLoop) -> tuple[str, ...]:
    """Every entry of the closed loop's state, in order."""
    return tuple(e for b in loop.states for e in b.entries)


def linearise(case: Case, t: float, x: np.ndarray, at: str = "input") -> LinearLoop:
    """The case's closed loop opened at ``at`` and linearised at ``(t, x)`` (module docstring).
    The sample-and-hold of a sampled controller is not in the linear model (a continuous-time
    loop); delay (Pade), limits (inactive inside them) and actuator dynamics are."""
    fn = broken(case.structure, at)
    loop = case.loop
    v = np.asarray(x, dtype=float)[:len(PLANT_ENTRIES)] if at == "output" else None  # the plant block leads
    if v is None:  # the command at x closes the loop there: evaluate the broken loop at v = y
        v = _command(case, t, x)
    out = fn(float(t), f64(x), f64(case.p), np.zeros(loop.memory.n), v)
    A, B, C, D = (np.array(o, dtype=float) for o in out)
    channels = SURFACES if at == "input" else PLANT_ENTRIES
    return LinearLoop(A, B, C, D, at, tuple(channels), state_names(loop), float(t), np.array(x, dtype=float))


def _command(case: Case, t: float, x: np.ndarray) -> np.ndarray:
    """The law's command at ``(t, x)`` (what enters the actuators on the continuous-time loop;
    a sampled controller's held command is memory, not a function of ``x``)."""
    return np.array(unsampled(case.structure)(float(t), f64(x), f64(case.p))[2], dtype=float).ravel()


def operating_points(case: Case, times) -> tuple[np.ndarray, np.ndarray, str]:
    """The states of the case's run at ``times`` (s): ``(times reached, states (k, n), how the
    run ended)``. The run is integrated only as far as the first output sample at or after the
    latest of ``times``; a time between output samples is reached by integrating from the
    sample before it (in a sampled run with the command held from that sample: samples between
    the two are not taken, which moves the state by about 1e-5 in the cases tried); times past
    where the run stopped are dropped."""
    from .integrate import _advance, integrate

    loop = compiled_loop(case)
    times = np.atleast_1d(np.asarray(times, dtype=float))
    last = int(np.searchsorted(case.t_out, times.max(initial=0.0) - 1e-12))  # first sample >= it
    t_out = case.t_out[: max(2, last + 1)]
    seed = case.config.actuators.noise.seed if case.config.actuators.noise is not None else 0
    traj = integrate(loop, case.p, case.y0, t_out, case.solver, case.sample_dt, case.noise_sigma, seed)
    got_t, got_x = [], []
    for t in times:
        if t < traj.t[0] - 1e-12 or t > traj.t[-1] + 1e-12:
            continue
        k = max(0, min(int(np.searchsorted(traj.t, t, side="right") - 1), len(traj.t) - 1))
        h = float(t - traj.t[k])
        x = (traj.Y[k] if h <= 1e-12
             else _advance(loop, case.solver, traj.Y[k], case.p, traj.U[k], traj.t[k], h))
        if x is not None:
            got_t.append(float(t))
            got_x.append(np.array(x))
    states = np.array(got_x).reshape(len(got_t), loop.n)
    return np.array(got_t), states, f"{traj.outcome.message} {traj.detail}"


FROZEN = (PLANT_ENTRIES.index("theta"),)
"""The plant state a trim holds: theta (the steady pull-up keeps pitching)."""


def trim_point(case: Case, t: float, x0: np.ndarray, max_iter: int = 30) -> tuple[np.ndarray, float]:
    """The closed loop's steady state near ``x0`` at frozen time ``t``: every rate zero but
    theta', theta held at ``x0``'s. The model (Eq. 1: no speed
    or thrust dynamics) has no level equilibrium at ``alpha* = 10 deg`` (``z_alpha dalpha``
    can only be balanced by ``q``), so the maneuver ends in a steady pull-up whose theta keeps
    growing: that is the trim. The law's adapted estimates are held at ``x0``'s too (they form
    a continuum of steady states); the plant, the command generators, the tracking integrator
    and the actuators are solved for by Gauss-Newton with the exact Jacobian.
    Returns ``(x, the largest remaining rate |f_i(x)|)``."""
    loop = case.loop
    field, jacobian_at = vector_field(case)
    x0 = np.asarray(x0, dtype=float)
    moving = {"plant", "reference", "xs", "actuator", "actuator_rate", "delay"}
    held = {i for b in loop.states if b.name not in moving for i in range(b.start, b.stop)}
    free = np.array([i for i in range(loop.n) if i not in FROZEN and i not in held])

    def full(z):
        x = x0.copy()
        x[free] = z
        return x

    def f(z):
        return field(t, full(z))[free]

    def jac(z):
        return jacobian_at(t, full(z))[np.ix_(free, free)]

    z = x0[free].copy()
    best, r = z.copy(), float(np.max(np.abs(f(z))))
    for _ in range(max_iter):  # Gauss-Newton (least-squares steps: the Jacobian may be singular)
        step = np.linalg.lstsq(jac(z), f(z), rcond=None)[0]
        z = z - step
        rz = float(np.max(np.abs(f(z))))
        if not math.isfinite(rz):
            break
        if rz < r:
            best, r = z.copy(), rz
        if rz < 1e-13 or np.max(np.abs(step)) < 1e-15:
            break
    return full(best), r if math.isfinite(r) else math.inf


__all__ = ["LinearLoop", "jacobian", "linearise", "operating_points", "state_names", "stiffness",
           "trim_point", "vector_field"]
