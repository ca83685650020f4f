"""The one place that decides how rcsim's math is compiled.

Model and control-law functions are plain numpy code decorated with :data:`jit`; numba
compiles them on first call and caches the machine code on disk.

Numba's cache checks only the source file of the function it caches, not of the functions it
calls: edit ``backstep.py`` and a cached ``integrate.dopri5`` would silently keep the old
Step 1. rcsim therefore keys its cache directory by a hash of the whole package's source,
so any edit of a compiled module starts a fresh cache (``$XDG_CACHE_HOME/rcsim/numba-<hash>``; an explicit
``NUMBA_CACHE_DIR`` wins). Set ``NUMBA_DISABLE_JIT=1`` to run the math as plain Python.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numba

_PACKAGE = Path(__file__).resolve().parents[1]


def source_hash() -> str:
    """A short hash of the package's compiled modules (every ``.py`` file that uses ``@jit``)."""
    h = hashlib.sha256()
    for path in sorted(_PACKAGE.rglob("*.py")):
        text = path.read_bytes()
        if b"@jit" in text:
            h.update(str(path.relative_to(_PACKAGE)).encode())
            h.update(text)
    return h.hexdigest()[:16]


if not os.environ.get("NUMBA_CACHE_DIR"):
    _base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    numba.config.CACHE_DIR = str(_base / "rcsim" / f"numba-{source_hash()}")

jit = numba.njit(cache=True)
"""Decorator for compiled, cached, nopython functions."""

jit_fast = numba.njit(cache=True, fastmath=True)
"""For the linear-algebra inner loops only (no NaN tests there): lets LLVM reassociate sums
and drop the zero imaginary part of real x complex products."""

jit_inline = numba.njit(inline="always")
"""Decorator for the generic solver kernels, which take the vector field as an argument.

A compiled function that receives another as a value cannot be cached on disk (numba treats
the callee's address as a dynamic global). Inlined at numba's IR level into a small cached
binding that names the vector field as a global (:mod:`rcsim.sim.closedloop` has one per
method), the call becomes static and the binding, kernel included, is cached."""

