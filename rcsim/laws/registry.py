"""The registry of control laws: everything rcsim needs of a law, declared in one place.

A law is one module that builds a :class:`Law` and calls :func:`register` (see
docs/writing-a-law.md and ``tests/law_proportional.py``). The config schema, the case
builder, the state layout, the closed loop, the HDF5 writer and the plots ask the registry;
none of them names a law.

The compiled closed loop calls :func:`law_control` and :func:`law_margin`; numba resolves
them, at compile time, to the registered law whose parameter record type ``lp`` is (one
record class per law, :attr:`Law.params_type`). A call through them is a static call, so the
closed loop stays cached on disk.
"""

from __future__ import annotations

import hashlib
import importlib.util
import math
import sys
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
from numba.extending import overload

from ..base.errors import InputError
from ..model.layout import BlockSpec


@dataclass(frozen=True)
class Built:
    """What :attr:`Law.build` returns for one case: the compiled parameter record ``lp`` and
    arrays record ``la``, the initial values of the law's blocks (block name -> values), the
    true analysis values (SDU laws) and extra HDF5 attributes."""

    lp: Any
    la: Any
    initial: Mapping[str, Any] = field(default_factory=dict)
    analysis: Any = None
    attrs: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Law:
    """One control law.

    ``name``: the config's ``controller.law``; ``label``: for legends and titles;
    ``config``: its pydantic model (with ``law: Literal[name]``); ``blocks``: its own state
    blocks (besides the plant and, if ``step1``, the Step-1 blocks: reference, xs, lambda_hat);
    ``params_type``: the class of its compiled parameter record; ``build(ctx) -> Built``;
    ``control``: the compiled ``control(t, y, kn, lp, la, L, out) -> (delta, z1, z2, x2d)``
    (writes its blocks' rates into ``out``); ``margin``: an optional compiled
    ``margin(y, lp, L) -> float``, negative where the law is no longer valid, and
    ``margin_message`` the failure it reports then (with ``{t}``).
    """

    name: str
    label: str
    config: type
    params_type: type
    build: Callable[[Any], Built]
    control: Any
    blocks: tuple[BlockSpec, ...] = ()
    step1: bool = True
    margin: Any = None
    margin_message: str = ""
    external: bool = False
    """Set by :func:`register`: the law's module lives outside the rcsim package (its closed
    loop is then compiled in memory only, :func:`rcsim.sim.closedloop.functions`)."""


_LAWS: dict[str, Law] = {}
_BY_PARAMS: dict[type, Law] = {}
_VERSION = [0]
_LOADED: dict[str, tuple[Law, ...]] = {}


def register(law: Law) -> Law:
    """Add ``law`` (or replace one of the same name); returns the registered law (marked
    ``external`` if its module lives outside the rcsim package)."""
    other = _BY_PARAMS.get(law.params_type)
    if other is not None and other.name != law.name and other.control is not law.control:
        raise ValueError(
            f"law {law.name!r}: its parameter record {law.params_type.__name__} already belongs to "
            f"{other.name!r} with another control function"
        )
    module = getattr(law.control, "py_func", law.control).__module__
    path = getattr(sys.modules.get(module), "__file__", None)
    outside = path is not None and Path(__file__).resolve().parents[1] not in Path(path).resolve().parents
    law = replace(law, external=outside)
    _LAWS[law.name] = law
    _BY_PARAMS[law.params_type] = law
    _VERSION[0] += 1
    return law


def load_law_module(path: str | Path) -> list[Law]:
    """Import a Python file that defines and registers laws (docs/writing-a-law.md); returns
    the laws it registered. Raises :class:`~rcsim.base.errors.InputError` naming the file."""
    path = Path(path)
    if not path.is_file():
        raise InputError(path, None, "law module not found")
    name = f"rcsim_law_{hashlib.sha256(str(path.resolve()).encode()).hexdigest()[:12]}"
    if name in _LOADED:  # once per process: a second load would replace the laws by copies
        return list(_LOADED[name])
    before = set(_LAWS.values())
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
    except Exception as exc:  # any error in a user's module: one line naming it
        sys.modules.pop(name, None)
        raise InputError(path, None, f"cannot load the law module: {type(exc).__name__}: {exc}") from None
    added = [law for law in _LAWS.values() if law not in before]
    if not added:
        raise InputError(path, None, "the module registered no law (call rcsim.laws.register(Law(...)))")
    _LOADED[name] = tuple(added)
    return added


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


def version() -> int:
    """Changes whenever a law is registered (the config schema rebuilds its union then)."""
    return _VERSION[0]


def law_control(t, y, kn, lp, la, L, out):  # pragma: no cover - replaced in compiled code
    """Compiled code only: the ``control`` of the law whose parameter record ``lp`` is."""
    raise NotImplementedError("law_control is resolved by numba at compile time")


def law_margin(y, lp, L):  # pragma: no cover - replaced in compiled code
    """Compiled code only: the ``margin`` of the law whose parameter record ``lp`` is (inf
    for a law without one)."""
    raise NotImplementedError("law_margin is resolved by numba at compile time")


def _law_of(lp_type) -> Law | None:
    return _BY_PARAMS.get(getattr(lp_type, "instance_class", None))


@overload(law_control)
def _law_control(t, y, kn, lp, la, L, out):
    law = _law_of(lp)
    if law is None:
        return None
    control = law.control

    def impl(t, y, kn, lp, la, L, out):
        return control(t, y, kn, lp, la, L, out)

    return impl


@overload(law_margin)
def _law_margin(y, lp, L):
    law = _law_of(lp)
    if law is None:
        return None
    margin = law.margin
    if margin is None:

        def none(y, lp, L):
            return math.inf

        return none

    def impl(y, lp, L):
        return margin(y, lp, L)

    return impl


def as_array(values, n: int) -> np.ndarray:
    """A writable float array (n,) from a scalar or a sequence (every compiled array field
    then has one type: a read-only broadcast view would be another one to compile for)."""
    return np.array(np.broadcast_to(np.asarray(values, dtype=float), (n,)), dtype=float)


__all__ = ["Built", "Law", "as_array", "get_law", "law_control", "law_margin", "laws", "load_law_module",
           "register", "version"]
