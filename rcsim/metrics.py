"""Scalar metrics of a run, the numbers sweeps, campaigns and reports compare.

Every metric is in degrees, deg/s or seconds (the units of the name's suffix), computed from
a :class:`~rcsim.result.Result`'s stored signals only. Tracking metrics need a closed-loop run
(they are NaN for open loop). Integrals use the trapezoid rule on the stored samples.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import trapezoid

from .result import Result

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


def _sign_changes(v: np.ndarray) -> int:
    """Sign changes of the nonzero increments of ``v``: how often a surface reverses."""
    d = np.diff(v)
    d = d[d != 0.0]
    return int(np.sum(np.sign(d[1:]) != np.sign(d[:-1])))


def _first_time(t: np.ndarray, mask: np.ndarray) -> float:
    idx = np.flatnonzero(mask)
    return float(t[idx[0]]) if idx.size else math.nan


def metrics(result: Result, phi_star_deg: float | None = None, alpha_star_deg: float | None = None) -> dict:
    """The :data:`METRICS` of ``result``. Targets default to the ones in its config."""
    s = result.signals
    t = s["t"]
    deg = np.degrees
    out: dict[str, float] = {
        "beta_peak_abs_deg": float(np.max(np.abs(deg(s["beta"])))),
        "p_peak_abs_degps": float(np.max(np.abs(deg(s["p"])))),
        "q_peak_abs_degps": float(np.max(np.abs(deg(s["q"])))),
        "r_peak_abs_degps": float(np.max(np.abs(deg(s["r"])))),
    }
    D = deg(np.stack([s["delta_a"], s["delta_r"], s["delta_e"]], axis=1))
    for i, k in enumerate(("a", "r", "e")):
        out[f"delta_{k}_peak_abs_deg"] = float(np.max(np.abs(D[:, i])))
    if "phi_ref" in s:
        for k in ("phi", "alpha"):
            e = deg(s[k] - s[f"{k}_ref"])
            out[f"{k}_err_final_deg"] = float(abs(e[-1]))
            span = t[-1] - t[0]
            out[f"{k}_err_rms_deg"] = float(np.sqrt(trapezoid(e**2, t) / span)) if span > 0 else 0.0
            out[f"{k}_err_peak_deg"] = float(np.max(np.abs(e)))
        if phi_star_deg is None or alpha_star_deg is None:
            targets = _targets(result)
            phi_star_deg = targets[0] if phi_star_deg is None else phi_star_deg
            alpha_star_deg = targets[1] if alpha_star_deg is None else alpha_star_deg
        out["t_reach_phi_s"] = _first_time(t, np.abs(deg(s["phi"]) - phi_star_deg) <= TARGET_BAND_DEG)
        out["t_reach_alpha_s"] = _first_time(t, np.abs(deg(s["alpha"]) - alpha_star_deg) <= TARGET_BAND_DEG)
    else:
        for k in ("phi_err_final_deg", "alpha_err_final_deg", "phi_err_rms_deg", "alpha_err_rms_deg",
                  "phi_err_peak_deg", "alpha_err_peak_deg", "t_reach_phi_s", "t_reach_alpha_s"):
            out[k] = math.nan
    out["effort_deg2s"] = float(trapezoid(np.sum(D**2, axis=1), t))
    out["tv_delta_deg"] = float(np.sum(np.abs(np.diff(D, axis=0))))
    span = t[-1] - t[0]
    out["switch_rate_hz"] = max(_sign_changes(D[:, i]) for i in range(3)) / span if span > 0 else 0.0
    return {k: out[k] for k in METRICS}
