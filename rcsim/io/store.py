"""HDF5 storage of results: one file per run, written atomically.

Layout (format ``rcsim-run/1``)::

    /                      attrs: format, name, config (resolved YAML), rcsim_version,
                                  git_commit (when known), status, status_detail, t_stop,
                                  created (ISO 8601 UTC), law, plant, flight_condition,
                                  flight_condition_label, approximate, provenance,
                                  solver_method, and for closed-loop runs the analysis values
                                  gamma, S, Ds, Us, L, Dstar, U, minors, w_a_true, u_s1_true
                                  (and w_a_names for the adaptive law)
    /signals/<name>        one dataset per signal, first axis time, gzip-compressed,
                           attr units (rad, rad/s, s, ...)
    /solver                attrs: nfev, naccept, nreject, wall_s

A file is written under a temporary name in the target directory and renamed into place,
so a crash never leaves a half-written file under the final name.
"""

from __future__ import annotations

import os
import subprocess
import tempfile
from collections.abc import Callable
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

import h5py
import numpy as np

from ..base.clock import utc_now_iso
from ..base.errors import OutputExistsError, ResultFileError
from .result import UNITS, Result, Status

FORMAT = "rcsim-run/1"
HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"
"""The first 8 bytes of an HDF5 file (without a user block)."""

_UMASK = os.umask(0)
os.umask(_UMASK)  # read the process umask once: temporary files get 0600, results the usual mode


def rcsim_version() -> str:
    """The installed rcsim version."""
    try:
        return version("rcsim")
    except PackageNotFoundError:  # pragma: no cover - running from an uninstalled tree
        return "unknown"


def git_commit() -> str | None:
    """The commit of the rcsim source tree, if it is a git checkout."""
    here = Path(__file__).resolve().parent
    try:
        out = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=here, capture_output=True, text=True, timeout=5,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() if out.returncode == 0 and out.stdout.strip() else None


def check_writable(path: Path | str, force: bool = False) -> None:
    """Raise :class:`OutputExistsError` if ``path`` exists and ``force`` is not set."""
    if Path(path).exists() and not force:
        raise OutputExistsError(path)


def remove_stale_temporaries(path: Path) -> list[Path]:
    """Remove the temporary files of earlier writes to ``path`` whose process is gone (a write
    killed by SIGKILL or a power cut leaves ``.NAME.<pid>.XXXX.tmp`` behind); returns them."""
    removed = []
    for tmp in path.parent.glob(f".{path.name}.*.tmp"):
        pid_text = tmp.name[len(path.name) + 2:].split(".", 1)[0]
        if not pid_text.isdigit() or _alive(int(pid_text)):
            continue
        tmp.unlink(missing_ok=True)
        removed.append(tmp)
    return removed


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process: alive
        return True
    return True


def atomic_write(path: Path | str, write: Callable[[Path], None], force: bool = False) -> Path:
    """Call ``write(tmp_path)`` and rename the file to ``path``; the rename is atomic.

    Refuses (:class:`OutputExistsError`) to replace an existing ``path`` unless ``force``.
    On any failure (Ctrl-C included) the temporary file is removed and ``path`` is untouched;
    temporaries that a killed process left are removed first (:func:`remove_stale_temporaries`).
    """
    path = Path(path)
    check_writable(path, force)
    path.parent.mkdir(parents=True, exist_ok=True)
    remove_stale_temporaries(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.{os.getpid()}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        write(tmp_path)
        os.chmod(tmp_path, 0o666 & ~_UMASK)
        if path.exists() and not force:
            raise OutputExistsError(path, "appeared while writing; not overwritten")
        os.replace(tmp_path, path)
    finally:
        if tmp_path.exists():
            tmp_path.unlink()
    return path


def _set_attr(obj, key: str, value) -> None:
    if value is None:
        return
    if isinstance(value, list | tuple) and value and isinstance(value[0], str):
        obj.attrs[key] = np.array(value, dtype=h5py.string_dtype())
    else:
        obj.attrs[key] = value


def write_result(result: Result, path: Path | str, force: bool = False) -> Path:
    """Write ``result`` to ``path`` (HDF5) atomically; see the module docstring for the layout."""

    def write(tmp: Path) -> None:
        with h5py.File(tmp, "w") as f:
            f.attrs["format"] = FORMAT
            f.attrs["name"] = result.name
            f.attrs["config"] = result.config_yaml
            f.attrs["rcsim_version"] = rcsim_version()
            _set_attr(f, "git_commit", git_commit())
            f.attrs["status"] = result.status.value
            f.attrs["status_detail"] = result.status_detail
            f.attrs["t_stop"] = result.t_stop
            f.attrs["created"] = utc_now_iso()
            for k, v in result.attrs.items():
                _set_attr(f, k, v)
            g = f.create_group("signals")
            for name, arr in result.signals.items():
                ds = g.create_dataset(name, data=np.asarray(arr), compression="gzip", shuffle=True)
                ds.attrs["units"] = result.units.get(name, UNITS.get(name, ""))
            s = f.create_group("solver")
            for k, v in result.stats.items():
                s.attrs[k] = v

    return atomic_write(path, write, force)


def attr_value(v):
    """An HDF5 attribute as a plain Python value (bytes and string arrays decoded)."""
    if isinstance(v, bytes):
        return v.decode()
    if isinstance(v, np.ndarray) and v.dtype.kind in "OS":
        return [x.decode() if isinstance(x, bytes) else str(x) for x in v]
    if isinstance(v, np.generic):
        return v.item()
    return v


_CORE = {"format", "name", "config", "rcsim_version", "git_commit", "status", "status_detail",
         "t_stop", "created"}


def open_rcsim_file(path: Path | str, fmt: str, what: str) -> h5py.File:
    """Open an rcsim HDF5 file of format ``fmt`` for reading (the caller closes it); a missing,
    non-HDF5 or foreign file is a :class:`~rcsim.base.errors.ResultFileError` naming the reason."""
    path = Path(path)
    if not path.exists():
        raise ResultFileError(path, None, "file not found")
    try:
        f = h5py.File(path, "r")
    except OSError:
        with open(path, "rb") as raw:
            head = raw.read(8)
        reason = "a truncated or damaged HDF5 file" if head == HDF5_SIGNATURE else "not an HDF5 file"
        raise ResultFileError(path, None, reason) from None
    found = attr_value(f.attrs.get("format", ""))
    if found != fmt:
        f.close()
        got = f"format {found!r}" if found else "no 'format' attribute"
        raise ResultFileError(path, "format", f"not an rcsim {what} file ({got}; expected {fmt!r})")
    return f


def read_result(path: Path | str) -> Result:
    """Read a run written by :func:`write_result`; a missing or foreign file is a
    :class:`~rcsim.base.errors.ResultFileError`."""
    path = Path(path)
    with open_rcsim_file(path, FORMAT, "run") as f:
        if "signals" not in f or "t" not in f["signals"]:
            raise ResultFileError(path, "signals/t", "missing")
        try:
            status = Status(attr_value(f.attrs["status"]))
        except (KeyError, ValueError):
            raise ResultFileError(path, "status", "missing or unknown") from None
        signals = {name: ds[()] for name, ds in f["signals"].items()}
        units = {name: attr_value(ds.attrs.get("units", "")) for name, ds in f["signals"].items()}
        attrs = {k: attr_value(v) for k, v in f.attrs.items() if k not in _CORE}
        attrs.update({k: attr_value(f.attrs[k]) for k in ("rcsim_version", "git_commit", "created")
                      if k in f.attrs})
        stats = {k: attr_value(v) for k, v in f["solver"].attrs.items()} if "solver" in f else {}
        return Result(
            name=attr_value(f.attrs.get("name", path.stem)),
            status=status,
            status_detail=attr_value(f.attrs.get("status_detail", "")),
            t_stop=float(f.attrs.get("t_stop", signals["t"][-1])),
            signals=signals,
            config_text=attr_value(f.attrs.get("config", "")),
            attrs=attrs,
            stats=stats,
            units=units,
        )
