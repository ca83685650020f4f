"""The closed-loop state layout: the one place that says which entry of the state is what.

The integrator, the control laws, the HDF5 writer and the plots all index the state through
a :class:`StateLayout` (Python side) and its :class:`Offsets` (the compiled side); no other
module writes an index number. The plant block comes first, always at the same place
(``PHI`` ... ``THETA``); every other block is present only if the configured law (or the
actuator model) uses it, at the offset its :class:`StateLayout` gives.

=============  ====  ========================================================================
block          size  entries
=============  ====  ========================================================================
plant           7    x1 = (phi, alpha, beta), x2 = (p, r, q), x3 = theta  (SPEC section 1)
reference       6    (phi_r, phi_r', phi_r'', alpha_r, alpha_r', alpha_r'')  (SPEC section 6)
xs              3    integral of the tracking error x1 - x1r  (Eq. 13)
lambda_hat      2    estimate of lambda = (z_alpha, y_beta)  (Eq. 19)
u_s1_hat        1    adaptive law: estimate of u_s1  (Eq. 37)
B_hat           5    adaptive_inverse: estimate of (l_da, l_dr, n_da, n_dr, mbar_de)
lambda2_hat     2    adaptive_inverse: Step-2 estimate of lambda
actuator        3    actuator positions (delta_a, delta_r, delta_e) when a lag is modelled
w_a_hat        42    adaptive law: estimate of w_a  (Eq. 37; layout in :mod:`rcsim.model.regressor`)
w_hat          17    adaptive_inverse: estimate of w = (w_p, w_r, w_q)  (docs/baselines.md)
=============  ====  ========================================================================

The long estimate blocks come last: their rates do not depend on themselves (``w_a_hat' =
Gamma_a^-1 psi_a^T z2`` involves no estimate), so the closed loop's Jacobian has a zero
trailing block, which the stiff solver exploits (:attr:`StateLayout.n_coupled`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

N_WA = 42
"""Number of entries of the adaptive law's parameter vector w_a (SPEC section 9)."""
N_W = 17
"""Number of entries of w = (w_p, w_r, w_q) (Eq. 2)."""
B_ENTRIES = ("l_da", "l_dr", "n_da", "n_dr", "mbar_de")
"""The structurally nonzero entries of B (Eq. 6): b11, b12, b21, b22, b33."""

PLANT_ENTRIES = ("phi", "alpha", "beta", "p", "r", "q", "theta")
PHI, ALPHA, BETA, P, R, Q, THETA = range(7)
N_PLANT = 7

BLOCK_SPECS: dict[str, tuple[tuple[str, ...], str]] = {
    "plant": (PLANT_ENTRIES, "rad, rad/s"),
    "reference": (("phi_r", "phi_r_d", "phi_r_dd", "alpha_r", "alpha_r_d", "alpha_r_dd"),
                  "rad, rad/s, rad/s^2"),
    "xs": (("xs_phi", "xs_alpha", "xs_beta"), "rad s"),
    "lambda_hat": (("z_alpha_hat", "y_beta_hat"), "1/s"),
    "u_s1_hat": (("u_s1_hat",), "1"),
    "B_hat": (tuple(f"{b}_hat" for b in B_ENTRIES), "1/s^2"),
    "lambda2_hat": (("z_alpha_hat2", "y_beta_hat2"), "1/s"),
    "actuator": (("delta_a_act", "delta_r_act", "delta_e_act"), "rad"),
    "w_a_hat": (tuple(f"w_a_hat_{i}" for i in range(N_WA)), "mixed"),
    "w_hat": (tuple(f"w_hat_{i}" for i in range(N_W)), "mixed"),
}
"""Every block a state can hold, in the order they are laid out."""
SELF_FREE = frozenset({"w_a_hat", "w_hat"})
"""Blocks whose rates do not depend on the block itself (the trailing zero block of J)."""


@dataclass(frozen=True)
class Block:
    """A named, contiguous slice of the closed-loop state."""

    name: str
    start: int
    size: int
    entries: tuple[str, ...]
    units: str

    @property
    def stop(self) -> int:
        return self.start + self.size

    @property
    def slice(self) -> slice:
        return slice(self.start, self.stop)


class Offsets(NamedTuple):
    """Start index of each block in the state, ``-1`` where absent (compiled code reads these)."""

    ref: int
    xs: int
    lam: int
    wa: int
    us1: int
    w: int
    b: int
    lam2: int
    act: int
    n: int


_OFFSET_FIELD = {"reference": "ref", "xs": "xs", "lambda_hat": "lam", "w_a_hat": "wa",
                 "u_s1_hat": "us1", "w_hat": "w", "B_hat": "b", "lambda2_hat": "lam2",
                 "actuator": "act"}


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
        """Where the trailing blocks of :data:`SELF_FREE` start (``n`` if there are none):
        ``J[m:, m:] = 0`` for ``m = n_coupled``."""
        m = self.n
        for b in reversed(self.blocks):
            if b.name not in SELF_FREE:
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


def make_layout(names: Sequence[str]) -> StateLayout:
    """The layout holding ``names`` (``plant`` first), in the order of :data:`BLOCK_SPECS`."""
    names = list(names)
    unknown = sorted(set(names) - set(BLOCK_SPECS))
    if unknown:
        raise ValueError(f"unknown state blocks: {unknown}")
    if not names or names[0] != "plant":
        raise ValueError("the plant block must come first")
    blocks, start = [], 0
    for name in BLOCK_SPECS:
        if name in names:
            entries, units = BLOCK_SPECS[name]
            blocks.append(Block(name, start, len(entries), entries, units))
            start += len(entries)
    return StateLayout(tuple(blocks))


STEP1 = ("plant", "reference", "xs", "lambda_hat")
LAW_BLOCKS: dict[str, tuple[str, ...]] = {
    "open_loop": ("plant",),
    "avsc": STEP1,
    "adaptive": (*STEP1, "w_a_hat", "u_s1_hat"),
    "backstepping_known": STEP1,
    "vsc_nominal": STEP1,
    "adaptive_inverse": (*STEP1, "w_hat", "B_hat", "lambda2_hat"),
}
"""The blocks each law carries (the actuator block is added when a lag is modelled)."""
