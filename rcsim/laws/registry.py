"""The registry of control laws: everything rcsim needs of a law, declared in one place.

A law is one module that builds a :class:`Law` and calls :func:`register` (see
docs/writing-a-law.md and ``tests/law_proportional.py``). A law is a *symbolic* function: its
:attr:`Law.control` receives CasADi symbols (:class:`LawInput`) and returns expressions
(:class:`LawOutput`); the closed loop (:mod:`rcsim.sim.closedloop`) builds one function per law
structure from it, and everything that varies between runs (gains, gamma_i, eps, the nominal
model) enters as a declared parameter (:attr:`Law.params`), filled per run by
:attr:`Law.build`. The config schema, the case builder, the closed loop, the HDF5 writer and
the plots ask the registry and the law's declared signals; none of them names a law.
"""

from __future__ import annotations

import hashlib
import importlib.util
import sys
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from ..base.errors import InputError
from ..base.validation import path_argument
from ..model.aircraft import Known
from ..model.layout import BlockSpec, SignalSpec


@dataclass(frozen=True)
class Built:
    """What :attr:`Law.build` returns for one case: the value of every declared parameter
    (name -> number or sequence), the initial values of the law's blocks (name -> values;
    others start at zero), the true analysis values (SDU laws), extra HDF5 attributes, and
    the true values of the law's estimate signals (signal name -> value), stored beside them."""

    params: Mapping[str, Any]
    initial: Mapping[str, Any] = field(default_factory=dict)
    analysis: Any = None
    attrs: Mapping[str, Any] = field(default_factory=dict)
    true_values: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Reference:
    """The command generators' outputs (SPEC 6), CasADi 3-vectors in x1 order
    (phi, alpha, beta): ``x1r``, ``x1r_d`` = x1r', ``x1r_dd`` = x1r''."""

    x1r: Any
    x1r_d: Any
    x1r_dd: Any


@dataclass(frozen=True)
class LawInput:
    """What a law's ``control`` sees, as CasADi symbols or expressions.

    ``t``: time; ``x`` (7,): the plant state as the controller measures it (order
    :data:`rcsim.model.layout.PLANT_ENTRIES`: phi, alpha, beta, p, r, q, theta); ``ref``: the
    command generators (:class:`Reference`; None for a law without ``reference``); ``s``: the
    law's own state blocks, name -> vector; ``p``: the law's parameters, name -> vector (a
    scalar parameter is a scalar); ``known``: what the controller knows of the airframe
    (:class:`~rcsim.model.aircraft.Known`: g0/V, alpha0, theta0); ``structure``: the law's
    structural choices (:attr:`Law.structure` of the config).
    """

    t: Any
    x: Any
    ref: Reference | None
    s: Mapping[str, Any]
    p: Mapping[str, Any]
    known: Known
    structure: tuple

    @property
    def x1(self):
        """``x1 = (phi, alpha, beta)``."""
        return self.x[0:3]

    @property
    def x2(self):
        """``x2 = (p, r, q)``."""
        return self.x[3:6]

    @property
    def theta(self):
        """``x3 = theta``."""
        return self.x[6]


@dataclass(frozen=True)
class LawOutput:
    """What a law's ``control`` returns: ``delta`` (3,), the commanded deflections
    (delta_a, delta_r, delta_e; rad, positive as in Eq. 1); ``rates``: the derivative of each
    own block, name -> vector; ``signals``: the value of each declared signal, name ->
    expression; ``margin``: optional scalar, negative where the law is no longer valid (the
    run then stops with :attr:`Law.margin_message`)."""

    delta: Any
    rates: Mapping[str, Any] = field(default_factory=dict)
    signals: Mapping[str, Any] = field(default_factory=dict)
    margin: Any = None


def no_structure(controller: Any) -> tuple:
    """A law whose expression graph never changes with its config."""
    return ()


@dataclass(frozen=True)
class Law:
    """One control law.

    ``name``: the config's ``controller.law``; ``label``: for legends and titles;
    ``config``: its pydantic model (with ``law: Literal[name]``); ``control``: the symbolic
    ``control(LawInput) -> LawOutput``; ``build(ctx) -> Built``: the numeric parameter values
    of one case; ``params``: its parameter blocks; ``blocks``: its own state blocks; ``signals``:
    what it records, each with a role (:class:`rcsim.model.layout.SignalSpec`); ``structure``:
    the config's choices that change the expression graph (e.g. ``switching: sat|sgn``), a
    hashable tuple: one compiled closed loop per distinct value; ``reference``: whether the
    command generators run (and ``LawInput.ref`` is given); ``margin_message``: the failure a
    negative ``LawOutput.margin`` reports (with ``{t}``).
    """

    name: str
    label: str
    config: type
    control: Callable[[LawInput], LawOutput]
    build: Callable[[Any], Built]
    params: tuple[BlockSpec, ...] = ()
    blocks: tuple[BlockSpec, ...] = ()
    signals: tuple[SignalSpec, ...] = ()
    structure: Callable[[Any], tuple] = no_structure
    reference: bool = True
    margin_message: str = ""
    source: str = ""
    """Set by :func:`register`: the file of the module that defines ``control``."""

    @property
    def external(self) -> bool:
        """Whether the law is defined outside the rcsim package."""
        return bool(self.source) and _PACKAGE not in Path(self.source).resolve().parents


_PACKAGE = Path(__file__).resolve().parents[1]
_LAWS: dict[str, Law] = {}
_LOADED: dict[str, tuple[Law, ...]] = {}
_BUILTIN: set[str] = set()


def register(law: Law) -> Law:
    """Add ``law``; returns the registered law (with its :attr:`Law.source`). A name is
    registered once: registering another law under a taken name is an ``ValueError``
    (registering the very same law again is not)."""
    source = getattr(sys.modules.get(law.control.__module__), "__file__", None) or ""
    law = replace(law, source=source)
    taken = _LAWS.get(law.name)
    if taken is not None:
        if taken == law:
            return taken
        owner = "a built-in law" if law.name in _BUILTIN else f"a law from {taken.source or '?'}"
        raise ValueError(f"law name {law.name!r} is already taken by {owner}")
    declared = [b.name for b in law.blocks] + [p.name for p in law.params]
    if len(set(declared)) != len(declared):
        raise ValueError(f"law {law.name!r}: block and parameter names must be unique, got {declared}")
    _LAWS[law.name] = law
    if not law.external:
        _BUILTIN.add(law.name)
    return law


def load_law_module(path: str | Path) -> list[Law]:
    """Import a Python file that defines and registers laws (docs/writing-a-law.md); returns
    the laws it registered. Raises :class:`~rcsim.base.errors.InputError` naming the file (and
    the line, for an error in the module)."""
    path = path_argument(path, "path", "load_law_module")
    if path.is_dir():
        raise InputError(path, None, "is a directory, not a Python file")
    if not path.is_file():
        raise InputError(path, None, "law module not found")
    name = f"rcsim_law_{hashlib.sha256(str(path.resolve()).encode()).hexdigest()[:12]}"
    if name in _LOADED:  # once per process: a second load would register copies
        return list(_LOADED[name])
    before = set(_LAWS)
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:  # importlib knows no loader for the file's suffix
        raise InputError(path, None, "not a Python module (.py)")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
    except (Exception, SystemExit) as exc:  # any error in a user's module: one line naming it
        sys.modules.pop(name, None)
        for added in set(_LAWS) - before:
            del _LAWS[added]
        line, text = describe_error(exc, path)
        reason = ((f"the law module {text} while it was loaded; a law module defines and registers laws, it "
                   "must not end the process") if isinstance(exc, SystemExit)
                  else f"cannot load the law module: {text}")
        raise InputError(path, line, reason) from None
    added = [_LAWS[n] for n in _LAWS if n not in before]
    if not added:
        raise InputError(path, None, "the module registered no law (call rcsim.laws.register(Law(...)))")
    _LOADED[name] = tuple(added)
    return added


class ErrorPlace(NamedTuple):
    """Where in a law's file an exception arose and what it said (:func:`describe_error`)."""

    line: str | None
    """``"line N"`` of the innermost frame in the file, None if no frame is in it."""
    text: str
    """``"Type: message"`` (its first line)."""


def describe_error(exc: BaseException, path: str | Path) -> ErrorPlace:
    """Where ``exc`` was raised in the file ``path`` and its one-line text."""
    line = None
    tb = exc.__traceback__
    target = str(Path(path).resolve())
    while tb is not None:
        if str(Path(tb.tb_frame.f_code.co_filename).resolve()) == target:
            line = tb.tb_lineno
        tb = tb.tb_next
    if isinstance(exc, SyntaxError) and exc.lineno and line is None:
        line = exc.lineno
    text = f"{type(exc).__name__}: {exc}".splitlines()[0]
    if isinstance(exc, SystemExit):
        text = f"called sys.exit({exc.code!r})"
    return ErrorPlace(f"line {line}" if line else None, text)


def get_law(name: str) -> Law:
    """The registered law ``name``."""
    try:
        return _LAWS[name]
    except KeyError:
        raise InputError(
            "controller.law", None, f"unknown law {name!r} (known: {', '.join(_LAWS)})"
        ) from None


def laws() -> tuple[Law, ...]:
    """Every registered law, in registration order."""
    return tuple(_LAWS.values())



def as_array(values, n: int) -> np.ndarray:
    """A float array (n,) from a scalar or a sequence."""
    return np.array(np.broadcast_to(np.asarray(values, dtype=float), (n,)), dtype=float)


__all__ = ["Built", "ErrorPlace", "Law", "LawInput", "LawOutput", "Reference", "as_array", "describe_error",
           "get_law", "laws", "load_law_module", "no_structure", "register"]
