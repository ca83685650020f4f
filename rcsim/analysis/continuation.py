"""Pseudo-arclength continuation of ``F(y, mu) = 0`` (Keller 1977; Allgower & Georg 1990,
chapters 2 and 9), knowing nothing of aircraft.

``F(y, mu)``: ``y`` (n,), ``mu`` scalar -> (n,); ``J(y, mu)`` -> (n, n + 1) = ``[F_y | F_mu]``.
A point of the curve is ``z = (y, mu)`` (n + 1,); its unit tangent ``t`` spans the null space
of ``J`` and is oriented continuously along the curve.

- predictor: ``z + h t``;
- corrector: Newton on ``F(z) = 0``, ``t . (z - z_pred) = 0`` (the hyperplane through the
  prediction, orthogonal to the tangent);
- step control: a corrector that fails, moves the point by more than ``h / 2`` or turns the
  tangent by more than ``max_turn_deg`` halves ``h`` (down to ``h_min``); an easy one (at most
  three iterations) grows it by ``grow`` up to ``h_max``;
- folds (limit points in mu): a sign change of ``t_mu`` between consecutive points, located by
  Newton on the Moore-Spence extended system ``F = 0, F_y v = 0, l . v = 1`` (2n + 1
  unknowns; the derivative of ``F_y v`` by central differences of ``J``), with bisection on
  ``t_mu`` as the fallback;
- stability of ``y' = F(y, mu)``: the eigenvalues of ``F_y`` at every point; a change in the
  number with positive real part marks a crossing of the imaginary axis, located by Brent's
  method on the real part of the crossing eigenvalue along the segment, and classed ``"real"``
  (a real eigenvalue through 0: a fold or a branch point) or ``"hopf"`` (a complex pair).
  Two crossings that cancel inside one step are not seen; ``h_max`` bounds that risk.

The curve is traced from a start point in both directions until it leaves ``mu_range``
(ending exactly on the bound), closes on itself, or reaches ``max_points`` per direction.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

Residual = Callable[[np.ndarray, float], np.ndarray]
Jacobian = Callable[[np.ndarray, float], np.ndarray]

REGULAR, FOLD, CROSSING, END = 0, 1, 2, 3
"""Point types along a traced curve."""


@dataclass(frozen=True)
class Options:
    """Step control and stopping rules (``mu_range`` in mu's units; steps in arclength)."""

    mu_range: tuple[float, float] = (-np.inf, np.inf)
    h0: float = 0.02
    h_min: float = 1e-7
    h_max: float = 0.05
    max_points: int = 500
    tol: float = 1e-10
    max_newton: int = 8
    max_turn_deg: float = 20.0
    grow: float = 1.6
    y_max: float = np.inf


@dataclass(frozen=True)
class Special:
    """A located point: ``kind`` ``"fold"``, ``"real"`` or ``"hopf"``, its index in the
    curve's arrays, for a fold the null vector ``v`` of ``F_y`` (n,), for a stability change
    the numbers of unstable eigenvalues before and after it (in curve order)."""

    kind: str
    index: int
    located: bool = True
    v: np.ndarray | None = None
    unstable: tuple[int, int] | None = None


@dataclass(frozen=True)
class Curve:
    """One traced curve, ordered by arclength ``s`` (m,): points ``z`` (m, n + 1), unit
    tangents ``t`` (m, n + 1), eigenvalues of ``F_y`` (m, n), ``stable`` (m,), ``point_type``
    (m,) (REGULAR, FOLD, CROSSING, END), the located ``folds`` and stability ``changes``, and
    why each end stopped (backward, forward); ``start`` is the index of the start point."""

    z: np.ndarray
    t: np.ndarray
    s: np.ndarray
    eigenvalues: np.ndarray
    stable: np.ndarray
    point_type: np.ndarray
    folds: tuple[Special, ...]
    changes: tuple[Special, ...]
    stops: tuple[str, str]
    start: int = 0
    stats: dict = field(default_factory=dict)


class ContinuationError(ArithmeticError):
    """The start point could not be corrected onto the curve."""


def tangent(Jz: np.ndarray, t_prev: np.ndarray | None = None) -> np.ndarray:
    """Unit null vector of ``Jz`` (n, n + 1), oriented along ``t_prev`` when given."""
    if t_prev is not None:
        try:
            e = np.zeros(Jz.shape[0] + 1)
            e[-1] = 1.0
            t = np.linalg.solve(np.vstack([Jz, t_prev]), e)
            return t / np.linalg.norm(t)
        except np.linalg.LinAlgError:
            pass
    t = np.linalg.svd(Jz)[2][-1]
    if t_prev is not None and t @ t_prev < 0:
        t = -t
    return t


def _newton(G: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]], z: np.ndarray, tol: float,
            max_iter: int) -> tuple[np.ndarray, bool, int]:
    """Newton on a square system ``G(z) -> (value, Jacobian)``: converged when the residual is
    below ``tol`` and the last step below ``tol (1 + |z|)``."""
    for it in range(1, max_iter + 1):
        g, D = G(z)
        if not np.all(np.isfinite(g)):
            return z, False, it
        try:
            dz = np.linalg.solve(D, -g)
        except np.linalg.LinAlgError:
            return z, False, it
        z = z + dz
        if np.linalg.norm(dz) <= tol * (1.0 + np.linalg.norm(z)):
            g, _ = G(z)
            return z, bool(np.linalg.norm(g) <= 10 * tol * (1.0 + np.linalg.norm(z))), it
    return z, False, max_iter


class _Problem:
    """F and J on points z = (y, mu), with evaluation counts."""

    def __init__(self, F: Residual, J: Jacobian, n: int) -> None:
        self.F, self.J, self.n = F, J, n
        self.nf = self.nj = 0

    def f(self, z):
        self.nf += 1
        return self.F(z[:-1], float(z[-1]))

    def j(self, z):
        self.nj += 1
        return self.J(z[:-1], float(z[-1]))

    def correct(self, z_pred, normal, opts):
        """Onto the curve within the hyperplane through ``z_pred`` orthogonal to ``normal``."""
        def G(z):
            return np.append(self.f(z), normal @ (z - z_pred)), np.vstack([self.j(z), normal])
        return _newton(G, z_pred, opts.tol, opts.max_newton)

    def correct_fixed_mu(self, z, opts):
        e = np.zeros(self.n + 1)
        e[-1] = 1.0
        return self.correct(z, e, opts)

    def eig(self, z):
        return np.linalg.eigvals(self.j(z)[:, :-1])


def solve_at(F: Residual, J: Jacobian, y: np.ndarray, mu: float, opts: Options = Options()
             ) -> tuple[np.ndarray, bool]:
    """Newton on ``F(., mu) = 0`` from ``y`` at fixed ``mu``: the solution and whether it converged."""
    pb = _Problem(F, J, len(y))
    z, ok, _ = pb.correct_fixed_mu(np.r_[y, mu], opts)
    return z[:-1], ok


def _walk(pb: _Problem, z0, t0, opts: Options) -> tuple[list, list, str]:
    """Points and tangents from (z0, t0) onward, and why the walk stopped."""
    lo, hi = opts.mu_range
    cos_turn = np.cos(np.radians(opts.max_turn_deg))
    zs, ts = [z0], [t0]
    z, t, h = z0, t0, opts.h0
    while len(zs) < opts.max_points:
        z_pred = z + h * t
        zc, ok, iters = pb.correct(z_pred, t, opts)
        if ok:
            tc = tangent(pb.j(zc), t)
            ok = tc @ t >= cos_turn and np.linalg.norm(zc - z_pred) <= 0.5 * h
        if not ok:
            h *= 0.5
            if h < opts.h_min:
                return zs, ts, f"step size below h_min = {opts.h_min:g} at mu = {z[-1]:.6g}"
            continue
        if not lo <= zc[-1] <= hi:
            bound = lo if zc[-1] < lo else hi
            frac = (bound - z[-1]) / (zc[-1] - z[-1])
            zb, okb, _ = pb.correct_fixed_mu(np.r_[(z + frac * (zc - z))[:-1], bound], opts)
            if okb:
                zs.append(zb)
                ts.append(tangent(pb.j(zb), t))
            return zs, ts, f"left the range at mu = {bound:.6g}"
        zs.append(zc)
        ts.append(tc)
        if np.max(np.abs(zc[:-1])) > opts.y_max:
            return zs, ts, f"|y| above y_max = {opts.y_max:g}"
        if len(zs) > 3 and np.linalg.norm(zc - z0) < h and (zc - z0) @ t0 >= 0 > (z - z0) @ t0:
            return zs, ts, "closed on itself"
        z, t = zc, tc
        if iters <= 3:
            h = min(h * opts.grow, opts.h_max)
    return zs, ts, f"max_points = {opts.max_points} reached"


def _on_segment(pb, za, zb, sigma, opts):
    """The curve point whose projection on the chord za -> zb is at fraction ``sigma``."""
    d = zb - za
    d = d / np.linalg.norm(d)
    return pb.correct(za + sigma * (zb - za), d, opts)


def locate_fold(pb: _Problem, za, ta, zb, tb, opts: Options) -> tuple[np.ndarray, np.ndarray | None, bool]:
    """The fold between two points whose tangents' mu components differ in sign: Moore-Spence
    Newton from the interpolated point, bisection on ``t_mu`` if that fails."""
    n = pb.n
    frac = ta[-1] / (ta[-1] - tb[-1])
    z_guess, ok, _ = _on_segment(pb, za, zb, frac, opts)
    v = (1 - frac) * ta[:n] + frac * tb[:n]
    v = v / np.linalg.norm(v)
    lvec = v.copy()
    chord = np.linalg.norm(zb - za)

    def G(w):
        z, vv = w[:n + 1], w[n + 1:]
        Jz = pb.j(z)
        Jy = Jz[:, :n]
        H = np.empty((n, n + 1))
        for k in range(n + 1):
            eps = 1e-6 * max(1.0, abs(z[k]))
            e = np.zeros(n + 1)
            e[k] = eps
            H[:, k] = (pb.j(z + e)[:, :n] @ vv - pb.j(z - e)[:, :n] @ vv) / (2 * eps)
        g = np.r_[pb.f(z), Jy @ vv, lvec @ vv - 1.0]
        D = np.zeros((2 * n + 1, 2 * n + 1))
        D[:n, :n + 1] = Jz
        D[n:2 * n, :n + 1] = H
        D[n:2 * n, n + 1:] = Jy
        D[2 * n, n + 1:] = lvec
        return g, D

    if ok:
        w, ok, _ = _newton(G, np.r_[z_guess, v], opts.tol, 20)
        if ok and np.linalg.norm(w[:n + 1] - z_guess) <= 2 * chord:
            return w[:n + 1], w[n + 1:] / np.linalg.norm(w[n + 1:]), True

    def t_mu(sigma):
        z, good, _ = _on_segment(pb, za, zb, sigma, opts)
        return tangent(pb.j(z), ta)[-1] if good else np.nan

    try:
        sigma = brentq(t_mu, 0.0, 1.0, xtol=1e-13)
        z, ok, _ = _on_segment(pb, za, zb, sigma, opts)
    except ValueError:
        ok = False
    return (z, None, True) if ok else (za + frac * (zb - za), None, False)


def _unstable(eigs) -> int:
    return int(np.sum(np.real(eigs) > 0.0))


def locate_crossing(pb: _Problem, za, zb, ua: int, ub: int, opts: Options) -> tuple[np.ndarray, str, bool]:
    """Where the number of unstable eigenvalues changes from ``ua`` to ``ub`` between two
    points: the ``k``-th largest real part (``k = max(ua, ub)``) passes through zero."""
    k = max(ua, ub)

    def point(sigma):
        return _on_segment(pb, za, zb, sigma, opts)

    def g(sigma):
        z, good, _ = point(sigma)
        return np.sort(np.real(pb.eig(z)))[::-1][k - 1] if good else np.nan

    try:
        sigma = brentq(g, 0.0, 1.0, xtol=1e-13)
        z, ok, _ = point(sigma)
    except ValueError:
        z, ok = 0.5 * (za + zb), False
    eigs = pb.eig(z)
    crit = eigs[np.argmin(np.abs(np.real(eigs)))]
    kind = "hopf" if abs(crit.imag) > 1e-6 * max(1.0, abs(crit)) else "real"
    return z, kind, ok


def trace(F: Residual, J: Jacobian, y0: np.ndarray, mu0: float, opts: Options = Options()) -> Curve:
    """The curve of ``F(y, mu) = 0`` through (``y0``, ``mu0``), traced both ways, with its folds
    and stability changes located and inserted in order. Raises :class:`ContinuationError` if
    ``y0`` cannot be corrected onto the curve at fixed ``mu0``."""
    y0 = np.asarray(y0, float)
    n = y0.size
    pb = _Problem(F, J, n)
    z0, ok, _ = pb.correct_fixed_mu(np.r_[y0, mu0], opts)
    if not ok:
        raise ContinuationError(f"no solution near y0 at mu = {mu0:g}")
    t0 = tangent(pb.j(z0))
    if t0[-1] < 0:
        t0 = -t0
    fz, ft, fstop = _walk(pb, z0, t0, opts)
    if fstop == "closed on itself":
        bz, bt, bstop = [z0], [t0], "closed on itself"
    else:
        bz, bt, bstop = _walk(pb, z0, -t0, opts)
    zs = [*bz[:0:-1], *fz]
    ts = [*(-t for t in bt[:0:-1]), *ft]
    eigs = [pb.eig(z) for z in zs]
    inserts: list[tuple[float, int, np.ndarray, str, object, bool]] = []
    for i in range(len(zs) - 1):
        za, zb = zs[i], zs[i + 1]
        if ts[i][-1] * ts[i + 1][-1] < 0:
            zf, v, located = locate_fold(pb, za, ts[i], zb, ts[i + 1], opts)
            inserts.append((i + _fraction(za, zb, zf), FOLD, zf, "fold", v, located))
        ua, ub = _unstable(eigs[i]), _unstable(eigs[i + 1])
        if ua != ub:
            zc, kind, located = locate_crossing(pb, za, zb, ua, ub, opts)
            inserts.append((i + _fraction(za, zb, zc), CROSSING, zc, kind, (ua, ub), located))
    inserts.sort(key=lambda x: x[0])
    z_out, t_out, e_out, type_out = [], [], [], []
    folds, changes = [], []
    j, start = 0, 0
    for i in range(len(zs)):
        if i == len(bz) - 1:
            start = len(z_out)
        z_out.append(zs[i])
        t_out.append(ts[i])
        e_out.append(eigs[i])
        type_out.append(END if i in (0, len(zs) - 1) and _is_bound(zs[i], opts) else REGULAR)
        while j < len(inserts) and inserts[j][0] < i + 1:
            _, ptype, z, kind, extra, located = inserts[j]
            same = [k for k in range(max(0, len(z_out) - 3), len(z_out))
                    if np.linalg.norm(z_out[k] - z) < 1e-7]
            if same:
                idx = same[0]
                type_out[idx] = FOLD if ptype == FOLD else type_out[idx]
            else:
                z_out.append(z)
                t_out.append(tangent(pb.j(z), ts[i]))
                e_out.append(pb.eig(z))
                type_out.append(ptype)
                idx = len(z_out) - 1
            if kind == "fold":
                folds.append(Special(kind, idx, located, v=extra))
            else:
                changes.append(Special(kind, idx, located, unstable=extra))
            j += 1
    z_arr = np.array(z_out)
    e_arr = np.array(e_out)
    stable = np.array([_unstable(e) == 0 for e in e_arr])
    ptype = np.array(type_out, dtype=np.int8)
    for sp in changes:  # on the boundary of the stable set: see the drawing rule in plots_rolls
        if 0 in sp.unstable:
            stable[sp.index] = True
    s = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(z_arr, axis=0), axis=1))]
    return Curve(z=z_arr, t=np.array(t_out), s=s, eigenvalues=e_arr, stable=stable, point_type=ptype,
                 folds=tuple(folds), changes=tuple(changes), stops=(bstop, fstop), start=start,
                 stats={"points": len(z_out), "residual_evaluations": pb.nf, "jacobian_evaluations": pb.nj})


def _fraction(za, zb, z) -> float:
    d = zb - za
    return float(np.clip((z - za) @ d / (d @ d), 0.0, 1.0 - 1e-12))


def _is_bound(z, opts: Options) -> bool:
    return bool(np.isclose(z[-1], opts.mu_range[0]) or np.isclose(z[-1], opts.mu_range[1]))
