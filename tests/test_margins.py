"""Loop margins (issue 17, item 2): textbook loops with known margins, python-control's numbers,
the structured singular value against a brute-force minimisation, and the validation the issue
asks for: a transport delay of 0.8x the predicted delay margin keeps the nonlinear run bounded,
1.25x does not (Figs. 2 and 4 and their FC2 counterparts)."""

from __future__ import annotations

import math

import h5py
import numpy as np
import pytest
from conftest import CONFIGS
from typer.testing import CliRunner

import rcsim
from rcsim.cli import app
from rcsim.experiments.margins import margins, read_margins
from rcsim.sim import margins as mg
from rcsim.sim.case import build_case
from rcsim.sim.metrics import metrics


def _tf_ss(num, den):
    from scipy.signal import tf2ss

    A, B, C, D = tf2ss(num, den)
    return A, B, C, D


def _loop(num, den):
    """The state space of ``G = num/den`` with ``L = G``: margins take ``L = -(C (sI-A)^-1 B + D)``,
    so the system handed over is ``-G``."""
    A, B, C, D = _tf_ss(num, den)
    return A, B, -C, -D


def test_third_order_lag_has_its_closed_form_margins():
    # L = K / (s + 1)^3, K = 4: phase crossover at sqrt(3) where |L| = K / 8 -> GM = 8 / K = 2;
    # gain crossover at w_c = sqrt(K^(2/3) - 1), PM = 180 - 3 atan(w_c), DM = PM / w_c
    K = 4.0
    A, B, C, D = _loop([K], np.poly([-1.0, -1.0, -1.0]))
    w = mg.frequency_grid(A, A - B @ C)
    c = mg.classical_margins(mg.loop_response(A, B, C, D), w)
    wc = math.sqrt(K ** (2 / 3) - 1)
    pm = 180.0 - 3 * math.degrees(math.atan(wc))
    assert c.gain_margin_db == pytest.approx(20 * math.log10(8 / K), abs=1e-9)
    assert c.phase_crossover_radps == pytest.approx(math.sqrt(3), rel=1e-10)
    assert c.crossover_radps == pytest.approx(wc, rel=1e-10)
    assert c.phase_margin_deg == pytest.approx(pm, abs=1e-8)
    assert c.delay_margin_s == pytest.approx(math.radians(pm) / wc, rel=1e-9)


def test_the_bandwidth_is_the_highest_of_several_crossovers():
    """The backstepping law with B known: at t = 0 its pitch loop (opened at delta_e) crosses
    |L| = 1 three times (0.61, 3.1 and 9.1 rad/s: down, up, down), its phase margin at the
    lowest. The bandwidth a cap bounds is the highest, above which |L| < 1; the protocol read
    crossover_radps, the phase margin's: 0.61 rad/s, while |L| > 1 between 3.1 and 9.1 rad/s."""
    from rcsim.experiments.margins import loops_of
    from rcsim.sim.case import build_case
    from rcsim.sim.linear import linearise

    case = build_case(rcsim.load_config(CONFIGS / "fc1_backstepping_known.yaml"))
    lo = loops_of(linearise(case, 0.0, case.y0), per_decade=20)
    pitch = lo.classical[lo.channels.index("delta_e")]
    assert len(pitch.gain_crossovers) == 3 and pitch.crossover_radps == min(pitch.gain_crossovers)
    assert pitch.bandwidth_radps == max(pitch.gain_crossovers) == pytest.approx(9.10, abs=0.01)
    mag = np.abs(lo.response[:, lo.channels.index("delta_e")])  # the pitch loop, the others closed
    assert np.all(mag[lo.w > 1.001 * pitch.bandwidth_radps] < 1.0)
    assert np.any(mag[(lo.w > 3.1) & (lo.w < 9.1)] > 1.0)
    for c in lo.classical:  # one crossover: the two readings agree
        if len(c.gain_crossovers) == 1:
            assert c.bandwidth_radps == c.crossover_radps


def test_an_integrator_loop_has_90_degrees_and_the_disk_of_size_two():
    # L = w_c / s: PM 90 deg, DM (pi/2)/w_c, no phase crossover; S - 1/2 = (s - w_c) / (2 (s + w_c)),
    # of modulus 1/2 at every frequency: alpha = 2, the disk's GM infinite and PM 2 atan(1) = 90 deg
    wc = 6000.0
    A, B, C, D = np.zeros((1, 1)), np.ones((1, 1)), -wc * np.ones((1, 1)), np.zeros((1, 1))
    w = mg.frequency_grid(A, A - B @ C)
    L = mg.loop_response(A, B, C, D)
    c = mg.classical_margins(L, w)
    assert c.phase_margin_deg == pytest.approx(90.0, abs=1e-9) and math.isinf(c.gain_margin_db)
    assert c.delay_margin_s == pytest.approx(math.pi / 2 / wc, rel=1e-10)
    d = mg.disk_margin(L, w)
    assert d.alpha == pytest.approx(2.0, rel=1e-9) and d.gain_margin_db > 200.0  # infinite as alpha -> 2
    assert d.phase_margin_deg == pytest.approx(90.0, abs=1e-6)


def test_disk_gain_and_phase_follow_seiler_et_al():
    # Seiler, Packard & Gahinet (2020), Eq. 14 with skew 0: gamma = (1 + a/2) / (1 - a/2),
    # cos(PM) = (1 + gamma_min gamma_max) / (gamma_min + gamma_max) with gamma_min = 1 / gamma
    for a in (0.1, 0.5, 1.0, 1.5):
        gm, pm = mg.disk_from_alpha(a)
        g = (1 + a / 2) / (1 - a / 2)
        assert gm == pytest.approx(20 * math.log10(g))
        assert pm == pytest.approx(math.degrees(math.acos((1 + 1) / (1 / g + g))), abs=1e-9)


@pytest.mark.parametrize("num,den", [
    ([4.0], np.poly([-1.0, -1.0, -1.0])),
    ([2.0, 2.0], np.poly([0.0, -1.0, -3.0, -5.0])),
    ([30.0, 60.0], [1.0, 3.0, 12.0, 0.5]),
])
def test_siso_margins_agree_with_python_control(num, den):
    control = pytest.importorskip("control")
    A, B, C, D = _loop(num, den)
    w = mg.frequency_grid(A, A - B @ C, per_decade=80)
    L = mg.loop_response(A, B, C, D)
    c = mg.classical_margins(L, w)
    gm, pm, _, wpc, wgc, _ = control.stability_margins(control.tf(num, den))
    if math.isinf(gm):
        assert math.isinf(c.gain_margin_db)
    else:
        assert c.gain_margin_db == pytest.approx(20 * math.log10(gm), abs=1e-6)
        assert c.phase_crossover_radps == pytest.approx(wpc, rel=1e-6)
    assert c.phase_margin_deg == pytest.approx(pm, abs=1e-6)
    assert c.crossover_radps == pytest.approx(wgc, rel=1e-6)
    DM, _, _ = control.disk_margins(control.tf(num, den), w, skew=0.0)
    d = mg.disk_margin(L, w)
    assert d.alpha <= DM * (1 + 1e-9)  # ours also refines the peak between grid points
    assert d.alpha == pytest.approx(DM, rel=1e-3)


def test_mu_upper_bound_against_a_brute_force_scaling():
    # for two channels mu is inf over one scalar d of sigma_max(diag(1, d) M diag(1, 1/d)): a grid
    rng = np.random.default_rng(3)
    d = np.geomspace(1e-4, 1e4, 40001)
    for _ in range(4):
        Mx = rng.normal(size=(2, 2)) + 1j * rng.normal(size=(2, 2))
        brute = min(np.linalg.norm(np.diag([1, x]) @ Mx @ np.diag([1, 1 / x]), 2) for x in d[::40])
        assert mg.mu_upper(Mx) <= brute * (1 + 1e-12)
        assert mg.mu_upper(Mx) == pytest.approx(brute, rel=2e-3)


def test_mimo_disk_margin_agrees_with_python_control():
    control = pytest.importorskip("control")
    pytest.importorskip("slycot")  # python-control's MIMO disk margins need it
    case = build_case(rcsim.load_config(CONFIGS / "fc1_adaptive_gamma2_1.yaml"))
    lin = rcsim.sim.linear.linearise(case, 0.0, case.y0)
    w = mg.frequency_grid(lin.A, lin.closed, per_decade=30)
    DM, DGM, DPM = control.disk_margins(lin.statespace(), w, skew=0.0)
    d = mg.disk_margin(mg.loop_response(lin.A, lin.B, lin.C, lin.D), w)
    assert d.alpha == pytest.approx(DM, rel=1e-4)
    assert d.gain_margin_db == pytest.approx(DGM, rel=1e-3)
    assert d.phase_margin_deg == pytest.approx(DPM, rel=1e-3)


def test_the_loop_exports_to_python_control_with_the_same_margins():
    control = pytest.importorskip("control")
    case = build_case(rcsim.load_config(CONFIGS / "fc1_avsc.yaml"))
    lin = rcsim.sim.linear.linearise(case, 0.0, case.y0)
    report = margins(case, (0.0,))
    ours = report.points[0].loops["input"].classical
    for i in range(3):
        sys_i = lin.statespace(i)
        assert isinstance(sys_i, control.StateSpace)
        w = np.geomspace(1e-2, 1e6, 4000)
        _, pm, _, _, wgc, _ = control.stability_margins(control.frd(sys_i, w))
        assert ours[i].phase_margin_deg == pytest.approx(pm, abs=0.05)
        assert ours[i].crossover_radps == pytest.approx(wgc, rel=1e-3)
    # the closed loop python-control forms is the Jacobian's
    cl = control.feedback(lin.statespace(), np.eye(3))
    ev = np.sort_complex(np.linalg.eigvals(cl.A))
    np.testing.assert_allclose(ev, np.sort_complex(np.linalg.eigvals(lin.closed)), rtol=1e-8, atol=1e-6)


def test_a_loops_response_on_a_grid_is_solved_once(rng, monkeypatch):
    """Freqresp keeps its last grid's response: the same grid again is no new solve and the
    same (read-only) array; a single frequency or another grid is solved; the values are
    C (j w I - A)^-1 B + D."""
    n, m = 6, 2
    A, B = rng.normal(size=(n, n)) - 3 * np.eye(n), rng.normal(size=(n, m))
    C, D = rng.normal(size=(m, n)), rng.normal(size=(m, m))
    F = mg.Freqresp(A, B, C, D)
    solves = []
    solve = np.linalg.solve
    monkeypatch.setattr(np.linalg, "solve", lambda *a: solves.append(1) or solve(*a))
    w = np.geomspace(1e-2, 1e3, 50)
    G = F(w)
    assert F(w.copy()) is G and not G.flags.writeable and len(solves) == 1
    F(w[:1])
    F(w[:1])
    F(2 * w)
    assert len(solves) == 4
    direct = np.array([C @ np.linalg.inv(1j * x * np.eye(n) - A) @ B + D for x in w])
    np.testing.assert_allclose(G, direct, rtol=1e-10, atol=1e-12)


def _bounded(r) -> bool:
    m = metrics(r)
    deflection = max(m["delta_a_peak_abs_deg"], m["delta_r_peak_abs_deg"], m["delta_e_peak_abs_deg"])
    return r.status is rcsim.Status.COMPLETED and deflection < 90.0


@pytest.mark.parametrize("name", ["fc1_avsc.yaml", "fc1_adaptive.yaml", "fc2_avsc.yaml", "fc2_adaptive.yaml"])
def test_delay_margin_predicts_the_nonlinear_runs(name):
    """The smallest uniform delay margin over 11 instants of the run separates a bounded run
    (0.8x) from an unbounded one (1.25x). Slow (up to about 3 s, the adaptive loops): the
    margins at 11 instants and two runs."""
    cfg = rcsim.load_config(CONFIGS / name)
    report = margins(build_case(cfg), tuple(np.linspace(0.0, 10.0, 11)))
    predicted = min(p.loops["input"].uniform_delay_s for p in report.points)
    assert 1e-5 < predicted < 1e-2
    # A run stops once a deflection reaches 90 deg (checked every 0.05 s of integration): the
    # criterion of _bounded, so the stop cannot change a verdict; a diverging run ends at once
    # instead of grinding on (fc2_adaptive at 1.25x: 0.03 s instead of 7 s).
    stop = {"region": {"deflection_max_deg": 90.0}, "solver": {"chunk_s": 0.05}}
    below = rcsim.run(cfg.with_updates({"actuators": {"delay_s": 0.8 * predicted}, **stop}))
    above = rcsim.run(cfg.with_updates({"actuators": {"delay_s": 1.25 * predicted}, **stop}))
    assert _bounded(below), below.status_detail
    assert not _bounded(above), above.status_detail


def test_margins_cli_writes_the_layout(tmp_path):
    out = tmp_path / "m.h5"
    r = CliRunner().invoke(app, ["margins", str(CONFIGS / "fc1_avsc.yaml"), "--at", "0", "--at", "1.5",
                                 "--trim", "--out", str(out)])
    assert r.exit_code == 0, r.output
    assert out.with_suffix(".png").is_file()
    with h5py.File(out) as f:
        assert f.attrs["format"] == "rcsim-margins/1"
        g = f["margins"]
        np.testing.assert_array_equal(g["t"][()], [0.0, 1.5, 10.0])
        assert [s.decode() for s in g["point"][()]] == ["run", "run", "trim"]
        for ch in ("delta_a", "delta_r", "delta_e"):
            for key in ("gain_margin_db", "phase_margin_deg", "delay_margin_s", "crossover_radps"):
                assert g[ch][key].shape == (3,)
        for key in ("alpha", "gain_margin_db", "phase_margin_deg"):
            assert g["disk"][key].shape == (3,)
        # the frozen closed loop's slowest modes: zero (lambda_hat's y_beta, unexcited) to slightly
        # positive at the trim's steady pull-up (theta's kinematics), nothing near the z2 loops
        assert g["state"].shape[0] == 3 and np.all(g["max_real_eig"][()] < 0.1)
    data = read_margins(out)
    assert data["delta_e"]["crossover_radps"][0] == pytest.approx(6716.8, rel=1e-3)  # the pitch z2 loop


@pytest.mark.parametrize("args,reason", [
    (["--at", "-1"], "--at"),
    (["--at", "99"], "past the run"),
    (["--profile", "nope.yaml"], "nope.yaml"),
])
def test_margins_cli_bad_input_writes_nothing(tmp_path, args, reason):
    out = tmp_path / "m.h5"
    r = CliRunner().invoke(app, ["margins", str(CONFIGS / "fc1_avsc.yaml"), *args, "--out", str(out)])
    assert r.exit_code == 2 and reason in r.output
    assert not out.exists() and not out.with_suffix(".png").exists()


def _no_work(*args, **kwargs):
    raise AssertionError("the command did work before refusing its input")


@pytest.mark.parametrize("name,reason", [
    ("fig.png", "would be"),  # the figure beside the HDF5 is the HDF5 itself
    ("fig.PNG", "would be"),  # the same file on a case-insensitive file system
    ("fig.pdf", "names a figure"),
    ("fig.svg", "names a figure"),
])
def test_margins_cli_refuses_an_out_its_figure_would_overwrite(tmp_path, monkeypatch, name, reason):
    """The figure goes beside the HDF5 as <stem>.png: ``--out fig.png`` wrote the result, then
    the figure over it (exit 0). Refused before any work, even with --force an existing file
    is left as it was."""
    monkeypatch.setattr("rcsim.experiments.margins.margins", _no_work)
    out = tmp_path / name
    out.write_bytes(b"kept")
    r = CliRunner().invoke(app, ["margins", str(CONFIGS / "fc1_avsc.yaml"), "--out", str(out), "--force"])
    assert r.exit_code == 2, r.output
    assert "--out" in r.output and reason in r.output and len(r.output.strip().splitlines()) == 1, r.output
    assert out.read_bytes() == b"kept" and sorted(p.name for p in tmp_path.iterdir()) == [name]


def test_margins_cli_refuses_an_out_that_names_no_file(tmp_path, monkeypatch):
    """``--out .`` was a traceback (``Path('.').with_suffix``), exit 1."""
    monkeypatch.setattr("rcsim.experiments.margins.margins", _no_work)
    monkeypatch.chdir(tmp_path)
    r = CliRunner().invoke(app, ["margins", str(CONFIGS / "fc1_avsc.yaml"), "--out", "."])
    assert r.exit_code == 2 and "--out" in r.output and "names no file" in r.output, r.output
    assert not list(tmp_path.iterdir())
