"""The closed loop's layouts: the one place that says which entry of a vector is what.

Three vectors of one closed loop are laid out here, each as named, contiguous blocks:

- the **state** (:class:`Layout` of :class:`BlockSpec`): the plant first, always at the same
  place (``PHI`` ... ``THETA``), then the command generators, the law's own blocks and the
  actuator states; the integrator, the HDF5 writer and the plots index it by block name;
- the **parameters** (a :class:`Layout` too): everything that varies between runs of one
  closed-loop *structure* (the airframe's coefficients, the gains, the targets, the actuator
  limits), so that one built function serves a whole sweep;
- the **signals** (:class:`SignalSpec`): what a run records at every output time, each with a
  :class:`Role` that says what it is. Plots, metrics and the HDF5 file read the roles; no module
  outside a law names the law's signals.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from enum import StrEnum

PLANT_ENTRIES = ("phi", "alpha", "beta", "p", "r", "q", "theta")
"""x1 = (phi, alpha, beta), x2 = (p, r, q), x3 = theta (SPEC section 1)."""
PHI, ALPHA, BETA, P, R, Q, THETA = range(7)
N_PLANT = 7
PLANT_UNITS = {"phi": "rad", "alpha": "rad", "beta": "rad", "theta": "rad", "p": "rad/s", "q": "rad/s",
               "r": "rad/s"}
SURFACES = ("delta_a", "delta_r", "delta_e")
"""The control surfaces, in the order of ``delta`` (SPEC section 1)."""


@dataclass(frozen=True)
class BlockSpec:
    """A named block of entries (of the state or of the parameters): the entries' names and
    their units."""

    name: str
    entries: tuple[str, ...]
    units: str

    @property
    def size(self) -> int:
        return len(self.entries)


def vector(name: str, size: int, units: str) -> BlockSpec:
    """A block ``name`` of ``size`` entries named ``name_0 ...`` (``name`` if one)."""
    return BlockSpec(name, (name,) if size == 1 else tuple(f"{name}_{i}" for i in range(size)), units)


PLANT = BlockSpec("plant", PLANT_ENTRIES, "rad, rad/s")
ACTUATOR = BlockSpec("actuator", ("delta_a_act", "delta_r_act", "delta_e_act"), "rad")
"""Actuator positions (delta_a, delta_r, delta_e) when a lag is modelled (docs/actuators.md)."""


@dataclass(frozen=True)
class Block:
    """A named, contiguous slice of a laid-out vector."""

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


@dataclass(frozen=True)
class Layout:
    """The blocks of one vector, in order, with their offsets."""

    blocks: tuple[Block, ...]

    @property
    def n(self) -> int:
        return self.blocks[-1].stop if self.blocks else 0

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(b.name for b in self.blocks)

    def __contains__(self, name: str) -> bool:
        return name in self.names

    def __iter__(self) -> Iterator[Block]:
        return iter(self.blocks)

    def __getitem__(self, name: str) -> Block:
        for b in self.blocks:
            if b.name == name:
                return b
        raise KeyError(f"block {name!r} is not in this layout ({', '.join(self.names)})")


def make_layout(specs: Sequence[BlockSpec]) -> Layout:
    """The layout of ``specs`` in the given order; block names must be unique."""
    names = [s.name for s in specs]
    if len(set(names)) != len(names):
        raise ValueError(f"duplicate blocks: {names}")
    blocks, start = [], 0
    for spec in specs:
        blocks.append(Block(spec, start))
        start += spec.size
    return Layout(tuple(blocks))


class Role(StrEnum):
    """What a recorded signal is. Plots and metrics choose signals by role."""

    STATE = "state"
    """A plant state (phi, alpha, beta, p, r, q, theta)."""
    DEFLECTION = "deflection"
    """The surface deflections the plant sees (delta_a, delta_r, delta_e)."""
    COMMAND = "command"
    """What the law commands, before actuators and sampling."""
    REFERENCE = "reference"
    """The commanded value of the plant signals named in :attr:`SignalSpec.of`."""
    TRACKING_ERROR = "tracking_error"
    """A law's error variables (e.g. the backstepping z1, z2), one column per entry of ``of``."""
    ESTIMATE = "estimate"
    """An adapted estimate; its true value (when known) is stored beside it."""
    INTERNAL = "internal"
    """Anything else a law records (virtual controls, integrator states)."""
    MEASUREMENT_ERROR = "measurement_error"
    """The sensor noise the controller saw."""


@dataclass(frozen=True)
class SignalSpec:
    """One recorded signal: ``name``, its column names (one for a scalar signal, stored (N,);
    several, stored (N, k)), ``units``, ``role``; for references and tracking errors, ``of``:
    the plant signals its columns refer to; for estimates, ``highlight``: the columns worth a
    panel of their own (a paper's figure), by name."""

    name: str
    entries: tuple[str, ...]
    units: str
    role: Role
    of: tuple[str, ...] = ()
    highlight: tuple[str, ...] = ()

    @property
    def size(self) -> int:
        return len(self.entries)

    @property
    def scalar(self) -> bool:
        return self.entries == (self.name,)


def scalar_signal(name: str, units: str, role: Role, of: tuple[str, ...] = ()) -> SignalSpec:
    """A signal of one column, stored (N,)."""
    return SignalSpec(name, (name,), units, role, of)


PLANT_SIGNALS = tuple(scalar_signal(n, PLANT_UNITS[n], Role.STATE) for n in PLANT_ENTRIES)
DEFLECTION_SIGNALS = tuple(scalar_signal(n, "rad", Role.DEFLECTION) for n in SURFACES)


__all__ = [
    "ACTUATOR", "ALPHA", "BETA", "Block", "BlockSpec", "DEFLECTION_SIGNALS", "Layout", "N_PLANT", "P", "PHI",
    "PLANT", "PLANT_ENTRIES", "PLANT_SIGNALS", "PLANT_UNITS", "Q", "R", "Role", "SURFACES", "SignalSpec",
    "THETA", "make_layout", "scalar_signal", "vector",
]
