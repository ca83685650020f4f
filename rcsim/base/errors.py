"""The rcsim exception hierarchy.

Every user-facing error subclasses a builtin it refines (as python-control's
``ControlArgument(TypeError)`` does) and carries a one-line message that names the file,
the key and the reason. The CLI maps them to exit codes in one place
(``rcsim.cli.console.fail``). A run that fails or leaves the model's region is not an
exception: its :class:`~rcsim.io.result.Status` says so.
"""

from __future__ import annotations


class RcsimError(Exception):
    """Base of every error rcsim raises on purpose."""


class InputError(RcsimError, ValueError):
    """Bad user input: a config, parameter file, sweep file, HDF5 file or CLI argument.

    ``source`` is the file (or argument) at fault and ``key`` the offending entry, when known.
    """

    def __init__(self, source: object, key: str | None, reason: str) -> None:
        self.source = str(source)
        self.key = key
        self.reason = reason
        where = f"{self.source}: {key}: " if key else f"{self.source}: "
        super().__init__(where + reason)

    def __reduce__(self):  # raised in worker processes too: pickled by its arguments
        return type(self), (self.source, self.key, self.reason)


class ConfigError(InputError):
    """An invalid experiment config (YAML)."""


class ParameterFileError(InputError):
    """An invalid aircraft parameter file."""


class ResultFileError(InputError):
    """A missing, unreadable or non-rcsim HDF5 file."""


class SweepError(InputError):
    """An invalid sweep spec, sweep option or sweep output state."""


class CampaignError(InputError):
    """An invalid campaign file."""


class LawError(InputError):
    """A law whose code fails when its closed loop is built (the source is the law's file, the
    reason names the line), or that breaks its own declarations."""


class MissingExtraError(RcsimError, ImportError):
    """An optional dependency is not installed; the message names the extra that provides it."""


class OutputExistsError(RcsimError, FileExistsError):
    """Refusing to overwrite an existing result without ``force`` (the CLI's ``--force``)."""

    def __init__(self, path: object, reason: str = "exists; not overwritten (force it to overwrite)") -> None:
        self.path = str(path)
        self.reason = reason
        super().__init__(f"{path}: {reason}")

    def __reduce__(self):
        return type(self), (self.path, self.reason)


class OutputPathError(InputError):
    """An output that cannot be written where it is asked for: its directory is a regular
    file, is not writable or cannot be created, or the output names an existing directory."""


class OutputWriteError(RcsimError, OSError):
    """An output that could not be written to its end: no space left on the device (ENOSPC), a
    file-size limit (EFBIG), a quota, its directory removed or replaced during the work, a full
    standard output. Nothing partial is left under the output's name. The CLI exits 4."""

    def __init__(self, path: object, reason: str) -> None:
        self.path = str(path)
        self.reason = reason
        super().__init__(f"{path}: {reason}")

    def __reduce__(self):  # raised in worker processes too: pickled by its arguments
        return type(self), (self.path, self.reason)


class OutputLockedError(InputError):
    """An output another rcsim process is writing (its lock file names the process)."""


class DecompositionError(RcsimError, ValueError):
    """A matrix without the SDU decomposition (a leading principal minor is zero or tiny);
    ``minor`` is the 1-based index of the offending leading minor, when that is the cause."""

    def __init__(self, message: str, minor: int | None = None) -> None:
        self.minor = minor
        super().__init__(message)
