"""The control laws, one module each, and their registry (:mod:`rcsim.laws.registry`).

Each law module declares its config model, its parameters, its state blocks, its signals
with their roles and a symbolic ``control(LawInput) -> LawOutput`` (CasADi expressions: the
commanded deflections, the rates of its blocks, its signals), and registers itself; importing
this package registers the built-in laws. ``LawInput.known`` is
:class:`rcsim.model.aircraft.Known` (no aircraft coefficient: the paper's laws cannot see them).

Shared pieces: :mod:`~rcsim.laws.backstep` and :mod:`~rcsim.laws.step1` (Step 1, Eqs. 13-19),
:mod:`~rcsim.laws.sdu_law` (the SDU laws' gamma_i and minors' signs, Eq. 26),
:mod:`~rcsim.laws.sliding` (sat/sgn), :mod:`~rcsim.laws.inverse` (the model-inverting Step 2).
"""

from . import adaptive, adaptive_inverse, avsc, backstepping_known, open_loop, vsc_nominal
from .registry import Built, Law, LawInput, LawOutput, Reference, get_law, laws, load_law_module, register

__all__ = [
    "Built", "Law", "LawInput", "LawOutput", "Reference", "adaptive", "adaptive_inverse", "avsc",
    "backstepping_known", "get_law", "laws", "load_law_module", "open_loop", "register", "vsc_nominal",
]
