"""Loop margins of a case (``rcsim margins``): the closed loop opened at the actuator inputs
(and at the measured outputs), linearised at chosen instants of its run and at the trim that
ends its maneuver, with every margin of :mod:`rcsim.sim.margins`.

Per analysis point (an instant of the run, or the trim):

- per actuator channel, loop at a time (the other two closed): gain margin (dB), phase margin
  (deg), delay margin (s), crossover (rad/s);
- the same delay in all three channels (what ``actuators.delay_s`` is): its margin and frequency;
- the multiloop symmetric disk margin at the actuator inputs (alpha, gain margin dB, phase margin
  deg), and with ``outputs`` the same two analyses at the seven measured plant states;
- whether the frozen-time closed loop is stable (its largest eigenvalue real part).

:func:`write_margins` stores them under ``/margins`` (layout in its docstring), atomically.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..io.config import config_to_yaml
from ..io.store import code_provenance, write_hdf5
from ..sim import margins as mg
from ..sim.case import Case
from ..sim.linear import LinearLoop, linearise, operating_points, state_names, trim_point

TRIM_TOL = 1e-8
"""Largest ``|f(x)|`` (per second) at which a trim counts as an equilibrium."""


@dataclass(frozen=True)
class Loops:
    """The margins of one opening (``input`` or ``output``) at one point."""

    at: str
    channels: tuple[str, ...]
    classical: tuple[mg.Classical, ...]
    disk: mg.Disk
    uniform_delay_s: float
    uniform_delay_radps: float
    w: np.ndarray
    response: np.ndarray
    """Each channel's loop-at-a-time ``L_i(j w)`` (k, m)."""


@dataclass(frozen=True)
class MarginPoint:
    """One analysis point: ``kind`` ``run`` (an instant) or ``trim``; its time and state, the
    frozen closed loop's largest eigenvalue real part, and the :class:`Loops` per opening."""

    kind: str
    t: float
    x: np.ndarray
    max_real_eig: float
    loops: dict[str, Loops]
    detail: str = ""

    @property
    def stable(self) -> bool:
        return self.max_real_eig < 0.0


@dataclass(frozen=True)
class MarginReport:
    """Every point of one case, with the state's entry names."""

    case: Case
    states: tuple[str, ...]
    points: tuple[MarginPoint, ...]
    run_detail: str = ""
    """How the run ended, integrated as far as the latest instant asked for (or its end, with a trim)."""
    notes: tuple[str, ...] = field(default_factory=tuple)


def loops_of(lin: LinearLoop, per_decade: int = 40) -> Loops:
    """Every margin of one opened loop (module docstring)."""
    w = mg.frequency_grid(lin.A, lin.closed, per_decade=per_decade)
    classical, resp = [], np.empty((len(w), len(lin.channels)), dtype=complex)
    for i in range(len(lin.channels)):
        Li = mg.loop_response(*lin.channel(i))
        classical.append(mg.classical_margins(Li, w))
        resp[:, i] = Li(w)[:, 0, 0]
    L = mg.loop_response(lin.A, lin.B, lin.C, lin.D)
    tau, w_tau = mg.uniform_delay_margin(L, w)
    return Loops(lin.at, lin.channels, tuple(classical), mg.disk_margin(L, w), tau, w_tau, w, resp)


def margin_point(case: Case, kind: str, t: float, x: np.ndarray, openings=("input",),
                 detail: str = "") -> MarginPoint:
    """The margins of ``case`` at ``(t, x)`` for each opening."""
    loops = {}
    closed = None
    for at in openings:
        lin = linearise(case, t, x, at)
        closed = lin.closed if closed is None else closed
        loops[at] = loops_of(lin)
    slowest = float(np.max(np.linalg.eigvals(closed).real))
    return MarginPoint(kind, float(t), np.array(x), slowest, loops, detail)


def margins(case: Case, times=(0.0,), trim: bool = False, outputs: bool = False) -> MarginReport:
    """The margins of ``case`` at each of ``times`` (s) along its run and, with ``trim``, at the
    closed loop's equilibrium at the end of the maneuver (Newton from the run's final state,
    the targets held). ``outputs`` adds the loop opened at the measured outputs."""
    openings = ("input", "output") if outputs else ("input",)
    want = sorted({float(t) for t in times})
    if trim:
        want = sorted({*want, float(case.t_out[-1])})
    ts, X, detail = operating_points(case, want)
    points = [margin_point(case, "run", t, x, openings) for t, x in zip(ts, X, strict=True) if t in times]
    notes = []
    missing = [t for t in times if float(t) not in set(ts)]
    if missing:
        notes.append(f"the run stopped before t = {', '.join(f'{t:g}' for t in missing)} s ({detail})")
    if trim:
        if len(ts) and ts[-1] == float(case.t_out[-1]):
            x, r = trim_point(case, float(ts[-1]), X[-1])
            ok = r <= TRIM_TOL
            point = margin_point(case, "trim", float(ts[-1]), x, openings,
                                 f"equilibrium |f| = {r:.2e}" + ("" if ok else " (not an equilibrium)"))
            points.append(point)
            if not ok:
                notes.append(f"the trim's residual |f| = {r:.2e} exceeds {TRIM_TOL:g}: not an equilibrium")
        else:
            notes.append("no trim: the run did not reach the end of its maneuver")
    return MarginReport(case, state_names(case.loop), tuple(points), detail,
                        tuple(notes))


def loop_margins(config, at=(0.0,), trim: bool = False, outputs: bool = False, profile=None) -> MarginReport:
    """The loop margins of ``config`` (a path or a :class:`~rcsim.io.config.Config`), as
    ``rcsim margins`` computes them: the loop opened at the actuator inputs (and with
    ``outputs`` at the measured outputs), linearised at the instants ``at`` (s) of its run and,
    with ``trim``, at its final steady state; ``profile`` (a path) lays a hardware profile over
    the config. ``report.points[k].loops["input"]`` holds the numbers; :func:`write_margins`
    stores them. Also ``rcsim.loop_margins``."""
    from ..api import load_case
    from ..io.config import Config, load_config
    from ..io.profile import load_profile, profiled

    cfg = config if isinstance(config, Config) else load_config(config)
    if profile is not None:
        cfg = profiled(cfg, load_profile(profile))
    return margins(load_case(cfg), tuple(at), trim=trim, outputs=outputs)


def write_margins(report: MarginReport, path: str | Path, force: bool = False) -> Path:
    """The margins as HDF5 (``rcsim-margins/1``), atomically:

    - ``/margins/t`` (k,), ``/margins/point`` (k,: ``run`` or ``trim``), ``/margins/state``
      (k, n; attribute ``columns``), ``/margins/max_real_eig`` (k,, 1/s; negative: the frozen
      closed loop is stable);
    - ``/margins/<surface>/{gain_margin_db, phase_margin_deg, delay_margin_s, crossover_radps}``
      (k,) per actuator channel, loop at a time;
    - ``/margins/disk/{alpha, gain_margin_db, phase_margin_deg, frequency_radps}`` (k,), the
      multiloop symmetric disk margin at the actuator inputs;
    - ``/margins/all_channels/{delay_margin_s, frequency_radps}`` (k,), the same delay in every
      channel;
    - with the outputs opened, the same under ``/margins/outputs/`` per plant state;
    - ``/margins/response/{w, L_real, L_imag}``: every point's loop-at-a-time responses at the
      inputs (k, nw, 3).

    Infinite margins (no crossing) are stored as ``inf``. Root attributes: the format, the
    case's name, law, the config (YAML) and the provenance."""
    case = report.case

    def fill(f) -> None:
        f.attrs["format"] = "rcsim-margins/1"
        f.attrs["name"] = case.name
        f.attrs["law"] = case.law
        f.attrs["config"] = config_to_yaml(case.config)
        f.attrs["notes"] = "\n".join(report.notes)
        for k, v in code_provenance().items():
            f.attrs[k] = v
        g = f.create_group("margins")
        pts = report.points
        g["t"] = np.array([p.t for p in pts])
        g["point"] = np.array([p.kind for p in pts], dtype="S")
        g["detail"] = np.array([p.detail for p in pts], dtype="S")
        g["state"] = np.array([p.x for p in pts]).reshape(len(pts), len(report.states))
        g["state"].attrs["columns"] = np.array(report.states, dtype="S")
        g["max_real_eig"] = np.array([p.max_real_eig for p in pts])
        for at, where in (("input", g), ("output", None)):
            if not pts or at not in pts[0].loops:
                continue
            grp = where if where is not None else g.create_group("outputs")
            first = pts[0].loops[at]
            for i, ch in enumerate(first.channels):
                c = grp.create_group(ch)
                for key in ("gain_margin_db", "phase_margin_deg", "delay_margin_s", "crossover_radps"):
                    c[key] = np.array([getattr(p.loops[at].classical[i], key) for p in pts])
            d = grp.create_group("disk")
            for key in ("alpha", "gain_margin_db", "phase_margin_deg", "frequency_radps"):
                d[key] = np.array([getattr(p.loops[at].disk, key) for p in pts])
            a = grp.create_group("all_channels")
            a["delay_margin_s"] = np.array([p.loops[at].uniform_delay_s for p in pts])
            a["frequency_radps"] = np.array([p.loops[at].uniform_delay_radps for p in pts])
        if pts:
            r = g.create_group("response")
            nw = max(len(p.loops["input"].w) for p in pts)
            W = np.full((len(pts), nw), np.nan)
            LR = np.full((len(pts), nw, 3), np.nan + 0j)
            for k, p in enumerate(pts):
                lo = p.loops["input"]
                W[k, :len(lo.w)] = lo.w
                LR[k, :len(lo.w)] = lo.response
            r["w"], r["L_real"], r["L_imag"] = W, LR.real, LR.imag

    return write_hdf5(path, fill, force=force)


def read_margins(path: str | Path) -> dict:
    """``/margins`` of a margins file as nested dicts of arrays (strings decoded)."""
    from ..io.store import open_rcsim_file

    def walk(g) -> dict:
        out = {}
        for k, v in g.items():
            if hasattr(v, "keys"):
                out[k] = walk(v)
            else:
                a = v[()]
                text = getattr(a, "dtype", None) is not None and a.dtype.kind == "S"
                out[k] = np.char.decode(a) if text else a
        return out

    with open_rcsim_file(path, "rcsim-margins/1", "a margins file") as f:
        return walk(f["margins"])


def summary_rows(report: MarginReport) -> list[tuple[str, ...]]:
    """One row per point and channel: the numbers the CLI prints."""

    def fmt(v: float, spec: str) -> str:
        return "inf" if math.isinf(v) else ("-" if math.isnan(v) else format(v, spec))

    rows = []
    for p in report.points:
        lo = p.loops["input"]
        where = f"{p.kind} t={p.t:g}"
        for ch, c in zip(lo.channels, lo.classical, strict=True):
            rows.append((where, ch, fmt(c.gain_margin_db, ".3g"), fmt(c.phase_margin_deg, ".4g"),
                         fmt(1e3 * c.delay_margin_s, ".4g"), fmt(c.crossover_radps, ".5g")))
        rows.append((where, "all (same delay)", "", "", fmt(1e3 * lo.uniform_delay_s, ".4g"),
                     fmt(lo.uniform_delay_radps, ".5g")))
        d = lo.disk
        rows.append((where, f"disk alpha {d.alpha:.3g}", fmt(d.gain_margin_db, ".3g"),
                     fmt(d.phase_margin_deg, ".4g"), "", fmt(d.frequency_radps, ".4g")))
    return rows


__all__ = ["Loops", "MarginPoint", "MarginReport", "TRIM_TOL", "loop_margins", "loops_of", "margin_point",
           "margins",
           "read_margins", "summary_rows", "write_margins"]
