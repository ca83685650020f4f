"""Actuator realism between a law's command and the plant (docs/actuators.md), as CasADi
expressions. All off by default, so the paper's cases are simulated exactly as the paper
states them.

- position limits ``|delta_i| <= pos_max_i``;
- rate limits ``|delta_i'| <= rate_max_i``;
- a first-order lag ``tau_i delta_i' = sat(delta_cmd_i) - delta_i`` (actuator states);
- a sampled-data controller: the command is computed at ``t_k = k dt`` and held (ZOH);
- seeded sensor noise: at each sample instant the controller's measurement of the plant
  state gets a fresh Gaussian error, held until the next sample.

Semantics: the controller's own states (command generators, xs, estimates) integrate
continuously from the (noisy, held) measurement; with ZOH only the deflection command is
sampled. Without a lag, rate limits act on the held command, one sample at a time.

What the integrator holds between samples, the *memory* ``u`` (:attr:`Hardware.memory`), is
an input of the closed loop that the integrator updates at sample instants (:func:`hold`).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from ..model.layout import PLANT_ENTRIES, SURFACES, BlockSpec

PARAMS = (BlockSpec("actuator", ("pos_max_a", "pos_max_r", "pos_max_e", "rate_max_a", "rate_max_r",
                                 "rate_max_e", "tau_a", "tau_r", "tau_e", "sample_dt"), "rad, rad/s, s"),)
"""Position limits, rate limits, lag time constants and the sample interval."""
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
    """rate limits (on the actuator states with ``lag``, else on the held command)"""

    @property
    def active(self) -> bool:
        return any((self.limited, self.lag, self.zoh, self.noisy, self.rate_limited))

    @property
    def memory(self) -> tuple[BlockSpec, ...]:
        """The blocks of the memory ``u``."""
        return ((HELD,) if self.zoh else ()) + ((NOISE,) if self.noisy else ())


def clip(v, limit):
    """Elementwise ``clip(v_i, -limit_i, limit_i)``."""
    return ca.fmin(limit, ca.fmax(-limit, v))


def actuate(hw: Hardware, delta_cmd, held, position, a):
    """The deflection the plant sees, and (with a lag) the actuator states' rates.

    ``delta_cmd`` is the law's command (the ``held`` one under ZOH); it is position-limited
    first. With a lag, ``delta' = clip((sat(cmd) - delta) / tau, +-rate_max)``; the state then
    never leaves the position limits if it starts inside them. ``a`` is the actuator
    parameter vector (:data:`PARAMS`). Returns ``(delta (3,), position rates (3,) or None)``.
    """
    if not hw.active:
        return delta_cmd, None
    pos_max, rate_max, tau = a[0:3], a[3:6], a[6:9]
    cmd = held if hw.zoh else delta_cmd
    if hw.limited:
        cmd = clip(cmd, pos_max)
    if not hw.lag:
        return cmd, None
    rate = (cmd - position) / tau
    if hw.rate_limited:
        rate = clip(rate, rate_max)
    return (clip(position, pos_max) if hw.limited else position), rate


def hold(hw: Hardware, delta_cmd, held, a):
    """The new held command at a sample instant; without a lag, rate-limited to
    ``rate_max dt`` per sample."""
    if hw.rate_limited and not hw.lag:
        step = a[3:6] * a[9]
        return ca.fmin(held + step, ca.fmax(held - step, delta_cmd))
    return delta_cmd


__all__ = ["HELD", "Hardware", "NOISE", "PARAMS", "actuate", "clip", "hold"]
