"""The readings search (issue 13, part 2; docs/readings.md): the table, the plan of readings,
the analysis (on a synthetic table with a known answer), the reduced grid run end to end
against the normal reproduction, the report, the CLI's bad input, and the open loop's input
timing it needs. The full grid is never run here: ``rcsim readings --full`` /
``benchmarks/readings_full.py``."""

from __future__ import annotations

import copy
import csv
import json

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from rcsim.base.errors import InputError
from rcsim.cli import app
from rcsim.experiments import readings as rd
from rcsim.experiments.report import Tolerance
from rcsim.experiments.reproduce import load_cases
from rcsim.experiments.reproduction import readings_report
from rcsim.experiments.reproduction import readings_search as rs
from rcsim.experiments.reproduction.scoring import measure, score_measured, tally
from rcsim.experiments.reproduction.tables import load_tables
from rcsim.sim.simulate import simulate

GAMMA50 = "sensitivity.avsc_gamma_50_50_50.beta_peak_abs_deg"


@pytest.fixture(scope="module")
def outcome() -> rd.Outcome:
    """The reduced search, with Fig. 1's threshold curves on 3 points each instead of the
    reduced grid's 9 and 5: every reading and statement is the shipped table's; the curves
    still bracket both thresholds, and their finer analysis is tests/test_fig1_threshold.py's.
    (The shipped curves are 28 open-loop runs, 10 of them with their own trim branch: 5 of
    this fixture's 8 s.)"""
    data = yaml.safe_load(rs.search_path().read_text())
    for grid in data["fig1_threshold"]["curves"].values():
        grid["reduced"]["n"] = 3
    return rd.run_search("reduced", workers=1, search=rs.parse_search(data))


def _reading(o: rd.Outcome, **values) -> rd.Scored:
    for x in o.scored.values():
        if x.reading.values == values:
            return x
    raise AssertionError(f"no reading {values}")


# --- the table and the plan ------------------------------------------------------------------


def test_every_quantity_is_justified_and_affects_a_case():
    search = rs.load_search()
    laws = {c: cfg.controller.law for c, cfg in rd.base_configs().items()}
    for name, q in search.quantities.items():
        assert q.why.strip(), name
        assert rs.affected_cases(search, name, laws), name
    assert rs.affected_cases(search, "fig1_hold", laws) == ["fig1"]
    assert set(rs.affected_cases(search, "C2_adaptive", laws)) == {
        c for c, law in laws.items() if law == "adaptive"
    }
    assert rs.affected_cases(search, "gamma2", laws) == ["fig4", "fig6", "sens_adaptive_gamma3_50"]


def test_plan_default_first_no_duplicates_full_grid_larger():
    search = rs.load_search()
    reduced, full = rs.plan(search, "reduced"), rs.plan(search, "full")
    assert reduced[0].values == {} and reduced[0].origin == "default"
    keys = [json.dumps(sorted(r.values.items()), default=str) for r in full]
    assert len(keys) == len(set(keys))
    assert len(full) > 10 * len(reduced)
    for name, q in search.quantities.items():  # one at a time: every value of each grid
        for v in q.reduced:
            assert any(r.values == {name: v} for r in reduced), (name, v)


def test_a_bad_table_is_one_line_naming_the_key():
    data = yaml.safe_load(rs.search_path().read_text())
    bad = copy.deepcopy(data)
    bad["quantities"]["eps"]["full"].append(0.9)  # the current reading listed in a grid
    with pytest.raises(rs.SearchError, match=r"quantities\.eps: .*current reading"):
        rs.parse_search(bad)
    bad = copy.deepcopy(data)
    bad["joint"]["settling"]["full"]["nope"] = [1.0]
    with pytest.raises(rs.SearchError, match="unknown quantity 'nope'"):
        rs.parse_search(bad)
    bad = copy.deepcopy(data)
    bad["statements"]["settling"]["rows"] = ["fig2_avsc_fc1.settle_within"]
    with pytest.raises(rs.SearchError, match="no reported quantity"):
        rs.parse_search(bad, paper_rows=[s.path for s in load_tables().expanded])


def test_a_value_a_config_refuses_is_caught_before_any_run():
    data = yaml.safe_load(rs.search_path().read_text())
    data["quantities"]["K0_adaptive"]["reduced"] = [[-1.0, 1.0, 1.0]]
    search = rs.parse_search(data)
    with pytest.raises(InputError, match=r"quantities\.K0_adaptive: value .* refused on case"):
        rd.validate_grid(search, rs.plan(search, "reduced"), rd.base_configs())


# --- the analysis on a synthetic table -------------------------------------------------------


def test_explains_breaks_and_explains_all_on_a_known_table():
    statements = {"s1": ["a"], "s2": ["b", "c"]}
    verdicts = {
        "d": {"a": "differs", "b": "close", "c": "matches", "x": "matches", "y": "matches"},
        "r1": {
            "a": "matches",
            "b": "close",
            "c": "matches",
            "x": "matches",
            "y": "matches",
        },  # s1, breaks nothing
        "r2": {
            "a": "matches",
            "b": "matches",
            "c": "matches",
            "x": "differs",
            "y": "matches",
        },  # both, breaks x
        "r3": {"a": "close", "b": "matches", "c": "matches", "x": "matches", "y": "close"},  # s2, breaks y
        "r4": {"a": "matches", "b": "matches", "c": "matches", "x": "matches", "y": "matches"},  # both, clean
    }
    a = rs.analyse(verdicts, "d", statements)
    assert a.default_explained == {"s1": False, "s2": False}
    assert [e.reading for e in a.statements["s1"]] == ["r4", "r1", "r2"]
    # r2 and r3 break one row each: more matches first
    assert [e.reading for e in a.statements["s2"]] == ["r4", "r2", "r3"]
    assert [e.reading for e in a.explains_all] == ["r4", "r2"]
    assert [e.reading for e in a.clear] == ["r4"]
    r2 = next(e for e in a.explains_all if e.reading == "r2")
    assert r2.broken == ("x",) and set(r2.fixed) == {"a", "b"}
    # 'close' counts when asked to
    assert "r3" in [
        e.reading for e in rs.analyse(verdicts, "d", statements, ("matches", "close")).statements["s1"]
    ]
    # without r4, nothing explains both without a cost; the merge takes r1 (s1), then for s2
    # not r2 (its p contradicts r1's) but r3
    del verdicts["r4"]
    a = rs.analyse(verdicts, "d", statements)
    assert a.clear == [] and [e.reading for e in a.explains_all] == ["r2"]
    readings = {
        "d": rs.Reading("d", {}, "default"),
        "r1": rs.Reading("r1", {"p": 1}, "one at a time"),
        "r2": rs.Reading("r2", {"p": 2, "q": 2}, "joint"),
        "r3": rs.Reading("r3", {"q": 3}, "one at a time"),
    }
    merged = rs.combine(a, readings, "d")
    assert merged is not None and merged.origin == "combined" and merged.values == {"p": 1, "q": 3}
    readings["r5"] = rs.Reading("r5", {"q": 3, "p": 1}, "joint")
    assert rs.combine(a, readings, "d").id == "r5"  # the same values: the reading already there


def test_approximate_rows_are_broken_apart_and_cost_nothing():
    """The table above with row y of approximate data (FC2): r3, which broke only y, now breaks
    nothing that counts, ranks before r2 (one FC1 break) and lists y apart."""
    statements = {"s2": ["b", "c"]}
    verdicts = {
        "d": {"b": "close", "c": "matches", "x": "matches", "y": "matches"},
        "r2": {"b": "matches", "c": "matches", "x": "differs", "y": "matches"},
        "r3": {"b": "matches", "c": "matches", "x": "matches", "y": "close"},
    }
    plain = rs.analyse(verdicts, "d", statements)
    assert [(e.reading, e.broken) for e in plain.statements["s2"]] == [("r2", ("x",)), ("r3", ("y",))]
    a = rs.analyse(verdicts, "d", statements, approximate=["y"])
    r3, r2 = a.statements["s2"]
    assert (r3.reading, r3.broken, r3.broken_approx) == ("r3", (), ("y",))
    assert (r2.reading, r2.broken, r2.broken_approx) == ("r2", ("x",), ())
    assert [e.reading for e in a.clear] == ["r3"]


def test_chance_permutes_the_target_over_the_grid():
    """Hand-counted: with |value - target| <= 0.5 matching, the paper's 1.2 is explained by a and b;
    each reading's own value as a target: a and b explain 1.0 and 1.1, c alone 5.0, and d (never
    settled) lends none. Only c breaks nothing."""
    tol = Tolerance("abs", 0.5, 1.0)
    values = {"a": [1.0], "b": [1.1], "c": [5.0], "d": [float("nan")]}
    c = rs.chance(values, [1.2], [tol], free={"c"})
    assert (c.n, c.explained, c.counts, c.free) == (4, 2, (2, 2, 1), (False, False, True))
    assert c.median == 2.0 and c.at_least == pytest.approx(2 / 3) and c.free_share == pytest.approx(1 / 3)
    assert rs.chance(values, [9.0], [tol]).explained == 0
    # two rows, bounds ("within"): a reading explains a target when both its values are within it
    bound = Tolerance("upper", close=1.5)
    two = {"x": [4.0, 6.0], "y": [5.0, 5.0], "z": [3.0, 4.0]}
    c = rs.chance(two, [5.0, 5.0], [bound, bound])
    assert (c.explained, c.counts) == (2, (2, 2, 1))  # y, z; x: x, z; y: y, z; z: z
    # 'close' explains when asked to
    assert rs.chance(values, [1.2], [tol], explained_by=("matches", "close")).counts == (2, 2, 1)


# --- the reduced grid end to end ------------------------------------------------------------


def test_the_default_reading_is_the_normal_reproduction(outcome):
    cases = load_cases()
    results = {n: simulate(c) for n, c in cases.items()}
    rows = score_measured(measure(results, {n: c.aircraft for n, c in cases.items()}))
    d = outcome.default
    assert d.reading.values == {} and set(d.cases) == set(cases)
    assert d.tally == tally(rows)
    assert d.verdicts == {f"{r.figure}.{r.quantity}": r.verdict for r in rows}


def test_a_reading_moves_the_rows_of_the_cases_it_affects_only(outcome):
    d = outcome.default
    fast = _reading(outcome, lambda_r=2.0)  # every closed-loop case
    assert "sens_avsc_gamma50" in fast.cases and "fig1" not in fast.cases
    assert abs(fast.values[GAMMA50] - d.values[GAMMA50]) > 0.1
    assert fast.verdicts[GAMMA50] != d.verdicts[GAMMA50]
    hold = _reading(outcome, fig1_hold=1.0)  # Fig. 1 only
    assert hold.cases == ("fig1",)
    assert hold.values[GAMMA50] == d.values[GAMMA50]
    assert hold.values["fig1_open_loop_fc1.beta_min_deg"] != d.values["fig1_open_loop_fc1.beta_min_deg"]
    eps = _reading(outcome, eps=0.09)  # the AVSC cases only
    assert set(eps.cases) == {"fig2", "fig2_design", "fig3", "sens_avsc_gamma50", "sens_avsc_gamma5",
                              "fig2_no_integral"}
    assert (
        eps.verdicts["fig4_adaptive_fc1.settle_within_s"] == d.verdicts["fig4_adaptive_fc1.settle_within_s"]
    )


def test_the_settling_band_remeasures_the_same_runs(outcome):
    """A measurement, not an input: under the 5 % band only the settling rows can change, and the
    runs are the same (every other statement's value is the default's)."""
    d, five = outcome.default, _reading(outcome, settle_band="5pct")
    settling = set(outcome.search.statements["settling"].rows)
    assert {r for r, v in five.verdicts.items() if v != d.verdicts[r]} <= settling
    assert five.verdicts != d.verdicts
    assert all(five.values[r] == d.values[r] for r in five.values if r not in settling)
    assert all(five.values[r] < d.values[r] for r in settling)  # a wider band is entered sooner


def test_airframe_scales_act_on_each_cases_own_coefficients():
    configs = rd.base_configs()
    own = []
    for case in ("fig2", "fig3"):  # FC1 and the FC2 approximation: each its own l_da, times 1.05
        base = rd.resolve(configs[case], {}, "t").aircraft.coefficients
        scaled = rd.resolve(configs[case], {"aircraft.l_da_scale": 1.05}, "t").aircraft.coefficients
        assert scaled.l_da == pytest.approx(1.05 * base.l_da, rel=1e-15)
        assert scaled._replace(l_da=base.l_da) == base
        own.append(base.l_da)
    assert own[0] != own[1]
    for overrides, match in (
        ({"aircraft.l_dax_scale": 1.05}, r"aircraft\.l_dax_scale: unknown airframe key"),
        ({"aircraft.l_da_scale": "x"}, r"aircraft\.l_da_scale: must be a finite factor"),
        ({"measure.settle_band": "3pct"}, r"measure\.settle_band: unknown settling band '3pct'"),
        ({"measure.band": "5pct"}, r"measure\.band: unknown measurement option"),
    ):
        with pytest.raises(InputError, match=match):
            rd.resolve(configs["fig2"], overrides, "t")


def test_the_report_names_every_statement_and_keeps_the_current_readings(outcome, tmp_path):
    paths = rd.write_outputs(outcome, tmp_path)
    assert [p.name for p in paths] == list(rd.OUTPUTS)
    md = (tmp_path / "readings.md").read_text()
    for name in outcome.search.statements:
        assert readings_report._statement_text(outcome, name) in md
    assert "The current readings stay the default." in md
    data = json.loads((tmp_path / "readings.json").read_text())
    assert data["findings"]["default_kept"] is True
    assert set(data["findings"]["statements"]) == set(outcome.search.statements)
    assert len(data["readings"]) == len(outcome.scored)
    with (tmp_path / "readings.csv").open() as f:
        assert len(list(csv.reader(f))) == len(outcome.scored) + 1
    # Fig. 1 near its threshold: every run of every curve of the reduced grid, the figure, the section
    d = outcome.search.fig1_threshold
    curves = data["fig1_threshold"]["curves"]
    assert {p: len(v) for p, v in curves.items()} == {
        p: g.reduced.n * len(d.durations_s) for p, g in d.curves.items()
    }
    assert (tmp_path / rd.FIG1_FIGURE).stat().st_size > 10_000
    assert "## Fig. 1 near its jump threshold" in md and readings_report.describe(outcome.fig1) in md
    for c in outcome.fig1.curves.values():
        assert c.threshold(min(c.durations)) is not None
    assert md.count("By chance:") == len(outcome.search.statements)
    with pytest.raises(InputError, match="already holds a readings search"):
        rd.check_output(tmp_path)


def test_the_threshold_figure_legend_is_off_the_data(outcome):
    """Fig. 1 near its jump threshold, as the search draws it from the fixture's curves (two
    curves of 3 points, the smallest that still draws both thresholds): legend under the
    panels, no text outside the figure."""
    from figure_helpers import all_texts, legends_over_data, outside_figure, renderer_of

    from rcsim.plotting.rolls import threshold_figure

    fig = threshold_figure(list(outcome.fig1.curves.values()), outcome.fig1.paper_beta_deg)
    renderer = renderer_of(fig)
    assert fig.legends and legends_over_data(fig, renderer) == []
    assert outside_figure(all_texts(fig), fig, renderer) == []


def test_cli_bad_input_is_one_line_and_exit_2(tmp_path):
    runner = CliRunner()
    blocker = tmp_path / "file"
    blocker.write_text("x")
    res = runner.invoke(app, ["readings", "--out", str(blocker)])
    assert res.exit_code == 2 and res.output.count("error:") == 1
    res = runner.invoke(app, ["reproduce", "--readings", "--check"])
    assert res.exit_code == 2 and "does not combine" in res.output
    res = runner.invoke(app, ["reproduce", "--full"])
    assert res.exit_code == 2 and "needs --readings" in res.output


# --- the open loop's input timing -------------------------------------------------------------


def test_open_loop_ramp_and_hold():
    cfg = rd.base_configs()["fig1"]
    base = simulate(rd.resolve(cfg, {}, "t"))
    same = simulate(rd.resolve(cfg, {"controller.ramp_s": 0.0, "controller.hold_s": None}, "t"))
    np.testing.assert_array_equal(base.signals["delta_a"], same.signals["delta_a"])
    r = simulate(rd.resolve(cfg, {"controller.ramp_s": 0.5, "controller.hold_s": 2.0}, "t"))
    t, da = r.t, np.degrees(r.signals["delta_a"])
    assert da[np.searchsorted(t, 0.25)] == pytest.approx(10.0, abs=1e-6)
    assert da[np.searchsorted(t, 1.0)] == pytest.approx(20.0, abs=1e-12)
    assert np.all(da[t > 2.0] == 0.0)
    low = simulate(rd.resolve(cfg, {rs.ALPHA0_KEY: 0.0}, "t"))
    assert low.signals["alpha"][0] == 0.0 and base.signals["alpha"][0] == pytest.approx(np.radians(1.5))
