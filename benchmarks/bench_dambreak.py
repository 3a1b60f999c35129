"""Benchmark: the dam break at two sizes, 1 and 2 OpenMP threads.

Reports particle-steps per second and wall-clock seconds per simulated
second. The case is ``inputs/dambreak.txt`` rescaled (column a = 0.2 m in a
1.0 x 0.5 m box) to about 5 k and 20 k particles. Each measurement runs
``--steps`` predictor-corrector steps after ``--warmup`` steps from the
start of the collapse.

Usage::

    python benchmarks/bench_dambreak.py [--steps 400] [--threads 1 2] [--json out.json]
"""

from __future__ import annotations  # noqa: I001

import argparse
import json
import os
import platform
import re
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # idle BLAS threads would spin against OpenMP

from pysph_driver.casefile import parse_case_text
from pysph_driver.generator import generate
from pysph_driver.library import Solver, SolverConfig, get_num_threads, set_num_threads

REPO = Path(__file__).resolve().parents[1]
SIZES = {"5k": 0.0045, "20k": 0.0022}


def case_text(dx: float) -> str:
    """inputs/dambreak.txt with a 0.2 x 0.4 m column in a 1.0 x 0.5 m box at spacing dx."""
    text = (REPO / "inputs" / "dambreak.txt").read_text()
    subs = {
        r"^0\.2 (\s+Maximum Depth)": r"0.4 \1",
        r"^0\.6,0\.3 ": "1.0,0.5 ",
        r"^0\.005,0\.005 ": f"{dx},{dx} ",
        r"^0\.005,0\.1 ": f"{dx},0.2 ",
        r"^0\.005,0\.2 ": f"{dx},0.4 ",
    }
    for pattern, repl in subs.items():
        text, n = re.subn(pattern, repl, text, flags=re.MULTILINE)
        if n != 1:
            raise RuntimeError(f"inputs/dambreak.txt changed: pattern {pattern!r} matched {n} times")
    return text


def measure(dx: float, threads: int, steps: int, warmup: int) -> dict:
    indat, particles = generate(parse_case_text(case_text(dx), "bench_dambreak.txt"))
    set_num_threads(threads)
    solver = Solver(SolverConfig.from_indat(indat), particles)
    solver.step(warmup)
    t0_sim = solver.time
    t0 = time.perf_counter()
    solver.step(steps)
    wall = time.perf_counter() - t0
    sim = solver.time - t0_sim
    return {
        "particles": particles.np,
        "fluid": particles.n_fluid,
        "threads": get_num_threads(),
        "steps": steps,
        "wall_s": wall,
        "particle_steps_per_s": particles.np * steps / wall,
        "wall_s_per_sim_s": wall / sim,
        "dt_mean_s": sim / steps,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=400)
    parser.add_argument("--warmup", type=int, default=50)
    parser.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--sizes", nargs="+", default=list(SIZES), choices=list(SIZES))
    parser.add_argument("--json", type=Path, default=None, help="also write the results here")
    args = parser.parse_args()

    machine = f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, {platform.system()}"
    rows = []
    print(f"# sphdrive dam-break benchmark on {machine}")
    print(f"{'size':>5} {'particles':>9} {'threads':>7} {'Mpart-steps/s':>13} {'wall/sim s':>10} "
          f"{'wall s':>7}")
    for size in args.sizes:
        for threads in args.threads:
            r = measure(SIZES[size], threads, args.steps, args.warmup)
            r["size"] = size
            rows.append(r)
            print(f"{size:>5} {r['particles']:>9} {r['threads']:>7} {r['particle_steps_per_s'] / 1e6:>13.3f} "
                  f"{r['wall_s_per_sim_s']:>10.1f} {r['wall_s']:>7.2f}", flush=True)
    if args.json:
        args.json.write_text(json.dumps({"machine": machine, "results": rows}, indent=2) + "\n")


if __name__ == "__main__":
    main()
