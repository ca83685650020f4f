"""Output locks: one writer per output at a time.

A sweep, a campaign or a reproduction that writes ``<out>`` first creates ``<out>.lock``
beside it, holding the owner's pid, host, process start time and command line (JSON,
format ``rcsim-lock/1``), and removes it when done (also on Ctrl-C, SIGTERM or an error). A
second writer to the same output is refused with :class:`~rcsim.base.errors.OutputLockedError`
("in use by pid N on HOST"), before it reads or writes anything of the first one's (its
journal, its partial results).

A lock whose owner is gone (killed by SIGKILL, a power cut) is *stale*: on the owner's host,
when no process with its pid (and start time) exists. A stale lock is taken over; a lock of
another host is never judged (a network file system): the message names it, to be removed by
hand if that process is known to be gone.

The lock is created atomically with its content (written to a temporary file, then
hard-linked to the lock's name, which fails if it exists), so a reader never sees a
half-written lock.
"""

from __future__ import annotations

import contextlib
import json
import os
import socket
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from ..base.clock import utc_now_iso
from ..base.errors import OutputLockedError, OutputPathError

LOCK_FORMAT = "rcsim-lock/1"
TAKEOVER_TRIES = 5
"""How often a writer retries after losing a race for a stale lock."""


def lock_path(out: str | Path) -> Path:
    """The lock file of the output ``out``: ``<out>.lock`` beside it."""
    out = Path(out)
    return out.with_name(out.name + ".lock")


def _stat(pid: int) -> list[str] | None:
    """The fields of ``/proc/<pid>/stat`` after the command name (Linux), None if unknown."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except (OSError, IndexError):
        return None


def _start_time(pid: int) -> int | None:
    """The start time of process ``pid`` (clock ticks since boot; Linux), None if unknown."""
    fields = _stat(pid)
    try:
        return int(fields[19]) if fields else None
    except (IndexError, ValueError):
        return None


def _alive(pid: int, start: int | None) -> bool:
    """Whether the process ``pid`` (started at ``start``, if known) still runs on this host;
    a pid reused by a later process does not count."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process
        pass
    fields = _stat(pid)
    if fields is not None and fields[0] in ("Z", "X"):  # killed, not yet reaped by its parent
        return False
    if start is not None:
        now = _start_time(pid)
        if now is not None and now != start:
            return False
    return True


def _owner_record() -> dict[str, Any]:
    return {"format": LOCK_FORMAT, "pid": os.getpid(), "host": socket.gethostname(),
            "start": _start_time(os.getpid()), "created": utc_now_iso(), "command": " ".join(sys.argv)}


def _parse(raw: bytes) -> dict[str, Any] | None:
    try:
        data = json.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError):
        return None
    return data if isinstance(data, dict) and isinstance(data.get("pid"), int) else None


def read_lock(path: str | Path) -> dict[str, Any] | None:
    """The owner recorded in the lock file ``path`` (None if missing or unreadable)."""
    try:
        return _parse(Path(path).read_bytes())
    except OSError:
        return None


def is_stale(owner: dict[str, Any]) -> bool:
    """Whether the lock of ``owner`` was left by a process of this host that is gone."""
    return owner.get("host") == socket.gethostname() and not _alive(owner["pid"], owner.get("start"))


def _create(lock: Path, content: bytes) -> bool:
    """Create ``lock`` holding ``content`` atomically; False if it exists."""
    fd, tmp = tempfile.mkstemp(prefix=f".{lock.name}.{os.getpid()}.", suffix=".tmp", dir=lock.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(content)
            f.flush()
            os.fsync(f.fileno())
        try:
            os.link(tmp, lock)
        except FileExistsError:
            return False
        except OSError:  # a file system without hard links: exclusive create, then write
            return _create_exclusive(lock, content)
        return True
    finally:
        with contextlib.suppress(OSError):
            os.unlink(tmp)


def _create_exclusive(lock: Path, content: bytes) -> bool:
    try:
        fd = os.open(lock, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
    except FileExistsError:
        return False
    with os.fdopen(fd, "wb") as f:
        f.write(content)
    return True


def _take_over(lock: Path, seen: bytes) -> None:
    """Remove the stale ``lock`` whose content was ``seen``, unless another writer replaced it
    in the meantime (then it is put back)."""
    aside = lock.with_name(f".{lock.name}.{os.getpid()}.stale")
    try:
        os.rename(lock, aside)
    except FileNotFoundError:  # another writer took it over first
        return
    try:
        if aside.read_bytes() != seen:  # a fresh lock, not the stale one: restore it
            with contextlib.suppress(FileExistsError):
                os.link(aside, lock)
    finally:
        with contextlib.suppress(OSError):
            os.unlink(aside)


def _refuse(out: Path, lock: Path, owner: dict[str, Any] | None) -> OutputLockedError:
    if owner is None:
        return OutputLockedError(out, None, f"in use (unreadable lock file {lock}); remove the lock file if "
                                 "no rcsim process is writing it")
    host = owner.get("host", "?")
    since = f" since {owner['created']}" if owner.get("created") else ""
    other = "" if host == socket.gethostname() else "; remove the lock file if that process is gone"
    return OutputLockedError(out, None, f"in use by pid {owner['pid']} on {host}{since} (lock file {lock}); "
                             f"wait until it finishes{other}")


def acquire(out: str | Path) -> Path:
    """Lock the output ``out`` for this process (creating its directory if needed); a live
    owner is an :class:`~rcsim.base.errors.OutputLockedError`, a stale one is taken over.
    Returns the lock file."""
    out = Path(out)
    lock = lock_path(out)
    if lock.is_dir():
        raise OutputPathError(lock, None, "is a directory, where the output's lock file goes; move it away")
    lock.parent.mkdir(parents=True, exist_ok=True)
    content = json.dumps(_owner_record()).encode()
    for _ in range(TAKEOVER_TRIES):
        if _create(lock, content):
            return lock
        try:
            seen = lock.read_bytes()
        except FileNotFoundError:  # released in the meantime: try again
            continue
        owner = _parse(seen)
        if owner is None or not is_stale(owner):
            raise _refuse(out, lock, owner)
        _take_over(lock, seen)
    raise _refuse(out, lock, read_lock(lock))


def release(lock: Path) -> None:
    """Remove ``lock`` if this process still owns it."""
    owner = read_lock(lock)
    if owner is not None and owner.get("pid") == os.getpid() and owner.get("host") == socket.gethostname():
        with contextlib.suppress(FileNotFoundError):
            lock.unlink()


@contextlib.contextmanager
def output_lock(out: str | Path) -> Iterator[Path]:
    """``with output_lock(out):`` the body is the only rcsim writer of ``out`` (see the module
    docstring); the lock is removed when the body ends, however it ends."""
    out = Path(out)
    missing = [d for d in (out.parent, *out.parent.parents) if not d.exists()]
    lock = acquire(out)
    try:
        yield lock
    finally:
        release(lock)
        for d in missing:  # directories the lock created, if nothing else was put in them
            with contextlib.suppress(OSError):
                d.rmdir()


__all__ = ["LOCK_FORMAT", "acquire", "is_stale", "lock_path", "output_lock", "read_lock", "release"]
