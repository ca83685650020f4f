"""A law defined outside the package: a PID autopilot, written as a new user would write one
(docs/writing-a-law.md walks through this file). Nothing in it is backstepping: the proof
that a law is one file plus ``register``, and that plots and metrics find its signals by role.

Conventions (rcsim's, those of the paper's Eq. 1):
- the plant state ``inp.x`` is ``(phi, alpha, beta, p, r, q, theta)`` (rad, rad/s): note r
  before q; it is the state the controller *measures* (with sensor noise, if configured);
- the command ``delta`` is ``(delta_a, delta_r, delta_e)`` (rad), positive as in Eq. (1): for
  FC1, a positive aileron rolls left (l_da < 0), a positive rudder yaws left (n_dr < 0), a
  positive elevator pitches down (mbar_de < 0);
- ``inp.ref`` are the command generators' outputs: ``x1r = (phi_r, alpha_r, beta_r)`` and its
  derivatives ``x1r_d``, ``x1r_dd`` (CasADi 3-vectors);
- everything is a CasADi expression: write arithmetic as usual, use ``casadi`` functions
  (``ca.sin``, ``ca.fmin``, ``ca.if_else``), not numpy's.

The law: with the tracking errors ``e = x1 - x1r``,

    delta_a = kp_a e_phi + ki_a int e_phi + kd_a (p - phi_r')         (roll: l_da < 0)
    delta_e = kp_e e_alpha + ki_e int e_alpha + kd_e (q - alpha_r')   (pitch: mbar_de < 0)
    delta_r = -kp_r e_beta - kd_r r                                   (sideslip and yaw damping)
"""

from __future__ import annotations

from typing import Literal

import casadi as ca

from rcsim.base.schema import Model, NonNegFloat, Vec3Pos
from rcsim.laws import Built, Law, LawInput, LawOutput, register
from rcsim.model.layout import BlockSpec, Role, SignalSpec, vector

E_INT = BlockSpec("e_int", ("e_int_phi", "e_int_alpha", "e_int_beta"), "rad s")
"""The integral of the tracking error (the law's own state)."""


class PIDConfig(Model):
    """``controller: {law: pid, kp: [a, r, e], ki: [a, e], kd: [a, r, e]}`` (gains per surface)."""

    law: Literal["pid"]
    kp: Vec3Pos
    kd: Vec3Pos
    ki_a: NonNegFloat = 0.0
    ki_e: NonNegFloat = 0.0


def control(inp: LawInput) -> LawOutput:
    """The PID law of the module docstring."""
    kp, kd, ki = inp.p["kp"], inp.p["kd"], inp.p["ki"]
    phi, alpha, beta, p, r, q = (inp.x[i] for i in range(6))
    e = inp.x1 - inp.ref.x1r
    e_int = inp.s["e_int"]
    delta_a = kp[0] * e[0] + ki[0] * e_int[0] + kd[0] * (p - inp.ref.x1r_d[0])
    delta_r = -kp[1] * e[2] - kd[1] * r
    delta_e = kp[2] * e[1] + ki[1] * e_int[1] + kd[2] * (q - inp.ref.x1r_d[1])
    return LawOutput(delta=ca.vertcat(delta_a, delta_r, delta_e), rates={"e_int": e},
                     signals={"e": e, "e_int": e_int})


def build(ctx) -> Built:
    """The gains of the config, as the law's parameters."""
    c = ctx.controller
    return Built(params={"kp": c.kp, "kd": c.kd, "ki": [c.ki_a, c.ki_e]})


LAW = register(Law(
    name="pid", label="PID (test law)", config=PIDConfig, control=control, build=build,
    params=(vector("kp", 3, "1"), vector("kd", 3, "s"), vector("ki", 2, "1/s")),
    blocks=(E_INT,),
    signals=(SignalSpec("e", ("phi", "alpha", "beta"), "rad", Role.TRACKING_ERROR,
                        of=("phi", "alpha", "beta")),
             SignalSpec("e_int", E_INT.entries, E_INT.units, Role.INTERNAL)),
))
