"""The closed loop: plant (full or design model), command generators, the chosen law and the
actuators, built once per *structure* as CasADi functions.

A :class:`Structure` is everything that changes the expression graph (the law and its
structural choices, the plant model, which actuator features are on). Everything else that
varies between runs is a parameter: the vector ``p`` laid out by :attr:`ClosedLoop.params`
(the airframe's coefficients, what the controller knows, the region's bounds, the targets,
the actuator limits, the law's parameters). So one built (and compiled) closed loop serves a
whole sweep, campaign or tuning.

Every function takes ``(t, x, p, u)``: time, the state (:attr:`ClosedLoop.states`), the
parameters and the sampled-data memory ``u`` (:attr:`ClosedLoop.memory`: the held command and
measurement error of a sampled controller; empty otherwise):

- ``ode``: the vector field in CasADi's DAE scheme, on a *segment* of time: with
  ``p_seg = [p; t_a; h]``, ``dx/dtau = h f(t_a + tau h, x)`` for ``tau`` in ``[0, 1]``, so
  that one integrator serves runs, chunks and sample intervals of any length;
- ``outputs``: every recorded signal (:attr:`ClosedLoop.signals`) and the region margins;
- ``margins``: ``(theta_max - |theta|, |det G1| - det_min, deflection_max - max |delta|,
  tracking_max - the largest tracking error, the law's margin)``, each negative outside where
  the run is valid (SPEC 2) or past its stop bounds (``region.deflection_max_deg``,
  ``region.tracking_max_deg``: infinite by default);
- ``sample``: the new memory at a sample instant, given the new measurement error.
"""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass
from typing import Any, NamedTuple

import casadi as ca

from ..base.errors import LawError
from ..laws import Law, LawInput, Reference, get_law
from ..laws.registry import describe_error
from ..model.aircraft import Coefficients, Known
from ..model.layout import (
    DEFLECTION_SIGNALS,
    PLANT,
    PLANT_SIGNALS,
    SURFACES,
    BlockSpec,
    Layout,
    Role,
    SignalSpec,
    make_layout,
    scalar_signal,
)
from ..model.plant import PLANTS, det_G1
from ..model.reference import PARAMS as TARGET_PARAMS
from ..model.reference import REFERENCE, reference_rates, x1r_derivatives
from . import actuators
from .actuators import Hardware

CORE_PARAMS = (BlockSpec("plant", Coefficients._fields, "rad, rad/s, s, ft/s"),
               BlockSpec("known", Known._fields, "1/s, rad, rad"),
               BlockSpec("region", ("theta_max", "det_G1_min", "deflection_max", "tracking_max"),
                         "rad, -, rad, rad"))
"""The airframe's true coefficients (the plant only), what the controller knows, the region."""
MARGINS = ("theta", "det_G1", "deflection", "tracking", "law")
"""The margins' order (:func:`margins`)."""
REFERENCE_SIGNALS = tuple(scalar_signal(f"{n}_ref", "rad", Role.REFERENCE, of=(n,)) for n in ("phi", "alpha",
                                                                                                 "beta"))
COMMAND_SIGNAL = SignalSpec("delta_cmd", SURFACES, "rad", Role.COMMAND, of=SURFACES)
NOISE_SIGNAL = SignalSpec("noise", actuators.NOISE.entries, actuators.NOISE.units, Role.MEASUREMENT_ERROR)


@dataclass(frozen=True)
class Structure:
    """What changes a closed loop's expression graph: the law, its structural choices
    (:attr:`rcsim.laws.Law.structure`), the plant model and the actuator features."""

    law: str
    law_structure: tuple = ()
    plant: str = "full"
    hardware: Hardware = Hardware()


class Functions(NamedTuple):
    """The closed loop's CasADi functions (module docstring): symbolic, or loaded compiled code."""

    ode: ca.Function
    outputs: ca.Function
    margins: ca.Function
    sample: ca.Function | None
    jacobian: ca.Function
    """``jac_ode``, the derivative of ``ode`` in CasADi's Jacobian scheme (what CVODES and
    IDAS call): output 1, ``d ode / d x``, is the only block computed; the others are declared
    structurally zero (rcsim never asks an integrator for sensitivities, and the derivative
    with respect to the ~100 parameters cost as much as the one with respect to the state)."""


@dataclass(frozen=True)
class ClosedLoop:
    """One closed-loop structure: its layouts, its signals and its functions."""

    structure: Structure
    law: Law
    states: Layout
    params: Layout
    memory: Layout
    signals: tuple[SignalSpec, ...]
    outputs: Layout
    """Where each signal (and, last, the ``margins``) sits in the ``outputs`` vector."""
    functions: Functions

    @property
    def n(self) -> int:
        return self.states.n

    def with_functions(self, functions: Functions) -> ClosedLoop:
        """The same closed loop evaluated by other (e.g. compiled) functions."""
        return ClosedLoop(self.structure, self.law, self.states, self.params, self.memory, self.signals,
                          self.outputs, functions)


def state_blocks(law: Law, hw: Hardware) -> tuple[BlockSpec, ...]:
    """The plant, the command generators (if the law uses them), the law's blocks and the
    actuator's states (:attr:`Hardware.blocks`: the delay's Pade states, the positions with a
    lag or a second-order actuator, and the latter's rates)."""
    return (PLANT, *((REFERENCE,) if law.reference else ()), *law.blocks, *hw.blocks)


def param_blocks(law: Law, hw: Hardware) -> tuple[BlockSpec, ...]:
    """:data:`CORE_PARAMS`, the targets (if the law uses the generators), the actuator
    parameters (if any feature is on) and the law's own."""
    return (*CORE_PARAMS, *(TARGET_PARAMS if law.reference else ()), *(actuators.PARAMS if hw.active else ()),
            *law.params)


def signal_specs(law: Law, hw: Hardware) -> tuple[SignalSpec, ...]:
    """The plant states, the deflections, the command (with actuators), the measurement error
    (with noise), the references (with the generators) and the law's own signals."""
    return (*PLANT_SIGNALS, *DEFLECTION_SIGNALS, *((COMMAND_SIGNAL,) if hw.active else ()),
            *((NOISE_SIGNAL,) if hw.noisy else ()), *(REFERENCE_SIGNALS if law.reference else ()),
            *law.signals)


def _views(layout: Layout, v) -> dict[str, Any]:
    """``block name -> v[block]`` (a one-entry block as a scalar)."""
    return {b.name: v[b.start] if b.size == 1 else v[b.slice] for b in layout}


class _Parts(NamedTuple):
    """The closed loop's pieces at one ``(t, x, p, u)``, before they are assembled."""

    xdot: Any
    delta: Any
    delta_cmd: Any
    signals: dict
    margins: Any


def _law_control(law: Law, inp: LawInput):
    """``law.control(inp)``, a failure in the law's code reported as one line naming its file
    and line (:class:`~rcsim.base.errors.LawError`)."""
    try:
        out = law.control(inp)
    except Exception as exc:  # noqa: BLE001 - any error in a law's code, reported as one line
        line, text = describe_error(exc, law.source)
        raise LawError(law.source or law.name, line,
                       f"law {law.name!r} fails to build its closed loop: {text}") from None
    missing = sorted({b.name for b in law.blocks} - set(out.rates))
    unknown = sorted(set(out.rates) - {b.name for b in law.blocks})
    sig_missing = sorted({s.name for s in law.signals} - set(out.signals))
    for what, names in (("gives no rate for its blocks", missing),
                        ("gives rates of undeclared blocks", unknown),
                        ("gives no value for its signals", sig_missing)):
        if names:
            raise LawError(law.source or law.name, None, f"law {law.name!r} {what} {names}")
    return out


def _parts(loop_layout: tuple[Layout, Layout, Layout], law: Law, st: Structure, t, x, p, u,
           measured_in=None, command_in=None) -> _Parts:
    """The pieces of the closed loop; ``measured_in`` replaces the measured plant state the law
    sees and ``command_in`` the command entering the actuators (the loop broken there, for
    linear analysis: :func:`broken`)."""
    states, params, memory = loop_layout
    hw = st.hardware
    X, P, U = _views(states, x), _views(params, p), _views(memory, u)
    c = Coefficients(*ca.vertsplit(P["plant"]))
    kn = Known(*ca.vertsplit(P["known"]))
    plant = X["plant"]
    measured = plant + U["noise"] if hw.noisy else plant
    if measured_in is not None:
        measured = measured_in
    rates: dict[str, Any] = {}
    ref, signals = None, {}
    if law.reference:
        r = X["reference"]
        ref = Reference(*x1r_derivatives(r))
        rates["reference"] = reference_rates(r, P["targets"])
        signals.update(phi_ref=r[0], alpha_ref=r[3], beta_ref=ca.SX(0.0))
    own = {b.name: X[b.name] for b in law.blocks}
    inp = LawInput(t, measured, ref, own, {q.name: P[q.name] for q in law.params}, kn, st.law_structure)
    out = _law_control(law, inp)
    rates.update(out.rates)
    held = U.get("held")
    if command_in is None and measured_in is None:
        delta, act_rates = actuators.actuate(hw, out.delta, held, X, P.get("actuator"))
    else:  # a broken loop is a continuous-time one: no sample-and-hold
        continuous = dataclasses.replace(hw, zoh=False, noisy=False)
        cmd = out.delta if command_in is None else command_in
        delta, act_rates = actuators.actuate(continuous, cmd, None, X, P.get("actuator"))
    rates.update(act_rates)
    rates["plant"] = PLANTS[st.plant](plant, delta, c)
    xdot = ca.vertcat(*(rates[b.name] for b in states))
    x1, theta = plant[0:3], plant[6]
    law_margin = out.margin if out.margin is not None else ca.inf
    reg = P["region"]
    # a run's stop bounds (inf by default): the largest deflection, and the largest tracking error
    # |phi - phi_r|, |alpha - alpha_r|, |beta| (the campaign's measures) where the law tracks
    if law.reference:
        errors = (ca.fabs(plant[0] - signals["phi_ref"]), ca.fabs(plant[1] - signals["alpha_ref"]),
                  ca.fabs(plant[2]))
        tracking = ca.fmax(ca.fmax(errors[0], errors[1]), errors[2])
    else:
        tracking = ca.SX(0.0)
    margins = ca.vertcat(reg[0] - ca.fabs(theta), ca.fabs(det_G1(x1, theta, kn)) - reg[1],
                         reg[2] - ca.mmax(ca.fabs(delta)), reg[3] - tracking, law_margin)
    signals.update({n: plant[i] for i, n in enumerate(s.name for s in PLANT_SIGNALS)})
    signals.update({n: delta[i] for i, n in enumerate(SURFACES)})
    if hw.active:
        signals["delta_cmd"] = held if hw.zoh else out.delta
    if hw.noisy:
        signals["noise"] = U["noise"]
    signals.update(out.signals)
    return _Parts(xdot, delta, out.delta, signals, margins)


@functools.cache
def build(st: Structure) -> ClosedLoop:
    """The symbolic closed loop of structure ``st`` (once per process and structure)."""
    law = get_law(st.law)
    hw = st.hardware
    states = make_layout(state_blocks(law, hw))
    params = make_layout(param_blocks(law, hw))
    memory = make_layout(hw.memory)
    signals = signal_specs(law, hw)
    out_layout = make_layout([*(BlockSpec(s.name, s.entries, s.units) for s in signals),
                              BlockSpec("margins", MARGINS, "rad, -, rad, rad, -")])
    layouts = (states, params, memory)
    t, tau = ca.SX.sym("t"), ca.SX.sym("tau")
    x, p, u = ca.SX.sym("x", states.n), ca.SX.sym("p", params.n), ca.SX.sym("u", memory.n)
    t_a, h = ca.SX.sym("t_a"), ca.SX.sym("h")
    here = _parts(layouts, law, st, t, x, p, u)
    seg = ca.substitute(h * here.xdot, t, t_a + tau * h)
    empty = ca.SX(0, 1)
    ode = ca.Function("ode", [tau, x, empty, ca.vertcat(p, t_a, h), u], [seg, empty, empty, empty],
                      ["t", "x", "z", "p", "u"], ["ode", "alg", "quad", "zero"])
    y = ca.vertcat(*(ca.reshape(ca.SX(here.signals[s.name]), s.size, 1) for s in signals), here.margins)
    outputs = ca.Function("outputs", [t, x, p, u], [y], ["t", "x", "p", "u"], ["y"])
    margins = ca.Function("margins", [t, x, p, u], [here.margins], ["t", "x", "p", "u"], ["m"])
    sample = None
    if hw.zoh:
        noise = ca.SX.sym("noise", actuators.NOISE.size)
        u_pre = ca.vertcat(u[0:3], noise) if hw.noisy else u  # the new error is seen at once
        at = _parts(layouts, law, st, t, x, p, u_pre)
        held = actuators.hold(hw, at.delta_cmd, u[0:3], _views(params, p)["actuator"])
        sample = ca.Function("sample", [t, x, p, u, noise], [ca.vertcat(held, noise) if hw.noisy else held],
                             ["t", "x", "p", "u", "noise"], ["u_next"])
    return ClosedLoop(st, law, states, params, memory, signals, out_layout,
                      Functions(ode, outputs, margins, sample, _state_jacobian(ode)))


def _state_jacobian(ode: ca.Function) -> ca.Function:
    """``jac_ode`` with only its ``d ode / d x`` block (see :attr:`Functions.jacobian`)."""
    ins = ode.sx_in()
    outs = ode.call(ins)
    J = ca.jacobian(outs[0], ins[1])
    nominal = [ca.SX(ca.Sparsity(o.size1(), o.size2())) for o in outs]
    blocks, names = [], []
    for i, out in enumerate(outs):
        for j, arg in enumerate(ins):
            blocks.append(J if (i, j) == (0, 1) else ca.SX(ca.Sparsity(out.numel(), arg.numel())))
            names.append(f"jac_{ode.name_out(i)}_{ode.name_in(j)}")
    return ca.Function(f"jac_{ode.name()}", [*ins, *nominal], blocks,
                       [*ode.name_in(), *(f"out_{n}" for n in ode.name_out())], names)


BREAKS = ("input", "output")
"""Where :func:`broken` opens the loop: at the actuator inputs (the law's command, 3 channels)
or at the measured outputs (the plant state the law sees, 7 channels)."""


@functools.cache
def broken(st: Structure, at: str = "input") -> ca.Function:
    """The closed loop of ``st`` opened at the actuator inputs (``at="input"``) or at the
    measured outputs (``"output"``), linearised by AD:
    ``linear(t, x, p, u, v) -> (A, B, C, D)`` with ``x' = f(t, x, v)``, ``y = g(t, x, v)``,
    ``A = df/dx``, ``B = df/dv``, ``C = dg/dx``, ``D = dg/dv``.

    At the input, ``v`` replaces the command entering the actuator path (delay, limits,
    actuator dynamics; the sample-and-hold is not modelled: a continuous-time loop) and ``y``
    is the law's command; at the output, ``v`` replaces the measured plant state the law sees
    and ``y`` is the plant state. Closing ``v = y`` gives back the closed loop. Built once per
    structure and evaluated in CasADi's virtual machine: it is not part of the compiled
    functions, so the simulation path does not pay for it.
    """
    if at not in BREAKS:
        raise ValueError(f"at must be one of {BREAKS}, got {at!r}")
    law, layouts, (t, x, p, u) = _symbols(st)
    if at == "input":
        v = ca.SX.sym("v", 3)
        here = _parts(layouts, law, st, t, x, p, u, command_in=v)
        y = here.delta_cmd
    else:
        v = ca.SX.sym("v", PLANT.size)
        here = _parts(layouts, law, st, t, x, p, u, measured_in=v)
        y = _views(layouts[0], x)["plant"]
    f = here.xdot
    return ca.Function(f"linear_{at}", [t, x, p, u, v],
                       [ca.densify(ca.jacobian(f, x)), ca.densify(ca.jacobian(f, v)),
                        ca.densify(ca.jacobian(y, x)), ca.densify(ca.jacobian(y, v))],
                       ["t", "x", "p", "u", "v"], ["A", "B", "C", "D"])


@functools.cache
def unsampled(st: Structure) -> ca.Function:
    """The closed loop of ``st`` as the linear analysis sees it, a continuous-time loop: the
    law's command enters the actuator path (delay, limits, actuator dynamics) directly, without
    the sample-and-hold of a sampled controller and without measurement error (:func:`broken`
    closed at ``v = y``). ``unsampled(t, x, p) -> (f, df/dx, command)`` in real time, ``f`` the
    vector field, ``command`` the law's. For a structure without a sample-and-hold ``f`` is the
    closed loop's own. Built once per structure, evaluated in CasADi's virtual machine."""
    law, layouts, (t, x, p, u) = _symbols(st)
    v = ca.SX.sym("v", 3)
    here = _parts(layouts, law, st, t, x, p, ca.DM.zeros(layouts[2].n), command_in=v)
    command = here.delta_cmd  # the law's, from x: it does not read v
    f = ca.substitute(here.xdot, v, command)
    return ca.Function("unsampled", [t, x, p], [f, ca.densify(ca.jacobian(f, x)), command],
                       ["t", "x", "p"], ["f", "A", "command"])


def _symbols(st: Structure) -> tuple[Law, tuple[Layout, Layout, Layout], tuple]:
    """The law of ``st``, its state, parameter and memory layouts, and symbols ``t, x, p, u``."""
    law = get_law(st.law)
    hw = st.hardware
    layouts = (make_layout(state_blocks(law, hw)), make_layout(param_blocks(law, hw)), make_layout(hw.memory))
    return law, layouts, (ca.SX.sym("t"), ca.SX.sym("x", layouts[0].n), ca.SX.sym("p", layouts[1].n),
                          ca.SX.sym("u", layouts[2].n))


def parameter_vector(loop: ClosedLoop, values: dict[str, Any]) -> list[float]:
    """The flat parameter vector of ``values`` (block name -> number or sequence) in the
    order of :attr:`ClosedLoop.params`; every block must be given, with its size."""
    out: list[float] = []
    for b in loop.params:
        v = values[b.name]
        flat = [float(v)] if b.size == 1 and not hasattr(v, "__len__") else [float(e) for e in v]
        if len(flat) != b.size:
            raise ValueError(f"parameter {b.name!r}: {len(flat)} values for {b.size} entries")
        out.extend(flat)
    return out


__all__ = ["BREAKS", "CORE_PARAMS", "ClosedLoop", "broken",
           "Functions", "MARGINS", "Structure", "build", "parameter_vector",
           "param_blocks", "signal_specs", "state_blocks", "unsampled"]
