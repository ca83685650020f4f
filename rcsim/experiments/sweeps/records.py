"""Run records: what a sweep keeps of each run (status, detail, stop time, wall time,
evaluations, the closed loop's stiffness at t = 0, every metric), as JSON lines for the journal
and as the columns of the sweep file (:mod:`rcsim.io.sweep_file`)."""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from ...io.result import Result, Status
from ...io.sweep_file import Param, read_sweep, write_sweep_file
from ...sim.metrics import METRICS
from .plan import Plan

NAN_METRICS = {k: math.nan for k in METRICS}
"""The metrics of a run that produced no result."""


@dataclass(frozen=True)
class RunRecord:
    """How one run of a sweep ended and its metrics; ``result`` when its histories are kept.

    ``stiffness_per_s`` is the largest |eigenvalue| of the closed loop's Jacobian at t = 0 (the
    z2 loop's bandwidth for the laws that have one; exact, from CasADi's AD, for every method;
    NaN only if it cannot be computed: :func:`rcsim.sim.linear.stiffness`)."""

    index: int
    status: Status
    status_detail: str
    t_stop_s: float
    wall_s: float
    nfev: int
    metrics: Mapping[str, float]
    result: Result | None = field(default=None, compare=False)
    stiffness_per_s: float = math.nan

    def to_json(self) -> str:
        return json.dumps({"index": self.index, "status": self.status.value, "detail": self.status_detail,
                           "t_stop_s": self.t_stop_s, "wall_s": self.wall_s, "nfev": self.nfev,
                           "stiffness_per_s": self.stiffness_per_s, "metrics": dict(self.metrics),
                           "history": self.result is not None})

    @classmethod
    def from_json(cls, line: str) -> RunRecord:
        d = json.loads(line)
        return cls(index=int(d["index"]), status=Status(d["status"]), status_detail=d["detail"],
                   t_stop_s=float(d["t_stop_s"]), wall_s=float(d["wall_s"]), nfev=int(d["nfev"]),
                   metrics={k: float(d["metrics"][k]) for k in METRICS},
                   stiffness_per_s=float(d.get("stiffness_per_s", math.nan)))


def write_records(path: str | Path, plan: Plan, records: Sequence[RunRecord],
                  history_path: Callable[[int], Path], force: bool = False) -> Path:
    """Write the sweep file of ``plan`` from its ``records`` (in run order), atomically; kept
    histories are copied from the ``rcsim-run/1`` files ``history_path(i)``."""
    attrs = {"name": plan.name, "description": plan.description, "fingerprint": plan.fingerprint,
             "base_config": plan.base_yaml, "base_config_path": str(plan.base_path), "spec": plan.spec_yaml,
             "mode": plan.mode, **plan.meta}
    params = [Param(ax.key, ax.label, ax.spacing, ax.values, [p[ax.key] for p in plan.points])
              for ax in plan.axes]
    runs = {"status": [r.status.value for r in records], "status_detail": [r.status_detail for r in records],
            "t_stop_s": [r.t_stop_s for r in records], "wall_s": [r.wall_s for r in records],
            "nfev": [r.nfev for r in records], "stiffness_per_s": [r.stiffness_per_s for r in records]}
    metrics = {name: ([r.metrics[name] for r in records], description)
               for name, description in METRICS.items()}
    return write_sweep_file(path, attrs=attrs, shape=plan.shape, params=params, runs=runs, metrics=metrics,
                            histories=plan.histories, history_path=history_path, force=force)


def read_records(path: str | Path) -> tuple[RunRecord, ...]:
    """The run records of a sweep file (without histories)."""
    sf = read_sweep(path)
    r = sf.runs
    return tuple(
        RunRecord(index=i, status=Status(r["status"][i]), status_detail=str(r["status_detail"][i]),
                  t_stop_s=float(r["t_stop_s"][i]), wall_s=float(r["wall_s"][i]), nfev=int(r["nfev"][i]),
                  metrics={k: float(v[i]) for k, v in sf.metrics.items()},
                  stiffness_per_s=float(r["stiffness_per_s"][i]) if "stiffness_per_s" in r else math.nan)
        for i in range(sf.n_runs)
    )


__all__ = ["NAN_METRICS", "RunRecord", "read_records", "write_records"]
