"""Actuator realism between a law's command and the plant (docs/actuators.md). All off by
default, so the paper's cases are simulated exactly as the paper states them.

- position limits ``|delta_i| <= pos_max_i``;
- rate limits ``|delta_i'| <= rate_max_i``;
- a first-order lag ``tau_i delta_i' = sat(delta_cmd_i) - delta_i`` (actuator states);
- a sampled-data controller: the command is computed at ``t_k = k dt`` and held (ZOH);
- seeded sensor noise: at each sample instant the controller's measurement of the plant
  state gets a fresh Gaussian error, held until the next sample.

Semantics: the controller's own states (command generators, xs, estimates) integrate
continuously from the (noisy, held) measurement; with ZOH only the deflection command is
sampled. Without a lag, rate limits act on the held command, one sample at a time.

The held command and the current measurement error live in a small mutable array ``mem``
(:data:`HELD`, :data:`NOISE` offsets) that the integrator updates at sample instants.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..base.jit import jit
from ..model.layout import N_PLANT

INF = np.inf
HELD = 0
"""``mem[HELD:HELD + 3]``: the held command (delta_a, delta_r, delta_e)."""
NOISE = 3
"""``mem[NOISE:NOISE + 7]``: the measurement error of the plant state."""
MEM_SIZE = NOISE + N_PLANT


class Actuator(NamedTuple):
    """Compiled actuator and sampling parameters (radians, seconds); scalars and tuples only."""

    active: bool
    pos_max: tuple[float, float, float]
    rate_max: tuple[float, float, float]
    tau: tuple[float, float, float]
    zoh: bool
    dt: float
    noisy: bool
    noise_sigma: tuple[float, float, float, float, float, float, float]
    seed: int


def ideal() -> Actuator:
    """No limits, no lag, continuous control, no noise: the paper's setting."""
    return Actuator(False, (INF, INF, INF), (INF, INF, INF), (0.0, 0.0, 0.0), False, 0.0, False,
                    (0.0,) * N_PLANT, 0)


@jit
def clip3(d, limit):
    """Elementwise ``clip(d_i, -limit_i, limit_i)``."""
    return (min(limit[0], max(-limit[0], d[0])), min(limit[1], max(-limit[1], d[1])),
            min(limit[2], max(-limit[2], d[2])))


@jit
def actuate(y, delta_cmd, act, mem, L, out):
    """The deflection the plant sees, and (with a lag) the actuator states' derivatives.

    ``delta_cmd`` is the law's command, or the held one under ZOH; it is position-limited
    first. With a lag, ``delta' = clip((sat(cmd) - delta) / tau, +-rate_max)`` is written into
    ``out``; the state then never leaves the position limits if it starts inside them.
    """
    if act.zoh:
        cmd = clip3((mem[HELD], mem[HELD + 1], mem[HELD + 2]), act.pos_max)
    else:
        cmd = clip3((delta_cmd[0], delta_cmd[1], delta_cmd[2]), act.pos_max)
    if L.act < 0:
        return cmd
    pos = (y[L.act], y[L.act + 1], y[L.act + 2])
    for i in range(3):
        rate = (cmd[i] - pos[i]) / act.tau[i]
        out[L.act + i] = min(act.rate_max[i], max(-act.rate_max[i], rate))
    return clip3(pos, act.pos_max)


@jit
def measured(y, act, mem):
    """The state the controller sees: the plant part with the held measurement error."""
    ym = y.copy()
    if act.noisy:
        for i in range(N_PLANT):
            ym[i] += mem[NOISE + i]
    return ym


@jit
def draw_noise(act, mem):
    """A new measurement error sample (numba's RNG, seeded by :func:`seed`)."""
    for i in range(N_PLANT):
        mem[NOISE + i] = act.noise_sigma[i] * np.random.standard_normal()


@jit
def seed(act):
    """Seed the compiled RNG so that a noisy run is reproducible by its seed."""
    np.random.seed(act.seed)


@jit
def hold(delta_cmd, act, mem, L):
    """Sample-and-hold the command at a sample instant; without a lag, rate-limit the held
    command to ``rate_max dt`` per sample."""
    for i in range(3):
        new = delta_cmd[i]
        if L.act < 0 and act.rate_max[i] < INF:
            step = act.rate_max[i] * act.dt
            new = min(mem[HELD + i] + step, max(mem[HELD + i] - step, new))
        mem[HELD + i] = new
