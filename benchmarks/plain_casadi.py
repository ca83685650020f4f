"""The plain CasADi script a control engineer would write for the paper's closed loops: the
strongest simple alternative to rcsim, and the one ``benchmarks/bench.py`` times rcsim against.

Written from the paper's equations (docs/model.md), not from rcsim's code: the closed loop of
Fig. 2 (AVSC, Eq. 29) or Figs. 4-7 (the adaptive law, Eqs. 35, 37, its regressor from Eq. 27
with x2d' by AD) as one SX expression, integrated by SUNDIALS CVODES with exact Jacobians
and ``jit`` (CasADi compiles the integrator's functions with the C compiler at build time),
called through ``Function.buffer`` on preallocated numpy arrays (no conversions), and the
deflections re-evaluated at the output times by a mapped function. It uses rcsim only for the
aircraft data (``rcsim.flight_condition``) and the SDU factors' signs.

    python benchmarks/plain_casadi.py      # times FC1 AVSC and FC1 adaptive
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import casadi as ca
import numpy as np

import rcsim


def _plant(x, d, c):
    """Eq. (1)."""
    phi, alpha, beta, p, r, q, th = (x[i] for i in range(7))
    da, dr, de = d[0], d[1], d[2]
    dal = alpha - c.alpha0
    grav = c.gV * (ca.cos(th) * ca.cos(phi) - math.cos(c.theta0))
    return ca.vertcat(
        p + q * ca.tan(th) * ca.sin(phi) + r * ca.tan(th) * ca.cos(phi),
        q - p * beta + c.z_alpha * dal + grav + c.z_de * de,
        c.y_beta * beta + p * (math.sin(c.alpha0) + dal) - r * math.cos(c.alpha0)
        + c.gV * ca.cos(th) * ca.sin(phi) + c.y_da * da + c.y_dr * dr,
        c.l_beta * beta + c.l_q * q + c.l_r * r + (c.l_betaalpha * beta + c.l_ralpha * r) * dal + c.l_p * p
        - c.i1 * q * r + (c.l_da + c.l_alphada * dal) * da + c.l_dr * dr,
        c.n_beta * beta + c.n_r * r + c.n_p * p + c.n_palpha * p * dal - c.i3 * p * q + c.n_q * q
        + (c.n_da + c.n_alphada * dal) * da + c.n_dr * dr,
        c.mbar_alpha * dal + c.mbar_q * q + c.i2 * p * r - c.m_alphadot * p * beta + c.m_alphadot * grav
        + c.mbar_de * de,
        q * ca.cos(phi) - r * ca.sin(phi))


def _x2d(x1, th, xs, x1r, x1r_d, lh, gV, a0, C1, K0):
    """Eq. (15)."""
    phi, alpha, beta = x1[0], x1[1], x1[2]
    f10 = ca.vertcat(0, gV * (ca.cos(th) * ca.cos(phi) - 1), gV * ca.cos(th) * ca.sin(phi))
    f11 = ca.vertcat(ca.horzcat(0, 0), ca.horzcat(alpha - a0, 0), ca.horzcat(0, beta))
    G1 = ca.vertcat(ca.horzcat(1, ca.tan(th) * ca.cos(phi), ca.tan(th) * ca.sin(phi)),
                    ca.horzcat(-beta, 0, 1),
                    ca.horzcat(math.sin(a0) + alpha - a0, -math.cos(a0), 0))
    xt = x1 - x1r
    z1 = xt + K0 * xs
    v = x1r_d - f10 - f11 @ lh - C1 * z1 - K0 * xt
    return ca.solve(G1, v), z1, xt, G1, f10, f11


@dataclass
class PlainRun:
    """One built closed loop: ``run(gamma)`` integrates it (gamma_i, the SDU design parameters,
    are the closed loop's parameters: a sweep over them reuses the build) and returns the
    states (m, n) and the deflections (m, 3) at the output times after t = 0."""

    F: ca.Function
    D: ca.Function
    x0: np.ndarray
    t: np.ndarray
    gamma: np.ndarray

    def __post_init__(self) -> None:
        m, n = len(self.t), len(self.x0)
        self.Y = np.empty((m - 1, n))
        self.Dv = np.empty((m - 1, 3))
        self.p = np.array(self.gamma, dtype=float)
        self.fb, self.ft = self.F.buffer()
        self.fb.set_arg(0, memoryview(self.x0))
        self.fb.set_arg(2, memoryview(self.p))
        self.fb.set_res(0, memoryview(self.Y))
        self.db, self.dt = self.D.buffer()
        self.db.set_arg(0, memoryview(self.Y))
        self.db.set_arg(1, memoryview(self.p))
        self.db.set_res(0, memoryview(self.Dv))

    def run(self, gamma=None) -> tuple[np.ndarray, np.ndarray]:
        if gamma is not None:
            self.p[:] = gamma
        self.ft()
        self.dt()
        return self.Y, self.Dv


def build(fc: str = "fc1", law: str = "avsc", rtol: float = 1e-8, atol: float = 1e-10, jit: bool = True,
          duration: float = 10.0, n_out: int = 2001, gamma=None) -> PlainRun:
    """The closed loop of the paper's Fig. 2 (``avsc``) or Fig. 4 with gamma2 = 1.00
    (``adaptive``) at ``fc``, as a :class:`PlainRun`."""
    c = rcsim.flight_condition(fc).coefficients
    B = np.array([[c.l_da, c.l_dr, 0], [c.n_da, c.n_dr, 0], [0, 0, c.mbar_de]])
    minors = np.array([B[0, 0], np.linalg.det(B[:2, :2]), np.linalg.det(B)])
    signs = np.sign(minors)
    gamma0 = np.array(gamma if gamma is not None else ((0.5, 0.5, 0.1) if law == "avsc" else (1.0, 1.0, 0.2)))
    gamma = ca.SX.sym("gamma", 3)
    ds = signs * np.r_[1.0, signs[:2]] * gamma  # sgn(d*_i) gamma_i
    C1, C2 = (10.0, 20.0) if law == "avsc" else (4.0, 4.0)
    K0, lam_r, a0 = np.ones(3), 1.5, c.alpha0
    phi_s, alpha_s = math.radians(360.0), math.radians(10.0)
    # state: plant (7), generators (6), xs (3), lambda_hat (2), [u_s1_hat (1), w_a_hat (42)]
    n = 18 if law == "avsc" else 61
    x = ca.SX.sym("x", n)
    pl, ref, xs, lh = x[0:7], x[7:13], x[13:16], x[16:18]
    x1, x2, th = pl[0:3], pl[3:6], pl[6]
    x1r, x1r_d, x1r_dd = (ca.vertcat(ref[i], ref[i + 3], 0) for i in range(3))

    def gen(y, ys):
        return ca.vertcat(y[1], y[2], lam_r**3 * (ys - y[0]) - 3 * lam_r**2 * y[1] - 3 * lam_r * y[2])

    x2d, z1, xt, G1, f10, f11 = _x2d(x1, th, xs, x1r, x1r_d, lh, c.gV, a0, C1, K0)
    z2 = x2 - x2d
    lh_d = ca.vertcat(20.0, 20.0) ** -1 * (f11.T @ z1)
    rates = [gen(ref[0:3], phi_s), gen(ref[3:6], alpha_s), xt, lh_d]
    gamma1 = gamma[0]
    if law == "avsc":
        u = -G1.T @ z1 - C2 * z2 - 2.0 * ca.fmin(1, ca.fmax(-1, z2 / 0.9))
        u_s1 = 0.0
    else:
        u_s1, wa = x[18], x[19:61]
        # x2d' = h10 + h11 lambda (Eqs. 22-23) by the chain rule, derivatives by AD
        J = {k: ca.jacobian(x2d, v) for k, v in (("x1", x1), ("th", th), ("xs", xs), ("r", ref), ("lh", lh))}
        dref = ca.vertcat(rates[0], rates[1])
        a = f10 + G1 @ x2
        h10 = J["x1"] @ a + J["th"] * (x2[2] * ca.cos(x1[0]) - x2[1] * ca.sin(x1[0])) + J["xs"] @ xt \
            + J["r"] @ dref + J["lh"] @ lh_d
        h11 = J["x1"] @ f11
        p, r, q = x2[0], x2[1], x2[2]
        beta, dal = x1[2], x1[1] - a0
        grav = c.gV * (ca.cos(th) * ca.cos(x1[0]) - 1)
        Fp = ca.vertcat(beta, q, r, beta * dal, r * dal, p, q * r)
        Fr = ca.vertcat(beta, r, p, p * dal, q, p * q)
        Fq = ca.vertcat(dal, q, p * beta - grav, p * r)
        tail = [ca.vertcat(-h10[i], -h11[i, 0], -h11[i, 1]) for i in range(3)]
        z = ca.SX.zeros
        # Eq. (27) with S^-1 = [[s11, s12, 0], [s12, s22, 0], [0, 0, s33]]: rows p, r, q over
        # s11 (w_p, 1, lambda), s12 w_p, s12 w_r, s12 (1, lambda), s22 (w_r, 1, lambda), s33 (w_q, 1, lambda)
        psi = ca.vertcat(ca.vertcat(Fp, tail[0], z(7), Fr, tail[1], z(9), z(7)).T,
                         ca.vertcat(z(10), Fp, z(6), tail[0], Fr, tail[1], z(7)).T,
                         ca.vertcat(z(10), z(7), z(6), z(3), z(9), Fq, tail[2]).T)
        u = -G1.T @ z1 - psi @ wa - C2 * z2
        rates.append(ca.DM(0))  # placeholder for u_s1_hat', set below
        rates.append((psi.T @ z2) / 2.0)
    d_r = u[1] / ds[1]
    d_e = u[2] / ds[2]
    d_a = (u[0] - gamma1 * signs[0] * u_s1 * d_r) / ds[0]
    delta = ca.vertcat(d_a, d_r, d_e)
    if law != "avsc":
        rates[4] = signs[0] * gamma1 * d_r * z2[0]  # Gamma_s = 1
    xdot = ca.vertcat(_plant(pl, delta, c), *rates)
    t = np.linspace(0.0, duration, n_out)
    opts = {"reltol": rtol, "abstol": atol, "max_num_steps": 100000}
    if jit:
        opts.update(jit=True, compiler="shell", jit_options={"flags": ["-O2"], "verbose": False})
    F = ca.integrator("F", "cvodes", {"x": x, "p": gamma, "ode": xdot}, 0.0, list(t[1:]), opts)
    D = ca.Function("D", [x, gamma], [delta]).map(n_out - 1, [False, True], [False])
    x0 = np.zeros(n)
    x0[1], x0[10] = a0, a0
    return PlainRun(F, D, x0, t, gamma0)


def main() -> None:
    import os
    import tempfile

    os.chdir(tempfile.mkdtemp(prefix="plain-casadi-"))  # CasADi's jit writes its C file here
    for law in ("avsc", "adaptive"):
        start = time.perf_counter()
        pr = build(law=law)
        built = time.perf_counter() - start
        pr.run()
        times = []
        for _ in range(20):
            start = time.perf_counter()
            pr.run()
            times.append(time.perf_counter() - start)
        print(f"FC1 {law}: build (with jit) {built:.2f} s, "
              f"run {np.median(times) * 1e3:.2f} ms (median of 20)")


if __name__ == "__main__":
    main()
