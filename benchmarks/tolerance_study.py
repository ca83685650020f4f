"""Which default tolerance keeps sweep metrics accurate? (docs/sweeps.md, "Accuracy").

For FC1 AVSC and FC1 adaptive on a 4 x 4 x 4 log grid of gamma_i in [0.1, 100] (10 s runs),
every metric of a run with the default ``solver.method: cvodes`` at rtol in RTOLS (atol =
rtol / 100) is compared with the same config run by IDAS at rtol 1e-11, atol 1e-13 (another
implementation and error control: the reference does not share CVODES's errors). A run is
outside the bound if any metric differs by more than 1e-3 deg (0.1 % for the efforts, one
output sample for the times to reach), or if the two runs end differently. Prints one table
row per case and rtol.

    python benchmarks/tolerance_study.py            # about 1-2 minutes on 2 cores
"""

from __future__ import annotations

import itertools
import math
import time

import numpy as np

import rcsim
from rcsim.io.config import packaged_configs_dir
from rcsim.sim.metrics import METRICS, metrics

RTOLS = (1e-6, 1e-7, 1e-8, 1e-9)
GRID = np.logspace(-1, 2, 4)
EFFORTS = ("effort_deg2s", "tv_delta_deg")
ABS_DEG, REL_EFFORT = 1e-3, 1e-3


def outside(m: dict, ref: dict, dt: float) -> tuple[bool, str, float]:
    """Whether ``m`` misses the bound around ``ref``; the worst metric and its deviation."""
    worst, worst_key, miss = 0.0, "", False
    for k in METRICS:
        a, b = m[k], ref[k]
        if math.isnan(a) and math.isnan(b):
            continue
        dev = abs(a - b)
        limit = REL_EFFORT * abs(b) if k in EFFORTS else (dt * 1.001 if k.endswith("_s") else ABS_DEG)
        if not dev <= limit:
            miss = True
        score = dev / limit if limit > 0 else math.inf
        if score > worst:
            worst, worst_key = score, k
    return miss, worst_key, worst


def main() -> None:
    for name in ("fc1_avsc", "fc1_adaptive"):
        base = rcsim.load_config(packaged_configs_dir() / f"{name}.yaml")
        cfgs = [base.with_updates({"controller.gamma": list(map(float, g))})
                for g in itertools.product(GRID, GRID, GRID)]
        refs = []
        for cfg in cfgs:
            tight = {"solver.method": "idas", "solver.rtol": 1e-11, "solver.atol": 1e-13,
                     "solver.max_steps": 200_000}
            r = rcsim.run(cfg.with_updates(tight))
            refs.append((r.status, metrics(r)))
        for rtol in RTOLS:
            n_out, worst, worst_key, steps, wall = 0, 0.0, "", 0, 0.0
            for cfg, (status, ref) in zip(cfgs, refs, strict=True):
                start = time.perf_counter()
                r = rcsim.run(cfg.with_updates({"solver.rtol": rtol, "solver.atol": rtol / 100}))
                wall += time.perf_counter() - start
                steps += r.stats["nsteps"]
                if r.status is not status:
                    n_out += 1
                    continue
                miss, key, score = outside(metrics(r), ref, cfg.solver.output_dt_s)
                n_out += miss
                if score > worst:
                    worst, worst_key = score, key
            print(f"{name:13s} rtol {rtol:g}: {n_out} of {len(cfgs)} outside the bound; worst {worst_key} "
                  f"at {worst:.3f} x its bound; {steps / len(cfgs):.0f} steps a run; "
                  f"serial time {wall:.2f} s",
                  flush=True)


if __name__ == "__main__":
    main()
