"""The symbolic closed loops against the numba core they replaced.

``tests/data/core_fixtures/`` holds, for 13 cases (every law; full and design plant; FC2; a
nominal w_a*; sgn switching with ZOH and noise; lag, rate and position limits; ZOH with rate
limits), 200 states around the case's trajectory and what the numba core computed there: the
right-hand side and the re-evaluated outputs (``make_fixtures.py`` beside them made them, at
the commit that stored them). The CasADi closed loops are independent code (the x2d' split of
Eqs. 22-23 by AD instead of by hand, the regressor, the actuators), so agreement to rounding
checks both. Errors are normalised per component by the component's largest magnitude over
the 200 states (a rate that crosses zero has no relative error of its own).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from rcsim.base.buffers import Call
from rcsim.io.config import validate_config
from rcsim.model.layout import SURFACES
from rcsim.sim.case import build_case
from rcsim.sim.integrate import _outputs

FIXTURES = Path(__file__).parent / "data" / "core_fixtures"
CASES = sorted(p.stem for p in FIXTURES.glob("*.npz"))
RTOL = 1e-12


def _case(z, name):
    data = json.loads(str(z["config"]))
    data.pop("solver")  # the numba core's methods; the model is what is compared
    return build_case(validate_config(data, name), name)


def _normalised(new: np.ndarray, old: np.ndarray) -> float:
    scale = np.max(np.abs(old), axis=0)
    scale = np.where(scale > 0, scale, 1.0)
    return float(np.max(np.abs(new - old) / scale))


def test_every_law_has_fixtures():
    from rcsim.laws import laws

    covered = {json.loads(str(np.load(FIXTURES / f"{c}.npz")["config"]))["controller"]["law"] for c in CASES}
    assert covered >= {law.name for law in laws() if not law.external}


@pytest.mark.parametrize("name", CASES)
def test_closed_loop_matches_the_numba_core(name):
    z = np.load(FIXTURES / f"{name}.npz")
    case = _case(z, name)
    loop = case.loop
    old_blocks = json.loads(str(z["blocks"]))
    assert {b for b, _, _ in old_blocks} == set(loop.states.names)
    n = loop.n
    y = np.zeros((len(z["t"]), n))
    for block, start, size in old_blocks:  # the old layout, block by block
        y[:, loop.states[block].slice] = z["y"][:, start:start + size]
    u = z["d"][:, :loop.memory.n]  # held command (3), then the noise (7): the old memory's order
    ode = Call(loop.functions.ode)
    F = np.empty((len(z["t"]), n))
    p_seg = np.concatenate([case.p, [0.0, 1.0]])  # the segment (t_a, h) = (0, 1): dx/dtau = f(t)
    for k in range(len(z["t"])):
        ode({0: z["t"][k:k + 1], 1: y[k].copy(), 3: p_seg, 4: u[k].copy()}, {0: F[k]})
    F_old = np.zeros_like(F)
    for block, start, size in old_blocks:
        F_old[:, loop.states[block].slice] = z["F"][:, start:start + size]
    assert _normalised(F, F_old) < RTOL
    O = _outputs(loop, z["t"], y, case.p, u)
    lay = loop.outputs
    delta = np.column_stack([O[:, lay[s].start] for s in SURFACES])
    assert _normalised(delta, z["delta"]) < RTOL
    if "delta_cmd" in lay:
        assert _normalised(O[:, lay["delta_cmd"].slice], z["delta_cmd"]) < RTOL
    if "z1" in lay:
        for key in ("z1", "z2", "x2d"):
            assert _normalised(O[:, lay[key].slice], z[key]) < RTOL, key
