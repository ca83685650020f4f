"""The full grid of the readings search (docs/readings.md): not a test, a command.

Runs ``rcsim.experiments.readings.run_search("full")`` (every reading of
``rcsim/data/readings_search.yaml``'s full grids, scored against all the paper's reported
numbers), writes readings.md, readings.json, readings.csv and fig1_threshold.png into the output directory
(default ``results/readings_full``), and prints the timing and the findings per open
statement. Same as ``rcsim readings --full --out DIR``.

    python benchmarks/readings_full.py [OUT_DIR] [--workers N]   # about 3-4.5 minutes on 2 cores
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

from rcsim.experiments import readings as rd


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", nargs="?", type=Path, default=Path("results/readings_full"))
    parser.add_argument("--workers", type=int, default=None)
    args = parser.parse_args()
    rd.check_output(args.out, force=True)
    t0 = time.perf_counter()
    o = rd.run_search("full", workers=args.workers)
    rd.write_outputs(o, args.out, force=True)
    wall = time.perf_counter() - t0
    print(f"{len(o.scored)} readings, {o.runs} runs, {wall:.1f} s with {o.workers} worker(s) "
          f"({1000 * wall / o.runs:.1f} ms per run); load average {os.getloadavg()[0]:.2f}")
    for st, cands in o.analysis.statements.items():
        free = sum(not e.broken for e in cands)
        best = (f"; best {o.scored[cands[0].reading].reading.label()} breaks {len(cands[0].broken)}"
                if cands else "")
        print(f"  {st}: explained by {len(cands)} readings, {free} breaking nothing{best}")
    print(f"  explains all: {len(o.analysis.explains_all)}; wrote {args.out}/readings.md")


if __name__ == "__main__":
    main()
