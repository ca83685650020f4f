"""``rcsim reproduce``: every case of the paper (SPEC 10), its figures and the report.

The cases are the shipped configs (``configs/``) plus overrides for the sensitivity statements
and the gamma readings. Each reported quantity of the paper has a :class:`~rcsim.experiments.report.Spec`
in :data:`SPECS` saying which case measures it and how it is judged.

``--check`` compares the key figures of every case with ``rcsim/data/expected.json`` (what
rcsim produced when the cases were last verified, with tolerances); a drift fails loudly.
Updating that file is a deliberate act: ``rcsim reproduce --update-expected``.
"""

from __future__ import annotations

import datetime as _dt
import json
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from ..analysis.fig1 import reproduce_addendum as fig1_rolls_note
from ..api import load_case
from ..base.errors import InputError
from ..io.config import load_config, packaged_configs_dir
from ..io.result import Result, Status
from ..io.store import atomic_write, git_commit, rcsim_version, write_result
from ..model.regressor import S11_Z_ALPHA, S12_Y_BETA, W_A_NAMES
from ..plotting.runs import ESTIMATES, RESPONSE, figure, save
from ..sim.metrics import metrics
from ..sim.simulate import simulate
from .report import (
    ABOUT,
    APPENDIX,
    BETA_MIN,
    BOUND,
    CLAIM,
    DEFLECTION,
    INPUT,
    RATE,
    TIME_BOUND,
    Report,
    Spec,
    build_row,
    build_rows,
    load_paper,
    value_of,
)

PRINTED, GAMMA2_1, APPENDIX_READING = (1.0, 100.0, 0.2), (1.0, 1.0, 0.2), (100.0, 1.0, 0.2)


@dataclass(frozen=True)
class CaseDef:
    """A reproduction case: a shipped config and dotted-key overrides."""

    config: str
    overrides: Mapping[str, Any]
    title: str


CASES: dict[str, CaseDef] = {
    "fig1": CaseDef("fc1_open_loop.yaml", {}, "Fig. 1: open loop, FC1"),
    "fig2": CaseDef("fc1_avsc.yaml", {}, "Fig. 2: adaptive VSC, FC1"),
    "fig2_design": CaseDef("fc1_avsc.yaml", {"plant": "design"}, "Fig. 2 law on the design model"),
    "fig3": CaseDef("fc2_avsc.yaml", {}, "Fig. 3: adaptive VSC, FC2 (approximate data)"),
    "fig4": CaseDef("fc1_adaptive.yaml", {}, "Fig. 4: adaptive law, FC1, printed gamma (1, 100, 0.2)"),
    "fig4_gamma2_1": CaseDef("fc1_adaptive_gamma2_1.yaml", {},
                             "Fig. 4: adaptive law, FC1, gamma2 = 1.00 reading"),
    "fig4_appendix": CaseDef("fc1_adaptive.yaml", {"controller.gamma": list(APPENDIX_READING)},
                             "Fig. 4: adaptive law, FC1, gamma (100, 1, 0.2) (appendix-consistent)"),
    "fig6": CaseDef("fc2_adaptive.yaml", {}, "Fig. 6: adaptive law, FC2, printed gamma"),
    "fig6_gamma2_1": CaseDef("fc2_adaptive_gamma2_1.yaml", {}, "Fig. 6: adaptive law, FC2, gamma2 = 1.00"),
    "sens_avsc_gamma50": CaseDef("fc1_avsc.yaml", {"controller.gamma": [50.0, 50.0, 50.0]},
                                 "AVSC, FC1, gamma = (50, 50, 50)"),
    "sens_adaptive_100_100_1": CaseDef("fc1_adaptive.yaml", {"controller.gamma": [100.0, 100.0, 1.0]},
                                       "adaptive, FC1, gamma = (100, 100, 1)"),
    "sens_adaptive_gamma3_50": CaseDef("fc1_adaptive.yaml", {"controller.gamma": [1.0, 100.0, 50.0]},
                                       "adaptive, FC1, gamma = (1, 100, 50)"),
    "sens_adaptive_gamma3_50_gamma2_1": CaseDef(
        "fc1_adaptive_gamma2_1.yaml", {"controller.gamma": [1.0, 1.0, 50.0]},
        "adaptive, FC1, gamma = (1, 1, 50)"),
}

FIGURES: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "fig1": (("fig1",), ("angles",)),
    "fig2": (("fig2",), RESPONSE),
    "fig3": (("fig3",), RESPONSE),
    "fig4": (("fig4", "fig4_gamma2_1"), RESPONSE),
    "fig5": (("fig4", "fig4_gamma2_1"), ESTIMATES),
    "fig6": (("fig6", "fig6_gamma2_1"), RESPONSE),
    "fig7": (("fig6", "fig6_gamma2_1"), ESTIMATES),
}
"""Figure -> (cases overlaid, panels). Figs. 4-7 overlay the printed and gamma2 = 1 readings."""


def _extrema(v: np.ndarray) -> int:
    d = np.diff(v)
    d = d[np.abs(d) > 1e-12]
    return int(np.sum(np.sign(d[1:]) != np.sign(d[:-1])))


def _settle_time(t: np.ndarray, err_deg: np.ndarray, band: float = 1.0) -> float:
    """First time after which ``|err| <= band`` for the rest of the run (NaN if never)."""
    outside = np.flatnonzero(np.abs(err_deg) > band)
    if outside.size == 0:
        return float(t[0])
    return float(t[outside[-1] + 1]) if outside[-1] + 1 < t.size else math.nan


def measure(result: Result) -> dict[str, Any]:
    """Everything the report reads from one case."""
    m: dict[str, Any] = {**result.summary(), **metrics(result)}
    s = result.signals
    deg = np.degrees
    m["status"] = result.status.value
    m["beta_min_deg"] = float(np.min(deg(s["beta"])))
    m["t_beta_min_s"] = float(s["t"][np.argmin(s["beta"])])
    m["extrema_alpha"], m["extrema_beta"] = _extrema(s["alpha"]), _extrema(s["beta"])
    for k in ("delta_a", "delta_r", "delta_e"):
        peak = np.max(np.abs(s[k]))
        m[f"tv_over_peak_{k}"] = float(np.sum(np.abs(np.diff(s[k]))) / peak) if peak > 0 else 0.0
    if "phi_ref" in s:
        cfg_targets = load_targets(result)
        m["t_settle_s"] = max(_settle_time(s["t"], deg(s["phi"]) - cfg_targets[0]),
                              _settle_time(s["t"], deg(s["alpha"]) - cfg_targets[1]))
        m["phi_at_5s_deg"] = float(np.interp(5.0, s["t"], deg(s["phi"])))
    if "w_a_true" in result.attrs:
        w = np.asarray(result.attrs["w_a_true"])
        m["u_s1_true"] = float(result.attrs["u_s1_true"])
        m["w_a_largest"] = float(w[np.argmax(np.abs(w))])
        m["w_a_largest_name"] = W_A_NAMES[int(np.argmax(np.abs(w)))]
        m["gamma"] = [float(g) for g in np.asarray(result.attrs["gamma"])]
    if "w_a_hat" in s:
        w_true = np.asarray(result.attrs["w_a_true"])
        est = {"w_a10": (s["w_a_hat"][:, S11_Z_ALPHA], w_true[S11_Z_ALPHA]),
               "w_a13": (s["w_a_hat"][:, S12_Y_BETA], w_true[S12_Y_BETA]),
               "u_s1": (s["u_s1_hat"], float(result.attrs["u_s1_true"])),
               "norm of w_a": (np.linalg.norm(s["w_a_hat"], axis=1), float(np.linalg.norm(w_true)))}
        for name, (e, true) in est.items():
            bounded = bool(np.all(np.isfinite(e)) and np.max(np.abs(e)) < 10 * abs(true) + 1)
            m[f"est_{name}"] = {"final": float(e[-1]), "true": float(true), "range": float(np.ptp(e)),
                                "bounded": bounded}
    return m


def load_targets(result: Result) -> tuple[float, float]:
    import yaml

    t = (yaml.safe_load(result.config_yaml) or {}).get("targets", {})
    return float(t.get("phi_star_deg", 360.0)), float(t.get("alpha_star_deg", 10.0))


# --- what each reported quantity is measured by -------------------------------------------

def _claim_coupled(m):
    ok = m["beta_peak_abs_deg"] > 5.0 and m["extrema_alpha"] >= 4 and m["extrema_beta"] >= 4
    return ok, (f"peak abs(beta) {m['beta_peak_abs_deg']:.1f} deg; {m['extrema_alpha']} extrema of alpha, "
                f"{m['extrema_beta']} of beta in 10 s")


def _claim_divergence(m):
    ok = m["beta_min_deg"] < -5.0 and m["t_beta_min_s"] < 3.0
    return ok, f"beta falls to {m['beta_min_deg']:.1f} deg at t = {m['t_beta_min_s']:.2f} s"


def _claim_smooth(m):
    tv = [m[f"tv_over_peak_{k}"] for k in ("delta_a", "delta_r", "delta_e")]
    ok = m["status"] == "completed" and max(tv) <= 4.0 and m["phi_err_final_deg"] < 1.0
    return ok, (f"{m['status']}; total variation / peak of delta = {tv[0]:.1f}, {tv[1]:.1f}, {tv[2]:.1f} "
                "(no chattering if <= 4)")


def _claim_panel(name):
    def claim(m):
        e = m[f"est_{name}"]
        return (e["bounded"] and e["range"] > 0,
                f"drawn; final {e['final']:.4g} (true {e['true']:.4g}), bounded and time-varying")
    return claim


def _claim_alpha_poor(m):
    return m["alpha_err_peak_deg"] > 1.0, f"peak abs(alpha - alpha_ref) = {m['alpha_err_peak_deg']:.2f} deg"


SETTLE_NOTE = ("rcsim: time after which phi and alpha stay within 1 deg of 360 and 10 deg; the command "
               "generator alone needs 6.7 s to bring phi_r within 1 deg of 360 deg")
Q_NOTE = "FC2 data approximate (derived from FC1)"


def _fig_specs(key: str, case: str, qualitative: bool = False) -> list[Spec]:
    note = Q_NOTE if qualitative else ""
    return [Spec(f"{key}.delta_peak_deg.{k}", case, DEFLECTION, value_of(f"delta_{k}_peak_deg"), note,
                 qualitative) for k in ("a", "r", "e")]


def _response_specs(key: str, case: str) -> list[Spec]:
    return [
        Spec(f"{key}.settle_within_s", case, TIME_BOUND, value_of("t_settle_s"), SETTLE_NOTE),
        Spec(f"{key}.beta_peak_abs_max_deg", case, BOUND, value_of("beta_peak_abs_deg")),
        *_fig_specs(key, case),
        *[Spec(f"{key}.rate_peak_degps.{k}", case, RATE, value_of(f"{k}_peak_degps"))
          for k in ("p", "q", "r")],
    ]


def _panel_specs(key: str, case: str, qualitative: bool = False) -> list[Spec]:
    names = ("w_a10", "w_a13", "u_s1", "norm of w_a")
    note = Q_NOTE if qualitative else ""
    return [Spec(f"{key}.panels.{i}", case, CLAIM, _claim_panel(n), note, qualitative)
            for i, n in enumerate(names)]


SPECS: list[Spec] = [
    Spec("fig1_open_loop_fc1.inputs.delta_a_deg", "fig1", INPUT, value_of("delta_a_peak_deg")),
    Spec("fig1_open_loop_fc1.inputs.delta_r_deg", "fig1", INPUT, value_of("delta_r_peak_deg")),
    Spec("fig1_open_loop_fc1.inputs.delta_e_deg", "fig1", INPUT, value_of("delta_e_peak_deg")),
    Spec("fig1_open_loop_fc1.claims.0", "fig1", CLAIM, _claim_coupled),
    Spec("fig1_open_loop_fc1.claims.1", "fig1", CLAIM, _claim_divergence,
         "'rapid divergence' read as beta below -5 deg within 3 s; the -20 deg is judged in beta_min_deg"),
    Spec("fig1_open_loop_fc1.beta_min_deg", "fig1", BETA_MIN, value_of("beta_min_deg"),
         "rcsim's sideslip peaks once at about -12.7 deg and stays oscillatory; same inputs and FC1 data"),
    *_response_specs("fig2_avsc_fc1", "fig2"),
    *_fig_specs("fig3_avsc_fc2", "fig3", qualitative=True),
    Spec("fig3_avsc_fc2.claims.0", "fig3", CLAIM, _claim_smooth, Q_NOTE, True),
    *_response_specs("fig4_adaptive_fc1", "fig4"),
    *_panel_specs("fig5_adaptive_fc1_estimates", "fig4"),
    *_fig_specs("fig6_adaptive_fc2", "fig6", qualitative=True),
    Spec("fig6_adaptive_fc2.claims.0", "fig6", CLAIM, _claim_smooth, Q_NOTE, True),
    *_panel_specs("fig7_adaptive_fc2_estimates", "fig6", qualitative=True),
    Spec("sensitivity.avsc_gamma_50_50_50.beta_peak_abs_deg", "sens_avsc_gamma50", ABOUT,
         value_of("beta_peak_abs_deg"), "paper: 'about 1 deg'"),
    Spec("sensitivity.adaptive_gamma_100_100_1.beta_peak_abs_deg", "sens_adaptive_100_100_1", ABOUT,
         value_of("beta_peak_abs_deg"), "paper: 'about 0.7 deg'"),
    Spec("sensitivity.adaptive_gamma3_50.note", "sens_adaptive_gamma3_50", CLAIM, _claim_alpha_poor,
         "printed gamma1, gamma2 with gamma3 = 50; 'poorly' read as a peak error above 1 deg"),
    Spec("appendix_fc1.u_s1", "fig4", APPENDIX, value_of("u_s1_true"),
         "printed gamma (1, 100, 0.2); gamma (100, 1, 0.2) gives 0.16650 (see the gamma2 section)"),
    Spec("appendix_fc1.w_a_largest_entry", "fig4", APPENDIX, value_of("w_a_largest"),
         "printed gamma; gamma (100, 1, 0.2) gives s11*l_betaalpha = -1493.4 (see the gamma2 section)"),
]

READINGS = (("printed (1, 100, 0.2)", "fig4"), ("gamma2 = 1.00: (1, 1, 0.2)", "fig4_gamma2_1"),
            ("gamma1/gamma2 = 100: (100, 1, 0.2)", "fig4_appendix"))

KEY_FIGURES = ("phi_final_deg", "alpha_final_deg", "beta_peak_abs_deg", "p_peak_degps", "q_peak_degps",
               "r_peak_degps", "delta_a_peak_deg", "delta_r_peak_deg", "delta_e_peak_deg",
               "phi_err_peak_deg", "alpha_err_peak_deg")
EXPECTED_RTOL, EXPECTED_ATOL = 1e-4, 1e-5
"""Drift tolerance of --check: |now - expected| <= atol + rtol |expected| (deg, deg/s).
Far below any scientific change, far above rounding differences between machines."""


def default_configs_dir() -> Path:
    """The paper's configs as packaged with rcsim (``rcsim/data/configs``; the repository's
    ``configs/`` is a link to it), so ``rcsim reproduce`` runs from any directory."""
    return packaged_configs_dir()


def expected_path() -> Path:
    return Path(str(resources.files("rcsim").joinpath("data", "expected.json")))


def run_cases(configs_dir: Path, out_dir: Path, progress: Callable[[str], None] | None = None,
              force: bool = False) -> dict[str, Result]:
    """Validate every case up front, then run and store them (``out_dir/results/<case>.h5``)."""
    cases = {}
    for name, cd in CASES.items():
        path = configs_dir / cd.config
        cfg = load_config(path)
        if cd.overrides:
            cfg = cfg.with_updates(dict(cd.overrides), str(path))
        cfg = cfg.model_copy(update={"name": name})
        cases[name] = load_case(cfg, str(path))
    results = {}
    for name, case in cases.items():
        if progress:
            progress(name)
        results[name] = simulate(case)
        write_result(results[name], out_dir / "results" / f"{name}.h5", force=force)
    return results


def make_figures(results: Mapping[str, Result], out_dir: Path) -> list[Path]:
    """fig1.png ... fig7.png from the stored results."""
    out = []
    for fig, (case_names, panels) in FIGURES.items():
        rs = [results[c] for c in case_names]
        title = " / ".join(CASES[c].title for c in case_names)
        out.append(save(figure(rs, panels, title=title), out_dir / f"{fig}.png"))
    return out


def gamma_readings(measured: Mapping[str, Mapping[str, Any]], paper: Mapping[str, Any]) -> tuple[list, str]:
    fig4 = [s for s in SPECS if s.path.startswith("fig4_adaptive_fc1.")]
    rows = []
    for label, case in READINGS:
        m = measured[case]
        verdicts = [build_row(Spec(s.path, case, s.tolerance, s.measure), paper, measured).verdict
                    for s in fig4]
        matches = verdicts.count("matches")
        rows.append({"reading": label, "case": case, "gamma": m["gamma"],
                     **{k: m[k] for k in ("beta_peak_abs_deg", "delta_a_peak_deg", "delta_r_peak_deg",
                                          "delta_e_peak_deg", "p_peak_degps", "u_s1_true", "w_a_largest",
                                          "w_a_largest_name")},
                     "u_s1": m["u_s1_true"], "fig4_matches": f"{matches} of {len(fig4)}"})
    best = max(rows[:2], key=lambda r: int(r["fig4_matches"].split()[0]))
    other = rows[1] if best is rows[0] else rows[0]
    text = (f"The figures support the {best['reading']} reading: it matches {best['fig4_matches']} of the "
            f"Fig. 4 quantities (peak abs(beta) {best['beta_peak_abs_deg']:.3g} deg against the paper's "
            f"< 0.08 deg), the {other['reading']} reading {other['fig4_matches']} (peak abs(beta) "
            f"{other['beta_peak_abs_deg']:.3g} deg). Neither reproduces the appendix: its u_s1 = 0.1665 "
            f"and largest entry -1493.4 (s11*l_betaalpha) need gamma1/gamma2 = 100, i.e. gamma = "
            f"(100, 1, 0.2), which gives u_s1 = {rows[2]['u_s1']:.5f} and {rows[2]['w_a_largest']:.1f} but "
            f"a response unlike Fig. 4 (peak delta_a {rows[2]['delta_a_peak_deg']:.0f} deg; "
            f"{rows[2]['fig4_matches']} Fig. 4 quantities match): the appendix and the figures were "
            f"evidently not computed with the same gamma.")
    return rows, text


def provenance(results: Mapping[str, Result]) -> dict[str, str]:
    out = {}
    for case in ("fig2", "fig3"):
        a = results[case].attrs
        out[str(a["flight_condition_label"])] = str(a["provenance"])
    return out


def notes(measured: Mapping[str, Mapping[str, Any]], results: Mapping[str, Result]) -> list[str]:
    """Why rcsim and the paper differ where they do, with rcsim's numbers."""
    m = measured
    c1 = results["fig2"].attrs
    fc = {k: results[k].attrs.get("flight_condition") for k in ("fig2", "fig3")}
    from ..model.aircraft import flight_condition

    def trim_de(name: str) -> float:
        c = flight_condition(name).coefficients
        return float(np.degrees(-c.mbar_alpha * (np.radians(10.0) - c.alpha0) / c.mbar_de))

    return [
        f"Fig. 2/4 settling: the paper's 'within 5 s' cannot hold for a 1 deg band: the command filter "
        f"(triple pole at -1.5) itself brings phi_r within 1 deg of 360 deg only at 6.7 s, and rcsim's phi "
        f"tracks phi_r within {m['fig2']['phi_err_peak_deg']:.3f} deg throughout (Fig. 2); at t = 5 s "
        f"phi = {m['fig2']['phi_at_5s_deg']:.1f} deg.",
        f"Fig. 2 peak abs(beta): rcsim {m['fig2']['beta_peak_abs_deg']:.4f} deg on the full model against "
        f"the paper's bound 0.005 deg. On the design model (no y_da, z_de, no dalpha-dependence of G2) the "
        f"same law gives {m['fig2_design']['beta_peak_abs_deg']:.4f} deg, within the bound: the terms the "
        f"design neglects, which the paper also simulates, add the rest.",
        f"Fig. 3/6 ({fc['fig3']}): rcsim's FC2 is FC1 scaled by dynamic pressure, which keeps the ratio "
        f"mbar_alpha/mbar_de; the quasi-static elevator trim -mbar_alpha*dalpha/mbar_de for alpha = 10 deg "
        f"is {trim_de('fc1'):.2f} deg at FC1 and {trim_de('fc2'):.2f} deg at rcsim's FC2, so rcsim's "
        f"peak delta_e stays near -7.3 deg, while the paper's -3.5 deg implies about half that ratio at "
        f"M = 0.7, sea level. Qualitative comparison only.",
        f"Fig. 1: the stated inputs with the public FC1 data ({c1.get('flight_condition')}) give a sideslip "
        f"excursion to {m['fig1']['beta_min_deg']:.1f} deg at t = {m['fig1']['t_beta_min_s']:.2f} s, not "
        f"-20 deg; the coupled, oscillatory character is reproduced. The paper's FC1 table may differ "
        f"from the public one (SPEC 3).",
    ]


def reproduce(out_dir: Path, configs_dir: Path | None = None, progress: Callable[[str], None] | None = None,
              force: bool = False) -> tuple[Report, dict[str, Result], dict[str, dict]]:
    """Run every case, write results, figures, report.md and report.json into ``out_dir``."""
    out_dir = Path(out_dir)
    if (out_dir / "report.json").exists() and not force:
        raise InputError(out_dir, None, "already holds a reproduction; pass --force to overwrite it")
    results = run_cases(configs_dir or default_configs_dir(), out_dir, progress, force=True)
    measured = {name: measure(r) for name, r in results.items()}
    paper = load_paper()
    rows = build_rows(SPECS, paper, measured)
    readings, verdict = gamma_readings(measured, paper)
    report = Report(
        rows=rows, provenance=provenance(results), readings=readings, reading_verdict=verdict,
        cases={k: {kk: v for kk, v in m.items() if not kk.startswith("est_")} for k, m in measured.items()},
        meta={"rcsim_version": rcsim_version(), "git_commit": git_commit() or "unknown",
              "created": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
              "cases": ", ".join(f"{k} ({v.status.value})" for k, v in results.items())},
        notes=[*notes(measured, results), fig1_rolls_note(results["fig1"], out_dir)],  # + fig1_rolls.png
    )
    make_figures(results, out_dir)
    atomic_write(out_dir / "report.md", lambda p: p.write_text(report.to_markdown()), force=True)
    atomic_write(out_dir / "report.json", lambda p: p.write_text(report.to_json()), force=True)
    return report, results, measured


def key_figures(measured: Mapping[str, Mapping[str, Any]]) -> dict[str, dict[str, float]]:
    return {case: {k: float(m[k]) for k in KEY_FIGURES if k in m and math.isfinite(m[k])}
            for case, m in measured.items()}


def check_expected(measured: Mapping[str, Mapping[str, Any]], path: Path) -> list[str]:
    """Drifts of the key figures from the expected file, as one line each (empty: no drift)."""
    try:
        expected = json.loads(Path(path).read_text())
    except FileNotFoundError:
        raise InputError(path, None, "expected-values file not found") from None
    except json.JSONDecodeError as exc:
        raise InputError(path, None, f"malformed JSON: {exc.msg}") from None
    rtol, atol = expected.get("rtol", EXPECTED_RTOL), expected.get("atol", EXPECTED_ATOL)
    now = key_figures(measured)
    drifts = []
    for case, figs in expected.get("cases", {}).items():
        if case not in now:
            drifts.append(f"{case}: case missing from this reproduction")
            continue
        for k, v in figs.items():
            got = now[case].get(k)
            if got is None or not abs(got - v) <= atol + rtol * abs(v):
                drifts.append(f"{case}.{k}: expected {v:.6g}, got {got if got is None else f'{got:.6g}'}")
    for case in sorted(set(now) - set(expected.get("cases", {}))):
        drifts.append(f"{case}: no expected values (run --update-expected after review)")
    return drifts


def write_expected(measured: Mapping[str, Mapping[str, Any]], path: Path) -> Path:
    data = {"rtol": EXPECTED_RTOL, "atol": EXPECTED_ATOL, "rcsim_version": rcsim_version(),
            "git_commit": git_commit() or "unknown",
            "updated": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
            "cases": key_figures(measured)}
    return atomic_write(path, lambda p: p.write_text(json.dumps(data, indent=1) + "\n"), force=True)


__all__ = ["CASES", "SPECS", "reproduce", "check_expected", "write_expected", "Status"]
