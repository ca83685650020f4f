"""The journal of a running sweep: finished runs, appended and fsync'd as they arrive.

``<out>.partial/journal.jsonl`` holds a header line (format ``rcsim-sweep-journal/1``, the
sweep's fingerprint, the run count) and one JSON line per finished run;
``<out>.partial/histories/<i>.h5`` holds kept time histories (format ``rcsim-run/1``), written
before the run's journal line. A crash loses at most the runs in flight; a resumed sweep reads
the journal and runs only the rest. The directory is removed once the sweep file is written.
"""

from __future__ import annotations

import json
import os
import shutil
from collections.abc import Iterable
from pathlib import Path

from ...base.clock import utc_now_iso
from ...base.errors import OutputWriteError, SweepError
from ...io.store import os_reason, write_result
from .records import RunRecord

JOURNAL_FORMAT = "rcsim-sweep-journal/1"


def partial_dir(out: str | Path) -> Path:
    """Where an unfinished sweep writing ``out`` keeps its journal: ``<out>.partial/``."""
    out = Path(out)
    return out.with_name(out.name + ".partial")


class Journal:
    """The append-only record of finished runs of the sweep writing ``out``."""

    def __init__(self, out: str | Path) -> None:
        self.dir = partial_dir(out)
        self.path = self.dir / "journal.jsonl"
        self.histories = self.dir / "histories"

    def exists(self) -> bool:
        return self.path.exists()

    def history_path(self, index: int) -> Path:
        return self.histories / f"{index}.h5"

    def start(self, fingerprint: str, n_runs: int) -> None:
        """A fresh journal (any previous one is discarded); one that cannot be written (no
        space left) is removed again: :class:`~rcsim.base.errors.OutputWriteError`."""
        self.remove()
        header = {"format": JOURNAL_FORMAT, "fingerprint": fingerprint, "n_runs": n_runs,
                  "created": utc_now_iso()}
        try:
            self.histories.mkdir(parents=True)
            with open(self.path, "w") as f:
                f.write(json.dumps(header) + "\n")
                f.flush()
                os.fsync(f.fileno())
        except OSError as exc:
            self.remove()
            raise OutputWriteError(self.path, f"cannot write: {os_reason(exc)}; nothing was run") from None

    def load(self, fingerprint: str) -> dict[int, RunRecord]:
        """The finished runs. A last line cut short by a crash is dropped (and cut from the
        file); a run whose kept histories are missing counts as not finished."""
        raw = self.path.read_bytes()
        end = raw.rfind(b"\n") + 1
        if end < len(raw):
            with open(self.path, "r+b") as f:
                f.truncate(end)
        try:
            lines = raw[:end].decode().splitlines()
            header = json.loads(lines[0]) if lines else {}
        except (UnicodeDecodeError, json.JSONDecodeError):
            header = {}
        if not isinstance(header, dict) or header.get("format") != JOURNAL_FORMAT:
            raise SweepError(self.path, None, "not an rcsim sweep journal; pass --force to start over")
        if header.get("fingerprint") != fingerprint:
            raise SweepError(self.path, "fingerprint", "the journal belongs to a different sweep (the "
                             "spec, a config or a parameter file changed); pass --force to start over")
        done: dict[int, RunRecord] = {}
        for n, line in enumerate(lines[1:], start=2):
            try:
                rec = RunRecord.from_json(line)
                keep = json.loads(line)["history"]
            except (json.JSONDecodeError, KeyError, TypeError, ValueError):
                raise SweepError(self.path, f"line {n}", "corrupt; pass --force to start over") from None
            if not keep or self.history_path(rec.index).exists():
                done[rec.index] = rec
        return done

    def append(self, records: Iterable[RunRecord]) -> None:
        """Record finished runs: kept histories first, then one line each, then one fsync. A
        journal removed while the sweep runs, or one that cannot grow (no space left), is an
        :class:`~rcsim.base.errors.OutputWriteError` (the lines written so far stay valid)."""
        records = list(records)
        if not self.path.is_file():
            raise OutputWriteError(self.path, "removed while the sweep ran (the runs journalled so far are "
                                   "lost); start the sweep again")
        for r in records:
            if r.result is not None:
                write_result(r.result, self.history_path(r.index), force=True)
        try:
            fd = os.open(self.path, os.O_WRONLY | os.O_APPEND)  # never re-created: see above
            with os.fdopen(fd, "a") as f:
                for r in records:
                    f.write(r.to_json() + "\n")
                f.flush()
                os.fsync(f.fileno())
        except OSError as exc:
            raise OutputWriteError(self.path, f"cannot write: {os_reason(exc)}") from None

    def remove(self) -> None:
        if self.dir.exists():
            shutil.rmtree(self.dir)


__all__ = ["JOURNAL_FORMAT", "Journal", "partial_dir"]
