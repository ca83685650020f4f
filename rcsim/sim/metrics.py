"""Scalar metrics of a run, the numbers sweeps, campaigns and reports compare.

Every metric is in degrees, deg/s or seconds (the units of the name's suffix), computed from
a :class:`~rcsim.io.result.Result`'s stored signals only. Tracking metrics need a closed-loop run
(they are NaN for open loop). Integrals use the trapezoid rule on the stored samples.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ..io.result import Result
from ..model.layout import SURFACES, Role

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


def _values(t, S, has_ref, phi_star, alpha_star, band) -> np.ndarray:
    """Every metric, in :data:`METRICS` order, from ``t`` (m,) and the rows of ``S`` (11, m):
    phi, alpha, beta, p, q, r (rad, rad/s), the deflections delta_a, delta_r, delta_e (rad)
    and the references phi_ref, alpha_ref (rad; ignored unless ``has_ref``). A few passes
    over contiguous rows: a sweep computes this for every run."""
    k = 180.0 / np.pi
    out = np.full(len(_ORDER), np.nan)
    out[0:7] = k * np.max(np.abs(S[2:9]), axis=1)  # |beta|, |p|, |q|, |r|, |delta_i| peaks
    span = t[-1] - t[0]
    dt = np.diff(t)
    w = np.zeros_like(t)  # trapezoid weights: sum(w * f) = int f dt
    w[:-1] += 0.5 * dt
    w[1:] += 0.5 * dt
    if has_ref:
        e = k * (S[0:2] - S[9:11])  # phi, alpha tracking errors (deg)
        out[7:9] = np.abs(e[:, -1])
        out[9:11] = np.sqrt((e * e) @ w / span) if span > 0 else 0.0
        out[11:13] = np.max(np.abs(e), axis=1)
        for j, target in enumerate((phi_star, alpha_star)):
            inside = np.flatnonzero(np.abs(k * S[j] - target) <= band)
            if inside.size:
                out[13 + j] = t[inside[0]]
    D = S[6:9]
    out[15] = k * k * (np.sum(D * D, axis=0) @ w)
    inc = np.diff(D, axis=1)
    out[16] = k * np.sum(np.abs(inc))
    worst = 0
    for c in range(3):  # sign changes of the nonzero increments: how often a surface reverses
        nz = np.sign(inc[c][inc[c] != 0.0])
        worst = max(worst, int(np.count_nonzero(nz[1:] != nz[:-1])))
    out[17] = worst / span if span > 0 else 0.0
    return out


_ORDER = tuple(METRICS)


def metrics(result: Result, phi_star_deg: float | None = None, alpha_star_deg: float | None = None) -> dict:
    """The :data:`METRICS` of ``result``. Targets default to the ones in its config."""
    s = result.signals
    refs = [result.reference_of(n) for n in ("phi", "alpha")]
    has_ref = all(r is not None for r in refs)
    if has_ref and (phi_star_deg is None or alpha_star_deg is None):
        targets = _targets(result)
        phi_star_deg = targets[0] if phi_star_deg is None else phi_star_deg
        alpha_star_deg = targets[1] if alpha_star_deg is None else alpha_star_deg
    t = np.asarray(s["t"], dtype=float)
    columns = [s[k] for k in ("phi", "alpha", "beta", "p", "q", "r", *SURFACES)]
    columns += refs if has_ref else [s["phi"], s["alpha"]]  # placeholders, not read
    values = _values(t, np.vstack(columns), has_ref, float(phi_star_deg or 0.0),
                     float(alpha_star_deg or 0.0), TARGET_BAND_DEG)
    return {k: float(v) for k, v in zip(_ORDER, values, strict=True)}


# --- The reproduction report's measurements ------------------------------------------------
# Everything `rcsim reproduce` reads from a run, by name: the run summary (signed peaks and
# finals, :meth:`Result.summary`), the :data:`METRICS` above, and the quantities below. Pure
# functions of a stored result (and, for the elevator trim, of the aircraft it flew).

@dataclass(frozen=True)
class SettleBand:
    """A settling band, per channel: an absolute width (``deg``) or a ``fraction`` of the
    channel's step (its target minus its command's initial value: 360 deg for phi, alpha* -
    alpha0 for alpha). ``label`` names it in the report, ``source`` says where it comes from."""

    label: str
    source: str
    deg: float | None = None
    fraction: float | None = None

    def width_deg(self, step_deg: float) -> float:
        """The band's half-width (deg) for a channel whose step is ``step_deg``."""
        return float(self.deg) if self.deg is not None else float(self.fraction) * abs(step_deg)


SETTLE_BANDS: dict[str, SettleBand] = {
    "1deg": SettleBand(
        "1 deg", deg=TARGET_BAND_DEG,
        source="rcsim's time-to-target band (TARGET_BAND_DEG, issue 5's 'time to reach 1 deg'); not a "
               "textbook settling criterion"),
    "2pct": SettleBand(
        "2 % of the step", fraction=0.02,
        source="the common textbook settling time: the response reaches and stays within a band of a "
               "percentage of its final value, 'usually 2 % or 5 %' (Ogata, Modern Control Engineering, "
               "chapter on transient and steady-state response analyses, definitions of transient-response "
               "specifications); 2 % is the criterion of Ogata's four-time-constant settling time"),
    "5pct": SettleBand(
        "5 % of the step", fraction=0.05,
        source="the other common textbook criterion (Ogata, as for 2 %; three time constants)"),
}
"""The settling bands the report and the readings search know (``measurements(...,
settle_band=...)``; the search varies it: docs/readings.md)."""

SETTLE_BAND = "2pct"
"""The band the report adopts for the paper's "within 5 s" (Figs. 2 and 4). Decided, with this
reason, before the settling times under 2 % and 5 % were computed (the 1 deg result was known,
and the issue reported two 5 % times): the paper does not say what "within 5 s" means, and in a
control paper an unqualified settling time is the textbook one, a band of a percentage of the
step; of the two common percentages, 2 % is the one Ogata's settling-time rule uses and the
stricter. A relative band treats the 360 deg roll and the 8.5 deg angle-of-attack step alike,
which the former absolute 1 deg band (0.28 % of the one, 12 % of the other) does not. The 1 deg
and 5 % results are reported beside it."""

APPENDIX_HALF_UNIT = 0.05
"""Half a unit of the appendix's last printed digit: it prints w_a as 10^3 x [0.0022 ...], four
decimals inside the factor, so an entry prints as 0.0 when its magnitude is below 0.05."""

ESTIMATE_BOUND = (10.0, 1.0)
"""An estimate counts as bounded when finite and ``max |estimate| < 10 |true| + 1`` (a
generous envelope: the paper only says its Fig. 5/7 estimates stay bounded)."""

ESTIMATES: dict[str, str] = {
    "w_a10": "the paper's w_a10, entry s11*z_alpha of w_a (1/s)",
    "w_a13": "the paper's w_a13, entry s12*y_beta of w_a (1/s)",
    "u_s1": "u_s1, the off-diagonal entry of Us (-)",
    "w_norm": "the Euclidean norm of w_a (mixed units)",
}
"""The estimate traces of the paper's Figs. 5 and 7 (adaptive law only)."""

MEASUREMENTS: dict[str, str] = {
    "t_stop_s": "time the run stopped",
    "phi_final_deg": "phi at the end",
    "alpha_final_deg": "alpha at the end",
    "p_peak_degps": "p of largest magnitude (signed)",
    "q_peak_degps": "q of largest magnitude (signed)",
    "r_peak_degps": "r of largest magnitude (signed)",
    "delta_a_peak_deg": "delta_a of largest magnitude (signed)",
    "delta_r_peak_deg": "delta_r of largest magnitude (signed)",
    "delta_e_peak_deg": "delta_e of largest magnitude (signed)",
    **METRICS,
    "status": "how the run ended (completed, left_region, failed)",
    "completed": "whether the run completed",
    "flight_condition": "the flight condition's name (FC1, FC2, ...)",
    "band_deg": "the band of the time-to-target measurements (TARGET_BAND_DEG)",
    "beta_min_deg": "most negative beta",
    "t_beta_min_s": "when beta is most negative",
    "extrema_alpha": "number of local extrema of alpha",
    "extrema_beta": "number of local extrema of beta",
    "tv_over_peak_delta_a": "total variation of delta_a over its peak magnitude",
    "tv_over_peak_delta_r": "total variation of delta_r over its peak magnitude",
    "tv_over_peak_delta_e": "total variation of delta_e over its peak magnitude",
    # closed loop
    "phi_star_deg": "the roll target phi*",
    "alpha_star_deg": "the angle-of-attack target alpha*",
    "lambda_r": "the command generator's triple pole is at -lambda_r (1/s)",
    "settle_band": "the settling band of t_settle_s (SETTLE_BANDS; default SETTLE_BAND)",
    "settle_band_phi_deg": "its half-width for phi",
    "settle_band_alpha_deg": "its half-width for alpha",
    "t_settle_s": "time after which phi and alpha stay within the settling band of their targets",
    "t_settle_ref_s": "the same for the commands phi_ref and alpha_ref (the command generator alone)",
    **{f"settle_band_{k}": f"the name of the band {k} ({b.label})" for k, b in SETTLE_BANDS.items()},
    **{f"t_settle_{k}_s": f"t_settle_s with the band {b.label}" for k, b in SETTLE_BANDS.items()},
    **{f"t_settle_ref_{k}_s": f"t_settle_ref_s with the band {b.label}" for k, b in SETTLE_BANDS.items()},
    "err_persistence": "how much of the tracking error of phi and alpha persists: the larger of their "
                       "persistence() ratios (near 1: a steady-state error; small: the error decays)",
    "elevator_trim_deg": "quasi-static elevator for alpha*, -mbar_alpha (alpha* - alpha0) / mbar_de",
    "gamma": "the SDU design parameters (gamma1, gamma2, gamma3)",
    "gamma12_ratio": "gamma1 / gamma2",
    "u_s1_true": "the true u_s1 of the SDU factor Us",
    "w_a_largest": "the true w_a entry of largest magnitude",
    "w_a_largest_name": "the name of that entry",
    "w_a": "the true w_a, every entry (a list)",
    "w_a_names": "the names of its entries (a list)",
    "w_a_entries_printing_zero": "entries of the true w_a that print as 0.0 at the appendix's precision "
                                 f"(|x| < {APPENDIX_HALF_UNIT:g})",
    "minors": "the leading principal minors of the true B (a list)",
    "minor_abs_min": "the smallest magnitude among them",
    "n_lambda_hat": "number of adapted entries of lambda_hat (Step 1)",
    "n_w_a_hat": "number of adapted entries of w_a_hat (the adaptive law)",
    "n_adapted": "number of adapted parameters in all (lambda_hat, w_a_hat, u_s1_hat)",
    # adaptive law
    **{f"est_{k}_{part}": f"{what}: {desc}" for k, desc in ESTIMATES.items()
       for part, what in (("final", "final estimate"), ("true", "true value"),
                          ("range", "range (max - min) of the estimate"),
                          ("bounded", "estimate bounded (ESTIMATE_BOUND)"))},
}
"""Every measurement :func:`measurements` can return, name -> description. Closed-loop,
analysis and estimate entries are present only for runs that have them."""


def settle_time(t: np.ndarray, err: np.ndarray, band: float = TARGET_BAND_DEG) -> float:
    """First time after which ``|err| <= band`` for the rest of the run (``t[0]`` if always,
    NaN if the last sample is outside)."""
    outside = np.flatnonzero(np.abs(err) > band)
    if outside.size == 0:
        return float(t[0])
    return float(t[outside[-1] + 1]) if outside[-1] + 1 < t.size else float("nan")


def settling(t: np.ndarray, signals, targets_deg: tuple[float, float],
             band: SettleBand) -> tuple[tuple[float, float], float, float]:
    """Settling of phi and alpha (``signals`` maps ``phi``, ``alpha`` and their references
    ``phi_ref``, ``alpha_ref`` to arrays, rad) on their targets (deg) within ``band``: the two
    half-widths (deg), the time after which both stay within them, and the same for the commands
    alone (NaN: not settled by the end)."""
    widths, response, command = [], [], []
    for channel, target in zip(("phi", "alpha"), targets_deg, strict=True):
        ref = np.degrees(signals[f"{channel}_ref"])
        w = band.width_deg(target - ref[0])
        widths.append(float(w))
        response.append(settle_time(t, np.degrees(signals[channel]) - target, w))
        command.append(settle_time(t, ref - target, w))
    return (widths[0], widths[1]), float(np.max(response)), float(np.max(command))


def persistence(t: np.ndarray, err: np.ndarray, window_s: float = 1.0, lag_s: float = 2.0) -> float:
    """How much of an error is left: its RMS over the last ``window_s`` of the run over its RMS
    over the ``window_s`` that ends ``lag_s`` earlier. Near 1 (or above) for an error that
    persists, a steady-state error; small for one that decays (an error decaying with time
    constant tau gives about exp(-lag_s / tau)). NaN if the run is too short or the earlier RMS is 0."""
    end = t[-1]
    last = (t > end - window_s) & (t <= end)
    before = (t > end - lag_s - window_s) & (t <= end - lag_s)
    if t[0] > end - lag_s - window_s or not last.any() or not before.any():
        return float("nan")
    earlier = float(np.sqrt(np.mean(err[before] ** 2)))
    return float(np.sqrt(np.mean(err[last] ** 2)) / earlier) if earlier > 0 else float("nan")


def extrema_count(v: np.ndarray, flat: float = 1e-12) -> int:
    """Local extrema of a sampled signal: sign changes of its increments, ignoring increments
    of magnitude ``<= flat`` (a constant stretch is not an extremum)."""
    d = np.diff(v)
    d = d[np.abs(d) > flat]
    return int(np.sum(np.sign(d[1:]) != np.sign(d[:-1])))


def tv_over_peak(v: np.ndarray) -> float:
    """Total variation over peak magnitude: 2 for one excursion out and back, large when the
    signal chatters (0 for a signal that is zero throughout)."""
    peak = float(np.max(np.abs(v)))
    return float(np.sum(np.abs(np.diff(v))) / peak) if peak > 0 else 0.0


def signal_at_deg(result: Result, signal: str, t_s: float) -> float:
    """``signal`` (rad or rad/s) at ``t_s``, linearly interpolated, in deg or deg/s."""
    return float(np.interp(t_s, result.signals["t"], np.degrees(result.signals[signal])))


def quasi_static_elevator_deg(mbar_alpha: float, mbar_de: float, alpha0: float, alpha: float) -> float:
    """The elevator that holds ``alpha`` (rad) against the pitch stiffness alone:
    ``-mbar_alpha (alpha - alpha0) / mbar_de`` (deg), from the q-equation of Eq. (1) with every
    rate zero."""
    return float(np.degrees(-mbar_alpha * (alpha - alpha0) / mbar_de))


ESTIMATE_COLUMNS = {"w_a10": "s11*z_alpha", "w_a13": "s12*y_beta", "u_s1": "u_s1_hat",
                    "w_norm": "s11*z_alpha"}
"""The estimate column each of :data:`ESTIMATES` reads (``w_norm``: the norm of the estimate
signal that has that column)."""


def _estimate(result: Result, column: str) -> tuple[str, int] | None:
    """The estimate signal with the column ``column`` and the column's index, or None."""
    for spec in result.with_role(Role.ESTIMATE):
        if column in spec.entries:
            return spec.name, spec.entries.index(column)
    return None


class EstimateTrace(NamedTuple):
    """An estimate over the output samples and the value it estimates (:func:`estimate_trace`)."""

    trace: np.ndarray
    true: float


def estimate_trace(result: Result, name: str) -> EstimateTrace:
    """The estimate trace of :data:`ESTIMATES` ``name`` and its true value (adaptive law)."""
    found = _estimate(result, ESTIMATE_COLUMNS[name])
    if found is None:
        raise KeyError(name)
    signal, i = found
    v, true = np.asarray(result.signals[signal]), np.atleast_1d(result.true_values[signal])
    if name == "w_norm":
        return EstimateTrace(np.linalg.norm(v.reshape(len(v), result.specs[signal].size), axis=1),
                             float(np.linalg.norm(true)))
    return EstimateTrace(v if v.ndim == 1 else v[:, i], float(true[i]))


def estimate_summary(estimate: np.ndarray, true: float) -> dict[str, float | bool]:
    """Final value, true value, range and boundedness (:data:`ESTIMATE_BOUND`) of a trace."""
    factor, offset = ESTIMATE_BOUND
    finite = bool(np.all(np.isfinite(estimate)))
    return {"final": float(estimate[-1]), "true": float(true), "range": float(np.ptp(estimate)),
            "bounded": finite and float(np.max(np.abs(estimate))) < factor * abs(true) + offset}


def _config_value(result: Result, dotted: str, default):
    """A value of the run's resolved config, by dotted key."""
    node = result.config
    if node is not None:
        for part in dotted.split("."):
            node = getattr(node, part, None)
        return default if node is None else node
    import yaml

    node = yaml.safe_load(result.config_yaml) or {}
    for part in dotted.split("."):
        node = node.get(part) if isinstance(node, dict) else None
    return default if node is None else node


def _aircraft_of(result: Result):
    from ..io.config import validate_config
    from .case import build_case

    cfg = result.config
    if cfg is None:
        import yaml

        cfg = validate_config(yaml.safe_load(result.config_yaml), f"{result.name} (stored config)")
    return build_case(cfg, result.name).aircraft


def measurements(result: Result, aircraft=None, settle_band: str = SETTLE_BAND) -> dict:
    """Every applicable :data:`MEASUREMENTS` entry of ``result`` (numbers, bools, names;
    ``gamma`` a list). ``aircraft``: the :class:`~rcsim.model.aircraft.Aircraft` the run flew,
    for the elevator trim (rebuilt from the stored config if not given); ``settle_band``: a key
    of :data:`SETTLE_BANDS`, the band of ``t_settle_s`` and ``t_settle_ref_s``."""
    if settle_band not in SETTLE_BANDS:
        raise ValueError(f"unknown settling band {settle_band!r} (known: {', '.join(SETTLE_BANDS)})")
    m: dict = {**result.summary(), **metrics(result)}
    s, a = result.signals, result.attrs
    t, deg = s["t"], np.degrees
    m["status"] = result.status.value
    m["completed"] = result.success
    m["flight_condition"] = str(a.get("flight_condition", ""))
    m["band_deg"] = TARGET_BAND_DEG
    k = int(np.argmin(s["beta"]))
    m["beta_min_deg"], m["t_beta_min_s"] = float(deg(s["beta"][k])), float(t[k])
    m["extrema_alpha"], m["extrema_beta"] = extrema_count(s["alpha"]), extrema_count(s["beta"])
    for surface in ("delta_a", "delta_r", "delta_e"):
        m[f"tv_over_peak_{surface}"] = tv_over_peak(s[surface])
    phi_ref = result.reference_of("phi")
    if phi_ref is not None:
        phi_star, alpha_star = _targets(result)
        m["phi_star_deg"], m["alpha_star_deg"] = phi_star, alpha_star
        m["lambda_r"] = float(_config_value(result, "targets.lambda_r", float("nan")))
        channels = {"phi": s["phi"], "alpha": s["alpha"], "phi_ref": phi_ref,
                    "alpha_ref": result.reference_of("alpha")}
        for key, band in SETTLE_BANDS.items():
            m[f"settle_band_{key}"] = band.label
            widths, m[f"t_settle_{key}_s"], m[f"t_settle_ref_{key}_s"] = settling(
                t, channels, (phi_star, alpha_star), band)
            if key == settle_band:
                m["settle_band"] = band.label
                m["settle_band_phi_deg"], m["settle_band_alpha_deg"] = widths
                m["t_settle_s"], m["t_settle_ref_s"] = m[f"t_settle_{key}_s"], m[f"t_settle_ref_{key}_s"]
        m["err_persistence"] = float(np.max([persistence(t, channels[k] - channels[f"{k}_ref"])
                                             for k in ("phi", "alpha")]))
        c = (aircraft or _aircraft_of(result)).coefficients
        m["elevator_trim_deg"] = quasi_static_elevator_deg(c.mbar_alpha, c.mbar_de, c.alpha0,
                                                           np.radians(alpha_star))
    if "gamma" in a:
        gamma = [float(g) for g in np.asarray(a["gamma"])]
        m["gamma"], m["gamma12_ratio"] = gamma, gamma[0] / gamma[1]
    if "w_a_true" in a:
        from ..model.regressor import W_A_NAMES

        w = np.asarray(a["w_a_true"])
        i = int(np.argmax(np.abs(w)))
        m["u_s1_true"] = float(a["u_s1_true"])
        m["w_a_largest"], m["w_a_largest_name"] = float(w[i]), W_A_NAMES[i]
        m["w_a"], m["w_a_names"] = [float(v) for v in w], list(W_A_NAMES)
        m["w_a_entries_printing_zero"] = int(np.sum(np.abs(w) < APPENDIX_HALF_UNIT))
    if "minors" in a:
        minors = [float(v) for v in np.asarray(a["minors"])]
        m["minors"], m["minor_abs_min"] = minors, float(np.min(np.abs(minors)))
    estimates = result.with_role(Role.ESTIMATE)
    if estimates:
        m["n_adapted"] = sum(e.size for e in estimates)
        for key, column in (("n_lambda_hat", "z_alpha_hat"), ("n_w_a_hat", ESTIMATE_COLUMNS["w_a10"])):
            found = _estimate(result, column)
            if found is not None:
                m[key] = result.specs[found[0]].size
    if _estimate(result, ESTIMATE_COLUMNS["w_a10"]) is not None:
        for name in ESTIMATES:
            for part, v in estimate_summary(*estimate_trace(result, name)).items():
                m[f"est_{name}_{part}"] = v
    return m

