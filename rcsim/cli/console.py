"""What every CLI module shares: the consoles, the exit codes, the one place that turns an
error into one line on stderr and its exit code, the handling of Ctrl-C and SIGTERM, and the
command classes that show flags without typer's ``<bool>`` and end every ``--help`` with the
exit codes.

Exit codes (README, "Command line", and :data:`EXIT_CODES`): 0 the work completed (a run that
left the model's region is a physical outcome and counts as completed; so does a sweep or a
campaign some of whose runs failed); 1 a numerical failure outside a run (e.g. a continuation
that did not converge) or a drift found by ``reproduce --check``; 2 bad input of any kind,
nothing written; 3 a run (or, with ``--strict``, a run of a sweep or campaign) failed; 4 an
output could not be written to its end (no space left, a file-size limit, its directory removed,
a full standard output), nothing partial left (a sweep keeps its journal for ``--resume``); 130
interrupted (Ctrl-C), 143 terminated (SIGTERM), in both cases nothing partial written.
"""

from __future__ import annotations

import copy
import errno
import logging
import os
import signal
import sys
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from typing import TYPE_CHECKING, Any, NoReturn

import typer
import typer.main
from rich.console import Console
from typer.core import TyperCommand, TyperGroup

from ..base.errors import OutputExistsError, OutputWriteError

if TYPE_CHECKING:
    from rich.progress import Progress, ProgressColumn

STDOUT = "standard output"
"""What an :class:`~rcsim.base.errors.OutputWriteError` of a failed write to stdout names."""


class _Stdout:
    """The process's standard output as :data:`console` writes to it: whatever ``sys.stdout`` is
    at the time of the write (a test runner replaces it); a write that fails (``> /dev/full``, a
    closed pipe) is an :class:`~rcsim.base.errors.OutputWriteError` naming :data:`STDOUT`."""

    def _do(self, method: str, *args):
        try:
            return getattr(sys.stdout, method)(*args)
        except OSError as exc:
            from ..io.store import os_reason

            why = "closed (a broken pipe)" if exc.errno == errno.EPIPE else f"cannot write: {os_reason(exc)}"
            raise OutputWriteError(STDOUT, why) from None

    def write(self, text: str) -> int:
        return self._do("write", text)

    def flush(self) -> None:
        self._do("flush")

    def __getattr__(self, name: str):
        return getattr(sys.stdout, name)


console = Console(file=_Stdout(), soft_wrap=True, emoji=False)
err_console = Console(stderr=True, emoji=False)


def progress_bar(*columns: str | ProgressColumn, **kwargs: Any) -> Progress:
    """A transient rich progress bar on stderr (``columns`` and ``kwargs`` as
    :class:`rich.progress.Progress` takes them), shown only on an interactive terminal.

    Anywhere else (a file, a pipe, a test runner, ``TERM=dumb``) it is disabled: rich draws
    nothing there, but stopping the bar printed an empty line (``Progress.stop`` ends a
    non-interactive display with a newline), so stderr held a blank line before the one line of
    an error, or after a command that succeeded. On a terminal the transient bar erases itself
    and leaves nothing either."""
    from rich.progress import Progress

    return Progress(*columns, console=err_console, transient=True, disable=not err_console.is_interactive,
                    **kwargs)


EXIT_INPUT = 2
"""Exit code for bad input of any kind (configs, parameter files, HDF5 files, arguments)."""
EXIT_FAILED = 3
"""Exit code when a run failed (its status is ``failed``)."""
EXIT_WRITE = 4
"""Exit code when an output could not be written to its end (ENOSPC, EFBIG, a full stdout)."""
EXIT_INTERRUPTED = 130
"""Ctrl-C (128 + SIGINT)."""
EXIT_TERMINATED = 143
"""SIGTERM (128 + SIGTERM)."""


EXIT_CODES = (
    "Exit codes: 0 completed (a run that left the model's region is a physical outcome, and a sweep or "
    "campaign completes even if some of its runs failed); 1 a numerical failure outside a run, or a "
    "drift found by reproduce --check; 2 bad input of any kind (one line on stderr, nothing written); "
    "3 a run failed (for a sweep or campaign with --strict: any of its runs); 4 an output could not "
    "be written to its end (no space left, a file-size limit, a full stdout; nothing partial left, a "
    "sweep keeps its journal for --resume); 130 interrupted (Ctrl-C), 143 terminated (SIGTERM)."
)
"""The epilog of every command's ``--help`` (README, "Exit codes")."""


def _no_bool_metavar(option) -> None:
    """Typer shows a flag as ``--force <bool>``; a flag takes no value, so show none."""
    if option is not None and getattr(option, "is_flag", False) and option.metavar is None:
        option.metavar = ""


class Command(TyperCommand):
    """A command whose flags (``--force``, ``--help``) are shown without a ``<bool>`` value, and
    whose line in ``rcsim --help`` is its first paragraph in full (click would cut it at 45
    characters)."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        for param in self.params:
            _no_bool_metavar(param)

    def get_help_option(self, ctx):
        option = super().get_help_option(ctx)
        _no_bool_metavar(option)
        return option

    def get_short_help_str(self, limit: int = 45) -> str:
        from typer._click.utils import make_default_short_help

        return self.short_help or make_default_short_help(self.help or "", max_length=10_000)


class Group(TyperGroup):
    """The ``rcsim`` group, its ``--help`` shown without a ``<bool>`` value; an exception (or a
    ``sys.exit``) from inside a ``--law-module`` file, in any command, is one line naming the
    file and line (:func:`rcsim.cli.laws.law_module_error`)."""

    def invoke(self, ctx):
        try:
            return super().invoke(ctx)
        except (Exception, SystemExit) as exc:
            from .laws import law_module_error

            error = law_module_error(exc)
            if error is None:
                raise
            fail(error)

    def get_help_option(self, ctx):
        option = super().get_help_option(ctx)
        _no_bool_metavar(option)
        return option


class App(typer.Typer):
    """``typer.Typer`` whose commands are :class:`Command` (unless they ask for another class)
    and end their epilog (if any) with :data:`EXIT_CODES`.

    Help is click's plain text, not typer's rich panels: typer's rich help imports
    ``rich.markdown`` (and markdown-it) whether or not any help is markdown, about 0.1 s of the
    0.32 s ``rcsim --help`` took (0.22 s without it; issue 20 asks for 0.3 s). Tables and
    progress bars still use rich."""

    def __init__(self, **kwargs) -> None:
        kwargs.setdefault("cls", Group)
        kwargs.setdefault("rich_markup_mode", None)
        kwargs.setdefault("epilog", EXIT_CODES)
        super().__init__(**kwargs)

    def command(self, name: str | None = None, *, cls: type[TyperCommand] | None = None,
                epilog: str | None = None, **kwargs):
        epilog = f"{epilog}\n\n{EXIT_CODES}" if epilog else EXIT_CODES
        return super().command(name, cls=cls or Command, epilog=epilog, **kwargs)

    def __call__(self, *args, **kwargs):
        """Run the command line (``args``, default ``sys.argv[1:]``). When it starts with a
        command's name, typer builds the group with that command alone: building all eleven
        (their parameters read from the signatures) took 40-75 ms of every command's start,
        building one 4 ms. Anything else (``--help``, ``--law-module``, a misspelt command)
        gets the whole group."""
        argv = kwargs["args"] if "args" in kwargs else args[0] if args else sys.argv[1:]
        first = next(iter(argv or ()), None)
        named = [c for c in self.registered_commands
                 if (c.name or typer.main.get_command_name(c.callback.__name__)) == first]
        if len(named) != 1 or self.registered_groups:
            return super().__call__(*args, **kwargs)
        lean = copy.copy(self)
        lean.registered_commands = named
        return typer.Typer.__call__(lean, *args, **kwargs)


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised where Python next runs (between two chunks of compiled work)."""


class _StderrLines(logging.Handler):
    """rcsim's notices (the compile notice), one plain line each on stderr: no wrapping."""

    def emit(self, record: logging.LogRecord) -> None:
        with suppress(OSError, ValueError):
            sys.stderr.write(self.format(record) + "\n")
            sys.stderr.flush()


def show_notices() -> None:
    """Print the ``rcsim`` loggers' INFO lines on stderr (once per process)."""
    log = logging.getLogger("rcsim")
    if not any(isinstance(h, _StderrLines) for h in log.handlers):
        log.addHandler(_StderrLines())
        log.setLevel(logging.INFO)


@contextmanager
def interruptible(what: str) -> Iterator[None]:
    """Ctrl-C and SIGTERM end ``what`` with one line and exit 130 / 143. The compiled
    integrator runs in chunks of a few tens of milliseconds, so either is seen within that;
    results are written atomically, so nothing partial is left behind."""

    def on_term(signum, frame):
        raise Terminated()

    previous = signal.signal(signal.SIGTERM, on_term)
    try:
        yield
    except KeyboardInterrupt as exc:
        terminated = isinstance(exc, Terminated)
        word = "terminated" if terminated else "interrupted"
        err_console.print(f"{word}: {what} stopped; nothing was written", markup=False, highlight=False,
                          soft_wrap=True)
        raise typer.Exit(code=EXIT_TERMINATED if terminated else EXIT_INTERRUPTED) from None
    finally:
        signal.signal(signal.SIGTERM, previous)


def fail(exc: Exception | str, code: int | None = None) -> NoReturn:
    """Print ``error: <exc>`` (one line, the file, key and reason) and exit with ``code``:
    :data:`EXIT_WRITE` for an :class:`~rcsim.base.errors.OutputWriteError`, else
    :data:`EXIT_INPUT`."""
    if code is None:
        code = EXIT_WRITE if isinstance(exc, OutputWriteError) else EXIT_INPUT
    if isinstance(exc, OutputExistsError):
        exc = f"{exc.path}: {exc.reason}".replace("not overwritten (force it to overwrite)",
                                                   "pass --force to overwrite")
    if isinstance(exc, OutputWriteError) and exc.path == STDOUT:
        silence_stdout()
    err_console.print(f"error: {' '.join(str(exc).split())}", markup=False, highlight=False, soft_wrap=True)
    raise typer.Exit(code=code)


def silence_stdout() -> None:
    """Point the standard output at ``/dev/null`` once a write to it failed, so that nothing
    tries it again (the interpreter's last flush would print a second error)."""
    with suppress(OSError, ValueError):
        null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(null, sys.stdout.fileno())
        os.close(null)

