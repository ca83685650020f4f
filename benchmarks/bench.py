"""rcsim's speed benchmark: a command that prints numbers and ratios, not a test.

    python benchmarks/bench.py            # every part (about 3-5 minutes on 2 cores)
    python benchmarks/bench.py --quick    # single runs and a small sweep only (about 1 minute)

Compared side by side in one process, at equal accuracy (issue 16's measure: the largest
deviation of phi, alpha and beta from a reference at rtol 1e-12, over the 2,001 output samples;
every contender still computes the deflections):

- **rcsim**: ``rcsim.run(config)`` as shipped (config object to Result: case build,
  integration, every signal, packaging), median of repeats;
- **the plain CasADi script** (``benchmarks/plain_casadi.py``): the closed loop as one SX
  expression, CVODES with ``jit``, buffer calls, the deflections re-evaluated; over an rtol
  ladder, timed at its fastest rung whose error is no worse than rcsim's;
- **the fastest scipy loop**: ``solve_ivp`` LSODA, BDF and Radau (exact Jacobian) over rcsim's
  compiled vector field, same ladder and rule.

Then the whole-process timings a user sees: a 1,000-run gamma sweep from the CLI (against the
plain script's serial loop over the same gammas), the 400-run campaign, a warm
``rcsim reproduce``, the first ``rcsim run`` on an empty compiled-code cache, and a
``--law-module`` law's first run. Each target of issue 16 is printed with its measured value.
Timings on a shared machine vary; the last line gives the load average.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

import rcsim
from rcsim.base.buffers import Call, f64
from rcsim.io.config import packaged_configs_dir
from rcsim.sim.simulate import compiled_loop

HERE = Path(__file__).resolve().parent
RCSIM = [sys.executable, "-P", "-c", "from rcsim.cli import main; main()"]
"""The command line, in a fresh process of this interpreter (``-P``: the installed rcsim)."""
sys.path.insert(0, str(HERE))
import plain_casadi  # noqa: E402

CONFIGS = packaged_configs_dir()
CASES = {  # label -> (config, the plain script's (fc, law, gamma) or None)
    "FC1 open loop (Fig. 1)": ("fc1_open_loop.yaml", None),
    "FC1 AVSC (Fig. 2)": ("fc1_avsc.yaml", ("fc1", "avsc", (0.5, 0.5, 0.1))),
    "FC2 AVSC (Fig. 3)": ("fc2_avsc.yaml", ("fc2", "avsc", (0.5, 0.5, 0.1))),
    "FC1 adaptive (Figs. 4-5)": ("fc1_adaptive.yaml", ("fc1", "adaptive", (1.0, 100.0, 0.2))),
    "FC1 adaptive, gamma2 = 1": ("fc1_adaptive_gamma2_1.yaml", ("fc1", "adaptive", (1.0, 1.0, 0.2))),
    "FC2 adaptive (Figs. 6-7)": ("fc2_adaptive.yaml", ("fc2", "adaptive", (1.0, 100.0, 0.2))),
}
LADDER = (1e-6, 2e-7, 1e-7, 5e-8, 2e-8, 1e-8, 5e-9, 2e-9, 1e-9, 1e-10)
"""rtol of the alternatives (atol = rtol / 100)."""
SCIPY = ("LSODA", "BDF", "Radau")
OBSERVED = ("phi", "alpha", "beta")


def median_time(fn: Callable[[], object], repeats: int) -> float:
    fn()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def observed(result: rcsim.Result) -> np.ndarray:
    return np.column_stack([result[k] for k in OBSERVED])


def reference(cfg) -> np.ndarray:
    r = rcsim.run(cfg.with_updates({"solver.rtol": 1e-12, "solver.atol": 1e-14, "solver.max_steps": 500_000}))
    check = rcsim.run(cfg.with_updates({"solver.method": "idas", "solver.rtol": 1e-12, "solver.atol": 1e-14,
                                        "solver.max_steps": 500_000}))
    ref = observed(r)
    spread = float(np.max(np.abs(ref - observed(check))))
    return ref, spread


def fastest(points: list[tuple[float, float, float]], error: float) -> tuple[float, float, float] | None:
    """The fastest ``(seconds, error, rtol)`` no less accurate than ``error``."""
    ok = [p for p in points if p[1] <= error]
    return min(ok) if ok else None


def scipy_points(cfg, method: str, ref: np.ndarray, repeats: int) -> list[tuple[float, float, float]]:
    """A plain ``solve_ivp`` loop over rcsim's compiled vector field and exact Jacobian."""
    from scipy.integrate import solve_ivp

    case = rcsim.build_case(cfg)
    loop = compiled_loop(case)
    ode, jac = Call(loop.functions.ode), Call(loop.functions.jacobian)
    sp = loop.functions.jacobian.sparsity_out(1)
    rows, cols = sp.get_triplet()
    p_seg, u = np.concatenate([case.p, [0.0, 1.0]]), np.zeros(0)
    xdot, nz = np.empty(loop.n), np.empty(sp.nnz())
    out = Call(loop.functions.outputs.map("o", "serial", len(case.t_out), [2], []))
    O = np.empty((len(case.t_out), loop.outputs.n))
    idx = [loop.outputs[k].start for k in OBSERVED]

    def fun(t, y):
        ode({0: np.array([t]), 1: f64(y), 3: p_seg, 4: u}, {0: xdot})
        return xdot.copy()

    def J(t, y):
        jac({0: np.array([t]), 1: f64(y), 3: p_seg, 4: u}, {1: nz})
        m = np.zeros((loop.n, loop.n))
        m[rows, cols] = nz
        return m

    pts = []
    for rtol in LADDER:
        def run(rtol=rtol):
            sol = solve_ivp(fun, (0.0, case.t_out[-1]), case.y0, method=method, t_eval=case.t_out, rtol=rtol,
                            atol=rtol / 100, jac=J)
            out({0: f64(sol.t), 1: f64(sol.y.T), 2: case.p, 3: np.zeros((len(sol.t), 0))}, {0: O})
            return O[:, idx]
        try:
            res = run()
        except Exception:  # noqa: BLE001 - a rung that fails is no point
            continue
        if res.shape != ref.shape:
            continue
        err = float(np.max(np.abs(res - ref)))
        pts.append((median_time(run, max(1, repeats // 3)), err, rtol))
        if err < 1e-10:
            break
    return pts


def plain_points(spec, ref: np.ndarray, repeats: int) -> list[tuple[float, float, float]]:
    fc, law, gamma = spec
    pts = []
    for rtol in LADDER:
        pr = plain_casadi.build(fc, law, rtol=rtol, atol=rtol / 100, gamma=gamma)
        Y, D = pr.run()
        err = float(np.max(np.abs(Y[:, 0:3] - ref[1:])))
        pts.append((median_time(pr.run, repeats), err, rtol))
    return pts


def single_runs(quick: bool, repeats: int) -> tuple[list[dict], dict]:
    rows, targets = [], {}
    for label, (config, spec) in CASES.items():
        if quick and label not in ("FC1 AVSC (Fig. 2)", "FC1 adaptive, gamma2 = 1"):
            continue
        cfg = rcsim.load_config(CONFIGS / config)
        ref, spread = reference(cfg)
        r = rcsim.run(cfg)
        err = float(np.max(np.abs(observed(r) - ref)))
        t_rcsim = median_time(lambda cfg=cfg: rcsim.run(cfg), repeats)
        row = {"case": label, "rcsim_s": t_rcsim, "error": err, "ref_spread": spread, "nfev": r.stats["nfev"],
               "integration_s": r.stats["integration_s"]}
        if spec is not None:
            row["plain"] = fastest(plain_points(spec, ref, repeats), err)
        best = None
        for m in SCIPY:
            p = fastest(scipy_points(cfg, m, ref, repeats), err)
            if p is not None and (best is None or p < best[1]):
                best = (m, p)
        row["scipy"] = best
        rows.append(row)
        print(_row(row), flush=True)
    return rows, targets


def _ms(s: float) -> str:
    return f"{s * 1e3:.2f} ms"


def _row(row: dict) -> str:
    plain = row.get("plain")
    scipy = row.get("scipy")
    parts = [f"{row['case']:26s} rcsim.run {_ms(row['rcsim_s'])} (error {row['error']:.1e}, "
             f"{row['nfev']} ev.; integration {_ms(row['integration_s'])})"]
    if plain is not None:
        parts.append(f"plain CasADi {_ms(plain[0])} at rtol {plain[2]:g} (error {plain[1]:.1e}): "
                     f"rcsim/plain {row['rcsim_s'] / plain[0]:.2f}")
    elif "plain" in row:
        parts.append("plain CasADi: no rung as accurate")
    if scipy is not None:
        m, (s, e, rt) = scipy
        parts.append(f"fastest scipy {m} {_ms(s)} at rtol {rt:g} (error {e:.1e}): "
                     f"speed-up {s / row['rcsim_s']:.1f}x")
    parts.append(f"reference spread (CVODES vs IDAS at 1e-12) {row['ref_spread']:.1e}")
    return "\n    ".join(parts)


def _process(args: list[str], env: dict | None = None, cwd: str | None = None) -> float:
    start = time.perf_counter()
    out = subprocess.run(args, capture_output=True, text=True, env={**os.environ, **(env or {})}, cwd=cwd)
    wall = time.perf_counter() - start
    if out.returncode != 0:
        raise RuntimeError(f"{' '.join(args)} failed: {out.stderr.strip()[-400:]}")
    return wall


def sweep(n_side: int, tmp: Path) -> tuple[float, float]:
    """``(the CLI's whole process, the plain script's serial loop)`` over n_side^3 gammas."""
    grid = f"0.1:100:log:{n_side}"
    out = tmp / f"sweep{n_side}.h5"
    cli = _process([*RCSIM, "sweep", "gamma", str(CONFIGS / "fc1_avsc.yaml"),
                    "--gamma1", grid, "--gamma2", grid, "--gamma3", grid, "--out", str(out), "--force"])
    g = np.logspace(-1, 2, n_side)
    pr = plain_casadi.build("fc1", "avsc")
    pr.run()
    start = time.perf_counter()
    for a in g:
        for b in g:
            for c in g:
                pr.run((a, b, c))
    return cli, time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="single runs of two cases and a 125-run sweep")
    parser.add_argument("--repeats", type=int, default=15)
    args = parser.parse_args()
    load_before = os.getloadavg()[0]
    tmp = Path(tempfile.mkdtemp(prefix="rcsim-bench-"))
    os.chdir(tmp)  # the plain script's jit writes its C files into the working directory
    print("single runs (median of repeats; equal accuracy: each alternative at its fastest rung "
          "no less accurate than rcsim):", flush=True)
    rows, _ = single_runs(args.quick, args.repeats)
    timings: dict[str, float] = {}
    n_side = 5 if args.quick else 10
    cli, plain = sweep(n_side, tmp)
    timings[f"{n_side ** 3}-run FC1 AVSC gamma sweep, CLI whole process"] = cli
    timings[f"{n_side ** 3}-run FC1 AVSC gamma sweep, plain script serial loop"] = plain
    if not args.quick:
        from rcsim.experiments.campaign import load_campaign, run_campaign
        from rcsim.experiments.reproduce import reproduce

        campaign = HERE.parent / "campaigns" / "fc1_robustness.yaml"
        if campaign.is_file():
            camp = load_campaign(campaign)
            run_campaign(camp, tmp / "camp0", force=True)
            start = time.perf_counter()
            run_campaign(camp, tmp / "camp", force=True)
            timings["400-run campaign (in process, warm)"] = time.perf_counter() - start
        reproduce(tmp / "rep0", force=True)
        start = time.perf_counter()
        reproduce(tmp / "rep", force=True)
        timings["rcsim reproduce (in process, warm)"] = time.perf_counter() - start
        cache = tmp / "empty-cache"
        timings["first rcsim run on an empty cache (whole process)"] = _process(
            [*RCSIM, "run", str(CONFIGS / "fc1_avsc.yaml"), "--out",
             str(tmp / "cold.h5")], env={"RCSIM_CACHE_DIR": str(cache)})
        timings["second rcsim run, cache filled (whole process)"] = _process(
            [*RCSIM, "run", str(CONFIGS / "fc1_avsc.yaml"), "--out",
             str(tmp / "warm.h5")], env={"RCSIM_CACHE_DIR": str(cache)})
        law = HERE.parent / "tests" / "law_pid.py"
        if law.is_file():
            cfg = tmp / "pid.yaml"
            cfg.write_text("flight_condition: fc1\nduration_s: 10.0\n"
                           "controller: {law: pid, kp: [0.35, 2.0, 1.0], "
                           "kd: [0.12, 0.5, 0.15], ki_a: 0.05, ki_e: 1.0}\n")
            timings["--law-module law, first run on an empty cache (whole process)"] = _process(
                [*RCSIM, "--law-module", str(law), "run", str(cfg), "--out",
                 str(tmp / "pid.h5")], env={"RCSIM_CACHE_DIR": str(tmp / "empty-cache-2")})
    print("\nwhole commands:")
    for k, v in timings.items():
        print(f"  {k}: {v:.2f} s")
    print("\ntargets (issue 16):")
    by = {r["case"]: r for r in rows}
    avsc = by.get("FC1 AVSC (Fig. 2)")
    if avsc is not None and avsc.get("plain"):
        print(f"  FC1 AVSC rcsim.run {_ms(avsc['rcsim_s'])} (target <= 1.2 ms), error {avsc['error']:.1e} "
              f"(target <= 2e-8 rad), {avsc['rcsim_s'] / avsc['plain'][0]:.2f} x the plain script "
              "(target <= 1)")
    for label in ("FC1 adaptive (Figs. 4-5)", "FC1 adaptive, gamma2 = 1"):
        if label in by:
            print(f"  {label}: rcsim.run {_ms(by[label]['rcsim_s'])} (target <= 2.5 ms)")
    key = f"{n_side ** 3}-run FC1 AVSC gamma sweep"
    ratio = timings[f"{key}, CLI whole process"] / timings[f"{key}, plain script serial loop"]
    print(f"  {key}: CLI / plain serial loop = {ratio:.2f} (target <= 0.8)")
    for k, target in (("first rcsim run on an empty cache (whole process)", 5.0),
                      ("--law-module law, first run on an empty cache (whole process)", 3.0),
                      ("rcsim reproduce (in process, warm)", 1.5),
                      ("400-run campaign (in process, warm)", 1.5)):
        if k in timings:
            print(f"  {k}: {timings[k]:.2f} s (target <= {target:g} s): "
                  f"{'met' if timings[k] <= target else 'MISSED'}")
    print(f"\n1-minute load average before / after: {load_before:.2f} / {os.getloadavg()[0]:.2f} "
          "(2 cores; a high 'before' means other jobs shared the machine)")
    if math.isnan(ratio):
        sys.exit(1)


if __name__ == "__main__":
    main()
