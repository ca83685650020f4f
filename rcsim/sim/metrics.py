"""Scalar metrics of a run, the numbers sweeps, campaigns and reports compare.

Every metric is in degrees, deg/s or seconds (the units of the name's suffix), computed from
a :class:`~rcsim.io.result.Result`'s stored signals only. Tracking metrics need a closed-loop run
(they are NaN for open loop). Integrals use the trapezoid rule on the stored samples.
"""

from __future__ import annotations

import numpy as np

from ..base.jit import jit
from ..io.result import Result

TARGET_BAND_DEG = 1.0
"""Band around a target for the time-to-reach metrics (issue 5: "time to reach 1 deg")."""

METRICS: dict[str, str] = {
    "beta_peak_abs_deg": "peak |beta|",
    "p_peak_abs_degps": "peak |p|",
    "q_peak_abs_degps": "peak |q|",
    "r_peak_abs_degps": "peak |r|",
    "delta_a_peak_abs_deg": "peak |delta_a|",
    "delta_r_peak_abs_deg": "peak |delta_r|",
    "delta_e_peak_abs_deg": "peak |delta_e|",
    "phi_err_final_deg": "|phi - phi_ref| at the end",
    "alpha_err_final_deg": "|alpha - alpha_ref| at the end",
    "phi_err_rms_deg": "RMS of phi - phi_ref",
    "alpha_err_rms_deg": "RMS of alpha - alpha_ref",
    "phi_err_peak_deg": "peak |phi - phi_ref|",
    "alpha_err_peak_deg": "peak |alpha - alpha_ref|",
    "t_reach_phi_s": "first time |phi - phi*| <= 1 deg",
    "t_reach_alpha_s": "first time |alpha - alpha*| <= 1 deg",
    "effort_deg2s": "control effort, integral of |delta|^2 dt",
    "tv_delta_deg": "chattering: total variation of delta (sum over surfaces)",
    "switch_rate_hz": "chattering: sign changes of delta's increments per second (largest surface)",
}
"""Metric name -> description; the name's suffix gives the unit."""


def _targets(result: Result) -> tuple[float, float]:
    """``(phi*, alpha*)`` in degrees: from the run's attributes, else from its config."""
    a = result.attrs
    if "phi_star_deg" in a and "alpha_star_deg" in a:
        return float(a["phi_star_deg"]), float(a["alpha_star_deg"])
    import yaml

    t = (yaml.safe_load(result.config_yaml) or {}).get("targets", {})
    return float(t.get("phi_star_deg", 360.0)), float(t.get("alpha_star_deg", 10.0))


@jit
def _values(t, x, D, ref, has_ref, phi_star, alpha_star, band):
    """Every metric, in :data:`METRICS` order, from ``t`` (m,), ``x`` (m, 6) = phi, alpha,
    beta, p, q, r (rad, rad/s), ``D`` (m, 3) deflections and ``ref`` (m, 2) phi_ref and
    alpha_ref (rad). One compiled pass: a sweep computes this for every run."""
    m = t.size
    k = 180.0 / np.pi
    out = np.full(len(_ORDER), np.nan)
    for j in range(4):  # |beta|, |p|, |q|, |r| peaks
        out[j] = k * np.max(np.abs(x[:, 2 + j]))
    for i in range(3):
        out[4 + i] = k * np.max(np.abs(D[:, i]))
    span = t[m - 1] - t[0]
    if has_ref:
        targets = (phi_star, alpha_star)
        for j in range(2):  # phi, alpha
            e = k * (x[:, j] - ref[:, j])
            out[7 + j] = abs(e[m - 1])
            sq = 0.0
            for i in range(m - 1):
                sq += 0.5 * (e[i] ** 2 + e[i + 1] ** 2) * (t[i + 1] - t[i])
            out[9 + j] = np.sqrt(sq / span) if span > 0 else 0.0
            out[11 + j] = np.max(np.abs(e))
            for i in range(m):
                if abs(k * x[i, j] - targets[j]) <= band:
                    out[13 + j] = t[i]
                    break
    effort, tv, worst = 0.0, 0.0, 0
    for i in range(m - 1):
        a = (D[i, 0] ** 2 + D[i, 1] ** 2 + D[i, 2] ** 2) * k * k
        b = (D[i + 1, 0] ** 2 + D[i + 1, 1] ** 2 + D[i + 1, 2] ** 2) * k * k
        effort += 0.5 * (a + b) * (t[i + 1] - t[i])
        for c in range(3):
            tv += k * abs(D[i + 1, c] - D[i, c])
    for c in range(3):  # sign changes of the nonzero increments: how often a surface reverses
        changes, last = 0, 0.0
        for i in range(m - 1):
            inc = D[i + 1, c] - D[i, c]
            if inc != 0.0:
                if last != 0.0 and np.sign(inc) != np.sign(last):
                    changes += 1
                last = inc
        worst = max(worst, changes)
    out[15], out[16] = effort, tv
    out[17] = worst / span if span > 0 else 0.0
    return out


_ORDER = tuple(METRICS)


def metrics(result: Result, phi_star_deg: float | None = None, alpha_star_deg: float | None = None) -> dict:
    """The :data:`METRICS` of ``result``. Targets default to the ones in its config."""
    s = result.signals
    has_ref = "phi_ref" in s
    if has_ref and (phi_star_deg is None or alpha_star_deg is None):
        targets = _targets(result)
        phi_star_deg = targets[0] if phi_star_deg is None else phi_star_deg
        alpha_star_deg = targets[1] if alpha_star_deg is None else alpha_star_deg
    t = np.ascontiguousarray(s["t"], dtype=float)
    x = np.column_stack([s[k] for k in ("phi", "alpha", "beta", "p", "q", "r")])
    D = np.column_stack([s["delta_a"], s["delta_r"], s["delta_e"]])
    ref = np.column_stack([s["phi_ref"], s["alpha_ref"]]) if has_ref else np.zeros((t.size, 2))
    values = _values(t, x, D, ref, has_ref, float(phi_star_deg or 0.0), float(alpha_star_deg or 0.0),
                     TARGET_BAND_DEG)
    return {k: float(v) for k, v in zip(_ORDER, values, strict=True)}
