"""The reproduction report: coverage of the paper's quantities, verdict logic, --check."""

from __future__ import annotations

import json
import shutil

import pytest
from typer.testing import CliRunner

from rcsim.cli import app
from rcsim.experiments import reproduce as rp
from rcsim.experiments.report import (
    Spec,
    Tolerance,
    build_row,
    build_rows,
    load_paper,
    paper_leaves,
    value_of,
)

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
    specs = [Spec("figA.peak.a", "c1", Tolerance("abs", 0.5, 1.5, "deg"), value_of("da")),
             Spec("figA.claims.0", "c1", Tolerance("claim"), lambda m: (m["ok"], "tv small")),
             Spec("figA.x.v", "c2", Tolerance("approx", 0.3, 2.0), value_of("b"))]
    rows = build_rows(specs, paper, {"c1": {"da": -14.0, "ok": True}, "c2": {"b": 3.0}})
    assert [r.verdict for r in rows] == ["close", "matches", "differs"]
    assert rows[0].difference == pytest.approx(-0.9) and rows[0].quantity == "peak.a"
    with pytest.raises(ValueError, match="figA.x.v"):
        build_rows(specs[:2], paper, {"c1": {"da": -14.0, "ok": True}})
    assert paper_leaves(paper) == ["figA.peak.a", "figA.claims.0", "figA.x.v"]
    row = build_row(specs[0], paper, {"c1": {"da": float("inf")}})
    assert row.verdict == "differs"


@pytest.fixture(scope="module")
def reproduction(tmp_path_factory):
    out = tmp_path_factory.mktemp("repro")
    report, results, measured = rp.reproduce(out)
    return out, report, measured


def test_reproduction_writes_figures_report_and_results(reproduction):
    out, report, _ = reproduction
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
    assert {r["case"] for r in data["gamma_readings"]} == {"fig4", "fig4_gamma2_1", "fig4_appendix"}
    assert sorted(p.name for p in (out / "results").iterdir()) == sorted(f"{c}.h5" for c in rp.CASES)


def test_reproduction_refuses_to_overwrite(reproduction):
    out, _, _ = reproduction
    from rcsim import InputError

    with pytest.raises(InputError, match="--force"):
        rp.reproduce(out)


def test_check_against_the_committed_expected_values(reproduction):
    _, _, measured = reproduction
    assert rp.check_expected(measured, rp.expected_path()) == []


def test_check_fails_on_a_perturbed_expected_value(reproduction, tmp_path):
    _, _, measured = reproduction
    data = json.loads(rp.expected_path().read_text())
    data["cases"]["fig2"]["beta_peak_abs_deg"] *= 1.01
    perturbed = tmp_path / "expected.json"
    perturbed.write_text(json.dumps(data))
    drifts = rp.check_expected(measured, perturbed)
    assert len(drifts) == 1 and drifts[0].startswith("fig2.beta_peak_abs_deg")


def test_cli_check_exits_nonzero_on_drift(tmp_path):
    exp = shutil.copy(rp.expected_path(), tmp_path / "expected.json")
    data = json.loads(exp.read_text())
    data["cases"]["fig4"]["delta_a_peak_deg"] += 0.01
    exp.write_text(json.dumps(data))
    r = runner.invoke(app, ["reproduce", "--check", "--expected", str(exp), "--out", str(tmp_path / "o")])
    assert r.exit_code == 1, r.output
    assert "fig4.delta_a_peak_deg" in r.output
    # and the unmodified file passes
    exp.write_text(rp.expected_path().read_text())
    r = runner.invoke(app, ["reproduce", "--check", "--expected", str(exp), "--out", str(tmp_path / "o"),
                            "--force"])
    assert r.exit_code == 0, r.output
