"""Where figures go: the formats every ``rcsim plot`` figure takes (one rule for runs, sweeps
and rolls), bounded file names for overlays, and the atomic write of a drawn figure."""

from __future__ import annotations

import hashlib
import io
from collections.abc import Sequence
from pathlib import Path

from ..base.errors import InputError
from ..io.store import write_bytes

FORMATS = ("png", "pdf", "svg")
"""The figure formats of every figure rcsim draws from stored files (``rcsim plot --format``)."""

MAX_STEM = 80
"""Longest file stem of an overlay before it is shortened (:func:`overlay_stem`)."""


def check_format(fmt: object) -> str:
    """``fmt`` if it is one of :data:`FORMATS`, else an :class:`~rcsim.base.errors.InputError`
    naming ``--format``."""
    if fmt not in FORMATS:
        raise InputError("--format", None, f"unknown format {fmt!r} ({', '.join(FORMATS)})")
    return str(fmt)


def overlay_stem(names: Sequence[str]) -> str:
    """The file stem of a figure of several runs: their names joined by ``+`` while that stays
    within :data:`MAX_STEM` characters, else ``<first>+<n>_more_<hash>`` (the hash of all the
    names, so that two different overlays never share a file): the name does not grow with
    the number of runs."""
    joined = "+".join(names)
    if len(joined) <= MAX_STEM:
        return joined
    digest = hashlib.sha256("\0".join(names).encode()).hexdigest()[:8]
    return f"{names[0][:MAX_STEM - 30]}+{len(names) - 1}_more_{digest}"


def _laid_out(fig, fmt: str, dpi) -> bool:
    """Whether ``fig``'s layout, as its last draw left it, is the one ``savefig`` would compute:
    a PNG at the figure's own dpi of a figure with a layout engine, drawn (or laid out by
    ``draw_without_rendering``) and not changed since (matplotlib marks any change ``stale``)."""
    renderer = getattr(fig.canvas, "get_renderer", None)  # an Agg canvas (or one built on it)
    return (fmt == "png" and not fig.stale and fig.get_layout_engine() is not None
            and dpi in (None, "figure", fig.dpi) and renderer is not None and renderer().dpi == fig.dpi)


def save_figure(fig, path: Path | str, fmt: str | None = None, force: bool = True, **savefig) -> Path:
    """``fig.savefig`` into memory, then the bytes to ``path`` atomically
    (:func:`rcsim.io.store.write_bytes`: a full disk is one line, never a partial figure). The
    format follows the suffix unless ``fmt`` is given; ``savefig`` are ``savefig``'s keywords.

    A figure already laid out (:func:`_laid_out`: a sweep's heatmaps after
    :func:`~rcsim.plotting.ticks.declutter`) is saved without laying it out again: the same
    pixels (tests/test_figures.py), without the constrained-layout pass, which for a sheet of
    18 heatmaps is 2.8 of the 6.7 s ``savefig`` takes."""
    fmt = fmt or Path(path).suffix.lstrip(".").lower() or "png"
    buffer = io.BytesIO()
    if _laid_out(fig, fmt, savefig.get("dpi")):
        engine = fig.get_layout_engine()
        fig.set_layout_engine("none")
        try:
            fig.savefig(buffer, format=fmt, **savefig)
        finally:
            fig.set_layout_engine(engine)
    else:
        fig.savefig(buffer, format=fmt, **savefig)
    return write_bytes(path, buffer.getvalue(), force=force)


__all__ = ["FORMATS", "MAX_STEM", "check_format", "overlay_stem", "save_figure"]
