"""The closed-loop state layout: the one place that says which entry of the state is what.

The integrator, the control laws, the HDF5 writer and the plots index the state through a
:class:`StateLayout` (Python side) and its :class:`Offsets` (the compiled side); no other
module writes an index number. The plant block comes first, always at the same place
(``PHI`` ... ``THETA``). The other blocks are declared by whoever owns them, as
:class:`BlockSpec`: the laws built on Step 1 share ``reference``, ``xs`` and ``lambda_hat``
(:mod:`rcsim.laws.step1`), each law declares its own (``w_a_hat``, ``u_s1_hat``, ...), and
the actuator model adds ``actuator`` when a lag is modelled.

Blocks whose rates do not depend on the block itself (``self_free``: the adaptive laws'
long parameter estimates, ``w_a_hat' = Gamma_a^-1 psi_a^T z2``) are laid out last, so that
the closed loop's Jacobian has a zero trailing block, which the stiff solver exploits
(:attr:`StateLayout.n_coupled`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

PLANT_ENTRIES = ("phi", "alpha", "beta", "p", "r", "q", "theta")
"""x1 = (phi, alpha, beta), x2 = (p, r, q), x3 = theta (SPEC section 1)."""
PHI, ALPHA, BETA, P, R, Q, THETA = range(7)
N_PLANT = 7


@dataclass(frozen=True)
class BlockSpec:
    """A named block of state entries: its entries' names, units, whether its rate is free
    of itself, and whether a result stores it as a signal of the block's name."""

    name: str
    entries: tuple[str, ...]
    units: str
    self_free: bool = False
    signal: bool = True

    @property
    def size(self) -> int:
        return len(self.entries)


PLANT = BlockSpec("plant", PLANT_ENTRIES, "rad, rad/s", signal=False)
ACTUATOR = BlockSpec("actuator", ("delta_a_act", "delta_r_act", "delta_e_act"), "rad", signal=False)
"""Actuator positions (delta_a, delta_r, delta_e) when a lag is modelled (docs/actuators.md)."""


@dataclass(frozen=True)
class Block:
    """A named, contiguous slice of the closed-loop state."""

    spec: BlockSpec
    start: int

    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def size(self) -> int:
        return self.spec.size

    @property
    def entries(self) -> tuple[str, ...]:
        return self.spec.entries

    @property
    def units(self) -> str:
        return self.spec.units

    @property
    def stop(self) -> int:
        return self.start + self.size

    @property
    def slice(self) -> slice:
        return slice(self.start, self.stop)


class Offsets(NamedTuple):
    """Start index of the shared blocks in the state, ``-1`` where absent (compiled code
    reads these); a law's own blocks' offsets live in its parameter record."""

    ref: int
    xs: int
    lam: int
    act: int
    n: int


_OFFSET_FIELD = {"reference": "ref", "xs": "xs", "lambda_hat": "lam", "actuator": "act"}


@dataclass(frozen=True)
class StateLayout:
    """The blocks of one configured state, in order, with their offsets."""

    blocks: tuple[Block, ...]

    @property
    def n(self) -> int:
        return self.blocks[-1].stop

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(b.name for b in self.blocks)

    def __contains__(self, name: str) -> bool:
        return name in self.names

    def __getitem__(self, name: str) -> Block:
        for b in self.blocks:
            if b.name == name:
                return b
        raise KeyError(f"block {name!r} is not in this layout ({', '.join(self.names)})")

    @property
    def n_coupled(self) -> int:
        """Where the trailing self-free blocks start (``n`` if there are none):
        ``J[m:, m:] = 0`` for ``m = n_coupled``."""
        m = self.n
        for b in reversed(self.blocks):
            if not b.spec.self_free:
                break
            m = b.start
        return m

    @property
    def offsets(self) -> Offsets:
        fields = {f: -1 for f in Offsets._fields}
        for b in self.blocks:
            if b.name in _OFFSET_FIELD:
                fields[_OFFSET_FIELD[b.name]] = b.start
        fields["n"] = self.n
        return Offsets(**fields)


def make_layout(specs: Sequence[BlockSpec]) -> StateLayout:
    """The layout of ``specs`` (``plant`` first), in the given order but with the self-free
    blocks moved to the end; block names must be unique."""
    specs = list(specs)
    if not specs or specs[0].name != "plant":
        raise ValueError("the plant block must come first")
    names = [s.name for s in specs]
    if len(set(names)) != len(names):
        raise ValueError(f"duplicate state blocks: {names}")
    ordered = [s for s in specs if not s.self_free] + [s for s in specs if s.self_free]
    blocks, start = [], 0
    for spec in ordered:
        blocks.append(Block(spec, start))
        start += spec.size
    return StateLayout(tuple(blocks))


__all__ = [
    "ACTUATOR",
    "ALPHA",
    "BETA",
    "Block",
    "BlockSpec",
    "N_PLANT",
    "Offsets",
    "P",
    "PHI",
    "PLANT",
    "PLANT_ENTRIES",
    "Q",
    "R",
    "StateLayout",
    "THETA",
    "make_layout",
]
