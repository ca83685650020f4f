"""HDF5 storage of results: one file per run, written atomically.

Layout (format ``rcsim-run/1``)::

    /                      attrs: format, name, config (resolved YAML), rcsim_version,
                                  git_commit and git_dirty (from a source checkout only,
                                  :func:`code_provenance`), status, status_detail, t_stop,
                                  created (ISO 8601 UTC), law, plant, flight_condition,
                                  flight_condition_label, approximate, provenance,
                                  solver_method, and for closed-loop runs the analysis values
                                  gamma, S, Ds, Us, L, Dstar, U, minors, w_a_true, u_s1_true
                                  (and w_a_names for the adaptive law)
    /signals/<name>        one dataset per signal, first axis time, gzip-compressed,
                           attrs units (rad, rad/s, s, ...), role (a
                           :class:`~rcsim.model.layout.Role`: state, deflection, command,
                           reference, tracking_error, estimate, internal,
                           measurement_error), ``of`` (the plant signals a reference or
                           error refers to), ``highlight`` (an estimate's columns worth a
                           panel), ``true_value`` (an estimate's true value, when known);
                           ``t`` is a dimension scale attached to every signal's first
                           axis; (N, k) signals carry ``columns`` (their k columns' names)
    /solver                attrs: method, nsteps, nfev, njev, nlinsetups, ... integration_s,
                           build_s, wall_s (:mod:`rcsim.sim.integrate`)

A file is written under a temporary name in the target directory and renamed into place,
so a crash never leaves a half-written file under the final name.
"""

from __future__ import annotations

import contextlib
import functools
import os
import subprocess
import tempfile
import tomllib
from collections.abc import Callable
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Literal

import h5py
import numpy as np

from ..base.clock import utc_now_iso
from ..base.errors import OutputExistsError, OutputPathError, ResultFileError
from ..model.layout import PLANT_ENTRIES, SURFACES, Role, SignalSpec
from .result import Result, Status

FORMAT = "rcsim-run/2"
LEGACY_FORMATS = ("rcsim-run/1",)
"""Older run files :func:`read_result` still reads (without signal roles, see :func:`_legacy_spec`)."""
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


PACKAGE_DIR = Path(__file__).resolve().parents[1]
"""The directory of the rcsim package that is running (``.../rcsim``)."""


def source_checkout(package_dir: Path | str | None = None) -> Path | None:
    """The root of the source checkout the package at ``package_dir`` runs from, or None.

    A checkout is the package directory's parent holding ``.git`` (a directory, or the file
    of a worktree) and a ``pyproject.toml`` whose ``project.name`` is ``rcsim``: an editable
    install or a run from a clone. An installed copy in ``site-packages`` is none, even when
    ``site-packages`` lies inside some other repository.
    """
    pkg = Path(package_dir).resolve() if package_dir is not None else PACKAGE_DIR
    root = pkg.parent
    if not (root / ".git").exists():
        return None
    try:
        project = tomllib.loads((root / "pyproject.toml").read_text(encoding="utf-8")).get("project", {})
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
        return None
    return root if isinstance(project, dict) and project.get("name") == "rcsim" else None


def _git(root: Path, *args: str) -> str | None:
    try:
        out = subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout if out.returncode == 0 else None


@functools.lru_cache(maxsize=8)
def git_state(package_dir: Path | str | None = None) -> tuple[str, bool] | None:
    """``(commit, dirty)`` of the source checkout the package runs from (None if it is not
    one, or git cannot tell): the checkout's HEAD, and whether ``git status --porcelain``
    lists any change to the package's files (modified, staged or untracked). Computed once
    per process: the code that runs is the code that was there when it started."""
    pkg = Path(package_dir).resolve() if package_dir is not None else PACKAGE_DIR
    root = source_checkout(pkg)
    if root is None:
        return None
    head = _git(root, "rev-parse", "HEAD")
    status = _git(root, "status", "--porcelain", "--", str(pkg.relative_to(root)))
    if not head or not head.strip() or status is None:
        return None
    return head.strip(), bool(status.strip())


def git_commit() -> str | None:
    """The commit of the source checkout rcsim runs from (None for an installed copy)."""
    state = git_state()
    return state[0] if state else None


def code_provenance() -> dict[str, str | bool]:
    """What every file rcsim writes records of the code that wrote it: ``rcsim_version``
    (the installed package's) and, only when running from a source checkout
    (:func:`source_checkout`), ``git_commit`` and ``git_dirty``."""
    out: dict[str, str | bool] = {"rcsim_version": rcsim_version()}
    state = git_state()
    if state is not None:
        out["git_commit"], out["git_dirty"] = state
    return out


PROBE_PREFIX = ".rcsim-probe."
"""The name of the empty file :func:`check_writable` creates and removes at once."""


def _can_write_into(directory: Path) -> bool:
    """Whether a file can be created in ``directory``, tried (``os.access`` says yes to root
    even on ``/proc`` or ``/sys``)."""
    if not os.access(directory, os.W_OK | os.X_OK):
        return False
    try:
        fd, probe = tempfile.mkstemp(prefix=f"{PROBE_PREFIX}{os.getpid()}.", suffix=".tmp", dir=directory)
    except OSError:
        return False
    os.close(fd)
    with contextlib.suppress(OSError):
        os.unlink(probe)
    return True


def check_writable(path: Path | str, force: bool = False,
                   kind: Literal["file", "directory"] = "file") -> None:
    """Check, before any work, that the output ``path`` can be written; nothing is left behind.

    ``kind="file"``: ``path`` must not be a directory, must not exist unless ``force``
    (:class:`OutputExistsError`), and its directory must exist or be creatable, and be
    writable. ``kind="directory"`` (an output directory): ``path`` is a writable directory
    or can be created. Every other failure is an :class:`~rcsim.base.errors.OutputPathError`
    naming ``path`` and the reason.
    """
    if kind not in ("file", "directory"):
        raise ValueError(f"kind must be 'file' or 'directory', got {kind!r}")
    path = Path(path)
    if path.exists():
        if kind == "file" and path.is_dir():
            raise OutputPathError(path, None, "is a directory; name a file (e.g. DIR/NAME.h5)")
        if kind == "file" and not force:
            raise OutputExistsError(path)
        if kind == "directory" and not path.is_dir():
            raise OutputPathError(path, None, "exists and is not a directory")
    directory = path if kind == "directory" else path.parent
    existing = directory
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if not existing.is_dir():
        raise OutputPathError(path, None, f"cannot create it: {existing} is a file, not a directory")
    if not _can_write_into(existing):
        where = Path.cwd() if str(existing) == "." else existing
        what = "is not writable" if existing == directory else "is not writable (cannot create the directory)"
        raise OutputPathError(path, None, f"{where} {what}")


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
            f.attrs.update(code_provenance())
            f.attrs["status"] = result.status.value
            f.attrs["status_detail"] = result.status_detail
            f.attrs["t_stop"] = result.t_stop
            f.attrs["created"] = utc_now_iso()
            for k, v in result.attrs.items():
                _set_attr(f, k, v)
            g = f.create_group("signals")
            for name, arr in result.signals.items():
                ds = g.create_dataset(name, data=np.asarray(arr), compression="gzip", shuffle=True)
                ds.attrs["units"] = result.units.get(name, "")
                columns = result.columns.get(name)
                if columns is not None and ds.ndim == 2 and ds.shape[1] == len(columns):
                    ds.attrs["columns"] = np.array(columns, dtype=h5py.string_dtype())
                spec = result.specs.get(name)
                if spec is not None:
                    ds.attrs["role"] = spec.role.value
                    for key in ("of", "highlight"):
                        if getattr(spec, key):
                            ds.attrs[key] = np.array(getattr(spec, key), dtype=h5py.string_dtype())
                if name in result.true_values:
                    ds.attrs["true_value"] = np.asarray(result.true_values[name], dtype=float)
            attach_time_scale(g)
            s = f.create_group("solver")
            for k, v in result.stats.items():
                s.attrs[k] = v

    return atomic_write(path, write, force)


_SCALE_ATTRS = ("DIMENSION_LIST", "DIMENSION_LABELS", "REFERENCE_LIST", "CLASS", "NAME")
"""The attributes by which HDF5 records dimension scales."""


def attach_time_scale(signals: h5py.Group) -> None:
    """Make ``signals/t`` an HDF5 dimension scale and attach it to the first axis of every
    other signal of the same length (netCDF-style readers then label that axis ``t``).

    Scales a group had are replaced: a group copied into another file (a sweep file's
    ``histories/<i>``) loses its references, and is repaired by calling this on the copy."""
    if "t" not in signals:
        return
    for ds in signals.values():
        for stale in _SCALE_ATTRS:
            if stale in ds.attrs:
                del ds.attrs[stale]
    t = signals["t"]
    t.make_scale("t")
    for name, ds in signals.items():
        if name != "t" and isinstance(ds, h5py.Dataset) and ds.ndim >= 1 and ds.shape[0] == t.shape[0]:
            ds.dims[0].attach_scale(t)
            ds.dims[0].label = "t"


def attr_value(v):
    """An HDF5 attribute as a plain Python value (bytes and string arrays decoded)."""
    if isinstance(v, bytes):
        return v.decode()
    if isinstance(v, np.ndarray) and v.dtype.kind in "OS":
        return [x.decode() if isinstance(x, bytes) else str(x) for x in v]
    if isinstance(v, np.generic):
        return v.item()
    return v


_CORE = {"format", "name", "config", "rcsim_version", "git_commit", "git_dirty", "status", "status_detail",
         "t_stop", "created"}


def open_rcsim_file(path: Path | str, fmt: str | tuple[str, ...], what: str) -> h5py.File:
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
    accepted = (fmt,) if isinstance(fmt, str) else fmt
    if found not in accepted:
        f.close()
        got = f"format {found!r}" if found else "no 'format' attribute"
        raise ResultFileError(path, "format", f"not an rcsim {what} file ({got}; expected {accepted[0]!r})")
    return f


def read_result(path: Path | str) -> Result:
    """Read a run written by :func:`write_result`; a missing or foreign file is a
    :class:`~rcsim.base.errors.ResultFileError`."""
    path = Path(path)
    with open_rcsim_file(path, (FORMAT, *LEGACY_FORMATS), "run") as f:
        if "signals" not in f or "t" not in f["signals"]:
            raise ResultFileError(path, "signals/t", "missing")
        try:
            status = Status(attr_value(f.attrs["status"]))
        except (KeyError, ValueError):
            raise ResultFileError(path, "status", "missing or unknown") from None
        signals = {name: ds[()] for name, ds in f["signals"].items()}
        units = {name: attr_value(ds.attrs.get("units", "")) for name, ds in f["signals"].items()}
        columns = {name: tuple(attr_value(ds.attrs["columns"])) for name, ds in f["signals"].items()
                   if "columns" in ds.attrs}
        legacy = attr_value(f.attrs["format"]) in LEGACY_FORMATS
        specs = {name: _spec(name, ds, columns.get(name, (name,)), units[name], legacy)
                 for name, ds in f["signals"].items() if name != "t"}
        true_values = {name: _true_value(ds.attrs["true_value"]) for name, ds in f["signals"].items()
                       if "true_value" in ds.attrs}
        attrs = {k: attr_value(v) for k, v in f.attrs.items() if k not in _CORE}
        attrs.update({k: attr_value(f.attrs[k]) for k in ("rcsim_version", "git_commit", "git_dirty",
                                                            "created") if k in f.attrs})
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
            columns=columns,
            specs=specs,
            true_values=true_values,
        )


def _true_value(v):
    v = np.asarray(v, dtype=float)
    return float(v) if v.ndim == 0 else v


def _spec(name: str, ds: h5py.Dataset, columns: tuple[str, ...], units: str, legacy: bool) -> SignalSpec:
    """A stored signal's :class:`~rcsim.model.layout.SignalSpec` from its attributes."""
    if "role" not in ds.attrs:
        return _legacy_spec(name, columns, units) if legacy else SignalSpec(name, columns, units, Role.INTERNAL)
    try:
        role = Role(attr_value(ds.attrs["role"]))
    except ValueError:
        role = Role.INTERNAL
    return SignalSpec(name, columns, units, role, tuple(attr_value(ds.attrs.get("of", []))),
                      tuple(attr_value(ds.attrs.get("highlight", []))))


_LEGACY_ROLES = {"phi_ref": (Role.REFERENCE, ("phi",)), "alpha_ref": (Role.REFERENCE, ("alpha",)),
                 "beta_ref": (Role.REFERENCE, ("beta",)), "delta_cmd": (Role.COMMAND, SURFACES),
                 "noise": (Role.MEASUREMENT_ERROR, ()), "z1": (Role.TRACKING_ERROR, ("phi", "alpha", "beta")),
                 "z2": (Role.TRACKING_ERROR, ("p", "r", "q")), "lambda_hat": (Role.ESTIMATE, ()),
                 "u_s1_hat": (Role.ESTIMATE, ()), "w_a_hat": (Role.ESTIMATE, ()), "w_hat": (Role.ESTIMATE, ()),
                 "B_hat": (Role.ESTIMATE, ()), "lambda2_hat": (Role.ESTIMATE, ())}
"""The roles of the signals rcsim 0.1 wrote (format ``rcsim-run/1``, before signals had roles)."""


def _legacy_spec(name: str, columns: tuple[str, ...], units: str) -> SignalSpec:
    if name in PLANT_ENTRIES:
        return SignalSpec(name, columns, units, Role.STATE)
    if name in SURFACES:
        return SignalSpec(name, columns, units, Role.DEFLECTION)
    role, of = _LEGACY_ROLES.get(name, (Role.INTERNAL, ()))
    return SignalSpec(name, columns, units, role, of)
