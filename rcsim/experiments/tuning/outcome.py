"""What a tuning produced, law by law: the data the engine makes and the report reads."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..sweeps.records import RunRecord
from .plan import LawPlan
from .select import Landscape, Selection


@dataclass(frozen=True)
class Matched:
    """A law's choice at the reference's z2-loop bandwidth: the band, the landscape it was
    chosen on, the selection (None if no feasible point lies in the band, ``reason`` says why)."""

    reference: str
    reference_stiffness: float
    factor: float
    sweep_path: Path
    landscape: Landscape
    selection: Selection | None
    reason: str = ""

    @property
    def band(self) -> tuple[float, float]:
        return self.reference_stiffness / self.factor, self.reference_stiffness * self.factor


@dataclass(frozen=True)
class LawResult:
    """One law's tuning: its plans, sweep file, landscape, selection, the shipped gains' run,
    and the matched choice."""

    law: LawPlan
    sweep_path: Path
    landscape: Landscape
    selection: Selection
    shipped: RunRecord
    matched: Matched | None = None

    @property
    def label(self) -> str:
        return self.law.label


@dataclass(frozen=True)
class TuningOutcome:
    """What :func:`tune` wrote: the report files, the tuned configs, the figures."""

    results: tuple[LawResult, ...]
    report_md: Path
    report_json: Path
    tuned_json: Path
    configs: dict[str, Path]
    figures: tuple[Path, ...]


__all__ = ["LawResult", "Matched", "TuningOutcome"]
