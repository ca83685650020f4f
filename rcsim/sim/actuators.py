"""Actuator realism between a law's command and the plant (docs/actuators.md), as CasADi
expressions. All off by default, so the paper's cases are simulated exactly as the paper
states them.

- position limits ``|delta_i| <= pos_max_i``;
- rate limits ``|delta_i'| <= rate_max_i``;
- a first-order lag ``tau_i delta_i' = sat(delta_cmd_i) - delta_i`` (actuator states);
- or a second-order actuator ``delta_i'' = omega_i^2 (sat(delta_cmd_i) - delta_i) - 2 zeta_i omega_i
  delta_i'`` (position and rate states; the rate limit acts on the position's rate);
- a transport delay ``delay_s`` on the command path, as a Pade approximant of stated order
  (:func:`pade`): linear states per surface, the delay itself a parameter;
- a sampled-data controller: the command is computed at ``t_k = k dt`` and held (ZOH);
- seeded sensor noise: at each sample instant the controller's measurement of the plant
  state gets a fresh Gaussian error, held until the next sample.

Signal path: law command -> [sample and hold] -> [delay] -> [position limit] -> [lag or
second-order actuator, rate limit] -> plant.

Semantics: the controller's own states (command generators, xs, estimates) integrate
continuously from the (noisy, held) measurement; with ZOH only the deflection command is
sampled. Without a lag, rate limits act on the held command, one sample at a time.

What the integrator holds between samples, the *memory* ``u`` (:attr:`Hardware.memory`), is
an input of the closed loop that the integrator updates at sample instants (:func:`hold`).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..model.layout import ACTUATOR, PLANT_ENTRIES, SURFACES, BlockSpec

PARAMS = (BlockSpec("actuator", ("pos_max_a", "pos_max_r", "pos_max_e", "rate_max_a", "rate_max_r",
                                 "rate_max_e", "tau_a", "tau_r", "tau_e", "sample_dt", "omega_a", "omega_r",
                                 "omega_e", "zeta_a", "zeta_r", "zeta_e", "delay_s"),
                    "rad, rad/s, s, rad/s, -, s"),)
"""Position limits, rate limits, lag time constants, the sample interval, the second-order
actuators' natural frequencies and damping ratios, and the transport delay."""
POS, RATE, TAU, DT = slice(0, 3), slice(3, 6), slice(6, 9), 9
OMEGA, ZETA, DELAY = slice(10, 13), slice(13, 16), 16
"""Where each quantity sits in the actuator parameter block."""
ACTUATOR_RATE = BlockSpec("actuator_rate", ("delta_a_rate", "delta_r_rate", "delta_e_rate"), "rad/s")
"""The rates of a second-order actuator's positions."""


def delay_block(order: int) -> BlockSpec:
    """The Pade states of the delay, ``order`` per surface (surface-major)."""
    return BlockSpec("delay", tuple(f"{s}_pade{k}" for s in SURFACES for k in range(order)), "rad")
HELD = BlockSpec("held", tuple(f"{s}_held" for s in SURFACES), "rad")
"""The held command (delta_a, delta_r, delta_e) of a sampled-data controller."""
NOISE = BlockSpec("noise", tuple(f"{n}_noise" for n in PLANT_ENTRIES), "rad, rad/s (plant-state order)")
"""The measurement error of the plant state, held between samples."""


@dataclass(frozen=True)
class Hardware:
    """Which actuator features a closed loop has (each changes its expression graph)."""

    limited: bool = False
    """position limits"""
    lag: bool = False
    """first-order actuator states"""
    zoh: bool = False
    """sampled-data controller with zero-order hold"""
    noisy: bool = False
    """sensor noise (needs ``zoh``)"""
    rate_limited: bool = False
    """rate limits (on the actuator states with ``lag`` or ``second_order``, else on the held command)"""
    second_order: bool = False
    """second-order actuator states (position and rate)"""
    delay_order: int = 0
    """order of the Pade approximant of the transport delay (0: no delay states)"""

    @property
    def active(self) -> bool:
        return any((self.limited, self.lag, self.zoh, self.noisy, self.rate_limited, self.second_order,
                    self.delay_order > 0))

    @property
    def dynamic(self) -> bool:
        """Whether the actuator positions are states (a lag or a second-order actuator)."""
        return self.lag or self.second_order

    @property
    def blocks(self) -> tuple[BlockSpec, ...]:
        """The actuator's state blocks: the delay's Pade states, the positions, their rates."""
        return (((delay_block(self.delay_order),) if self.delay_order else ())
                + ((ACTUATOR,) if self.dynamic else ()) + ((ACTUATOR_RATE,) if self.second_order else ()))

    @property
    def memory(self) -> tuple[BlockSpec, ...]:
        """The blocks of the memory ``u``."""
        return ((HELD,) if self.zoh else ()) + ((NOISE,) if self.noisy else ())


def clip(v, limit):
    """Elementwise ``clip(v_i, -limit_i, limit_i)``."""
    return ca.fmin(limit, ca.fmax(-limit, v))


@functools.cache
def pade(order: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """A state-space realisation ``(A, B, C, D)`` of the diagonal ``[order/order]`` Pade
    approximant of ``exp(-s)`` (unit delay):

        exp(-s) ~ N(-s) / N(s),   N(s) = sum_k c_k s^k,   c_k = (2n - k)! n! / ((2n)! k! (n - k)!)

    (Baker & Graves-Morris, *Pade Approximants*, 2nd ed., 1996, section 1.2; the all-pass form:
    ``|N(-jw) / N(jw)| = 1``). A delay ``tau`` is then ``x' = (A x + B u) / tau``,
    ``y = C x + D u`` (frequency scaling ``s -> s tau``). The realisation is the controllable
    canonical one (``scipy.signal.tf2ss``'s, written out: importing scipy.signal costs every
    process that builds a delayed loop about a second), balanced by a diagonal similarity
    (:func:`scipy.linalg.matrix_balance`)."""
    from scipy.linalg import matrix_balance

    if order < 1:
        raise ValueError(f"Pade order must be >= 1, got {order}")
    n = order
    f = math.factorial
    c = np.array([f(2 * n - k) * f(n) / (f(2 * n) * f(k) * f(n - k)) for k in range(n + 1)])
    den = c[::-1] / c[n]  # monic, highest power first
    num = (c * (-1.0) ** np.arange(n + 1))[::-1] / c[n]
    A = np.zeros((n, n))
    A[0] = -den[1:]
    A[1:, :-1] = np.eye(n - 1)
    B = np.zeros((n, 1))
    B[0, 0] = 1.0
    D = np.array([[num[0]]])
    C = (num[1:] - num[0] * den[1:])[None, :]
    _, (scale, _) = matrix_balance(A, permute=False, separate=True)
    T = np.diag(scale)
    Ti = np.diag(1.0 / scale)
    return Ti @ A @ T, Ti @ B, C @ T, float(D[0, 0])


def pade_response(order: int, w_tau: np.ndarray) -> np.ndarray:
    """The Pade approximant's frequency response at ``w tau`` (complex; exact: ``exp(-j w tau)``)."""
    A, B, C, D = pade(order)
    s = 1j * np.asarray(w_tau, dtype=float)
    eye = np.eye(A.shape[0])
    return np.array([(C @ np.linalg.solve(si * eye - A, B))[0, 0] + D for si in np.ravel(s)]).reshape(s.shape)


def _delayed(order: int, cmd, states, delay):
    """The Pade delay of ``cmd`` (3,) by ``delay``: ``(output (3,), state rates)``. At
    ``delay = 0`` the output is ``cmd`` itself and the states decay (``x' = -x``), so that a
    loop built for delays equals the undelayed loop there."""
    A, B, C, D = pade(order)
    positive = delay > 0
    tau = ca.if_else(positive, delay, 1.0)
    outs, rates = [], []
    for i in range(3):
        x = states[i * order:(i + 1) * order]
        xdot = (ca.mtimes(ca.DM(A), x) + ca.DM(B) * cmd[i]) / tau
        rates.append(ca.if_else(positive, xdot, -x))
        outs.append(ca.if_else(positive, ca.mtimes(ca.DM(C), x) + D * cmd[i], cmd[i]))
    return ca.vertcat(*outs), ca.vertcat(*rates)


def actuate(hw: Hardware, delta_cmd, held, states: dict, a) -> tuple:
    """The deflection the plant sees, and the rates of the actuator's state blocks.

    ``delta_cmd`` is the law's command (the ``held`` one under ZOH); it is delayed (with a
    delay), then position-limited. With a lag, ``delta' = clip((sat(cmd) - delta) / tau,
    +-rate_max)``; with a second-order actuator, ``delta' = clip(rho, +-rate_max)``,
    ``rho' = omega^2 (sat(cmd) - delta) - 2 zeta omega rho``. The position is clipped to the
    position limits. ``states``: block name -> its symbols (:attr:`Hardware.blocks`); ``a``
    the actuator parameter vector (:data:`PARAMS`). Returns ``(delta (3,), {block: rate})``.
    """
    if not hw.active:
        return delta_cmd, {}
    rates = {}
    cmd = held if hw.zoh else delta_cmd
    if hw.delay_order:
        cmd, rates["delay"] = _delayed(hw.delay_order, cmd, states["delay"], a[DELAY])
    if hw.limited:
        cmd = clip(cmd, a[POS])
    if not hw.dynamic:
        return cmd, rates
    position = states["actuator"]
    if hw.second_order:
        omega, zeta, rho = a[OMEGA], a[ZETA], states["actuator_rate"]
        rates["actuator_rate"] = omega * omega * (cmd - position) - 2.0 * zeta * omega * rho
        rate = rho
    else:
        rate = (cmd - position) / a[TAU]
    if hw.rate_limited:
        rate = clip(rate, a[RATE])
    rates["actuator"] = rate
    return (clip(position, a[POS]) if hw.limited else position), rates


def hold(hw: Hardware, delta_cmd, held, a):
    """The new held command at a sample instant; without a lag, rate-limited to
    ``rate_max dt`` per sample."""
    if hw.rate_limited and not hw.dynamic:
        step = a[RATE] * a[DT]
        return ca.fmin(held + step, ca.fmax(held - step, delta_cmd))
    return delta_cmd


__all__ = ["ACTUATOR_RATE", "HELD", "Hardware", "NOISE", "PARAMS", "actuate", "clip", "delay_block", "hold",
           "pade", "pade_response"]
