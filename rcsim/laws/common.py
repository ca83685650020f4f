"""What every backstepping law does first: read its states, advance the command generators
and run Step 1 (Eqs. 13-19). One definition, shared by every law built on Step 1."""

from __future__ import annotations

from ..base.jit import jit
from ..model.layout import ALPHA, BETA, PHI, THETA, P, Q, R
from ..model.linalg3 import add, mtv, scale, sub
from ..model.plant import N_WP, N_WQ, N_WR, f2_rows
from ..model.reference import command_rhs, x1r_derivatives
from .backstep import lambda_hat_dot, step1, x2d_dot_split


@jit
def backstep_front(y, kn, lp, L, out):
    """Unpack the closed-loop state ``y``, evaluate Step 1 and write the derivatives of the
    reference, xs and lambda_hat blocks into ``out``.

    Returns ``(x1, x2, theta, xt, z1, x2d, z2, G1_, G1_inv, x1r_d, x1r_dd, lambda_hat)``.
    """
    x1 = (y[PHI], y[ALPHA], y[BETA])
    x2 = (y[P], y[R], y[Q])
    theta = y[THETA]
    o = L.ref
    ref = (y[o], y[o + 1], y[o + 2], y[o + 3], y[o + 4], y[o + 5])
    xs = (y[L.xs], y[L.xs + 1], y[L.xs + 2])
    lambda_hat = (y[L.lam], y[L.lam + 1])
    x1r, x1r_d, x1r_dd = x1r_derivatives(ref)
    xt, z1, x2d, z2, G1_, G1_inv = step1(x1, x2, theta, xs, x1r, x1r_d, lambda_hat, kn, lp)
    out[o], out[o + 1], out[o + 2] = command_rhs(ref[0:3], lp.phi_star, lp.lam_r)
    out[o + 3], out[o + 4], out[o + 5] = command_rhs(ref[3:6], lp.alpha_star, lp.lam_r)
    out[L.xs], out[L.xs + 1], out[L.xs + 2] = xt
    out[L.lam], out[L.lam + 1] = lambda_hat_dot(x1, z1, kn, lp)
    return x1, x2, theta, xt, z1, x2d, z2, G1_, G1_inv, x1r_d, x1r_dd, lambda_hat


@jit
def solve_triangular_law(u, ds, gamma1_sgn_D1_u_s1):
    """Eq. (26): solve ``Ds delta + [gamma1 sgn(D1) u_s1 delta_r, 0, 0] = u`` for delta.

    ``delta_r`` and ``delta_e`` come first; ``delta_a`` then uses ``delta_r`` (no algebraic
    loop). ``ds`` is the diagonal of ``Ds``.
    """
    delta_r = u[1] / ds[1]
    delta_e = u[2] / ds[2]
    delta_a = (u[0] - gamma1_sgn_D1_u_s1 * delta_r) / ds[0]
    return (delta_a, delta_r, delta_e)


@jit
def f2_times(x, w, kn):
    """``f2(x) w`` for any parameter vector ``w`` (17,) laid out as (w_p, w_r, w_q) (Eq. 2)."""
    F_p, F_r, F_q = f2_rows(x, kn)
    a = 0.0
    for j in range(N_WP):
        a += F_p[j] * w[j]
    b = 0.0
    for j in range(N_WR):
        b += F_r[j] * w[N_WP + j]
    c = 0.0
    for j in range(N_WQ):
        c += F_q[j] * w[N_WP + N_WR + j]
    return (a, b, c)


@jit
def cancel_model(y, kn, lp, L, out, w, lam, use_lambda_hat):
    """Step 1, then the model-cancelling part of Step 2 shared by the laws that invert a model
    of B (docs/baselines.md): ``v = h10 + h11 lam - f2(x) w - C2 z2 - G1^T z1`` (Eqs. 21-23).

    ``lam`` is the lambda of the model, or the Step-1 estimate if ``use_lambda_hat``.
    Returns ``(v, z1, z2, x2d, h11_z_alpha, h11_y_beta)``.
    """
    x1, x2, theta, xt, z1, x2d, z2, G1_, G1_inv, x1r_d, x1r_dd, lambda_hat = (
        backstep_front(y, kn, lp, L, out))
    h10, h11a, h11b = x2d_dot_split(x1, x2, theta, xt, z1, x2d, x1r_d, x1r_dd, lambda_hat,
                                    G1_, G1_inv, kn, lp)
    if use_lambda_hat:
        lam = lambda_hat
    x2d_dot = add(h10, add(scale(lam[0], h11a), scale(lam[1], h11b)))
    v = sub(sub(sub(x2d_dot, f2_times(y, w, kn)), scale(lp.C2, z2)), mtv(G1_, z1))
    return v, z1, z2, x2d, h11a, h11b
