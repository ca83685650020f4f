"""The control laws, one module each, and their registry (:mod:`rcsim.laws.registry`).

Each law module declares its config model, its compiled parameter record, its state blocks
and their initial values, its compiled ``control(t, y, kn, lp, la, L, out)`` returning
``(delta, z1, z2, x2d)`` (the commanded deflections and the Step-1 signals, 3-tuples; the
rates of its own blocks go into ``out``) and registers itself; importing this package
registers the built-in laws. ``kn`` is :class:`rcsim.model.aircraft.Known` (no aircraft
coefficient: the paper's laws cannot see them).

Shared pieces: :mod:`~rcsim.laws.backstep` and :mod:`~rcsim.laws.step1` (Step 1, Eqs. 13-19),
:mod:`~rcsim.laws.sdu_law` (the SDU laws' gamma_i and minors' signs, Eq. 26),
:mod:`~rcsim.laws.sliding` (sat/sgn), :mod:`~rcsim.laws.inverse` (the model-inverting Step 2).
"""

from . import adaptive, adaptive_inverse, avsc, backstepping_known, open_loop, vsc_nominal
from .registry import Built, Law, get_law, law_control, law_margin, laws, load_law_module, register

__all__ = [
    "Built", "Law", "adaptive", "adaptive_inverse", "avsc", "backstepping_known", "get_law", "law_control",
    "law_margin", "laws", "load_law_module", "open_loop", "register", "vsc_nominal",
]
