"""The reproduction tables (rcsim/data/reproduction.yaml): schema and cross-reference errors,
templates and expressions, and the staleness rule: no number in the report's prose that does
not come from a measurement of the run or from paper_figures.yaml."""

from __future__ import annotations

import copy

import pytest
import yaml

from rcsim.experiments.report import load_paper
from rcsim.experiments.reproduction.tables import (
    TablesError,
    load_tables,
    packaged_tables_path,
    validate_tables,
)
from rcsim.experiments.reproduction.templates import (
    Expr,
    TemplateError,
    references,
    render,
    stray_numbers,
)
from rcsim.sim.metrics import MEASUREMENTS


@pytest.fixture(scope="module")
def raw():
    return yaml.safe_load(packaged_tables_path().read_text())


def _error(data) -> str:
    with pytest.raises(TablesError) as info:
        validate_tables(data, "t.yaml", load_paper())
    message = str(info.value)
    assert "\n" not in message
    return message


def test_the_packaged_tables_load():
    t = load_tables()
    assert load_tables() is t  # parsed once per file version
    assert len(t.expanded) == 84 and len(t.cases) == 16 and len(t.figures) == 7
    assert {f"fig{i}" for i in range(1, 8)} == set(t.figures)


def test_unknown_keys_are_refused_with_one_line_naming_the_key(raw):
    data = copy.deepcopy(raw)
    data["cases"]["fig1"]["titel"] = "x"
    assert _error(data) == "t.yaml: cases.fig1.titel: unknown key"
    data = copy.deepcopy(raw)
    data["specs"][0]["tolerence"] = "input"
    assert _error(data) == "t.yaml: specs.0.tolerence: unknown key"
    data = copy.deepcopy(raw)
    data["extra"] = 1
    assert _error(data) == "t.yaml: extra: unknown key"
    data = copy.deepcopy(raw)
    del data["cases"]["fig2"]["config"]
    assert _error(data) == "t.yaml: cases.fig2.config: required key is missing"


def _spec(data, path):
    return next(s for s in data["specs"] if s["path"] == path)


def _like(data):
    return _spec(data, "fig4_adaptive_fc1.claims.0")["claim"]["like"]


@pytest.mark.parametrize("edit,expected", [
    (lambda d: d["specs"][0].update(case="fig9"),
     "specs[fig1_open_loop_fc1.inputs.delta_a_deg].case: unknown case"),
    (lambda d: d["specs"][0].update(tolerance="inputs"), "unknown tolerance 'inputs'"),
    (lambda d: d["specs"][0].update(measure="delta_{key}_peek_deg"),
     "unknown measurement 'delta_a_peek_deg'"),
    (lambda d: d["specs"][2].update(note="falls to {beta_mn_deg:.1f} deg"),
     "claims.1].note: unknown measurement"),
    (lambda d: d["specs"][2].update(note="{limits.within:g} s"), "unknown limits entry"),
    (lambda d: d["specs"][2].update(note="{paper.fig1_open_loop_fc1.beta_max_deg}"),
     "no such entry in paper"),
    (lambda d: d["specs"][2]["claim"].update(all=["beta_min_deg <"]), "claim.all.0: 'beta_min_deg <'"),
    (lambda d: d["specs"][2].update(measure="beta_min_deg"), "give either measure or claim"),
    (lambda d: d["specs"].pop(2), "no measurement for reported quantities: fig1_open_loop_fc1.claims.1"),
    (lambda d: d["specs"].append(dict(d["specs"][4])), "reported quantity measured twice"),
    (lambda d: d["figures"]["fig5"].update(panels=["w_a11"]), "figures.fig5.panels: unknown panel 'w_a11'"),
    (lambda d: d["figures"]["fig5"].update(cases=["fig5"]), "figures.fig5.cases: unknown case 'fig5'"),
    (lambda d: d["notes"][0].update(text="{cases.fig2.t_setle_s:.1f}"), "notes.0.text: unknown measurement"),
    (lambda d: d["notes"][0].update(when=["values.phi_at_paper_time > 0"]), "notes.0.when.0"),
    (lambda d: d["readings"].update(rank_by="fig5_adaptive_fc1_estimates"), "readings.rank_by"),
    (lambda d: d["readings"].update(text="{ranked.2.label}"), "unknown ranked entry"),
    (lambda d: d["tolerances"]["deflection"].update(match=2.0), "need 0 <= match <= close"),
    (lambda d: _like(d).update(case="fig9"), "claim.like.case: unknown case 'fig9'"),
    (lambda d: _like(d)["within"].update(claim=["x"]), "'claim' is not a numeric tolerance"),
    (lambda d: _like(d)["within"].update(rate=["p_peek_degps"]), "unknown measurement 'p_peek_degps'"),
    (lambda d: _spec(d, "fig4_adaptive_fc1.claims.0")["claim"].update(like=None), "a claim needs all"),
    (lambda d: _spec(d, "appendix_fc1.w_a3.{key}").update(measure="gamma"), "no measurement gamma_names"),
    (lambda d: _spec(d, "appendix_fc1.w_a3.{key}").update(note="{assigned.value}"), "unknown assigned entry"),
])
def test_cross_references_are_checked(raw, edit, expected):
    data = copy.deepcopy(raw)
    edit(data)
    assert expected in _error(data)


def _prose(t):
    """Every template of the tables that ends up as text in the report or a figure."""
    out = [(f"cases.{n}.title", c.title) for n, c in t.cases.items()]
    out += [(f"figures.{n}.title", f.title) for n, f in t.figures.items()]
    for s in t.expanded:
        out.append((f"specs[{s.path}].note", s.note))
        if s.claim is not None:
            out.append((f"specs[{s.path}].claim.shows", s.claim.shows))
    rd = t.readings
    out += [("readings.title", rd.title), ("readings.paper", rd.paper), ("readings.text", rd.text)]
    out += [(f"readings.{k}.label", r.label) for k, r in rd.readings.items()]
    out += list(rd.scored.items())
    out += [(f"notes.{i}.text", n.text) for i, n in enumerate(t.notes)]
    return out


def test_no_number_in_the_prose_outside_a_field():
    """The staleness rule: a number written into a note ('6.7 s', 'about -12.7 deg') goes stale
    silently when rcsim's output changes; as a field it is measured on every run. Digits that
    belong to names (FC1, gamma2, w_a10, Fig. 4, Eq. 29, section 3.5) are not numbers."""
    prose = _prose(load_tables())
    assert len(prose) > 60
    offenders = [(key, stray_numbers(text)) for key, text in prose if stray_numbers(text)]
    assert offenders == []


@pytest.mark.parametrize("text,numbers", [
    ("the command filter alone needs 6.7 s", ["6.7"]),
    ("peaks at about -12.7 deg", ["12.7"]),
    ("gamma (100, 1, 0.2) gives 0.16650", ["100", "1", "0.2", "0.16650"]),
    ("needs {t_settle_ref_s:.1f} s within {band_deg:g} deg", []),
    ("FC1 and FC2, gamma2 and gamma3, w_a10, u_s1, s11*l_betaalpha", []),
    ("Fig. 2/4 settling, Figs. 4-7, Eq. 29, Eqs. 35, docs/model.md, section 3.5", []),
    ("FC2 at M = 0.7", ["0.7"]),
])
def test_stray_numbers_finds_literal_values_only(text, numbers):
    assert stray_numbers(text) == numbers


def test_every_field_of_the_prose_names_a_known_value():
    roots = {"cases", "paper", "limits", "values", "matched", "analysis", "readings", "ranked", "like",
             "assigned"}
    for key, text in _prose(load_tables()):
        for ref in references(text):
            head = ref.split(".")[0]
            assert head in roots or head in MEASUREMENTS, (key, ref)


def test_templates_render_lists_indices_and_specs():
    scope = {"gamma": [1.0, 100.0, 0.2], "cases": {"fig2": {"x": 0.0082052}}, "name": "FC1", "ok": True}
    assert render("gamma {gamma:g}, gamma2 {gamma.1:.2f}", scope) == "gamma (1, 100, 0.2), gamma2 100.00"
    assert render("{cases.fig2.x:.4f} deg at {name}; {ok}", scope) == "0.0082 deg at FC1; True"
    with pytest.raises(TemplateError, match="cases.fig3.x"):
        render("{cases.fig3.x}", scope)
    assert render("{cases.fig3.x} deg", scope, missing="n/a") == "n/a deg"
    with pytest.raises(TemplateError, match="reference"):
        references("{0}")
    with pytest.raises(TemplateError, match="conversion"):
        references("{name!r}")


def test_expressions():
    scope = {"a": 2.0, "b": 3.0, "t": {"x": True}, "zero": 0.0}
    assert Expr.parse("a < b").evaluate(scope) is True
    assert Expr.parse("a >= b").evaluate(scope) is False
    assert Expr.parse("b / a").evaluate(scope) == 1.5
    assert Expr.parse("a - -5").evaluate(scope) == 7.0
    assert Expr.parse("t.x").evaluate(scope) is True
    assert str(Expr.parse("a  <=   4")) == "a <= 4"
    assert Expr.parse("a / zero").evaluate(scope) != Expr.parse("a / zero").evaluate(scope)  # NaN
    for bad in ("a <", "a ~ b", "a < b < c", "a < (b)"):
        with pytest.raises(TemplateError):
            Expr.parse(bad)
