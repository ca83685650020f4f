"""Write the closed-loop fixtures of the numba core (run once, with the numba core, before it
was removed; kept so that a reader can see how the stored numbers were made).

For each case below: 200 states drawn around the case's own trajectory (a trajectory sample at
a random time, each entry perturbed by 10 % of its spread along the run plus a small absolute
amount), a random sampled-data memory where the case has one, and what the numba core computed
there: the closed-loop right-hand side ``F`` (n,) and the re-evaluated outputs (applied
deflection, command, z1, z2, x2d). ``tests/test_core_fixtures.py`` checks the symbolic closed
loops against them.

    python tests/data/core_fixtures/make_fixtures.py   # at commit 'fixtures of the numba core'
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

import rcsim

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[2]
N = 200

ZOH_NOISE = {"actuators.sample_rate_hz": 5000.0,
             "actuators.noise": {"angles_deg": 0.01, "rates_degps": 0.05, "seed": 3}}
LAG_LIMITS = {"actuators.lag_s": [0.02, 0.03, 0.05], "actuators.rate_limit_degps": [80.0, 60.0, 40.0],
              "actuators.position_limit_deg": [25.0, 25.0, 20.0]}
CASES = {
    "open_loop": ("fc1_open_loop.yaml", {}),
    "avsc": ("fc1_avsc.yaml", {}),
    "avsc_design": ("fc1_avsc.yaml", {"plant": "design"}),
    "avsc_fc2": ("fc2_avsc.yaml", {}),
    "avsc_nominal": ("fc1_avsc.yaml", {"controller.nominal": {"flight_condition": "fc1", "scale": 0.8}}),
    "avsc_sgn_zoh_noise": ("fc1_avsc.yaml", {"controller.switching": "sgn", **ZOH_NOISE}),
    "avsc_lag_limits": ("fc1_avsc.yaml", LAG_LIMITS),
    "adaptive": ("fc1_adaptive.yaml", {}),
    "adaptive_initial": ("fc1_adaptive_gamma2_1.yaml",
                         {"controller.initial_estimates": {"flight_condition": "fc1", "scale": 0.5}}),
    "adaptive_zoh_limits": ("fc1_adaptive_gamma2_1.yaml",
                            {"actuators.sample_rate_hz": 1000.0,
                             "actuators.rate_limit_degps": [80.0, 60.0, 40.0],
                             "actuators.position_limit_deg": [25.0, 25.0, 20.0]}),
    "backstepping_known": ("fc1_backstepping_known.yaml", {}),
    "vsc_nominal": ("fc1_vsc_nominal.yaml", {}),
    "adaptive_inverse": ("fc1_adaptive_inverse.yaml", {}),
}


def states(result, case, rng):
    """``N`` states around the run's trajectory (module docstring)."""
    lay = case.layout
    Y = np.column_stack([result.signals[k] for k in ("phi", "alpha", "beta", "p", "r", "q", "theta")])
    blocks = []
    for b in lay.blocks[1:]:
        if b.name in result.signals:
            v = np.asarray(result.signals[b.name])
            blocks.append(v.reshape(len(v), -1))
        elif b.name == "reference":
            t = result.t
            from rcsim.model.reference import command_analytic
            tg = case.config.targets
            phi = command_analytic(t, 0.0, np.radians(tg.phi_star_deg), tg.lambda_r)
            alpha = command_analytic(t, case.aircraft.coefficients.alpha0, np.radians(tg.alpha_star_deg),
                                     tg.lambda_r)
            blocks.append(np.hstack([phi, alpha]))
        elif b.name == "actuator":
            blocks.append(np.column_stack([result.signals[k] for k in ("delta_a", "delta_r", "delta_e")]))
        else:
            raise KeyError(b.name)
    traj = np.hstack([Y, *blocks])
    assert traj.shape[1] == lay.n, (traj.shape, lay.n)
    pick = traj[rng.integers(0, len(traj), N)]
    spread = np.ptp(traj, axis=0)
    y = pick + rng.normal(size=pick.shape) * (0.1 * spread + 1e-3)
    y[:, 6] = np.clip(y[:, 6], -1.2, 1.2)  # theta well inside the region
    return y


def main() -> None:
    rng = np.random.default_rng(20261216)
    for name, (config, updates) in CASES.items():
        cfg = rcsim.load_config(ROOT / "configs" / config)
        if updates:
            cfg = cfg.with_updates(updates)
        cfg = cfg.model_copy(update={"duration_s": 6.0}) if name.endswith("zoh_noise") else cfg
        case = rcsim.build_case(cfg, config)
        result = rcsim.simulate(case)
        y = states(result, case, rng)
        t = rng.uniform(0.0, cfg.duration_s, N)
        d = np.zeros((N, case.d0().size))
        if case.actuator.zoh:
            d[:, 0:3] = rng.normal(scale=0.1, size=(N, 3))
        if case.actuator.noisy:
            d[:, 3:10] = rng.normal(scale=1e-3, size=(N, 7))
        loop, f = case.loop, case.functions
        F = np.array([f.rhs(t[k], y[k], d[k], loop) for k in range(N)])
        order = np.argsort(t)
        D, Dc, Z1, Z2, X2D = f.outputs(t[order], np.ascontiguousarray(y[order]),
                                       np.ascontiguousarray(d[order]), loop)
        inv = np.argsort(order)
        np.savez_compressed(
            HERE / f"{name}.npz", t=t, y=y, d=d, F=F, delta=D[inv], delta_cmd=Dc[inv], z1=Z1[inv], z2=Z2[inv],
            x2d=X2D[inv],
            blocks=np.array(json.dumps([[b.name, b.start, b.size] for b in case.layout.blocks])),
            config=np.array(json.dumps(cfg.model_dump(mode="json"))), status=np.array(result.status.value))
        print(f"{name}: n = {case.layout.n}, run {result.status.value}, |F| max {np.max(np.abs(F)):.3g}",
              file=sys.stderr)


if __name__ == "__main__":
    main()
