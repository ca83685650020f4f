"""``--law-module FILE``: loading a user's law module, and telling its failures from rcsim's.

A law module is a user's code running inside every command. When it fails (an exception while
it is imported, ``sys.exit`` called at import or later, a law whose ``build`` raises when a case
is built), the command ends in one line naming the module's file and the line where it failed,
with the exception, exit 2: the user's file is at fault, like a bad config. rcsim's own
failures are left alone (they are not the user's input).
"""

from __future__ import annotations

import traceback
from pathlib import Path
from types import TracebackType

from ..base.errors import InputError

LOADED: list[Path] = []
"""The law modules this process loaded through ``--law-module`` (resolved paths)."""


def _line_in(tb: TracebackType | None, files: set[Path]) -> tuple[Path, int] | None:
    """The last frame of ``tb`` inside one of ``files``: (file, line)."""
    found = None
    for frame in traceback.extract_tb(tb):
        try:
            path = Path(frame.filename).resolve()
        except (OSError, RuntimeError):
            continue
        if path in files and frame.lineno is not None:
            found = (path, frame.lineno)
    return found


def _where(exc: BaseException, files: set[Path]) -> tuple[Path, int] | None:
    """Where in ``files`` ``exc`` (or the exception it was raised from) happened."""
    for e in (exc, exc.__cause__, exc.__context__):
        if e is None:
            continue
        if isinstance(e, SyntaxError) and e.filename and Path(e.filename).resolve() in files:
            return Path(e.filename).resolve(), int(e.lineno or 0)
        hit = _line_in(e.__traceback__, files)
        if hit is not None:
            return hit
    return None


def _exit_text(exc: SystemExit) -> str:
    return f"called sys.exit({exc.code!r})" if exc.code is not None else "called sys.exit()"


def load(path: Path) -> None:
    """Load the law module ``path`` (:func:`rcsim.laws.load_law_module`, whose failures already
    name the file and the line, ``sys.exit`` at import included) and remember it."""
    from ..laws import load_law_module

    load_law_module(path)
    LOADED.append(Path(path).resolve())


def law_module_error(exc: BaseException) -> InputError | None:
    """If ``exc`` (raised by a command) happened inside a loaded law module: the one-line error
    naming the module's file and line; None otherwise."""
    if not LOADED or isinstance(exc, InputError):
        return None
    hit = _where(exc, set(LOADED))
    if hit is None:
        return None
    what = _exit_text(exc) if isinstance(exc, SystemExit) else f"{type(exc).__name__}: {exc}"
    return InputError(hit[0], f"line {hit[1]}", f"the law module failed: {what}")


__all__ = ["LOADED", "law_module_error", "load"]
