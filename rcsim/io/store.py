"""HDF5 storage of results: one file per run, written atomically.

Layout (format ``rcsim-run/2``; ``rcsim-run/1``, before signals had roles, is still read)::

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
    /solver                attrs: method, nsteps, nfev, njev, nniters, ... integration_s,
                           build_s, wall_s (:mod:`rcsim.sim.integrate`)

A file is written under a temporary name in the target directory and renamed into place,
so a crash never leaves a half-written file under the final name.
"""

from __future__ import annotations

import contextlib
import errno
import functools
import glob
import os
import subprocess
import tempfile
import tomllib
import uuid
from collections.abc import Callable, Iterator
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Literal, NamedTuple

import h5py
import numpy as np

from ..base.clock import utc_now_iso
from ..base.errors import OutputExistsError, OutputPathError, OutputWriteError, RcsimError, ResultFileError
from ..base.validation import path_argument, type_argument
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


def inside_package(path: Path | str) -> bool:
    """Whether ``path`` (symbolic links followed, e.g. a checkout's ``configs/``, a link into
    ``rcsim/data/configs``) lies in an rcsim package: the running one, or any other copy (a
    directory ``rcsim`` with an ``__init__.py`` and ``data/configs``: a source tree the running,
    installed copy was built from)."""
    resolved = Path(path).resolve()
    if resolved.is_relative_to(PACKAGE_DIR):
        return True
    return any(d.name == "rcsim" and (d / "__init__.py").is_file() and (d / "data" / "configs").is_dir()
               for d in (resolved, *resolved.parents))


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


class GitState(NamedTuple):
    """A source checkout's HEAD and whether the package's files differ from it."""

    commit: str
    dirty: bool


@functools.lru_cache(maxsize=8)
def git_state(package_dir: Path | str | None = None) -> GitState | None:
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
    return GitState(head.strip(), bool(status.strip()))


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

NAME_EXTRA = 32
"""Bytes an output's name may need beyond its own: rcsim writes ``NAME`` through
``.NAME.<pid>.XXXXXXXX.tmp`` and locks it as ``NAME.lock`` (written through a temporary too), a
sweep journals into ``NAME.partial``."""

_REASONS = {errno.ENOSPC: "no space left on the device", errno.EDQUOT: "disk quota exceeded",
            errno.EFBIG: "file too large (a file-size limit, ulimit -f)",
            errno.ENAMETOOLONG: "name too long for the file system", errno.EROFS: "read-only file system"}


def os_reason(exc: OSError) -> str:
    """What an ``OSError`` of a write means, in words (``no space left on the device``)."""
    return _REASONS.get(exc.errno, (exc.strerror or str(exc)).lower() if exc.errno else str(exc))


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


def broken_link(path: Path) -> str | None:
    """If ``path`` is a symbolic link that leads nowhere: ``a dangling symbolic link to X`` or
    ``a symbolic link loop``; None otherwise (not a link, or a link to something)."""
    if not path.is_symlink():
        return None
    try:
        path.resolve(strict=True)
    except FileNotFoundError:
        return f"a dangling symbolic link to {os.readlink(path)}"
    except (OSError, RuntimeError):  # ELOOP (RuntimeError before Python 3.13)
        return "a symbolic link loop"
    return None


def _limit(directory: Path, name: str, fallback: int) -> int:
    try:
        return os.pathconf(directory, name)
    except (OSError, ValueError):
        return fallback


def _check_lengths(path: Path, existing: Path) -> None:
    """Names longer than the file system takes (``existing`` is the deepest existing directory)."""
    name_max = _limit(existing, "PC_NAME_MAX", 255)
    missing = path.relative_to(existing).parts if path.is_relative_to(existing) else path.parts[-1:]
    for n, part in enumerate(missing):
        size = len(os.fsencode(part))
        room = name_max - (NAME_EXTRA if n == len(missing) - 1 else 0)
        if size > room:
            what = "name" if n == len(missing) - 1 else f"directory name {part[:24]}..."
            raise OutputPathError(path, None, f"{what} too long for the file system ({size} bytes; at most "
                                  f"{room} here, as rcsim writes through a temporary name {NAME_EXTRA} bytes "
                                  "longer)")
    size = len(os.fsencode(str(path.absolute())))
    room = _limit(existing, "PC_PATH_MAX", 4096) - NAME_EXTRA
    if size > room:
        raise OutputPathError(path, None, f"path too long for the file system ({size} bytes; at most {room})")


def check_writable(path: Path | str, force: bool = False,
                   kind: Literal["file", "directory"] = "file") -> None:
    """Check, before any work, that the output ``path`` can be written; nothing is left behind.

    ``kind="file"``: ``path`` must not be a directory, must not exist unless ``force``
    (:class:`OutputExistsError`; a symbolic link exists, even one that leads nowhere), and its
    directory must exist or be creatable, and be writable. ``kind="directory"`` (an output
    directory): ``path`` is a writable directory or can be created. Names too long for the file
    system (with the room rcsim's temporary names need), a dangling symbolic link or a loop
    among the directories, are refused too. Every other failure is an
    :class:`~rcsim.base.errors.OutputPathError` naming ``path`` and the reason.
    """
    if kind not in ("file", "directory"):
        raise ValueError(f"kind must be 'file' or 'directory', got {kind!r}")
    path = Path(path)
    directory = path if kind == "directory" else path.parent
    existing = directory
    while not os.path.lexists(existing) and existing != existing.parent:
        existing = existing.parent
    if existing.is_dir():
        _check_lengths(path, existing)  # first: a name too long cannot even be looked up
    link = broken_link(path)
    if link is not None:
        if kind == "directory":
            raise OutputPathError(path, None, f"is {link}; name a directory")
        if not force:
            raise OutputExistsError(path, f"exists ({link}); not overwritten (force it to overwrite)")
    elif path.exists():
        if kind == "file" and path.is_dir():
            raise OutputPathError(path, None, "is a directory; name a file (e.g. DIR/NAME.h5)")
        if kind == "file" and not force:
            raise OutputExistsError(path)
        if kind == "directory" and not path.is_dir():
            raise OutputPathError(path, None, "exists and is not a directory")
    link = broken_link(existing)
    if link is not None:
        raise OutputPathError(path, None, f"cannot create it: {existing} is {link}")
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
    for tmp in path.parent.glob(f".{glob.escape(path.name)}.*.tmp"):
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


MAX_NUMBER = 9999
"""Most numbered siblings tried by ``atomic_write(..., number=True)``."""


def numbered(path: Path | str, n: int) -> Path:
    """``path`` for ``n = 1``, else its ``n``-th numbered sibling: ``results/fc1_avsc-2.h5``."""
    path = Path(path)
    return path if n == 1 else path.with_name(f"{path.stem}-{n}{path.suffix}")


def _free_number(path: Path | str) -> int:
    for n in range(1, MAX_NUMBER + 1):
        if not os.path.lexists(numbered(path, n)):
            return n
    raise OutputPathError(path, None, f"{MAX_NUMBER} numbered siblings exist; name the output")


def _commit(tmp: Path, path: Path, force: bool, number: bool) -> Path:
    """Move the finished ``tmp`` to ``path`` (replacing it only with ``force``; with ``number``,
    to the first free numbered sibling): a hard link, which fails if the name is taken, so two
    writers racing for one name never overwrite each other."""
    if force:
        os.replace(tmp, path)
        return path
    for n in range(_free_number(path), MAX_NUMBER + 1) if number else (1,):
        target = numbered(path, n)
        try:
            os.link(tmp, target)
            return target
        except FileExistsError:
            continue
        except OSError as exc:  # a file system without hard links: check, then rename
            if exc.errno not in (errno.EPERM, errno.ENOTSUP, errno.EOPNOTSUPP, errno.EXDEV, errno.EMLINK):
                raise
            if not os.path.lexists(target):
                os.replace(tmp, target)
                return target
    raise OutputExistsError(path, "appeared while writing (another process wrote it); not overwritten")


def atomic_write(path: Path | str, write: Callable[[Path], None], force: bool = False,
                 number: bool = False) -> Path:
    """Call ``write(tmp_path)`` and move the file to ``path`` atomically; returns where it went.

    Refuses (:class:`OutputExistsError`) to replace an existing ``path`` unless ``force``;
    with ``number`` an existing ``path`` is kept and the file goes to the first free numbered
    sibling instead (``NAME-2.h5``, ``NAME-3.h5``, ...). A write that cannot finish (no space
    left, a file-size limit, the directory removed or replaced by a file) is an
    :class:`~rcsim.base.errors.OutputWriteError`. On any failure (Ctrl-C included) the
    temporary file is removed and ``path`` is untouched; temporaries that a killed process left
    are removed first (:func:`remove_stale_temporaries`).
    """
    path = Path(path)
    try:
        check_writable(path, force or number)
    except OutputPathError as exc:  # checked before the work, and no longer true after it
        raise OutputWriteError(path, f"cannot write: {exc.reason}; nothing was written") from None
    tmp_path = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        remove_stale_temporaries(path)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.{os.getpid()}.", suffix=".tmp", dir=path.parent)
        os.close(fd)
        tmp_path = Path(tmp)
        write(tmp_path)
        os.chmod(tmp_path, 0o666 & ~_UMASK)
        return _commit(tmp_path, path, force, number)
    except RcsimError:
        raise
    except OSError as exc:
        gone = exc.errno in (errno.ENOENT, errno.ENOTDIR) and not path.parent.is_dir()
        reason = f"its directory {path.parent} was removed or replaced" if gone else os_reason(exc)
        raise OutputWriteError(path, f"cannot write: {reason}; nothing was written") from None
    finally:
        if tmp_path is not None:
            with contextlib.suppress(OSError):
                tmp_path.unlink()


def write_bytes(path: Path | str, data: bytes | str, force: bool = False, number: bool = False) -> Path:
    """Write ``data`` (text is UTF-8) to ``path`` through :func:`atomic_write`, with plain
    ``os.write`` calls (whose failure is the one a full disk gives)."""
    raw = data.encode() if isinstance(data, str) else data

    def write(tmp: Path) -> None:
        fd = os.open(tmp, os.O_WRONLY | os.O_TRUNC)
        try:
            view = memoryview(raw)
            while view:
                view = view[os.write(fd, view):]
        finally:
            os.close(fd)

    return atomic_write(path, write, force, number)


def write_hdf5(path: Path | str, fill: Callable[[h5py.File], None], force: bool = False,
               number: bool = False) -> Path:
    """Build an HDF5 file in memory (``fill(f)``) and write it with :func:`write_bytes`.

    The HDF5 library then never writes to disk itself: a full disk or a file-size limit is one
    failing ``os.write`` (an :class:`~rcsim.base.errors.OutputWriteError`), never a failure
    inside the library, which cannot close a file whose write failed (it crashed the process)."""
    with h5py.File(f"rcsim-{uuid.uuid4().hex}.h5", "w", driver="core", backing_store=False) as f:
        fill(f)
        f.flush()
        image = f.id.get_file_image()
    return write_bytes(path, image, force, number)


def _set_attr(obj, key: str, value) -> None:
    if value is None:
        return
    if isinstance(value, list | tuple) and value and isinstance(value[0], str):
        obj.attrs[key] = np.array(value, dtype=h5py.string_dtype())
    else:
        obj.attrs[key] = value


def write_result(result: Result, path: Path | str, force: bool = False, number: bool = False) -> Path:
    """Write ``result`` to ``path`` (HDF5) atomically; see the module docstring for the layout.
    Returns the path written: with ``number`` an existing ``path`` is kept and the result goes
    to its first free numbered sibling (``NAME-2.h5``, ...; :func:`atomic_write`)."""
    type_argument(result, Result, "result", "write_result", "a Result (rcsim.run or rcsim.read_result)")
    path = path_argument(path, "path", "write_result")

    def write(f: h5py.File) -> None:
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

    return write_hdf5(path, write, force, number)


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


def _hdf5_reason(exc: OSError) -> str:
    """The gist of an HDF5 error: ``filter returned failure during read``."""
    text = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
    inner = text[text.find("(") + 1:text.rfind(")")] if "(" in text and text.endswith(")") else text
    return inner.split(", errno =")[0].strip() or text


def open_rcsim_file(path: Path | str, fmt: str | tuple[str, ...], what: str) -> h5py.File:
    """Open an rcsim HDF5 file of format ``fmt`` for reading (the caller closes it); a missing,
    unreadable, non-HDF5 or foreign file, a directory, or a file another process holds locked
    is a :class:`~rcsim.base.errors.ResultFileError` naming the reason."""
    path = Path(path)
    if not path.exists():
        raise ResultFileError(path, None, "file not found")
    if path.is_dir():
        raise ResultFileError(path, None, f"is a directory, not a file (name the {what} files in it)")
    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        if exc.errno in (errno.EAGAIN, errno.EWOULDBLOCK) or "unable to lock file" in str(exc):
            raise ResultFileError(path, None, "in use: another process has it open for writing (HDF5 locks "
                                  "it meanwhile); try again when that process is done") from None
        try:
            with open(path, "rb") as raw:
                head = raw.read(8)
        except OSError as inner:
            raise ResultFileError(path, None, f"cannot read: {os_reason(inner)}") from None
        reason = "a truncated or damaged HDF5 file" if head == HDF5_SIGNATURE else "not an HDF5 file"
        raise ResultFileError(path, None, reason) from None
    try:
        found = attr_value(f.attrs.get("format", ""))
    except OSError:
        found = None
    accepted = (fmt,) if isinstance(fmt, str) else fmt
    if not (isinstance(found, str) and found in accepted):
        f.close()
        got = ("an unreadable or non-text 'format' attribute" if not isinstance(found, str)
               else f"format {found!r}" if found else "no 'format' attribute")
        raise ResultFileError(path, "format", f"not an rcsim {what} file ({got}; expected {accepted[0]!r})")
    return f


def read_dataset(group: h5py.Group, name: str, path: Path | str) -> np.ndarray:
    """``group[name][()]``; missing, a group instead of a dataset, or damaged (a chunk that does not
    decompress) is a one-line :class:`~rcsim.base.errors.ResultFileError` naming the object."""
    key = f"{group.name.strip('/')}/{name}".lstrip("/")
    obj = group.get(name)
    if obj is None:
        raise ResultFileError(path, key, "missing")
    if not isinstance(obj, h5py.Dataset):
        raise ResultFileError(path, key, "a group, not a dataset (not laid out as rcsim writes it)")
    try:
        return obj[()]
    except OSError as exc:
        raise ResultFileError(path, key, f"damaged: cannot be read ({_hdf5_reason(exc)})") from None


def read_group(parent: h5py.Group, name: str, path: Path | str) -> h5py.Group:
    """``parent[name]``, which must be a group (else a one-line ResultFileError)."""
    key = f"{parent.name.strip('/')}/{name}".lstrip("/")
    obj = parent.get(name)
    if obj is None:
        raise ResultFileError(path, key, "missing")
    if not isinstance(obj, h5py.Group):
        raise ResultFileError(path, key, "a dataset, not a group (not laid out as rcsim writes it)")
    return obj


@contextlib.contextmanager
def reading(path: Path | str) -> Iterator[None]:
    """Inside: reading a file's objects; a missing object, one of the wrong kind or a damaged one
    becomes a one-line :class:`~rcsim.base.errors.ResultFileError` (the readers that do not name
    each object they read)."""
    try:
        yield
    except ResultFileError:
        raise
    except KeyError as exc:
        key = str(exc.args[0]) if exc.args else None
        raise ResultFileError(path, key, "missing") from None
    except OSError as exc:
        raise ResultFileError(path, None, f"damaged: cannot be read ({_hdf5_reason(exc)})") from None
    except (TypeError, AttributeError, ValueError, IndexError) as exc:
        raise ResultFileError(path, None, f"not laid out as rcsim writes it ({type(exc).__name__}: "
                              f"{str(exc).splitlines()[0] if str(exc) else ''})") from None


PLANT_SIGNALS = ("t", "phi", "alpha", "beta", "theta", "p", "q", "r", "delta_a", "delta_r", "delta_e")
"""The signals every run file has (the plant's states and deflections)."""


def read_result(path: Path | str) -> Result:
    """Read a run written by :func:`write_result`; a missing, foreign, incomplete or damaged
    file is a :class:`~rcsim.base.errors.ResultFileError`."""
    path = path_argument(path, "path", "read_result")
    with open_rcsim_file(path, (FORMAT, *LEGACY_FORMATS), "run") as f:
        return read_run_group(f, path)


def read_run_group(g: h5py.Group, path: Path | str) -> Result:
    """A run laid out as an ``rcsim-run/2`` file's root, from the group ``g`` of the file ``path``
    (the root of a run file, or a sweep file's ``histories/<i>``)."""
    where = g.name.strip("/")
    prefix = f"{where}/" if where else ""
    with reading(path):
        signals_group = read_group(g, "signals", path)
        missing = [n for n in PLANT_SIGNALS if n not in signals_group]
        if missing:
            held = ", ".join(signals_group) or "nothing"
            raise ResultFileError(path, f"{prefix}signals/{missing[0]}",
                                  f"missing (the run holds {held}: not a complete rcsim run)")
        try:
            status = Status(attr_value(g.attrs["status"]))
        except (KeyError, ValueError, TypeError):
            raise ResultFileError(path, f"{prefix}status", "missing or unknown") from None
        signals = {name: read_dataset(signals_group, name, path) for name in signals_group}
        n = len(signals["t"])
        for name, values in signals.items():
            if np.ndim(values) < 1 or len(values) != n:
                raise ResultFileError(path, f"{prefix}signals/{name}", f"{np.shape(values)} values, not one "
                                      f"per sample of t ({n})")
        datasets = signals_group.values()
        units = {ds.name.rsplit("/", 1)[1]: attr_value(ds.attrs.get("units", "")) for ds in datasets}
        columns = {ds.name.rsplit("/", 1)[1]: tuple(attr_value(ds.attrs["columns"])) for ds in datasets
                   if "columns" in ds.attrs}
        legacy = attr_value(g.attrs.get("format", FORMAT)) in LEGACY_FORMATS
        specs, true_values = {}, {}
        for ds in datasets:
            name = ds.name.rsplit("/", 1)[1]
            if name != "t":
                specs[name] = _spec(name, ds, columns.get(name, (name,)), units[name], legacy)
            if "true_value" in ds.attrs:
                true_values[name] = _true_value(ds.attrs["true_value"])
        attrs = {k: attr_value(v) for k, v in g.attrs.items() if k not in _CORE}
        attrs.update({k: attr_value(g.attrs[k]) for k in ("rcsim_version", "git_commit", "git_dirty",
                                                            "created") if k in g.attrs})
        stats = {k: attr_value(v) for k, v in g["solver"].attrs.items()} if "solver" in g else {}
        return Result(
            name=attr_value(g.attrs.get("name", Path(path).stem)),
            status=status,
            status_detail=attr_value(g.attrs.get("status_detail", "")),
            t_stop=float(g.attrs.get("t_stop", signals["t"][-1] if n else 0.0)),
            signals=signals,
            config_text=attr_value(g.attrs.get("config", "")),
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
        return (_legacy_spec(name, columns, units) if legacy
                else SignalSpec(name, columns, units, Role.INTERNAL))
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
                 "u_s1_hat": (Role.ESTIMATE, ()), "w_a_hat": (Role.ESTIMATE, ()),
                 "w_hat": (Role.ESTIMATE, ()), "B_hat": (Role.ESTIMATE, ()),
                 "lambda2_hat": (Role.ESTIMATE, ())}
"""The roles of the signals rcsim 0.1 wrote (format ``rcsim-run/1``, before signals had roles)."""


def _legacy_spec(name: str, columns: tuple[str, ...], units: str) -> SignalSpec:
    if name in PLANT_ENTRIES:
        return SignalSpec(name, columns, units, Role.STATE)
    if name in SURFACES:
        return SignalSpec(name, columns, units, Role.DEFLECTION)
    role, of = _LEGACY_ROLES.get(name, (Role.INTERNAL, ()))
    return SignalSpec(name, columns, units, role, of)
