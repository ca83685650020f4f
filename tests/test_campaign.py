"""Robustness campaigns (issue 6): reproducible draws, success rates from stored statuses."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import CONFIGS, write_yaml
from typer.testing import CliRunner

import rcsim
from rcsim.cli import app
from rcsim.experiments.campaign import CampaignSpec, Success, _minor_signs, draw, load_campaign, summarize
from rcsim.experiments.sweeps.records import RunRecord
from rcsim.io.result import Status
from rcsim.sim.metrics import METRICS

FC1 = rcsim.flight_condition("fc1")
runner = CliRunner()


def _spec(**kw):
    base = {"seed": 7, "draws": 10, "controllers": {"a": "x.yaml"},
            "scatter": {"default": {"distribution": "uniform", "relative": 0.3}}}
    base.update(kw)
    return CampaignSpec.model_validate(base)


def test_draws_are_reproducible_by_seed_and_index():
    s = _spec()
    a, b = draw(s, 3, FC1), draw(s, 3, FC1)
    assert a == b
    assert draw(_spec(draws=500), 3, FC1) == a  # independent of the campaign's size
    assert draw(s, 4, FC1) != a and draw(_spec(seed=8), 3, FC1) != a
    f = np.array(list(a.factors.values()))
    assert np.all((f >= 0.7) & (f <= 1.3)) and len(set(f)) > 20


def test_sign_flips_keep_or_break_the_minors_signs_as_asked():
    c = FC1.coefficients._asdict()
    target = _minor_signs(c)
    keep = _spec(sign_flips={"entries": ["n_dr"], "probability": 1.0, "preserve_minor_signs": True})
    free = _spec(sign_flips={"entries": ["n_dr"], "probability": 1.0, "preserve_minor_signs": False})
    for i in range(5):
        dk, df = draw(keep, i, FC1), draw(free, i, FC1)
        assert dk.flipped == () and df.flipped == ("n_dr",)
        values = {k: c[k] * df.factors[k] for k in c if k in df.factors}
        assert _minor_signs(values) != target  # flipping n_dr changes sgn(Delta_2)
    lax = _spec(sign_flips={"entries": ["l_dr", "n_da"], "probability": 0.5})
    flipped = [draw(lax, i, FC1) for i in range(40)]
    assert any(d.flipped for d in flipped)
    for d in flipped:
        values = {k: c[k] * d.factors[k] for k in d.factors}
        assert _minor_signs(values) == target


def _record(i, status, err=0.1, delta=10.0):
    m = {k: 0.0 for k in METRICS}
    m.update(phi_err_peak_deg=err, alpha_err_peak_deg=err / 2, beta_peak_abs_deg=0.01,
             delta_a_peak_abs_deg=delta)
    return RunRecord(i, status, "", 10.0, 0.1, 100, m)


def test_success_rate_is_computed_from_the_stored_statuses():
    ok, bad = Status.COMPLETED, Status.LEFT_REGION
    records = [_record(0, ok), _record(1, ok, err=2.0), _record(2, bad), _record(3, ok, delta=40.0),
               _record(4, ok), _record(5, Status.FAILED), _record(6, ok), _record(7, ok)]
    summary = summarize(records, ["x", "y"], 4, Success(tracking_tol_deg=1.0, delta_limit_deg=30.0), worst=2)
    assert summary["x"]["succeeded"] == 1 and summary["x"]["success_rate"] == pytest.approx(0.25)
    assert summary["y"]["succeeded"] == 3 and summary["y"]["status"]["failed"] == 1
    # worst first: the run that did not complete, then the largest tracking error
    assert [w["draw"] for w in summary["x"]["worst"]] == [2, 1]
    assert summary["x"]["worst"][0]["max_tracking_error_deg"] is None


def test_a_small_campaign_end_to_end(tmp_path):
    (tmp_path / "c").mkdir()
    spec = write_yaml(tmp_path / "c" / "camp.yaml", f"""
seed: 1
draws: 3
controllers:
  adaptive: {CONFIGS / 'fc1_adaptive_gamma2_1.yaml'}
  avsc: {CONFIGS / 'fc1_avsc.yaml'}
fixed: {{duration_s: 1.0}}
scatter: {{default: {{relative: 0.2}}}}
""")
    out = tmp_path / "out"
    r = runner.invoke(app, ["campaign", str(spec), "--out", str(out), "--workers", "1"])
    assert r.exit_code == 0, r.output
    data = json.loads((out / "report.json").read_text())
    assert set(data["summary"]) == {"adaptive", "avsc"}
    assert all(v["runs"] == 3 for v in data["summary"].values())
    for f in ("report.md", "success.png", "metrics.png", "campaign.h5"):
        assert (out / f).stat().st_size > 0
    # the runs used the drawn plants, reproducible by index
    plan = load_campaign(spec)
    d1 = draw(plan.campaign, 1, FC1)
    case = rcsim.load_case(plan.configs[1])
    assert case.aircraft.coefficients.l_da == pytest.approx(FC1.coefficients.l_da * d1.factors["l_da"])
    assert runner.invoke(app, ["campaign", str(spec), "--out", str(out)]).exit_code == 2  # no overwrite


def test_a_draw_scales_the_configs_own_coefficients_and_keeps_its_other_overrides(tmp_path):
    """A controller config's coefficient_overrides (the demo's reversed rudder, n_dr = 6.51) and
    the campaign's fixed ones are the airframe the draws scatter: every run flies factor x the
    config's own value, and keeps the overrides of coefficients not scattered. Before, a draw
    scaled the bare flight condition's coefficients and replaced the config's overrides: the
    demo's runs had n_dr = -6.56..-6.67 (FC1's sign), and fixed: {l_da: -40} was lost."""
    spec = write_yaml(tmp_path / "camp.yaml", f"""
seed: 1
draws: 3
controllers:
  demo: {CONFIGS / 'demo_sdu_adaptive.yaml'}
  avsc: {CONFIGS / 'fc1_avsc.yaml'}
fixed: {{duration_s: 1.0}}
scatter: {{default: {{relative: 0.0}}, coefficients: {{n_dr: {{relative: 0.1}}, l_p: {{relative: 0.1}}}}}}
""")
    plan = load_campaign(spec)
    for cfg in plan.configs:
        d = plan.draws[int(cfg.name.rsplit("draw", 1)[1])]
        own = rcsim.load_case(CONFIGS / ("demo_sdu_adaptive.yaml" if "_demo_" in cfg.name
                                         else "fc1_avsc.yaml"))
        c = rcsim.load_case(cfg).aircraft.coefficients
        assert c.n_dr == pytest.approx(own.aircraft.coefficients.n_dr * d.factors["n_dr"], rel=1e-12)
        assert c.l_p == pytest.approx(FC1.coefficients.l_p * d.factors["l_p"], rel=1e-12)
        assert c.l_da == FC1.coefficients.l_da  # not scattered: the config's own
    assert all(rcsim.load_case(c).aircraft.coefficients.n_dr > 0 for c in plan.configs if "_demo_" in c.name)
    fixed = write_yaml(tmp_path / "fixed.yaml", spec.read_text().replace(
        "fixed: {duration_s: 1.0}", "fixed: {duration_s: 1.0, coefficient_overrides: {l_da: -40.0}}"))
    assert all(rcsim.load_case(c).aircraft.coefficients.l_da == -40.0 for c in load_campaign(fixed).configs)


def test_a_campaign_whose_report_cannot_be_written_keeps_its_runs_and_nothing_else(tmp_path, monkeypatch):
    """A write failing in the report (a full disk at metrics.png) left report.json, report.md
    and success.png under a line saying nothing was written. Now this call's report files are
    removed, the line says the runs are kept in campaign.h5, and --resume writes the report
    from them without a run."""
    import rcsim.experiments.campaign as campaign
    from rcsim.base.errors import OutputWriteError

    spec = write_yaml(tmp_path / "camp.yaml", f"""
seed: 1
draws: 2
controllers: {{avsc: {CONFIGS / 'fc1_avsc.yaml'}}}
fixed: {{duration_s: 0.2}}
scatter: {{default: {{relative: 0.1}}}}
""")
    out = tmp_path / "out"
    real = campaign.campaign_figures

    def full_at_metrics(*args, **kwargs):
        (out / "success.png").write_bytes(b"drawn before the disk filled")
        raise OutputWriteError(out / "metrics.png",
                               "cannot write: no space left on the device; nothing was written")

    monkeypatch.setattr(campaign, "campaign_figures", full_at_metrics)
    r = runner.invoke(app, ["campaign", str(spec), "--out", str(out), "--workers", "1"])
    assert r.exit_code == 4, r.output
    assert f"the runs are kept in {out / 'campaign.h5'} and --resume writes the report" in r.output
    assert sorted(p.name for p in out.iterdir()) == ["campaign.h5"]
    monkeypatch.setattr(campaign, "campaign_figures", real)
    again = runner.invoke(app, ["campaign", str(spec), "--out", str(out), "--resume"])
    assert again.exit_code == 0, again.output
    assert {"campaign.h5", *campaign.REPORT_FILES} == {p.name for p in out.iterdir()}


def test_a_bad_fixed_value_is_blamed_on_fixed_not_on_the_controller(tmp_path):
    """It was reported as controllers.<label>: <the controller's config>: duration_s: ...,
    pointing at a config file that has no fault."""
    spec = write_yaml(tmp_path / "camp.yaml", f"""
seed: 1
draws: 2
controllers: {{avsc: {CONFIGS / 'fc1_avsc.yaml'}}}
fixed: {{duration_s: -1.0}}
""")
    r = runner.invoke(app, ["campaign", str(spec), "--out", str(tmp_path / "out")])
    assert r.exit_code == 2 and r.output.startswith(f"error: {spec}: fixed.duration_s: "), r.output
    assert "(with controllers.avsc)" in r.output and not (tmp_path / "out").exists()


@pytest.mark.parametrize("text,key", [
    ("seed: 1\ndraws: 2\ncontrollers: {a: nope.yaml}\n", "controllers.a"),
    ("seed: 1\ndraws: 0\ncontrollers: {a: nope.yaml}\n", "draws"),
    ("seed: 1\ndraws: 2\ncontrollers: {a: nope.yaml}\nbogus: 1\n", "bogus"),
    ("seed: 1\ndraws: 2\ncontrollers: {a: nope.yaml}\nname: ../../escape\n", "name"),  # names results/<name>
    ("seed: 1\ndraws: 2\ncontrollers: {a: nope.yaml}\nscatter: {coefficients: {l_xx: {relative: 0.1}}}\n",
     "scatter.coefficients.l_xx"),
])
def test_bad_campaign_files_exit_2(text, key, tmp_path):
    spec = write_yaml(tmp_path / "bad.yaml", text)
    r = runner.invoke(app, ["campaign", str(spec), "--out", str(tmp_path / "o")])
    assert r.exit_code == 2 and key in r.output and len(r.output.strip().splitlines()) == 1, r.output
    assert not (tmp_path / "o").exists()
