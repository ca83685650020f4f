"""The closed-loop state layout: the one place that says which entry of the state is what.

The integrator, the control laws, the HDF5 writer and the plots all index the state through
the constants and :class:`Block` objects below; no other module writes an index number.

The state is the concatenation, in this order, of the blocks a law uses (each law uses a
prefix of :data:`BLOCKS`, so every block sits at the same offset whatever the law):

=============  ====  ========================================================================
block          size  entries
=============  ====  ========================================================================
plant           7    x1 = (phi, alpha, beta), x2 = (p, r, q), x3 = theta  (SPEC section 1)
reference       6    (phi_r, phi_r', phi_r'', alpha_r, alpha_r', alpha_r'')  (SPEC section 6)
xs              3    integral of the tracking error x1 - x1r  (Eq. 13)
lambda_hat      2    estimate of lambda = (z_alpha, y_beta)  (Eq. 19)
w_a_hat        42    estimate of w_a  (Eq. 37; layout in :mod:`rcsim.regressor`)
u_s1_hat        1    estimate of u_s1  (Eq. 37)
=============  ====  ========================================================================
"""

from __future__ import annotations

from dataclasses import dataclass

N_WA = 42
"""Number of entries of the adaptive law's parameter vector w_a (SPEC section 9)."""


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


def _blocks(spec: tuple[tuple[str, tuple[str, ...], str], ...]) -> tuple[Block, ...]:
    out, start = [], 0
    for name, entries, units in spec:
        out.append(Block(name, start, len(entries), entries, units))
        start += len(entries)
    return tuple(out)


PLANT_ENTRIES = ("phi", "alpha", "beta", "p", "r", "q", "theta")
BLOCKS: tuple[Block, ...] = _blocks((
    ("plant", PLANT_ENTRIES, "rad, rad/s"),
    ("reference", ("phi_r", "phi_r_d", "phi_r_dd", "alpha_r", "alpha_r_d", "alpha_r_dd"),
     "rad, rad/s, rad/s^2"),
    ("xs", ("xs_phi", "xs_alpha", "xs_beta"), "rad s"),
    ("lambda_hat", ("z_alpha_hat", "y_beta_hat"), "1/s"),
    ("w_a_hat", tuple(f"w_a_hat_{i}" for i in range(N_WA)), "mixed"),
    ("u_s1_hat", ("u_s1_hat",), "1"),
))
BLOCK = {b.name: b for b in BLOCKS}

# Integer offsets for the compiled code (numba freezes module-level ints as constants).
PHI, ALPHA, BETA, P, R, Q, THETA = range(7)
X1 = BLOCK["plant"].start  # x1 = y[X1:X1 + 3]
X2 = X1 + 3  # x2 = (p, r, q) = y[X2:X2 + 3]
N_PLANT = BLOCK["plant"].stop
REF = BLOCK["reference"].start
XS = BLOCK["xs"].start
LAM = BLOCK["lambda_hat"].start
WA = BLOCK["w_a_hat"].start
US1 = BLOCK["u_s1_hat"].start

LAW_BLOCKS: dict[str, tuple[str, ...]] = {
    "open_loop": ("plant",),
    "step1": ("plant", "reference", "xs", "lambda_hat"),
    "adaptive": ("plant", "reference", "xs", "lambda_hat", "w_a_hat", "u_s1_hat"),
}
"""Which blocks each family of law carries (``step1``: any law built on Step 1 alone)."""


def state_size(blocks: tuple[str, ...]) -> int:
    """Length of the state made of ``blocks`` (which must be a prefix of :data:`BLOCKS`)."""
    names = tuple(b.name for b in BLOCKS[: len(blocks)])
    if names != tuple(blocks):
        raise ValueError(f"blocks {blocks} are not a prefix of {names}")
    return BLOCK[blocks[-1]].stop
