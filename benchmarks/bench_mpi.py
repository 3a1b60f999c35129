"""Benchmark: strong scaling of the MPI slabs (docs/mpi.md), 1 -> N ranks, on the dam break.

The case is `bench_dambreak.case_text` (a 0.2 x 0.4 m column in a 1.0 x 0.5 m box) at spacing
``--dx``. One measurement per rank count runs in a fresh process. 1 rank is the plain serial
run, without mpirun. N > 1 is ``mpirun -np N`` of this script's worker through
`pysph_driver.solver.parallel`. Each one takes ``--warmup`` steps, then times ``--steps`` steps
(``time.perf_counter`` around one ``solver.step`` on rank 0) with OMP_NUM_THREADS=1. It reports:

- wall seconds per step;
- the speed-up over 1 rank and the parallel efficiency;
- per step and over all ranks, the halo and migration bytes and messages sent (the
  point-to-point exchanges of sph_decomp; the collectives are extra: per evaluation one
  integer sum and one all-gather of 6 doubles per rank, per rebuild an all-gather of 32 bytes
  per particle, and per step 2 integer reductions);
- the share of rank 0's timed wall time spent inside communication calls (waiting included).

Needs the MPI build (.ci/run_mpi: run this with ``.venv-mpi/bin/python``). Wall-clock numbers
on a shared machine mean little: ``others`` (the cores that other processes used meanwhile,
from /proc/stat) is printed with each row.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from bench_dambreak import case_text  # noqa: E402 - after the path

ENV = dict(
    os.environ,
    OMP_NUM_THREADS="1",
    OMPI_ALLOW_RUN_AS_ROOT="1",
    OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
    OMPI_MCA_btl_vader_single_copy_mechanism="none",
    OMPI_MCA_mpi_yield_when_idle="1",
    OMPI_MCA_rmaps_base_oversubscribe="1",
)


def _busy_jiffies() -> float:
    fields = Path("/proc/stat").read_text().splitlines()[0].split()[1:]
    values = [float(v) for v in fields]
    return sum(values) - values[3] - values[4]  # all but idle and iowait


def _worker(case: Path, steps: int, warmup: int, out: Path) -> int:
    from pysph_driver.casefile import parse_case_text
    from pysph_driver.generator import generate_all
    from pysph_driver.solver import parallel
    from pysph_driver.solver.core import SolverConfig

    def command() -> int:
        gen = generate_all(parse_case_text(case.read_text(), case))
        solver = parallel.make_solver(SolverConfig.from_indat(gen.indat), gen.particles)
        solver.step(warmup)
        distributed = isinstance(solver, parallel.DistributedSolver)
        before = solver.decomposition() if distributed else {}
        ticks = os.sysconf("SC_CLK_TCK")
        busy0, cpu0 = _busy_jiffies(), time.process_time()
        t0 = time.perf_counter()
        solver.step(steps)
        wall = time.perf_counter() - t0
        busy = (_busy_jiffies() - busy0) / ticks
        after = solver.decomposition() if distributed else {}
        row: dict[str, Any] = {"particles": solver.np, "steps": steps, "wall_s": wall}
        row["ranks"] = int(after["size"][0]) if distributed else 1
        row["others"] = max(0.0, busy - row["ranks"] * (time.process_time() - cpu0)) / wall
        if distributed:
            row["bytes_per_step"] = (sum(after["halo_bytes"]) - sum(before["halo_bytes"])) / steps
            row["messages_per_step"] = (sum(after["halo_messages"]) - sum(before["halo_messages"])) / steps
            row["comm_share_rank0"] = (after["comm_seconds"][0] - before["comm_seconds"][0]) / wall
            row["owned"] = after["owned"]
            row["ghosts"] = after["ghosts"]
        out.write_text(json.dumps(row))
        return 0

    return parallel.launch(command)


def measure(case: Path, ranks: int, steps: int, warmup: int) -> dict[str, Any]:
    """One measurement in a fresh process (mpirun for ranks > 1)."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "row.json"
        command = [sys.executable, __file__, "--worker", str(case), str(steps), str(warmup), str(out)]
        if ranks > 1:
            command = ["mpirun", "-np", str(ranks), *command]
        subprocess.run(command, env=ENV, check=True, timeout=3600)
        return dict(json.loads(out.read_text()))


def main() -> None:
    """Parse the arguments, measure every rank count, print the table."""
    if len(sys.argv) > 1 and sys.argv[1] == "--worker":
        a = sys.argv[2:]
        sys.exit(_worker(Path(a[0]), int(a[1]), int(a[2]), Path(a[3])))
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dx", type=float, default=0.005)
    parser.add_argument("--steps", type=int, default=200)
    parser.add_argument("--warmup", type=int, default=20)
    parser.add_argument("--ranks", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        case = Path(tmp) / "dambreak.txt"
        case.write_text(case_text(args.dx))
        rows = [measure(case, n, args.steps, args.warmup) for n in args.ranks]
    base = rows[0]["wall_s"] / rows[0]["steps"]
    print("ranks particles  s/step  speed-up  efficiency  B/step  msgs/step  comm(rank0)  others")
    for r in rows:
        per = r["wall_s"] / r["steps"]
        speedup = base / per
        print(
            f"{r['ranks']:5d} {r['particles']:9d} {per:7.4f} {speedup:9.2f} {speedup / r['ranks']:11.2f} "
            f"{r.get('bytes_per_step', 0):7.0f} {r.get('messages_per_step', 0):10.1f} "
            f"{r.get('comm_share_rank0', 0):12.2f} {r['others']:7.2f}"
        )
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
