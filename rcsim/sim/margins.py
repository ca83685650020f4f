"""Stability margins of a linear loop ``L(s) = -(C (sI - A)^-1 B + D)`` (negative feedback:
the closed loop is ``(I + L)^-1``). Pure: numpy and scipy, no I/O.

The conventions are python-control's and MATLAB's:

- **Loop at a time** (:func:`loop_at_a_time`): channel ``i`` broken, the others closed.
- **Classical margins** (:func:`classical_margins`, as ``control.stability_margins``): the
  gain margin is ``1 / |L|`` at a phase crossover (``L`` real and negative), the one closest to
  0 dB, in dB; the phase margin is ``angle(L) + 180 deg`` wrapped to ``[-180, 180)`` at a gain
  crossover (``|L| = 1``), the one smallest in magnitude, with its crossover frequency; the
  delay margin is the smallest delay that brings a gain crossover onto -180 deg,
  ``min_k ((angle L(j w_k) + pi) mod 2 pi) / w_k`` (MATLAB ``allmargin``'s ``DelayMargin``).
- **Same delay in every channel** (:func:`uniform_delay_margin`): ``det(I + e^{-j w tau}
  L(j w)) = 0`` when ``-e^{j w tau}`` is an eigenvalue of ``L(j w)``: the smallest ``tau`` over
  the eigenvalues on the unit circle (characteristic loci; MacFarlane & Postlethwaite, Int. J.
  Control 25, 1977).
- **Disk margin**, symmetric (skew 0): ``alpha = 1 / sup_w mu(S - I/2)``, ``S = (I + L)^-1``,
  ``mu`` over diagonal complex perturbations, one per channel (Seiler, Packard & Gahinet, "An
  Introduction to Disk Margins", IEEE Control Systems 40(5), 2020, Eqs. 7 and 15); the
  multiloop margin perturbs every channel at once, independently. ``mu`` is bounded above by
  ``inf_D sigma_max(D M D^-1)`` over positive diagonal ``D`` (convex in ``log D``); for three or
  fewer scalar blocks the bound equals ``mu`` (Packard & Doyle, Automatica 29, 1993, section
  9.1), so for the three actuator channels the margin is exact. The disk's gain and phase
  margins (skew 0): ``GM = (1 + alpha/2) / (1 - alpha/2)``, ``PM = 2 atan(alpha / 2)``
  (Seiler et al., Eq. 14; infinite GM for ``alpha >= 2``).

Frequencies come from a log grid spanning the loop's modes (:func:`frequency_grid`); every
crossing is refined by Brent's method on the exact response and every peak by a bounded scalar
search, so the grid only has to separate the crossings.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq, minimize, minimize_scalar

Response = Callable[[np.ndarray], np.ndarray]
"""``w (k,) -> L(j w) (k, m, m)``."""


class Freqresp:
    """``G(j w) = C (j w I - A)^-1 B + D``, evaluated through the Hessenberg form of ``A``
    (one orthogonal reduction, then a solve per frequency). Call with ``w (k,)``: (k, p, m).

    The response on the last grid (more than one frequency) is kept and returned again (read
    only) for the same grid: the margins of one loop read it several times (its crossings, its
    Nyquist curve, the delay and disk margins), and for the adaptive law's 61-state loop each
    grid costs about as much as all the refinements between its points."""

    def __init__(self, A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, sign: float = 1.0) -> None:
        from scipy.linalg import hessenberg

        self.n = A.shape[0]
        self.D = sign * np.asarray(D, dtype=float)
        if self.n:
            H, Q = hessenberg(np.asarray(A, dtype=float), calc_q=True)
            self.H, self.QB, self.CQ = H, Q.T @ B, sign * (C @ Q)

    _last: tuple[np.ndarray, np.ndarray] | None = None

    def __call__(self, w) -> np.ndarray:
        w = np.atleast_1d(np.asarray(w, dtype=float))
        if self._last is not None and np.array_equal(self._last[0], w):
            return self._last[1]
        if not self.n:
            return np.broadcast_to(self.D, (len(w), *self.D.shape)).astype(complex)
        out = np.empty((len(w), *self.D.shape), dtype=complex)
        eye = np.eye(self.n)
        for k0 in range(0, len(w), 256):  # batched LU solves, a block of frequencies at a time
            wk = w[k0:k0 + 256]
            M = 1j * wk[:, None, None] * eye[None] - self.H[None]
            X = np.linalg.solve(M, np.broadcast_to(self.QB, (len(wk), *self.QB.shape)))
            out[k0:k0 + 256] = self.CQ[None] @ X + self.D[None]
        if len(w) > 1:
            out.flags.writeable = False
            self._last = (w.copy(), out)
        return out


def loop_response(A, B, C, D) -> Response:
    """``w -> L(j w) = -(C (j w I - A)^-1 B + D)``."""
    return Freqresp(A, B, C, D, sign=-1.0)


def loop_at_a_time(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, i: int
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The system seen by channel ``i`` when every other channel is closed (``v_j = y_j``):
    ``(A_i, b_i, c_i, d_i)``, so that channel ``i``'s loop is ``L_i = -(c_i (sI - A_i)^-1 b_i
    + d_i)``. With ``o`` the other channels and ``E = (I - D_oo)^-1``:
    ``A_i = A + B_o E C_o``, ``b_i = B_i + B_o E D_oi``, ``c_i = C_i + D_io E C_o``,
    ``d_i = D_ii + D_io E D_oi``."""
    m = B.shape[1]
    o = [j for j in range(m) if j != i]
    if not o:
        return A, B, C, D
    E = np.linalg.inv(np.eye(len(o)) - D[np.ix_(o, o)])
    Bo, Co = B[:, o], C[o, :]
    Ai = A + Bo @ E @ Co
    bi = B[:, [i]] + Bo @ E @ D[np.ix_(o, [i])]
    ci = C[[i], :] + D[np.ix_([i], o)] @ E @ Co
    di = D[np.ix_([i], [i])] + D[np.ix_([i], o)] @ E @ D[np.ix_(o, [i])]
    return Ai, bi, ci, di


def frequency_grid(*matrices: np.ndarray, per_decade: int = 40, span: float = 1e2, lo: float = 1e-3,
                   hi: float = 1e8) -> np.ndarray:
    """A log grid from ``min |lambda| / span`` to ``max |lambda| * span`` over the nonzero
    eigenvalues of the ``matrices`` (the open loop's and the closed loop's: a crossover lies
    near a closed-loop mode), clipped to ``[lo, hi]`` rad/s, ``per_decade`` points a decade."""
    lam = np.concatenate([np.abs(np.linalg.eigvals(M)) for M in matrices if M.size] or [np.array([1.0])])
    lam = lam[lam > 1e-9]
    a = max(lo, (lam.min() if lam.size else 1.0) / span)
    b = min(hi, (lam.max() if lam.size else 1.0) * span)
    n = max(2, int(math.ceil(per_decade * math.log10(b / a))) + 1)
    return np.geomspace(a, b, n)


def _siso(L: Response) -> Callable[[float], complex]:
    return lambda w: complex(L(np.array([w]))[0, 0, 0])


@dataclass(frozen=True)
class Classical:
    """One channel's classical margins (module docstring); ``inf`` where no crossing exists.

    ``gain_margin_db`` at ``phase_crossover_radps``; ``phase_margin_deg`` at
    ``crossover_radps``; ``delay_margin_s`` (the smallest over every gain crossover);
    ``gain_crossovers``, ``phase_crossovers``: every crossing found (rad/s)."""

    gain_margin_db: float
    phase_margin_deg: float
    delay_margin_s: float
    crossover_radps: float
    phase_crossover_radps: float
    gain_crossovers: tuple[float, ...]
    phase_crossovers: tuple[float, ...]

    @property
    def bandwidth_radps(self) -> float:
        """The highest gain crossover (rad/s; NaN with none): above it ``|L| < 1`` on the grid.
        What a bandwidth cap bounds; ``crossover_radps``, the phase margin's, is the crossover
        with the smallest ``|PM|``, which of several may be a lower one."""
        return max(self.gain_crossovers) if self.gain_crossovers else math.nan


def _crossings(f: Callable[[float], float], w: np.ndarray, values: np.ndarray) -> list[float]:
    """The roots of ``f`` bracketed by sign changes of ``values = f(w)`` on the grid, refined
    on ``log w``."""
    out = []
    s = np.sign(values)
    for k in np.flatnonzero(s[:-1] * s[1:] < 0):
        g = lambda lw: f(math.exp(lw))  # noqa: E731
        out.append(math.exp(brentq(g, math.log(w[k]), math.log(w[k + 1]), xtol=1e-14, rtol=1e-13)))
    return out


def classical_margins(L: Response, w: np.ndarray) -> Classical:
    """Gain, phase and delay margins and the crossover of the SISO loop ``L`` (module
    docstring), crossings located on the grid ``w`` and refined."""
    Lw = L(w)[:, 0, 0]
    one = _siso(L)
    tiny = 1e-300  # a channel whose loop vanishes at some frequency has no crossing there
    gain = _crossings(lambda x: math.log(max(abs(one(x)), tiny)), w, np.log(np.maximum(np.abs(Lw), tiny)))
    phase = [x for x in _crossings(lambda x: one(x).imag, w, Lw.imag) if one(x).real < 0]
    if Lw[0].imag == 0.0 and Lw[0].real < 0:  # on the negative real axis at the grid's start
        phase.insert(0, float(w[0]))
    gm, w_pc = math.inf, math.nan
    if phase:
        gms = [-20.0 * math.log10(abs(one(x))) for x in phase]
        k = int(np.argmin(np.abs(gms)))
        gm, w_pc = gms[k], phase[k]
    pm, w_c, dm = math.inf, math.nan, math.inf
    if gain:
        ang = np.array([math.degrees(np.angle(one(x))) for x in gain])
        pms = np.remainder(ang, 360.0) - 180.0
        k = int(np.argmin(np.abs(pms)))
        pm, w_c = float(pms[k]), gain[k]
        dm = float(min(np.remainder(np.radians(a) + math.pi, 2 * math.pi) / x for a, x in zip(ang, gain,
                                                                                                 strict=True)))
    return Classical(gm, pm, dm, w_c, w_pc, tuple(gain), tuple(phase))


def uniform_delay_margin(L: Response, w: np.ndarray) -> tuple[float, float]:
    """The smallest delay ``tau``, the same in every channel, at which ``det(I + e^{-j w tau}
    L(j w)) = 0``: ``(tau, w)`` (``(inf, nan)`` if no eigenvalue of ``L`` crosses the unit
    circle). Eigenvalue moduli are compared between neighbouring grid points by sorting; each
    crossing of ``|lambda| = 1`` is refined on the eigenvalue nearest the bracketed one."""
    Lw = L(w)
    moduli = np.sort(np.abs(np.linalg.eigvals(Lw)), axis=1)  # (k, m)
    best, w_best = math.inf, math.nan
    for j in range(moduli.shape[1]):
        s = np.sign(moduli[:, j] - 1.0)
        for k in np.flatnonzero(s[:-1] * s[1:] < 0):

            def g(lw, j=j):
                e = np.sort(np.abs(np.linalg.eigvals(L(np.array([math.exp(lw)]))[0])))
                return float(e[j] - 1.0)

            x = math.exp(brentq(g, math.log(w[k]), math.log(w[k + 1]), xtol=1e-14, rtol=1e-13))
            ev = np.linalg.eigvals(L(np.array([x]))[0])
            lam = ev[int(np.argmin(np.abs(np.abs(ev) - 1.0)))]
            tau = float(np.remainder(np.angle(lam) + math.pi, 2 * math.pi) / x)
            if tau < best:
                best, w_best = tau, x
    return best, w_best


def _scaled_norm(M: np.ndarray, d: np.ndarray) -> tuple[float, np.ndarray]:
    """``sigma_max(e^d M e^-d)`` and its gradient in ``d``: with ``u, v`` the top singular
    vectors, ``d sigma / d d_i = sigma (|u_i|^2 - |v_i|^2)``."""
    e = np.exp(d)
    N = (e[:, None] * M) / e[None, :]
    U, S, Vh = np.linalg.svd(N)
    u, v = U[:, 0], Vh[0].conj()
    return float(S[0]), float(S[0]) * (np.abs(u) ** 2 - np.abs(v) ** 2)


def perron_scaling(M: np.ndarray) -> np.ndarray:
    """``log d`` of the Perron scaling of ``|M|`` (stacked: (k, m, m) -> (k, m)): with ``x, y``
    the right and left Perron vectors of ``|M|``, ``d_i = sqrt(y_i / x_i)`` balances them, a
    good start for the D-scaling (Safonov, IEE Proc. D 129, 1982)."""
    A = np.abs(M) + 1e-300
    ev_r, R = np.linalg.eig(A)
    ev_l, Lf = np.linalg.eig(np.swapaxes(A, -1, -2))
    k = np.argmax(ev_r.real, axis=-1)
    kl = np.argmax(ev_l.real, axis=-1)
    x = np.abs(np.take_along_axis(R, k[..., None, None], axis=-1)[..., 0]) + 1e-300
    y = np.abs(np.take_along_axis(Lf, kl[..., None, None], axis=-1)[..., 0]) + 1e-300
    logd = 0.5 * (np.log(y) - np.log(x))
    return logd - logd[..., :1]


def _scaled_norms(M: np.ndarray, logd: np.ndarray) -> np.ndarray:
    e = np.exp(logd)
    N = (e[..., :, None] * M) / e[..., None, :]
    return np.linalg.norm(N, 2, axis=(-2, -1))


def mu_upper(M: np.ndarray, start: np.ndarray | None = None) -> float:
    """``inf_D sigma_max(D M D^-1)`` over positive diagonal ``D``: the D-scaled upper bound of
    the structured singular value of ``M`` for independent complex scalar perturbations of
    each channel (exact for three or fewer channels), minimised from the Perron scaling by
    L-BFGS-B with the analytic gradient; every scaling tried is an upper bound, the smallest
    is returned."""
    m = M.shape[0]
    if m == 1:
        return float(abs(M[0, 0]))
    d0 = perron_scaling(M) if start is None else start
    best = min(_scaled_norm(M, np.zeros(m))[0], _scaled_norm(M, d0)[0])

    def f(z):
        val, g = _scaled_norm(M, np.concatenate([[0.0], z]))
        return val, g[1:]

    res = minimize(f, d0[1:], jac=True, method="L-BFGS-B", options={"maxiter": 200, "gtol": 1e-10})
    return float(min(best, res.fun))


def _balanced_sensitivity(Lw: np.ndarray) -> np.ndarray:
    """``S - I/2``, ``S = (I + L)^-1``, at every frequency of ``Lw`` (k, m, m)."""
    eye = np.eye(Lw.shape[-1])
    return np.linalg.inv(eye + Lw) - 0.5 * eye


@dataclass(frozen=True)
class Disk:
    """A symmetric disk margin (skew 0): ``alpha``, its gain margin (dB) and phase margin (deg),
    and the frequency where ``mu(S - I/2)`` peaks."""

    alpha: float
    gain_margin_db: float
    phase_margin_deg: float
    frequency_radps: float


def disk_from_alpha(alpha: float) -> tuple[float, float]:
    """The gain margin (dB) and phase margin (deg) of a symmetric disk of size ``alpha``."""
    gm = math.inf if alpha >= 2.0 else 20.0 * math.log10((1.0 + alpha / 2.0) / (1.0 - alpha / 2.0))
    return gm, math.degrees(2.0 * math.atan(alpha / 2.0))


def disk_margin(L: Response, w: np.ndarray) -> Disk:
    """The multiloop symmetric disk margin of ``L`` (module docstring): ``mu(S - I/2)`` on the
    grid, its peak refined by a bounded search between the peak's neighbours."""
    M = _balanced_sensitivity(L(w))
    m = M.shape[1]
    # mu <= sigma_max(D M D^-1) for any D: the Perron-scaled norm bounds every point, and only
    # points whose bound beats the best so far are minimised
    starts = perron_scaling(M) if m > 1 else np.zeros((len(w), 1))
    sig = np.minimum(_scaled_norms(M, starts), np.linalg.norm(M, 2, axis=(1, 2)))
    peak, k = -1.0, 0
    for j in np.argsort(-sig):
        if sig[j] <= peak:
            break
        mu = sig[j] if m == 1 else mu_upper(M[j], starts[j])
        if mu > peak:
            peak, k = mu, int(j)
    w_peak = float(w[k])
    a, b = math.log(w[max(k - 1, 0)]), math.log(w[min(k + 1, len(w) - 1)])
    if b > a:
        res = minimize_scalar(lambda lw: -mu_upper(_balanced_sensitivity(L(np.array([math.exp(lw)])))[0]),
                              bounds=(a, b), method="bounded", options={"xatol": 1e-10})
        if -res.fun > peak:
            peak, w_peak = float(-res.fun), math.exp(res.x)
    alpha = math.inf if peak == 0.0 else 1.0 / peak
    gm, pm = disk_from_alpha(alpha)
    return Disk(alpha, gm, pm, w_peak)


__all__ = ["Classical", "Disk", "Freqresp", "Response", "classical_margins", "disk_from_alpha", "disk_margin",
           "frequency_grid", "loop_at_a_time", "loop_response", "mu_upper", "perron_scaling",
           "uniform_delay_margin"]
