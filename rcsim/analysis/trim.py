"""Steady states and linearisation of the airframe (Eq. 1, SPEC 2).

The **rate model** is Eq. (1)'s five rate equations (alpha, beta, p, r, q) with the phi- and
theta-dependent gravity terms dropped: it is :func:`rcsim.model.plant.full_model` evaluated at
``phi = 0``, ``theta = theta0``, where ``(g0/V)(cos theta cos phi - cos theta0)`` and
``(g0/V) cos theta sin phi`` vanish exactly. A steady roll (p, q, r, alpha, beta constant) is
not an equilibrium of the full model, whose phi keeps turning and carries the gravity terms
around; Schy & Hannah (1977), Mehra, Kessel & Carroll (1977) and Melhem & Rheinboldt (1982)
drop them for that reason, and so does this module. The equations are the plant's own: the
residual is computed by ``full_model`` itself, so a check of these steady states against the
published ones is a check of the plant.

Layouts: rate state ``y = (alpha, beta, p, r, q)`` (5,) = the plant's ``x[1:6]``; full state
``x = (phi, alpha, beta, p, r, q, theta)`` (7,); controls ``delta = (delta_a, delta_r,
delta_e)`` (3,). Angles in rad, rates in rad/s. ``c`` is a :class:`rcsim.model.aircraft.Coefficients`.
Pure functions: no I/O, no printing, no state.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from ..base.buffers import Call
from ..base.errors import RcsimError
from ..base.validation import type_argument
from ..model.aircraft import Aircraft, Coefficients
from ..model.plant import plant_function

FULL_STATES = ("phi", "alpha", "beta", "p", "r", "q", "theta")
RATE_STATES = ("alpha", "beta", "p", "r", "q")
CONTROLS = ("delta_a", "delta_r", "delta_e")
RATE_SLICE = slice(1, 6)
"""Where the rate state sits in the full state."""


class SteadyStateError(RcsimError, ArithmeticError):
    """Newton did not converge to a steady state (the message says from where and how far)."""


class OptionalDependencyError(RcsimError, ImportError):
    """An optional extra that a requested feature needs is not installed."""


def coefficients_of(aircraft_or_c, function: str = "coefficients_of"):
    """The :class:`~rcsim.model.aircraft.Coefficients` of an Aircraft, or the argument itself;
    anything else is a ``TypeError`` naming ``function``'s parameter ``c``."""
    if isinstance(aircraft_or_c, Aircraft):
        return aircraft_or_c.coefficients
    return type_argument(aircraft_or_c, Coefficients, "c", function,
                         "an Aircraft (rcsim.flight_condition('fc1')) or its Coefficients")


def embed(y: np.ndarray, c) -> np.ndarray:
    """The full state (7,) of rate state ``y`` (5,) with ``phi = 0``, ``theta = theta0``; of
    rate states as columns (5, m), the full states as columns (7, m)."""
    x = np.zeros((7, *np.shape(y)[1:]))
    x[RATE_SLICE] = y
    x[6] = c.theta0
    return x


class _Plant:
    """Eq. (1) and its exact derivatives at one point (:func:`rcsim.model.plant.plant_function`),
    evaluated in place on arrays bound once: :meth:`xdot` (7,) alone, or :meth:`all`
    ``(xdot (7,), A (7, 7), B (7, 3), dxdot/dc (7, 33))``. One per thread (the bound arrays
    are its state)."""

    def __init__(self) -> None:
        fn = plant_function("full")
        self.x, self.delta, self.c = np.empty(7), np.empty(3), np.empty(fn.size1_in(2))
        args = {0: self.x, 1: self.delta, 2: self.c}
        sp = [fn.sparsity_out(i) for i in range(4)]
        self.shapes = [s.shape for s in sp]  # tuples: CasADi's shape is a call each time
        self.flat = [np.ravel_multi_index(s.get_triplet(), s.shape) for s in sp]
        self.nz = [np.empty(s.nnz()) for s in sp]
        self.call_all = Call(fn)
        self.call_all.bind(args, dict(enumerate(self.nz)))
        self.xdot_out = np.empty(7)
        self.fn_xdot = fn.slice("xdot", [0, 1, 2], [0])
        self.call_xdot = Call(self.fn_xdot)
        self.call_xdot.bind(args, {0: self.xdot_out})
        self.mapped: dict[int, Call] = {}

    def _load(self, x, delta, c) -> None:
        self.x[:] = x
        self.delta[:] = delta
        self.c[:] = c

    def xdot(self, x, delta, c) -> np.ndarray:
        self._load(x, delta, c)
        self.call_xdot.run()
        return self.xdot_out.copy()

    def xdot_columns(self, X: np.ndarray, delta, c) -> np.ndarray:
        """:meth:`xdot` (7, m) at each column of ``X`` (7, m), the controls and coefficients the
        same: one call of the function mapped over ``m`` columns (``m`` calls took 10 ms for
        601 columns, the mapped one under 1 ms), the same numbers to the bit."""
        m = X.shape[1]
        call = self.mapped.get(m)
        if call is None:
            call = self.mapped[m] = Call(self.fn_xdot.map(f"xdot_{m}", "serial", m, [1, 2], []))
        out = np.empty(7 * m)
        self.delta[:] = delta
        self.c[:] = c
        call({0: np.ravel(X, order="F").astype(float), 1: self.delta, 2: self.c}, {0: out})
        return out.reshape((7, m), order="F")  # CasADi's layout is column-major

    def _dense(self, i: int) -> np.ndarray:
        m = np.zeros(self.shapes[i])
        m.flat[self.flat[i]] = self.nz[i]
        return m

    def all(self, x, delta, c) -> list[np.ndarray]:
        self._load(x, delta, c)
        self.call_all.run()
        return [self._dense(0)[:, 0], self._dense(1), self._dense(2), self._dense(3)]

    def jacobians(self, x, delta, c) -> tuple[np.ndarray, np.ndarray]:
        """``(A (7, 7), B (7, 3))`` of :meth:`all` (the same call), without densifying the
        rest: the continuation asks for them at every Newton step."""
        self._load(x, delta, c)
        self.call_all.run()
        return self._dense(1), self._dense(2)


_LOCAL = threading.local()


def _plant() -> _Plant:
    if not hasattr(_LOCAL, "plant"):
        _LOCAL.plant = _Plant()
    return _LOCAL.plant


def rate_model(y: np.ndarray, delta: np.ndarray, c) -> np.ndarray:
    """The rate model: Eq. (1) rows alpha', beta', p', r', q' without the gravity terms.
    ``y`` (5,), ``delta`` (3,) -> (5,)."""
    return _plant().xdot(embed(np.asarray(y, float), c), delta, c)[RATE_SLICE]


def full_jacobians(x: np.ndarray, delta: np.ndarray, c) -> tuple[np.ndarray, np.ndarray]:
    """Eq. (1) linearised: ``A = d xdot / dx`` (7, 7) and ``B = d xdot / d delta`` (7, 3) at
    any ``x`` (7,) and ``delta`` (3,), exactly (CasADi's AD of :func:`~rcsim.model.plant.full_model`;
    rows and columns in plant order)."""
    return _plant().jacobians(x, delta, c)


def coefficient_derivative(y: np.ndarray, delta: np.ndarray, c, name: str) -> np.ndarray:
    """``d (rate model) / d c_name`` (5,) for a coefficient (or ``alpha0``) by name, exactly."""
    dc = _plant().all(embed(np.asarray(y, float), c), delta, c)[3]
    return dc[RATE_SLICE, Coefficients._fields.index(name)]


def rate_jacobians(y: np.ndarray, delta: np.ndarray, c) -> tuple[np.ndarray, np.ndarray]:
    """The rate model linearised: ``A`` (5, 5), ``B`` (5, 3) (the rate block of
    :func:`full_jacobians` at ``phi = 0``, ``theta = theta0``)."""
    A, B = full_jacobians(embed(np.asarray(y, float), c), delta, c)
    return A[RATE_SLICE, RATE_SLICE], B[RATE_SLICE]


def is_stable(eigenvalues: np.ndarray) -> bool:
    """Asymptotically stable: every eigenvalue strictly in the left half-plane."""
    return bool(np.all(np.real(eigenvalues) < 0.0))


@dataclass(frozen=True)
class Linearisation:
    """``x' = A x + B delta`` about one state and control; eigenvalues of ``A``.

    For the full model about a steady roll (not an equilibrium of Eq. 1: phi turns) this is the
    frozen linearisation at that instant; for the rate model about a steady state it decides
    the steady state's stability.
    """

    A: np.ndarray
    B: np.ndarray
    eigenvalues: np.ndarray
    states: tuple[str, ...]
    controls: tuple[str, ...] = CONTROLS

    @property
    def stable(self) -> bool:
        return is_stable(self.eigenvalues)

    def statespace(self):
        """A python-control ``StateSpace`` (C = I, D = 0; named states, inputs and outputs).
        Needs the optional extra: ``pip install 'rcsim[control]'``."""
        try:
            import control
        except ImportError:
            raise OptionalDependencyError(
                "python-control is not installed; pip install 'rcsim[control]' (or control>=0.10)"
            ) from None
        n, m = self.B.shape
        return control.ss(self.A, self.B, np.eye(n), np.zeros((n, m)), states=list(self.states),
                          inputs=list(self.controls), outputs=list(self.states))


def linearise(x: np.ndarray, delta: np.ndarray, c, model: str = "full") -> Linearisation:
    """A and B of the ``"full"`` 7-state model (``x`` (7,)) or of the ``"rate"`` model
    (``x`` (5,), gravity dropped) about ``x`` and ``delta``; ``c`` an Aircraft or its
    Coefficients."""
    c = coefficients_of(c, "linearise")
    if model == "full":
        A, B = full_jacobians(np.asarray(x, float), np.asarray(delta, float), c)
        states = FULL_STATES
    elif model == "rate":
        A, B = rate_jacobians(np.asarray(x, float), np.asarray(delta, float), c)
        states = RATE_STATES
    else:
        raise ValueError(f"model must be 'full' or 'rate', got {model!r}")
    return Linearisation(A=A, B=B, eigenvalues=np.linalg.eigvals(A), states=states)


@dataclass(frozen=True)
class SteadyState:
    """A steady state of the rate model: ``y`` (5,) at ``delta`` (3,), its residual norm,
    Newton iterations, eigenvalues (5,) and stability."""

    y: np.ndarray
    delta: np.ndarray
    residual: float
    iterations: int
    eigenvalues: np.ndarray

    @property
    def stable(self) -> bool:
        return is_stable(self.eigenvalues)

    alpha = property(lambda self: float(self.y[0]))
    beta = property(lambda self: float(self.y[1]))
    p = property(lambda self: float(self.y[2]))
    r = property(lambda self: float(self.y[3]))
    q = property(lambda self: float(self.y[4]))


TRIM_TOL = 1e-11
"""Residual norm (rad/s, rad/s^2) at which Newton declares a steady state."""


def trim(c, delta, y0=None, tol: float = TRIM_TOL, max_iter: int = 50) -> SteadyState:
    """The steady state of the rate model at controls ``delta`` (3,) nearest ``y0`` (5,;
    default the untrimmed start alpha = alpha0, everything else 0): damped Newton with the
    analytic Jacobian. ``c``: an Aircraft or its Coefficients. Raises
    :class:`SteadyStateError` if it does not converge."""
    c = coefficients_of(c, "trim")
    delta = np.asarray(delta, float)
    y = np.array([c.alpha0, 0.0, 0.0, 0.0, 0.0]) if y0 is None else np.array(y0, float)
    f = rate_model(y, delta, c)
    norm = float(np.linalg.norm(f))
    for it in range(max_iter + 1):
        if not np.isfinite(norm):
            break
        if norm <= tol:
            A, _ = rate_jacobians(y, delta, c)
            return SteadyState(y=y, delta=delta, residual=norm, iterations=it,
                               eigenvalues=np.linalg.eigvals(A))
        A, _ = rate_jacobians(y, delta, c)
        try:
            step = np.linalg.solve(A, -f)
        except np.linalg.LinAlgError:
            raise SteadyStateError(f"trim at delta = {np.round(delta, 6).tolist()} rad: singular "
                                   f"Jacobian at y = {np.round(y, 6).tolist()}") from None
        lam = 1.0
        while lam > 1e-4:  # backtracking on |F|
            y_try = y + lam * step
            f_try = rate_model(y_try, delta, c)
            n_try = float(np.linalg.norm(f_try))
            if n_try < norm or n_try <= tol:
                break
            lam *= 0.5
        y, f, norm = y_try, f_try, n_try
    raise SteadyStateError(
        f"trim at delta = {np.round(delta, 6).tolist()} rad did not converge in {max_iter} Newton "
        f"iterations (|F| = {norm:.3g} at y = {np.round(y, 6).tolist()}); give a starting state y0 "
        "nearer the steady state")


# --- every steady state at fixed controls --------------------------------------------------

_LIN_ROWS = [0, 1, 3, 4]  # alpha', beta', r', q' rows of the rate model
_LIN_COLS = [0, 1, 3, 4]  # alpha, beta, r, q columns
P_INDEX = 2


def _affine_in_u(c, delta):
    """For fixed p the alpha', beta', r', q' equations are affine in u = (alpha, beta, r, q):
    ``rows(p, u) = f0 + p f1 + (M0 + p M1) u``. Their coefficients, read off the model."""
    def rows(p, u):
        y = np.zeros(5)
        y[P_INDEX] = p
        y[_LIN_COLS] = u
        return rate_model(y, delta, c)[_LIN_ROWS]

    f0, fp = rows(0.0, np.zeros(4)), rows(1.0, np.zeros(4))
    M0 = np.column_stack([rows(0.0, e) - f0 for e in np.eye(4)])
    M1 = np.column_stack([rows(1.0, e) - fp for e in np.eye(4)]) - M0
    return f0, fp - f0, M0, M1


def steady_states(c, delta, p_max: float = 12.0, n_grid: int = 1201,
                  tol: float = TRIM_TOL) -> tuple[SteadyState, ...]:
    """Every steady state of the rate model at controls ``delta`` (3,) with ``|p| <= p_max``.

    Schy & Hannah's reduction: for fixed p the alpha', beta', r', q' equations are linear in
    (alpha, beta, r, q), so the steady states are the roots of the scalar function
    ``g(p) = p'(p, u(p))``; roots are bracketed on a grid of ``n_grid`` values of p, refined by
    Brent's method and polished by :func:`trim` (poles of g, where the 4 x 4 system is singular,
    are discarded by that polish). Sorted by p; near-duplicates merged. ``c``: an Aircraft or
    its Coefficients.
    """
    c = coefficients_of(c, "steady_states")
    delta = np.asarray(delta, float)
    f0, f1, M0, M1 = _affine_in_u(c, delta)

    def u_of(p):
        return np.linalg.solve(M0 + p * M1, -(f0 + p * f1))

    def g(p):
        y = np.zeros(5)
        y[P_INDEX] = p
        y[_LIN_COLS] = u_of(p)
        return rate_model(y, delta, c)[P_INDEX]

    grid = np.linspace(-p_max, p_max, n_grid)
    try:  # one batched LAPACK call: the same solve per matrix as u_of
        u_grid = np.linalg.solve(M0 + grid[:, None, None] * M1, -(f0 + grid[:, None] * f1)[..., None])[..., 0]
    except np.linalg.LinAlgError:  # one exactly singular: point by point
        u_grid = np.full((n_grid, 4), np.nan)
        for i, p in enumerate(grid):
            try:
                u_grid[i] = u_of(p)
            except np.linalg.LinAlgError:
                continue  # exactly singular: g has a pole here
    y_grid = np.zeros((5, n_grid))  # the grid's rate states as columns
    y_grid[P_INDEX] = grid
    y_grid[_LIN_COLS] = u_grid.T
    gv = _plant().xdot_columns(embed(y_grid, c), delta, c)[RATE_SLICE][P_INDEX]
    found: list[SteadyState] = []
    for i in np.flatnonzero(np.sign(gv[:-1]) * np.sign(gv[1:]) <= 0):
        a, b = grid[i], grid[i + 1]
        p = a if gv[i] == 0 else b if gv[i + 1] == 0 else brentq(g, a, b, xtol=1e-14)
        y0 = np.zeros(5)
        y0[P_INDEX] = p
        y0[_LIN_COLS] = u_of(p)
        try:
            s = trim(c, delta, y0, tol=tol, max_iter=20)
        except SteadyStateError:
            continue  # a pole of g, not a root
        if abs(s.y[P_INDEX] - p) > 1e-6 * max(1.0, abs(p)):
            continue  # Newton wandered off to another root: not this bracket's
        if not any(np.linalg.norm(s.y - o.y) < 1e-8 for o in found):
            found.append(s)
    return tuple(sorted(found, key=lambda s: s.y[P_INDEX]))
