"""The reproduction report: coverage of the paper's quantities, verdict logic, the full
reproduction (files, figures, prose), scoring any results, --check."""

from __future__ import annotations

import json
import shutil

import pytest
from typer.testing import CliRunner

from rcsim.cli import app
from rcsim.experiments import reproduce as rp
from rcsim.experiments.report import Tolerance, load_paper, paper_leaves
from rcsim.experiments.reproduction import scoring
from rcsim.experiments.reproduction.tables import SpecDef, check_tables, load_tables

runner = CliRunner()


def test_every_reported_quantity_has_a_measurement():
    leaves = set(paper_leaves(load_paper()))
    specs = [s.path for s in rp.SPECS]
    assert len(specs) == len(set(specs))
    assert set(specs) == leaves


@pytest.mark.parametrize("tol,paper,value,expected", [
    (Tolerance("abs", 0.5, 1.5), -13.1, -13.5, "matches"),
    (Tolerance("abs", 0.5, 1.5), -13.1, -14.5, "close"),
    (Tolerance("abs", 0.5, 1.5), -13.1, -14.7, "differs"),
    (Tolerance("abs", 0.5, 1.5), -13.1, -12.6, "matches"),
    (Tolerance("rel", 0.05, 0.15), 100.0, 104.9, "matches"),
    (Tolerance("rel", 0.05, 0.15), 100.0, 85.5, "close"),
    (Tolerance("rel", 0.05, 0.15), 100.0, 84.0, "differs"),
    (Tolerance("upper", close=2.0), 0.005, 0.005, "matches"),
    (Tolerance("upper", close=2.0), 0.005, 0.0099, "close"),
    (Tolerance("upper", close=2.0), 0.005, 0.0101, "differs"),
    (Tolerance("upper", close=2.0), 0.005, -1.0, "matches"),
    (Tolerance("approx", 0.3, 2.0), 1.0, 1.29, "matches"),
    (Tolerance("approx", 0.3, 2.0), 1.0, 0.55, "close"),
    (Tolerance("approx", 0.3, 2.0), 1.0, 0.45, "differs"),
    (Tolerance("approx", 0.3, 2.0), 0.7, 1.5, "differs"),
    (Tolerance("approx", 0.3, 2.0), 0.7, -0.7, "differs"),
    (Tolerance("abs", 0.5, 1.5), 1.0, float("nan"), "differs"),
    (Tolerance("claim"), "text", True, "matches"),
    (Tolerance("claim"), "text", False, "differs"),
])
def test_verdicts_follow_the_stated_tolerances(tol, paper, value, expected):
    assert tol.verdict(paper, value) == expected


def test_bad_tolerances_are_refused():
    with pytest.raises(ValueError):
        Tolerance("abs", 2.0, 1.0)
    with pytest.raises(ValueError):
        Tolerance("upper", close=0.5)


def test_rows_from_synthetic_measurements():
    paper = {"figA": {"peak": {"a": -13.1}, "claims": ["smooth"], "x": {"v": 1.0, "note": "about 1"}}}
    tols = {"deg": Tolerance("abs", 0.5, 1.5, "deg"), "claim": Tolerance("claim"),
            "about": Tolerance("approx", 0.3, 2.0)}
    specs = [SpecDef(path="figA.peak.a", case="c1", tolerance="deg", measure="delta_a_peak_deg"),
             SpecDef(path="figA.claims.0", case="c1", tolerance="claim", limits={"tv_max": 4.0},
                     claim={"all": ["tv_over_peak_delta_a <= limits.tv_max"],
                            "shows": "tv/peak {tv_over_peak_delta_a:.1f}"},
                     note="smooth read as tv/peak <= {limits.tv_max:g}"),
             SpecDef(path="figA.x.v", case="c2", tolerance="about", measure="beta_peak_abs_deg",
                     note="paper: '{paper.figA.x.note}', c1 {cases.c1.delta_a_peak_deg:.1f} deg")]
    measured = {"c1": {"delta_a_peak_deg": -14.0, "tv_over_peak_delta_a": 2.0},
                "c2": {"beta_peak_abs_deg": 3.0}}
    rows = scoring.build_rows(specs, tols, paper, measured)
    assert [r.verdict for r in rows] == ["close", "matches", "differs"]
    assert rows[0].difference == pytest.approx(-0.9) and rows[0].quantity == "peak.a"
    assert rows[1].rcsim == "tv/peak 2.0" and rows[1].note == "smooth read as tv/peak <= 4"
    assert rows[2].note == "paper: 'about 1', c1 -14.0 deg"
    # a claim fails when its predicate does
    rows = scoring.build_rows(specs[1:2], tols, paper, {"c1": {"tv_over_peak_delta_a": 5.0}})
    assert rows[0].verdict == "differs"
    # only the specs of the cases given are scored; a note naming a case not given says so, or raises
    only = scoring.build_rows(specs, tols, paper, {"c2": measured["c2"]}, missing="n/a")
    assert [(r.case, r.note) for r in only] == [("c2", "paper: 'about 1', c1 n/a deg")]
    with pytest.raises(ValueError, match="cases.c1"):
        scoring.build_rows(specs, tols, paper, {"c2": measured["c2"]})
    assert paper_leaves(paper) == ["figA.peak.a", "figA.claims.0", "figA.x.v"]
    row = scoring.build_row(specs[0], tols["deg"], paper, {"c1": {"delta_a_peak_deg": float("inf")}})
    assert row.verdict == "differs"
    row = scoring.build_row(specs[0], tols["deg"], paper, {"c1": {}})  # a run without the measurement
    assert row.verdict == "differs" and row.rcsim is None and row.difference is None


def test_like_claims_judge_one_case_against_another():
    """A comparison claim: the row's case against another with the tables' tolerances, the other
    standing in for the paper; 'unlike' holds when at least one measurement falls outside."""
    paper = {"g": {"claims": ["similar", "different"]}}
    tols = {"claim": Tolerance("claim"), "deflection": Tolerance("abs", 0.5, 1.5, "deg"),
            "rate": Tolerance("rel", 0.05, 0.15)}
    like = {"case": "ref", "within": {"deflection": ["delta_a_peak_deg"], "rate": ["p_peak_degps"]}}
    specs = [SpecDef(path="g.claims.0", case="c", tolerance="claim",
                     claim={"like": {**like, "verdict": "close"}, "shows": "outside: {like.failing}"}),
             SpecDef(path="g.claims.1", case="c", tolerance="claim",
                     claim={"like": {**like, "expect": "unlike"}, "shows": "outside: {like.failing}"})]
    ref = {"delta_a_peak_deg": -13.0, "p_peak_degps": 100.0}
    near = {"c": {"delta_a_peak_deg": -14.0, "p_peak_degps": 110.0}, "ref": ref}  # both 'close'
    far = {"c": {"delta_a_peak_deg": -15.0, "p_peak_degps": 110.0}, "ref": ref}   # delta_a 2 deg off
    rows = scoring.build_rows(specs, tols, paper, near)
    assert [(r.verdict, r.rcsim) for r in rows] == [("matches", "outside: none"),
                                                     ("matches", "outside: delta_a_peak_deg, p_peak_degps")]
    rows = scoring.build_rows(specs, tols, paper, far)
    assert [(r.verdict, r.rcsim) for r in rows] == [("differs", "outside: delta_a_peak_deg"),
                                                     ("matches", "outside: delta_a_peak_deg, p_peak_degps")]
    same = {"c": dict(ref), "ref": ref}
    assert [r.verdict for r in scoring.build_rows(specs, tols, paper, same)] == ["matches", "differs"]


def test_assigned_entries_are_matched_one_to_one():
    """Printed values without names against a list of named entries: the assignment that
    minimizes the total difference (1.0 takes 0.7 so that 1.2 can have 1.17, which greedy
    nearest-first would give to 1.0), each entry used once (two printed zeros, two entries)."""
    paper = {"a": {"w": [1.0, 1.2, 0.0, 0.0]}}
    tol = {"e": Tolerance("abs", 0.05, 0.15)}
    specs = SpecDef(path="a.w.{key}", keys=["0", "1", "2", "3"], case="c", measure="w_a", assign=True,
                    tolerance="e", note="{assigned.name}").expand()
    measured = {"c": {"w_a": [1.17, 0.7, 0.0, 3.0, 0.01], "w_a_names": ["p", "q", "r", "s", "t"]}}
    rows = scoring.build_rows(specs, tol, paper, measured)
    assert [(r.rcsim, r.note, r.verdict) for r in rows] == [
        (0.7, "q", "differs"), (1.17, "p", "matches"), (0.0, "r", "matches"), (0.01, "t", "matches")]
    assert scoring.build_rows(specs, tol, paper, {"c": {}}, missing="n/a")[0].verdict == "differs"


def test_the_tables_must_cover_every_reported_quantity():
    tables, paper = load_tables(), load_paper()
    paper["fig2_avsc_fc1"]["new_quantity_deg"] = 1.0
    with pytest.raises(ValueError, match="fig2_avsc_fc1.new_quantity_deg"):
        check_tables(tables, paper)


@pytest.fixture(scope="module")
def reproduction(tmp_path_factory):
    out = tmp_path_factory.mktemp("repro")
    report, results, measured = rp.reproduce(out)
    return out, report, measured, results


def test_reproduction_writes_figures_report_and_results(reproduction):
    out, report, *_ = reproduction
    for i in range(1, 8):
        assert (out / f"fig{i}.png").stat().st_size > 10_000
    md = (out / "report.md").read_text()
    data = json.loads((out / "report.json").read_text())
    leaves = paper_leaves(load_paper())
    assert len(data["rows"]) == len(leaves) == len(report.rows)
    for row in data["rows"]:
        assert row["verdict"] in ("matches", "close", "differs")
        assert f"| {row['quantity']} |" in md
    assert all(r["qualitative"] for r in data["rows"] if r["case"] in ("fig3", "fig6"))
    assert "APPROXIMATION" in data["provenance"]["FC2 (approximate)"]
    assert "gamma2" in md and "0.1665" in md and "-1493.4" in md
    own_text = md.replace("\n".join(f"- **{k}**: {v}" for k, v in data["provenance"].items()), "")
    assert "SPEC" not in own_text  # (the aircraft data's provenance is quoted as it stands)
    assert "premise no longer holds" not in md and scoring.NOT_RUN not in " ".join(data["notes"])
    assert (out / "fig1_rolls.png").stat().st_size > 10_000
    assert {r["case"] for r in data["gamma_readings"]} == {"fig4", "fig4_gamma2_1", "fig4_appendix"}
    assert sorted(p.name for p in (out / "results").iterdir()) == sorted(f"{c}.h5" for c in rp.CASES)


def test_reproduction_refuses_to_overwrite(reproduction):
    out, *_ = reproduction
    from rcsim import InputError

    with pytest.raises(InputError, match="--force"):
        rp.reproduce(out)


def test_check_against_the_committed_expected_values(reproduction):
    _, _, measured, _ = reproduction
    assert rp.check_expected(measured, rp.expected_path()) == []


def test_check_fails_on_a_perturbed_expected_value(reproduction, tmp_path):
    _, _, measured, _ = reproduction
    data = json.loads(rp.expected_path().read_text())
    data["cases"]["fig2"]["beta_peak_abs_deg"] *= 1.01
    perturbed = tmp_path / "expected.json"
    perturbed.write_text(json.dumps(data))
    drifts = rp.check_expected(measured, perturbed)
    assert len(drifts) == 1 and drifts[0].startswith("fig2.beta_peak_abs_deg")


def test_check_finds_drift_and_the_cli_exits_nonzero_on_it(reproduction, tmp_path, monkeypatch):
    """check_expected on the reproduction's measured values: a shifted expected value is a drift,
    the shipped file none. The command's exit codes are checked over the same measured values
    (the CLI's own reproduction is what CI's ``rcsim reproduce --check`` runs)."""
    _, report, measured, results = reproduction
    exp = shutil.copy(rp.expected_path(), tmp_path / "expected.json")
    data = json.loads(exp.read_text())
    data["cases"]["fig4"]["delta_a_peak_deg"] += 0.01
    exp.write_text(json.dumps(data))
    drifts = rp.check_expected(measured, exp)
    assert len(drifts) == 1 and drifts[0].startswith("fig4.delta_a_peak_deg"), drifts
    assert rp.check_expected(measured, rp.expected_path()) == []
    monkeypatch.setattr(rp, "reproduce", lambda *a, **k: (report, results, measured))
    r = runner.invoke(app, ["reproduce", "--check", "--expected", str(exp), "--out", str(tmp_path / "o")])
    assert r.exit_code == 1 and "fig4.delta_a_peak_deg" in r.output, r.output
    r = runner.invoke(app, ["reproduce", "--check", "--out", str(tmp_path / "p")])
    assert r.exit_code == 0 and "every key figure within tolerance" in r.output, r.output


def test_figures_are_numbered_as_the_papers(reproduction):
    """fig5.png is the paper's Fig. 5 (the estimates), not a second Fig. 4."""
    _, _, measured, _ = reproduction
    titles = scoring.figure_titles(measured)
    assert set(titles) == {f"fig{i}" for i in range(1, 8)}
    for name, title in titles.items():
        assert title.startswith(f"Fig. {name[3:]}:"), title
    tables = load_tables()
    assert tables.figures["fig5"].panel_keys() == tables.figures["fig7"].panel_keys() == (
        "w_a10", "w_a13", "u_s1", "w_norm")


def test_drawing_inline_gives_the_same_figures(reproduction, tmp_path):
    """The figures the reproduction's worker processes drew are the ones this process draws
    from the same results, one layout group to a reused figure as the workers do."""
    from rcsim.experiments.reproduction.render import draw_figures

    out, _, measured, results = reproduction
    for group in rp.layout_groups():
        draw_figures(rp.figure_tasks(results, measured, tmp_path, names=group))
    for i in range(1, 8):
        assert (tmp_path / f"fig{i}.png").read_bytes() == (out / f"fig{i}.png").read_bytes(), i


def test_score_judges_results_run_with_other_overrides(reproduction):
    """score() on the gamma2 = 1.00 result in the printed case's place: the Fig. 4, Fig. 5 and
    appendix rows (and the adaptive law's parameter count), judged as the readings table counts
    them; Fig. 4's comparison with the adaptive VSC needs Fig. 2's run beside it, and fails
    without it."""
    _, report, _, results = reproduction
    rows = scoring.score({"fig4": results["fig4_gamma2_1"]})
    assert {r.figure for r in rows} == {"fig4_adaptive_fc1", "fig5_adaptive_fc1_estimates", "appendix_fc1",
                                        "comparison"}
    alone = next(r for r in rows if r.quantity == "claims.0" and r.figure == "fig4_adaptive_fc1")
    rows = scoring.score({"fig4": results["fig4_gamma2_1"], "fig2": results["fig2"]})
    fig4 = [r for r in rows if r.figure == "fig4_adaptive_fc1"]
    beside = next(r for r in fig4 if r.quantity == "claims.0")
    assert alone.verdict == "differs" and beside.verdict == "matches"
    reading = next(rd for rd in report.readings if rd["case"] == "fig4_gamma2_1")
    matches = sum(r.verdict == "matches" for r in fig4)
    assert f"{matches} of {len(fig4)}" == reading["matched"]["fig4_adaptive_fc1"]
    # the printed case's own rows are the report's
    own = scoring.score({"fig4": results["fig4"]})
    by_path = {(r.figure, r.quantity): r.verdict for r in report.rows}
    assert all(by_path[(r.figure, r.quantity)] == r.verdict for r in own)


def test_check_fails_when_a_premise_of_the_prose_stops_holding(reproduction):
    """The Fig. 2 note says the design model keeps |beta| within the paper's bound: a design-model
    run outside it must fail --check, not leave the sentence silently wrong."""
    _, _, measured, _ = reproduction
    changed = {k: dict(v) for k, v in measured.items()}
    changed["fig2_design"]["beta_peak_abs_deg"] = 0.02
    drifts = rp.check_expected(changed, rp.expected_path())
    premise = [d for d in drifts if d.startswith("premise no longer holds")]
    assert len(premise) == 1 and "cases.fig2_design.beta_peak_abs_deg" in premise[0], drifts


def _inline_here(_):
    from rcsim.experiments.reproduction.render import Workers

    return Workers(2)._inline


def test_workers_run_inline_where_they_cannot_fork():
    """A daemonic pool worker may not have children: reproduce() there draws inline."""
    import multiprocessing
    import sys

    from rcsim.experiments.reproduction.render import Workers

    assert Workers(1)._inline and Workers(2)._inline is not sys.platform.startswith("linux")
    with multiprocessing.get_context("fork").Pool(1) as pool:
        assert pool.map(_inline_here, [0]) == [True]
    fut = Workers(1).submit(divmod, 7, 2)
    assert fut.result() == (3, 1)
    with pytest.raises(ZeroDivisionError):
        Workers(1).submit(divmod, 1, 0).result()


def test_the_report_records_the_code_that_wrote_it(reproduction):
    """As every file rcsim writes: the version, and commit and dirty flag only from a source
    checkout (an installed copy has neither; no "unknown" placeholder)."""
    from rcsim.io.store import code_provenance

    meta = json.loads((reproduction[0] / "report.json").read_text())["meta"]
    keys = ("rcsim_version", "git_commit", "git_dirty")
    assert {k: meta.get(k) for k in keys} == {k: code_provenance().get(k) for k in keys}
    assert meta.get("git_commit") != "unknown"
