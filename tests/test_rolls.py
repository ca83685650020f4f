"""Steady rolls (issue 12): trim, linearisation, continuation, folds and stability, and their
validation against the published "aircraft stability problem".

The published problem (Mehra, Kessel & Carroll 1977; Melhem & Rheinboldt 1982; Rheinboldt's
PITCON; problem 6 of J. Burkardt's test_con) is FC1's rate model with gravity dropped and the
sideslip kinematics in stability axes. Its variables are

    x1..x8 = p, q, r, alpha, beta, delta_e, delta_a, delta_r      (rad, rad/s)

with the same signs as rcsim (x1 = p positive right wing down, x7 = delta_a with l_da < 0, ...),
while rcsim's rate state is y = (alpha, beta, p, r, q) and its controls (delta_a, delta_r,
delta_e). With alpha0 = 0 the two models coincide (checked term by term below against the
problem's own B and C arrays), so rcsim must reproduce the published numbers. Sources (public
GitHub mirrors of Burkardt's codes; each number below is copied verbatim from them):

- [F90] johannesgerer/jburkardt-f, test_con/test_con.f90: p06_barray, p06_carray (the
  function), p06_start (starting points) and, in p06_fun's comment, the limit points "Melhem and
  Rheinboldt list" and "Rheinboldt lists" (4 decimals there);
- [F77] johannesgerer/jburkardt-f77, pitcon66/pitcon66_prb2.f: the same two lists with all
  their printed digits (used here), and pitcon66_prb2_output.txt, PITCON's run at delta_e = -0.05;
- [OUT] johannesgerer/jburkardt-f, test_con/test_con_prb_output.txt: F(X0) at the starting
  points (P00_NEWTON_TEST) and the limit points of P06_LIMIT_TEST (5 decimals);
- [M] johannesgerer/jburkardt-m, test_con/test_con_test_output.txt: the MATLAB run of the same
  test (4 decimals), which continued towards positive aileron, and test_con/p06_start.m (its
  option-1 starting point differs from the F90 one).

The problem is not symmetric under (p, r, beta, delta_a, delta_r) -> -(...) because of l_q q in
the p equation: the F90 run and Rheinboldt's list are the negative-aileron folds, the MATLAB
run and Melhem & Rheinboldt's list the positive-aileron ones, and the numbers differ in the
third digit; rcsim reproduces both sides.
"""

from __future__ import annotations

import math

import casadi as ca
import h5py
import numpy as np
import pytest
import yaml
from conftest import DATA, random_plant_states
from scipy.optimize import minimize_scalar
from typer.testing import CliRunner

import rcsim
from rcsim.analysis import continuation as cont
from rcsim.analysis.jump import analyse_jump, describe, quasi_static
from rcsim.analysis.rolls import roll_diagrams, steady_rolls, with_alpha0
from rcsim.analysis.rolls_store import FORMAT, is_rolls_file, read_rolls, write_rolls
from rcsim.analysis.trim import (
    SteadyStateError,
    embed,
    full_jacobians,
    linearise,
    rate_jacobians,
    rate_model,
    steady_states,
    trim,
)
from rcsim.cli import app
from rcsim.model.plant import B_matrix, full_model

runner = CliRunner()


def _vec(v) -> np.ndarray:
    """A CasADi value (the pure model functions return DM on numbers) as a flat numpy array."""
    return np.asarray(ca.DM(v).full()).ravel()
PUB = ("p", "q", "r", "alpha", "beta", "delta_e", "delta_a")
"""The published problem's x1..x7 (x8 = delta_r = 0 throughout)."""


# --- the published function, from [F90] p06_barray and p06_carray ------------------------

B_PUB = np.array([  # B(i, j): row i = equation (p', q', r', alpha', beta'), column j = x_j
    [-3.933, 0.107, 0.126, 0.0, -9.99, 0.0, -45.83, -7.64],
    [0.0, -0.987, 0.0, -22.95, 0.0, -28.37, 0.0, 0.0],
    [0.002, 0.0, -0.235, 0.0, 5.67, 0.0, -0.921, -6.51],
    [0.0, 1.0, 0.0, -1.0, 0.0, -0.168, 0.0, 0.0],
    [0.0, 0.0, -1.0, 0.0, -0.196, 0.0, -0.0071, 0.0],
])
C_PUB = {  # C(i, j, k) (1-based, as printed): F_i += C(i, j, k) x_j x_k
    (1, 2, 3): -0.727, (1, 3, 4): 8.39, (1, 4, 5): -684.4, (1, 4, 7): 63.5,
    (2, 1, 3): 0.949, (2, 1, 5): 0.173,
    (3, 1, 2): -0.716, (3, 1, 4): -1.578, (3, 4, 7): 1.132,
    (4, 1, 5): -1.0,
    (5, 1, 4): 1.0,
}


def published_f(x: np.ndarray) -> np.ndarray:
    """[F90] p06_fun rows 1-5 at x (8,): (p', q', r', alpha', beta')."""
    f = B_PUB @ x
    for (i, j, k), v in C_PUB.items():
        f[i - 1] += v * x[j - 1] * x[k - 1]
    return f


def to_rcsim(x):
    """Published x (7 or 8,) -> rcsim y (5,) and delta (3,)."""
    p, q, r, alpha, beta, de, da = x[:7]
    dr = x[7] if len(x) > 7 else 0.0
    return np.array([alpha, beta, p, r, q]), np.array([da, dr, de])


def rcsim_f(x, c) -> np.ndarray:
    """rcsim's rate model at published x, rows in the published order."""
    y, d = to_rcsim(x)
    f = rate_model(y, d, c)  # alpha', beta', p', r', q'
    return np.array([f[2], f[4], f[3], f[0], f[1]])


@pytest.fixture(scope="module")
def published(tmp_path_factory):
    """The published problem as an aircraft parameter file: the published coefficients
    (tests/data, transcribed independently of rcsim/data/fc1.yaml) with alpha0_deg: 0."""
    coeffs = yaml.safe_load((DATA / "fc1_parameters_published.yaml").read_text())
    V = coeffs.pop("V_ftps")
    path = tmp_path_factory.mktemp("pub") / "stability_problem.yaml"
    path.write_text(yaml.safe_dump({"name": "stability_problem", "V_ftps": V, "alpha0_deg": 0.0,
                                    "theta0_deg": 0.0, "coefficients": coeffs}))
    return rcsim.load_parameter_file(path), path


def test_rcsim_is_the_published_function_when_alpha0_is_zero(published, rng):
    c = published[0].coefficients
    for _ in range(200):
        x = np.r_[rng.uniform(-4, 4), rng.uniform(-2, 2, 2), rng.uniform(-0.4, 0.4, 2),
                  rng.uniform(-0.2, 0.2), rng.uniform(-0.7, 0.7), rng.uniform(-0.1, 0.1)]
        np.testing.assert_allclose(rcsim_f(x, c), published_f(x), rtol=0, atol=1e-12)


def test_with_alpha0_the_models_differ_only_in_the_sideslip_kinematics(rng):
    """Eq. (1): beta' has p (sin a0 + dalpha) - r cos a0 where the problem has p dalpha - r."""
    c = rcsim.flight_condition("fc1").coefficients
    a0 = c.alpha0
    for _ in range(50):
        x = np.r_[rng.uniform(-4, 4, 3), rng.uniform(-0.3, 0.3, 2), rng.uniform(-0.1, 0.1, 2), 0.0]
        xp = x.copy()  # the published alpha is rcsim's dalpha
        x[3] += a0
        diff = rcsim_f(x, c) - published_f(xp)
        np.testing.assert_allclose(diff[:4], 0.0, atol=1e-12)
        assert diff[4] == pytest.approx(x[0] * np.sin(a0) - x[2] * (np.cos(a0) - 1.0), abs=1e-12)


# --- starting points: [F90] p06_start, [M] p06_start.m; printed F(X0): [OUT] ----------------

STARTS = {  # option: (x1..x8 as in p06_start, F(X0) as printed in P00_NEWTON_TEST or None)
    "F90 option 1": ([1.06001162985175758e-03, 5.12061216467178115e-02, 5.79953409787390485e-05,
                      5.96060845777059631e-02, 2.64683802731226678e-05, -5.0e-02, 0.0, 0.0],
                     [-0.365647e-10, -0.199294e-07, 0.103646e-10, 0.901222e-08, -0.649975e-12]),
    "M option 1": ([0.000009180674117, 0.051206082777927, -0.000003471121026, 0.059606082627213,
                    0.000016537664587, -0.05, 0.000109431378424, 0.0], None),
    "option 2": ([0.000001548268247, 0.008192973225663, -0.000000682134573, 0.009536973221178,
                  0.000002896734870, -0.008, 0.000018188778989, 0.0],
                 [0.178931e-13, 0.915047e-14, -0.210685e-14, 0.769611e-16, 0.468939e-15]),
    "option 4": ([-0.000010655314069, -0.051206082422980, 0.000005600187501, -0.059606082643400,
                  -0.000020891016199, 0.05, -0.000122595323216, 0.0],
                 [-0.212387e-13, -0.607569e-12, 0.256083e-15, -0.218034e-11, -0.174203e-15]),
    "option 5": ([-0.000027083319493, -0.102412164106124, 0.000014540858026, -0.119212165322433,
                  -0.000048014067202, 0.1, -0.000267808407544, 0.0],
                 [-0.315849e-12, -0.261829e-10, 0.694944e-14, -0.840713e-10, 0.341884e-16]),
}


@pytest.mark.parametrize("name", sorted(STARTS))
def test_residual_at_the_published_starting_points(published, name):
    """F90 option 1 is an approximate solution (|F| = 2.19e-8 as printed): rcsim reproduces its
    printed residual to the 6 digits printed; the others are solutions to rounding (their
    printed F(X0), at most 1e-10, is matched to that level)."""
    x, printed = STARTS[name]
    f = rcsim_f(np.array(x), published[0].coefficients)
    if name == "F90 option 1":
        np.testing.assert_allclose(f, printed, rtol=5e-6)
        assert np.linalg.norm(f) == pytest.approx(0.218724e-07, rel=5e-6)  # printed ||F(X0)||
    else:
        assert np.linalg.norm(f) < 1e-10
        if printed is not None:
            np.testing.assert_allclose(f, printed, atol=2e-13 * max(1.0, abs(x[5]) * 100))


def test_trim_converges_to_the_published_start_of_option_1(published):
    x, _ = STARTS["F90 option 1"]
    s = trim(published[0].coefficients, [0.0, 0.0, -0.05])
    y, _ = to_rcsim(np.array(x))
    np.testing.assert_allclose(s.y, y, rtol=1e-6, atol=1e-10)
    assert s.stable and s.residual < 1e-11


# --- limit points ---------------------------------------------------------------------------

# Each: x1..x7 verbatim as printed (x8 = 0). "digits" = the printed decimals, checked to half a
# unit of the last one (rounded values) or, for the two 1982 lists, to one unit (they truncate:
# every entry below that is off by more than half a unit is smaller in magnitude than rcsim's).
OUT_F90 = [  # [OUT] P06_LIMIT_TEST, the rows marked L, options 1-5 (negative aileron first)
    "2.96487 0.82556 0.07366 0.04131 0.26735 -0.05000 -0.50481",
    "2.81738 -0.17629 0.08993 0.02643 -0.07148 -0.00800 -0.20497",
    "3.75792 -0.65542 0.38658 0.09252 -0.19867 -0.00800 0.00621",
    "4.16383 0.08913 0.09481 0.02289 0.01623 -0.00800 -0.37766",
    "2.58733 -0.22355 0.05468 0.01368 -0.09169 -0.00000 -0.18691",
    "3.90051 -1.14815 0.58156 0.13352 -0.32859 0.00000 0.51016",
    "2.36398 -0.72974 -0.03160 -0.03879 -0.29584 0.05000 -0.29577",
    "4.24175 -3.04805 1.20725 0.25606 -0.78093 0.05000 4.50010",
    "2.29922 -1.41023 -0.06185 -0.07901 -0.58630 0.10000 -0.68972",
]
OUT_M = [  # [M] P06_LIMIT_TEST, rows marked L (positive aileron first)
    "-2.9691 0.8307 -0.0727 0.0410 -0.2688 -0.0500 0.5092",
    "-2.8159 -0.1748 -0.0895 0.0263 0.0710 -0.0080 0.2044",
    "-3.7571 -0.6491 -0.3835 0.0918 0.1968 -0.0080 -0.0038",
    "-4.1637 0.0923 -0.0926 0.0224 -0.0171 -0.0080 0.3782",
    "-2.5839 -0.2213 -0.0541 0.0135 0.0909 -0.0000 0.1861",
    "-3.9007 -1.1421 -0.5786 0.1328 0.3269 0.0000 -0.5070",
    "-2.3611 -0.7236 0.0327 -0.0391 0.2935 0.0500 0.2927",
    "-4.2425 -3.0424 -1.2043 0.2554 0.7793 0.0500 -4.4924",
    "-2.2982 -1.4033 0.0632 -0.0794 0.5834 0.1000 0.6838",
]
PITCON_RUN = ["2.965 0.826 0.074 0.041 0.267 -0.050 -0.505"]  # [F77] pitcon66_prb2_output.txt, step 14
MELHEM_RHEINBOLDT = [  # [F77] "Melhem lists the following limit points in X7"
    "-2.9691 0.83074 -0.072748 0.41029 -0.26880 -.05 0.50919",
    "-2.8158 -0.17481 -0.089469 0.026319 0.070951 -.008 0.20442",
    "-3.7571 -0.64911 -0.39350 0.091810 0.19685 -.008 -.0038238",
    "-4.1637 0.092284 -0.092610 0.022402 -0.017106 -.008 0.37823",
    "-2.5839 -0.22128 -0.054079 0.013524 0.090871 0.0 0.18608",
    "-3.9007 -1.1421 -0.57863 0.13284 0.32685 0.0 -0.50703",
    "-2.3610 -0.72360 0.032739 -0.039108 0.29347 0.05 0.29272",
    "-2.2982 1.4033 0.063244 -0.079383 0.58336 0.10 0.58336",
]
RHEINBOLDT = [  # [F77] "Rheinboldt lists the following limit points"
    "2.9648 0.82556 0.07366 0.041309 0.26734 -0.050 -.050481",
    "2.8173 -0.17628 0.08992 0.026429 -0.07147 -0.008 -.204973",
    "3.7579 -0.65541 0.38658 0.092520 -0.19867 -0.008 0.006200",
    "4.1638 0.08913 0.09480 0.022888 0.16232 -0.008 -.377660",
    "2.5873 -0.22354 0.05468 0.013676 -0.09168 0.000 -.186908",
    "3.9005 -1.14815 0.58156 0.133516 -0.32858 0.000 .510158",
    "2.3639 -0.72974 -0.31604 -0.038785 -0.29583 0.050 -.295772",
    "2.2992 -1.41023 -0.06184 -0.079009 -0.58629 0.100 -.689717",
]
TYPOS = {  # (list, row, variable): (corrected entry, why)
    ("melhem", 0, "alpha"): ("0.041029", "misplaced decimal point: 0.41029 would be 23.5 deg; the MATLAB "
                             "run prints 0.0410, rcsim 0.0410287"),
    ("melhem", 2, "r"): ("-0.38350", "one digit (9 for 8): the MATLAB run prints -0.3835, rcsim -0.383497"),
    ("melhem", 7, "q"): ("-1.4033", "flipped sign: q does not change sign with the aileron; the MATLAB "
                         "run prints -1.4033, Rheinboldt's mirror point -1.41023"),
    ("melhem", 7, "delta_a"): ("0.68379", "the entry repeats beta's 0.58336; the MATLAB run prints 0.6838, "
                               "rcsim 0.683797 (and 0.58336 is no fold: the branch passes it)"),
    ("rheinboldt", 0, "delta_a"): ("-.50481", "misplaced decimal point: test_con prints -0.50481 and "
                                   "PITCON's own run -0.505"),
    ("rheinboldt", 3, "beta"): ("0.016232", "misplaced decimal point: test_con prints 0.01623"),
    ("rheinboldt", 6, "r"): ("-0.031604", "misplaced decimal point: test_con prints -0.03160"),
}
RHEINBOLDT_FLOOR = 2e-5
"""Rheinboldt's list is checked to one unit of its last digit or 2e-5, whichever is larger. Not
typos: four entries are off by a little more than one unit of their last digit: at its third
point (delta_e = -0.008) q by 1.4e-5 (printed -0.65541, rcsim -0.6554237), alpha by 1.3e-6 and
delta_a by 8.2e-6 (printed 0.006200, rcsim 0.0062082), and alpha at the fourth by 1.1e-6;
test_con's 5-decimal run of those folds agrees with rcsim to the last digit. The list comes
from PITCON runs with absolute and relative tolerances 1e-4 (pitcon66_prb2.f: RWORK(1) =
RWORK(2) = 0.0001): its digits below 1e-5 are not significant."""


@pytest.fixture(scope="module")
def published_folds(published):
    """rcsim's folds of the trim branch at each published elevator setting (alpha0 = 0)."""
    ac = published[0]
    out = {}
    for de in (-0.05, -0.008, 0.0, 0.05, 0.1):
        wide = de == 0.05  # test_con's second fold at +-4.5 rad: longer steps (folds are located anyway)
        out[de] = steady_rolls(ac, delta_e=de, parameter_range=(-4.6, 4.6) if wide else (-0.75, 0.75),
                               seek_values=0, options=cont.Options(h_max=0.25 if wide else 0.05)).folds
    return out


def _ulp(text: str) -> float:
    return 10.0 ** -len(text.split(".")[1]) if "." in text else 1.0


def _nearest(folds, values):
    return min(folds, key=lambda f: abs(f["p"] - values[0]) + abs(f["delta_a"] - values[6]))


def _check(rows, name, folds_by_de, units_allowed, typos=True, floor=0.0):
    problems = []
    for i, row in enumerate(rows):
        entries = row.split()
        if typos:
            entries = [TYPOS.get((name, i, PUB[j]), (e,))[0] for j, e in enumerate(entries)]
        values = [float(e) for e in entries]
        fold = _nearest(folds_by_de[values[5]], values)
        for j, key in enumerate(PUB):
            tol = max(units_allowed * _ulp(entries[j]), floor) + 1e-12
            if abs(fold[key] - values[j]) > tol:
                problems.append(f"{name} row {i} {key}: printed {entries[j]}, rcsim {fold[key]:.7f}")
    return problems


@pytest.mark.parametrize("name, rows, units, floor", [
    ("test_con F90", OUT_F90, 0.5, 0.0), ("test_con MATLAB", OUT_M, 0.5, 0.0),
    ("PITCON run", PITCON_RUN, 0.5, 0.0), ("melhem", MELHEM_RHEINBOLDT, 1.0, 0.0),
    ("rheinboldt", RHEINBOLDT, 1.0, RHEINBOLDT_FLOOR),
])
def test_published_limit_points(published_folds, name, rows, units, floor):
    assert _check(rows, name, published_folds, units, floor=floor) == []


def test_each_documented_typo_fails_as_printed_and_passes_corrected(published_folds):
    lists = {"melhem": MELHEM_RHEINBOLDT, "rheinboldt": RHEINBOLDT}
    for (name, i, key), (fixed, _) in TYPOS.items():
        floor = RHEINBOLDT_FLOOR if name == "rheinboldt" else 0.0
        as_printed = _check([lists[name][i]], name, published_folds, 1.0, typos=False, floor=floor)
        assert any(f" {key}: printed" in p for p in as_printed), (name, i, key)
        entries = lists[name][i].split()
        entries[PUB.index(key)] = fixed
        fold = _nearest(published_folds[float(entries[5])], [float(e) for e in entries])
        assert abs(fold[key] - float(fixed)) <= _ulp(fixed), (name, i, key)


def test_melhem_points_satisfy_q_not_p_in_the_alpha_equation(published):
    """test_con's comment says Melhem's paper has B(4,1) = 1, B(4,2) = 0 (p, not q, in alpha');
    the listed numbers satisfy the q version (rcsim's Eq. 1) and not the p one."""
    c = published[0].coefficients
    entries = MELHEM_RHEINBOLDT[4].split()  # a row without typos
    x = np.r_[[float(e) for e in entries], 0.0]
    f = rcsim_f(x, c)
    assert np.max(np.abs(f)) < 2e-3  # 5 printed digits of terms up to ~50
    swapped = f[3] - x[1] + x[0]  # alpha' with p in place of q
    assert abs(swapped) > 1.0


# --- the generic continuation on problems with known answers --------------------------------

def _toy(F, dF):
    return (lambda y, mu: np.atleast_1d(F(y, mu)), lambda y, mu: np.atleast_2d(dF(y, mu)))


def test_continuation_through_the_fold_of_y2_plus_mu():
    """y' = y^2 + mu: a fold at (0, 0); stable (F_y = 2y < 0) for y < 0."""
    F, J = _toy(lambda y, mu: y[0] ** 2 + mu, lambda y, mu: [[2 * y[0], 1.0]])
    curve = cont.trace(F, J, [-1.0], -1.0, cont.Options(mu_range=(-4.0, 1.0)))
    assert [sp.kind for sp in curve.folds] == ["fold"] and [sp.kind for sp in curve.changes] == ["real"]
    z = curve.z[curve.folds[0].index]
    assert abs(z[0]) < 1e-9 and abs(z[1]) < 1e-12
    np.testing.assert_allclose(curve.z[:, 0] ** 2 + curve.z[:, 1], 0.0, atol=1e-10)
    ends = curve.z[[0, -1]]
    assert sorted(ends[:, 1]) == pytest.approx([-4.0, -4.0]) and sorted(ends[:, 0]) == pytest.approx([-2, 2])
    regular = curve.point_type == cont.REGULAR
    assert np.all(curve.stable[regular] == (curve.z[regular, 0] < 0))


def test_continuation_through_both_folds_of_an_s_curve():
    """y' = -(y^3 - y + mu): folds at y = +-1/sqrt(3), mu = -+2/(3 sqrt 3)."""
    F, J = _toy(lambda y, mu: -(y[0] ** 3 - y[0] + mu), lambda y, mu: [[-(3 * y[0] ** 2 - 1), -1.0]])
    curve = cont.trace(F, J, [-1.5], 1.875, cont.Options(mu_range=(-2.0, 2.0)))
    folds = sorted((curve.z[sp.index] for sp in curve.folds), key=lambda z: z[0])
    m = 2 / (3 * math.sqrt(3))
    np.testing.assert_allclose(folds, [[-1 / math.sqrt(3), -m], [1 / math.sqrt(3), m]], atol=1e-9)
    dy = np.diff(curve.z[:, 0])
    assert np.all(dy < 0) or np.all(dy > 0)  # one curve, in order along y
    assert curve.stops[0].startswith("left the range") and curve.stops[1].startswith("left the range")


def test_hopf_point_is_located_where_the_complex_pair_crosses():
    """y' = A(mu) (y - c(mu)), A = [[mu - 0.3, -1], [1, mu - 0.3]]: eigenvalues mu - 0.3 +- i."""
    def F(y, mu):
        A = np.array([[mu - 0.3, -1.0], [1.0, mu - 0.3]])
        return A @ (y - np.array([mu, mu**2]))

    def J(y, mu):
        A = np.array([[mu - 0.3, -1.0], [1.0, mu - 0.3]])
        d = y - np.array([mu, mu**2])
        return np.column_stack([A, d - A @ np.array([1.0, 2 * mu])])

    curve = cont.trace(F, J, [0.0, 0.0], 0.0, cont.Options(mu_range=(-1.0, 1.0)))
    assert curve.folds == () and [sp.kind for sp in curve.changes] == ["hopf"]
    z = curve.z[curve.changes[0].index]
    assert z[-1] == pytest.approx(0.3, abs=1e-10)
    np.testing.assert_allclose(z[:2], [0.3, 0.09], atol=1e-10)


# --- linearisation ----------------------------------------------------------------------------

def test_full_A_matches_central_differences_and_B_the_control_terms(rng):
    for aircraft in ("fc1", "fc2"):
        c = rcsim.flight_condition(aircraft).coefficients
        for x in random_plant_states(rng, 40, c.alpha0):
            delta = rng.uniform(-0.3, 0.3, 3)
            A, B = full_jacobians(x, delta, c)
            fd = np.empty((7, 7))
            for k in range(7):
                e = np.zeros(7)
                e[k] = 1e-6
                fd[:, k] = (_vec(full_model(x + e, delta, c))
                            - _vec(full_model(x - e, delta, c))) / 2e-6
            np.testing.assert_allclose(A, fd, rtol=1e-6, atol=1e-6 * (1 + np.abs(A).max()))
            # the model is affine in the controls: B is the coefficient of delta, exactly
            for k in range(3):
                e = np.zeros(3)
                e[k] = 1.0
                np.testing.assert_allclose(B[:, k],
                                           _vec(full_model(x, delta + e, c))
                                           - _vec(full_model(x, delta, c)),
                                           atol=1e-9)
            dal = x[1] - c.alpha0
            assert B[3].tolist() == pytest.approx([c.l_da + c.l_alphada * dal, c.l_dr, 0.0])
            assert B[4].tolist() == pytest.approx([c.n_da + c.n_alphada * dal, c.n_dr, 0.0])
            np.testing.assert_allclose(B[[1, 2, 5]], [[0, 0, c.z_de], [c.y_da, c.y_dr, 0], [0, 0, c.mbar_de]])
            assert not B[[0, 6]].any()
        # at dalpha = 0 the p, r, q rows are Eq. (6)'s B
        _, B0 = full_jacobians(embed(np.array([c.alpha0, 0, 0, 0, 0]), c), np.zeros(3), c)
        np.testing.assert_allclose(B0[3:6], np.array(B_matrix(c)))


def test_rate_model_is_the_full_model_without_gravity(rng):
    c = rcsim.flight_condition("fc1").coefficients._replace(theta0=0.2)
    for _ in range(20):
        y, d = rng.uniform(-0.5, 0.5, 5), rng.uniform(-0.3, 0.3, 3)
        x = np.r_[0.0, y, 0.2]
        np.testing.assert_array_equal(rate_model(y, d, c), _vec(full_model(x, d, c))[1:6])
        grav_free = c._replace(gV=0.0)
        x_any = np.r_[rng.uniform(-3, 3), y, rng.uniform(-1, 1)]
        np.testing.assert_allclose(rate_model(y, d, c), _vec(full_model(x_any, d, grav_free))[1:6],
                                   atol=1e-12)
        A, B = rate_jacobians(y, d, c)
        Af, Bf = full_jacobians(x, d, c)
        np.testing.assert_array_equal(A, Af[1:6, 1:6])
        np.testing.assert_array_equal(B, Bf[1:6])


def test_the_seek_grid_is_the_plant_evaluated_column_by_column(rng):
    """steady_states evaluates its grid in one call of the plant mapped over the columns: the
    same numbers, to the bit, as one call per state (a NaN state, a singular point of the
    grid, stays NaN)."""
    from rcsim.analysis.trim import RATE_SLICE, _plant
    from rcsim.model.layout import PHI, THETA

    ac = rcsim.flight_condition("fc1")
    X = random_plant_states(rng, 301, ac.coefficients.alpha0).T.copy()
    X[:, 7] = np.nan
    delta = np.array([0.2, -0.01, -0.05])
    each = np.stack([rate_model(X[RATE_SLICE, k], delta, ac.coefficients) for k in range(X.shape[1])], axis=1)
    X[THETA] = ac.coefficients.theta0  # rate_model's states: theta = theta0, phi irrelevant
    X[PHI] = 0.0
    mapped = _plant().xdot_columns(X, delta, ac.coefficients)[RATE_SLICE]
    assert np.array_equal(mapped, each, equal_nan=True) and np.isnan(mapped[:, 7]).all()


def test_linearise_and_its_statespace():
    c = rcsim.flight_condition("fc1").coefficients
    s = trim(c, [0.0, 0.0, 0.0])
    np.testing.assert_allclose(s.y, [c.alpha0, 0, 0, 0, 0], atol=1e-14)  # delta = 0 is the trim
    lin = linearise(s.y, s.delta, c, model="rate")
    assert lin.stable and lin.A.shape == (5, 5) and lin.B.shape == (5, 3)
    np.testing.assert_allclose(np.sort_complex(lin.eigenvalues), np.sort_complex(s.eigenvalues))
    full = linearise(embed(s.y, c), s.delta, c)
    assert full.states[0] == "phi" and full.A.shape == (7, 7)
    with pytest.raises(ValueError, match="full"):
        linearise(s.y, s.delta, c, model="half")
    control = pytest.importorskip("control")
    sys = lin.statespace()
    assert isinstance(sys, control.StateSpace)
    np.testing.assert_allclose(np.sort_complex(control.poles(sys)), np.sort_complex(lin.eigenvalues))
    assert list(sys.input_labels) == ["delta_a", "delta_r", "delta_e"]


def test_trim_fails_clearly():
    c = rcsim.flight_condition("fc1").coefficients
    with pytest.raises(SteadyStateError, match="did not converge"):
        trim(c, [0.3, 0.0, -0.05], y0=[5.0, 5.0, 50.0, 5.0, 5.0], max_iter=3)


# --- the aircraft diagram: completeness, folds and stability changes ---------------------------

@pytest.fixture(scope="module")
def fig1_diagram():
    return steady_rolls(rcsim.flight_condition("fc1"), delta_e=math.radians(-3.1))


def test_every_steady_state_is_on_a_branch(fig1_diagram):
    """The branches against the independent p-reduction of trim.steady_states."""
    c = rcsim.flight_condition("fc1").coefficients
    for da_deg in (-33.0, -12.0, 7.0, 20.0, 31.0):
        delta = np.array([math.radians(da_deg), 0.0, math.radians(-3.1)])
        states = steady_states(c, delta)
        on = []
        for b in fig1_diagram.branches:
            d = b.mu - delta[0]
            for i in np.flatnonzero(d[:-1] * d[1:] <= 0):
                y = b.y[i] + d[i] / (d[i] - d[i + 1]) * (b.y[i + 1] - b.y[i])
                on.append(trim(c, delta, y).y)
        assert len(on) == len(states) >= 3, da_deg
        for s in states:
            assert min(np.linalg.norm(s.y - y) for y in on) < 1e-8


def test_stability_changes_are_where_eigenvalues_cross(fig1_diagram):
    d = fig1_diagram
    assert {c.kind for c in d.changes} == {"real", "hopf"}
    for ch in d.changes:
        re = np.real(ch.eigenvalues)
        k = np.argmin(np.abs(re))
        assert abs(re[k]) < 1e-8
        if ch.kind == "hopf":
            assert abs(ch.eigenvalues[k].imag) > 0.1
    for b in d.branches:
        n_unstable = np.sum(np.real(b.eigenvalues) > 0, axis=1)
        regular = np.flatnonzero(b.point_type == cont.REGULAR)
        for i, j in zip(regular[:-1], regular[1:], strict=True):
            if n_unstable[i] != n_unstable[j]:  # a located change lies between them
                assert set(b.point_type[i + 1:j]) & {cont.CROSSING, cont.FOLD}, (b.mu[i], b.mu[j])


def test_fold_is_the_extreme_aileron_of_the_beta_parametrised_branch(fig1_diagram):
    """Independently: along the trim branch parametrised by beta (monotonic through the fold,
    unlike p, which turns near it too), delta_a(beta) from the five steady-state equations
    solved for (alpha, p, r, q, delta_a); its maximum is rcsim's fold."""
    c = rcsim.flight_condition("fc1").coefficients
    fold = max((f for f in fig1_diagram.folds if f.branch == 0), key=lambda f: f.mu)
    de = math.radians(-3.1)

    def delta_a_of(beta):
        def G(u):
            return rate_model(np.array([u[0], beta, u[1], u[2], u[3]]), np.array([u[4], 0.0, de]), c)
        u = np.array([fold["alpha"], fold["p"], fold["r"], fold["q"], fold.mu])
        for _ in range(30):  # Newton with a forward-difference Jacobian (not rcsim's analytic one)
            g = G(u)
            D = np.column_stack([(G(u + 1e-7 * e) - g) / 1e-7 for e in np.eye(5)])
            u = u - np.linalg.solve(D, g)
        assert np.max(np.abs(G(u))) < 1e-11
        return u[4]

    b0 = fold["beta"]
    best = minimize_scalar(lambda b: -delta_a_of(b), bracket=(b0 - 0.02, b0, b0 + 0.02), tol=1e-10)
    assert -best.fun == pytest.approx(fold.mu, abs=1e-9)
    assert best.x == pytest.approx(b0, abs=1e-4)  # the argument of a quadratic maximum: sqrt(tol)


def test_trim_branch_is_stable_at_trim_and_loses_stability_at_hopf_points(fig1_diagram):
    b = fig1_diagram.branches[0]
    assert b.mu[b.start] == 0.0 and b.stable[b.start]
    assert b.stops[0].startswith("left the range") and b.stops[1].startswith("left the range")
    hopf = sorted(c.mu for c in fig1_diagram.changes if c.branch == 0 and c.kind == "hopf")
    stable_mu = b.mu[b.stable & (b.point_type == cont.REGULAR)]
    assert len(hopf) == 2 and hopf[0] < 0 < hopf[1]
    assert stable_mu.min() >= hopf[0] - 1e-12 and stable_mu.max() <= hopf[1] + 1e-12


def test_continuation_in_a_coefficient_by_name():
    """Continuing in l_da through FC1's value gives the same steady state there as trim."""
    ac = rcsim.flight_condition("fc1")
    c = ac.coefficients
    d = steady_rolls(ac, delta_a=0.2, delta_e=-0.05, parameter="l_da", parameter_range=(-60.0, -30.0),
                     seek_values=0)
    b = d.branches[0]
    assert b.mu[b.start] == c.l_da and np.all(b["delta_a"] == 0.2)
    np.testing.assert_allclose(b.y[b.start], trim(c, [0.2, 0.0, -0.05]).y, atol=1e-10)
    i = np.argmin(np.abs(b.mu + 40.0))
    c2 = c._replace(l_da=float(b.mu[i]))
    assert np.linalg.norm(rate_model(b.y[i], [0.2, 0.0, -0.05], c2)) < 1e-9
    with pytest.raises(rcsim.InputError, match="unknown control or coefficient"):
        steady_rolls(ac, parameter="l_xx", parameter_range=(0, 1))


# --- files, CLI, plots ------------------------------------------------------------------------

def test_rolls_file_round_trip(fig1_diagram, tmp_path):
    path = write_rolls(fig1_diagram, tmp_path / "r.h5")
    assert is_rolls_file(path) and not is_rolls_file(tmp_path / "missing.h5")
    back = read_rolls(path)
    assert len(back.branches) == len(fig1_diagram.branches)
    for a, b in zip(back.branches, fig1_diagram.branches, strict=True):
        np.testing.assert_array_equal(a.y, b.y)
        np.testing.assert_array_equal(a.eigenvalues, b.eigenvalues)
        np.testing.assert_array_equal(a.stable, b.stable)
        assert a.start == b.start and a.stops == b.stops
    assert [(p.kind, p.branch, p.mu) for p in back.changes] == [(p.kind, p.branch, p.mu)
                                                                 for p in fig1_diagram.changes]
    assert all(p.located for p in (*back.folds, *back.changes)) and fig1_diagram.stats["not_located"] == 0
    with pytest.raises(rcsim.OutputExistsError):
        write_rolls(fig1_diagram, path)


def _run(*args):
    return runner.invoke(app, [str(a) for a in args])


def test_cli_rolls_writes_the_documented_file(tmp_path, published):
    out = tmp_path / "r.h5"
    r = _run("rolls", published[1], "--delta-e-deg", f"{math.degrees(-0.05)!r},0", "--delta-a-deg", "-30:30",
             "--out", out)
    assert r.exit_code == 0, r.output
    assert "wrote" in r.output and "fold delta_a" in r.output
    with h5py.File(out, "r") as f:
        assert f.attrs["format"] == FORMAT and f.attrs["kind"] == "rolls"
        for key in ("rcsim_version", "created", "alpha0", "parameter", "provenance"):
            assert key in f.attrs
        assert f.attrs["alpha0"] == 0.0
        units = {"p": "rad/s", "q": "rad/s", "r": "rad/s", "alpha": "rad", "beta": "rad",
                 "delta_a": "rad", "delta_e": "rad", "delta_r": "rad"}
        des = set()
        for g in f["branches"].values():
            for k, u in units.items():
                assert g[k].attrs["units"] == u
            assert g["stable"].dtype == bool and g["eigenvalues"].shape == (len(g["p"]), 5)
            assert np.all(np.abs(g["delta_a"][()]) <= math.radians(30) + 1e-12)
            des.add(round(float(g["delta_e"][0]), 9))
        assert des == {-0.05, 0.0}
        folds = f["folds"]
        n = len(folds["p"])
        assert n >= 4
        assert all(folds[k].shape == (n,) and folds[k].attrs["units"] == u for k, u in units.items())
    # delta_e = -0.05 rad: Melhem & Rheinboldt's fold at delta_a = 0.50919 rad is there
    assert np.min(np.abs(folds_of(out) - 0.50919)) < 1e-5
    plot_dir = tmp_path / "fig"
    r = _run("plot", out, "--out", plot_dir)
    assert r.exit_code == 0, r.output
    assert (plot_dir / "r_diagram.png").stat().st_size > 10_000
    again = _run("rolls", "fc1", "--delta-e-deg", "0", "--out", out)
    assert again.exit_code == 2 and "--force" in again.output


def folds_of(path):
    with h5py.File(path, "r") as f:
        return f["folds"]["delta_a"][()]


@pytest.mark.parametrize("args, where", [
    (["nope", "--delta-e-deg", "0"], "AIRCRAFT"),
    (["fc1", "--delta-e-deg", "0", "--delta-a-deg", "20:-20"], "--delta-a-deg"),
    (["fc1", "--delta-e-deg", "0", "--delta-a-deg", "-20"], "--delta-a-deg"),
    (["fc1", "--delta-e-deg", "0", "--delta-a-deg", "a:b"], "--delta-a-deg"),
    (["fc1", "--delta-e-deg", "x"], "--delta-e-deg"),
])
def test_cli_rolls_bad_input_exits_2_with_one_line(tmp_path, args, where):
    out = tmp_path / "r.h5"
    r = _run("rolls", *args, "--out", out)
    assert r.exit_code == 2, r.output
    line = r.output.strip()
    assert len(line.splitlines()) == 1 and line.startswith("error:") and where in line, line
    assert list(tmp_path.iterdir()) == []


def test_bad_parameter_file_names_file_and_key(tmp_path):
    bad = tmp_path / "ac.yaml"
    bad.write_text("V_ftps: 900\ncoefficients: {l_beta: -9.99}\n")
    r = _run("rolls", bad, "--delta-e-deg", "0", "--out", tmp_path / "r.h5")
    assert r.exit_code == 2 and str(bad) in r.output and "coefficients." in r.output
    assert not (tmp_path / "r.h5").exists()


def test_plot_draws_several_rolls_files_side_by_side(tmp_path, fig1_diagram):
    a = write_rolls(fig1_diagram, tmp_path / "a.h5")
    b = write_rolls(roll_diagrams(with_alpha0(rcsim.flight_condition("fc1"), 0.0), [math.radians(-3.1)],
                                  seek_values=0), tmp_path / "b.h5")
    r = _run("plot", a, b, "--out", tmp_path)
    assert r.exit_code == 0, r.output
    assert (tmp_path / "a+b_diagrams.png").stat().st_size > 10_000


# --- Fig. 1 -----------------------------------------------------------------------------------

def test_fig1_is_captured_by_the_stable_steady_roll_of_the_trim_branch(fig1_diagram):
    ac = rcsim.flight_condition("fc1")
    res = rcsim.run(rcsim.load_config(rcsim.io.config.packaged_configs_dir() / "fc1_open_loop.yaml"))
    a = analyse_jump(res, ac, fig1_diagram)
    assert not a.jump and a.captured.stable
    np.testing.assert_allclose(a.captured.y, a.quasi_static.y, atol=1e-10)
    # the late mean is nearer the captured roll than any other steady roll
    others = sorted(np.linalg.norm(s.y - a.late) for s in a.steady)
    assert others[0] == a.distance and others[1] > 1.5 * a.distance
    text = describe(a, fig1_diagram)
    assert "not a jump" in text and f"{math.degrees(a.beta_min):.1f}" in text


def test_quasi_static_path_stops_at_the_fold(fig1_diagram):
    c = rcsim.flight_condition("fc1").coefficients
    fold = max(f.mu for f in fig1_diagram.folds if f.branch == 0)
    qs, at = quasi_static(fig1_diagram, c, np.array([fold + 0.01, 0.0, math.radians(-3.1)]))
    assert qs is None and at == pytest.approx(fold)
    qs, at = quasi_static(fig1_diagram, c, np.array([fold - 0.01, 0.0, math.radians(-3.1)]))
    assert at is None and qs.residual < 1e-11


def test_stable_flags_mark_exactly_the_stable_set(fig1_diagram):
    """Regular points: stable iff no eigenvalue in Re >= 0; a located change is flagged stable
    only where it bounds a stable part (not at a fold between two unstable parts)."""
    for b in fig1_diagram.branches:
        regular = b.point_type == cont.REGULAR
        np.testing.assert_array_equal(b.stable[regular], np.all(np.real(b.eigenvalues[regular]) < 0, axis=1))
        for i in np.flatnonzero(~regular & (b.point_type != cont.END)):
            neighbours = [j for j in (i - 1, i + 1) if 0 <= j < len(b) and b.point_type[j] == cont.REGULAR]
            assert b.stable[i] == any(b.stable[j] for j in neighbours), (b.mu[i], b.point_type[i])


def test_more_aileron_makes_the_same_open_loop_jump(fig1_diagram):
    """At 24 deg (past rcsim's threshold near 21 deg, short of the fold at 35.7 deg, so a
    quasi-static roll exists) the run ends about a roll of an isolated high-rate branch."""
    ac = rcsim.flight_condition("fc1")
    cfg = rcsim.load_config(rcsim.io.config.packaged_configs_dir() / "fc1_open_loop.yaml")
    a = analyse_jump(rcsim.run(cfg.with_updates({"controller.delta_a_deg": 24.0})), ac, fig1_diagram)
    assert a.quasi_static is not None and a.jump
    assert abs(a.captured.p) > math.radians(290) > abs(a.quasi_static.p)
    assert "is a jump" in describe(a, fig1_diagram)
