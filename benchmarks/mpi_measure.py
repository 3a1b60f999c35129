"""Measurements for the MPI cost model (benchmarks/mpi_cost_model.py), on this machine.

Three measurements, each printed as one JSON object (``--json`` also writes it to a file):

- ``latency``: the latency of the collectives the kernel makes every evaluation (an
  ``Allreduce`` of 2 integers, an ``Allgather`` of 6 doubles per rank) and of a point-to-point
  exchange between two ranks (``Sendrecv``, 8 B to 1 MB), through mpi4py under
  ``mpirun -np P``: the median and the minimum over ``--reps`` repetitions, in microseconds.
- ``counts``: the messages and bytes per step of the current (replicated-data) design, read
  from the kernel's own counters (``DistributedSolver.decomposition``: the point-to-point halo
  and migration traffic, the collectives and the bytes of their results) after ``--steps``
  steps of SF2005 (``inputs/SF2005.txt``) under ``mpirun -np P``, with the wall time per step
  on rank 0 (P = 1: the serial solver).
- ``callgrind``: the instructions each rank executes inside the kernel's step calls
  (``--toggle-collect=wrap_sph_api_advance*``, as benchmarks/callgrind_ir.py), split into the
  kernel's own work and the MPI library's (waiting and polling included), under
  ``mpirun -np P valgrind``. With P = 1, 2, 3 this separates the work that the ranks split from
  the work that every rank repeats (the replicated part), independently of the machine's load.

Needs the MPI build (.ci/run_mpi; run with ``.venv-mpi/bin/python``). Usage::

    .venv-mpi/bin/python benchmarks/mpi_measure.py latency --ranks 2 3
    .venv-mpi/bin/python benchmarks/mpi_measure.py counts --ranks 2 3 --steps 100
    .venv-mpi/bin/python benchmarks/mpi_measure.py callgrind --ranks 1 2 3 --steps 20
"""

from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
ENV = dict(
    os.environ,
    OMP_NUM_THREADS="1",
    OPENBLAS_NUM_THREADS="1",
    OMPI_ALLOW_RUN_AS_ROOT="1",
    OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
    OMPI_MCA_btl_vader_single_copy_mechanism="none",
    OMPI_MCA_rmaps_base_oversubscribe="1",
)
SIZES = (8, 1024, 16384, 131072, 1048576)
# The MPI library's functions (and the kernel's calls into it) in callgrind's listing.
MPI_FUNCTION = re.compile(
    r"(?:^|:)(?:P?MPI_|mpi_|ompi_|opal_|mca_|orte_|pmix|PMIx|event_|libevent|sched_yield|__sched_yield|"
    r"__GI___sched_yield|poll|__poll|epoll)"
)
PAIR_FUNCTION = re.compile(r":__sph_ac_MOD_(?:fluid_sums|ac_rates\._omp_fn\.\d+)\b")
MPI_OBJECT = re.compile(r"libmpi|libopen-pal|libopen-rte|libpmix|libevent|libhwloc|mca_|openmpi")


def _latency_worker(reps: int, out: Path) -> int:
    from mpi4py import MPI

    comm = MPI.COMM_WORLD
    rank, size = comm.Get_rank(), comm.Get_size()
    import numpy as np

    ints = np.zeros(2, dtype=np.int32)
    six = np.zeros(6)
    gathered = np.zeros(6 * size)

    def timed(op: Any) -> dict[str, float]:
        comm.Barrier()
        for _ in range(max(10, reps // 10)):
            op()
        samples = []
        for _ in range(reps):
            t0 = time.perf_counter()
            op()
            samples.append(time.perf_counter() - t0)
        # every rank's sample: the slowest rank sets the time of a collective
        all_samples = comm.allgather(samples)
        worst = [max(s[k] for s in all_samples) for k in range(reps)]
        return {"median_us": 1e6 * statistics.median(worst), "min_us": 1e6 * min(worst)}

    row: dict[str, Any] = {"ranks": size}
    row["allreduce_2int"] = timed(lambda: comm.Allreduce(MPI.IN_PLACE, ints, op=MPI.SUM))
    row["allgather_6dbl"] = timed(lambda: comm.Allgather(six, gathered))
    row["barrier"] = timed(comm.Barrier)
    if size >= 2:
        pingpong: dict[str, Any] = {}
        for n in SIZES:
            buf = np.zeros(n // 8)
            rbuf = np.zeros(n // 8)
            peer = 1 - rank if rank < 2 else -1

            def exchange(buf: Any = buf, rbuf: Any = rbuf, peer: int = peer) -> None:
                if peer >= 0:
                    comm.Sendrecv(buf, dest=peer, recvbuf=rbuf, source=peer)

            pingpong[str(n)] = timed(exchange)
        row["sendrecv_bytes"] = pingpong
    if rank == 0:
        out.write_text(json.dumps(row))
    return 0


def _sf2005_solver(make: Any) -> Any:
    from pysph_driver.casefile import parse_case_file
    from pysph_driver.generator import generate_all
    from pysph_driver.run.setup import RunSetup
    from pysph_driver.solver.core import SolverConfig

    gen = generate_all(parse_case_file(REPO / "inputs" / "SF2005.txt"))
    setup = RunSetup.from_generated(gen)
    return make(
        SolverConfig.from_indat(gen.indat, **setup.config_overrides),
        gen.particles,
        normals=setup.normals,
        paddle=setup.paddle,
        gate=setup.gate,
        bodies=setup.bodies,
        wedge=setup.wedge,
    )


def _run_worker(steps: int, warmup: int, out: Path) -> int:
    from pysph_driver.solver import parallel

    def command() -> int:
        solver = _sf2005_solver(parallel.make_solver)
        if warmup:
            solver.step(warmup)
        distributed = isinstance(solver, parallel.DistributedSolver)
        before = solver.decomposition() if distributed else {}
        builds0 = solver.list_builds
        t0 = time.perf_counter()
        solver.step(steps)
        row: dict[str, Any] = {"particles": solver.np, "steps": steps, "wall_s": time.perf_counter() - t0}
        row["list_builds"] = solver.list_builds - builds0
        if distributed:
            after = solver.decomposition()
            row["delta"] = {k: [a - b for a, b in zip(after[k], before[k], strict=True)] for k in after}
            row["after"] = after
        out.write_text(json.dumps(row))
        return 0

    return parallel.launch(command)


def _mpirun(ranks: int, command: list[str], timeout: float) -> None:
    if ranks > 1 or command[0] == "valgrind":
        command = ["mpirun", "-np", str(ranks), *command]
    subprocess.run(command, env=ENV, check=True, timeout=timeout)


def latency(ranks: int, reps: int) -> dict[str, Any]:
    """The collectives' and the point-to-point exchange's latency on `ranks` ranks."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "row.json"
        cmd = [sys.executable, __file__, "--latency-worker", str(reps), str(out)]
        _mpirun(ranks, cmd, 600)
        return dict(json.loads(out.read_text()))


def counts(ranks: int, steps: int, warmup: int) -> dict[str, Any]:
    """Messages and bytes per step of the replicated design, from the kernel's counters."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "row.json"
        _mpirun(ranks, [sys.executable, __file__, "--run-worker", str(steps), str(warmup), str(out)], 1800)
        row = dict(json.loads(out.read_text()))
    n = row["steps"]
    timing = {
        "wall_s_per_step": row["wall_s"] / n,
        "wall_us_per_particle_step": 1e6 * row["wall_s"] / n / row["particles"],
    }
    if "delta" not in row:  # one rank: the serial solver, no decomposition
        return {"ranks": ranks, "particles": row["particles"], "steps": n, **timing}
    d = row["delta"]
    per_step = {
        "p2p_bytes_all_ranks": sum(d["halo_bytes"]) / n,
        "p2p_messages_all_ranks": sum(d["halo_messages"]) / n,
        "collectives_per_rank": d["collectives"][0] / n,
        "collective_bytes_per_rank": d["collective_bytes"][0] / n,
        "evaluations": d["evaluations"][0] / n,
        "list_rebuilds": d["list_rebuilds"][0] / n,
    }
    return {
        "ranks": ranks,
        "particles": row["particles"],
        "steps": n,
        **timing,
        "per_step": per_step,
        "ghosts": row["after"]["ghosts"],
        "owned": row["after"]["owned"],
    }


def _split_callgrind(path: Path) -> tuple[int, int, int, int]:
    """(kernel, MPI library, total, pair sums) instructions of one callgrind output file.

    Self costs by function; the pair sums are ``fluid_sums`` or the parallel loop of
    ``ac_rates`` into which LTO inlines it (as benchmarks/callgrind_ir.py counts them).
    """
    text = subprocess.run(
        ["callgrind_annotate", "--auto=no", "--threshold=100", str(path)],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    total = int(
        re.search(r"^\s*([\d,]+)\s+\(100.0%\)\s+PROGRAM TOTALS", text, re.MULTILINE).group(1).replace(",", "")
    )  # type: ignore[union-attr]
    kernel = mpi = pair = 0
    for m in re.finditer(r"^\s*([\d,]+)\s+\([^)]*\)\s+(\S+:\S+)(.*)$", text, re.MULTILINE):
        ir, name, rest = int(m.group(1).replace(",", "")), m.group(2), m.group(3)
        if MPI_FUNCTION.search(name) or MPI_OBJECT.search(rest):
            mpi += ir
        else:
            kernel += ir
        if PAIR_FUNCTION.search(name):
            pair += ir
    return kernel, mpi, total, pair


def callgrind(ranks: int, steps: int, keep: Path | None = None) -> dict[str, Any]:
    """Per-rank instructions (kernel, MPI library) in the step calls of SF2005 on `ranks` ranks."""
    with tempfile.TemporaryDirectory(dir=keep) as tmp:
        out = Path(tmp) / "row.json"
        cmd = [
            "valgrind",
            "--tool=callgrind",
            "--toggle-collect=wrap_sph_api_advance*",
            f"--callgrind-out-file={tmp}/cg.%q{{OMPI_COMM_WORLD_RANK}}",
            sys.executable,
            __file__,
            "--run-worker",
            str(steps),
            "0",
            str(out),
        ]
        env_yield = dict(ENV, OMPI_MCA_mpi_yield_when_idle="1")
        subprocess.run(
            ["mpirun", "-np", str(ranks), *cmd], env=env_yield, check=True, timeout=3600, capture_output=True
        )
        row = dict(json.loads(out.read_text()))
        files = [Path(tmp) / f"cg.{r}" for r in range(ranks)]
        if keep is not None:
            files = [f.rename(keep / f"callgrind.np{ranks}.{r}") for r, f in enumerate(files)]
        row = {
            "ranks": ranks,
            "particles": row["particles"],
            "steps": steps,
            "list_builds": row["list_builds"],
        }
        return _per_particle_step(row, files)


def _per_particle_step(row: dict[str, Any], files: list[Path]) -> dict[str, Any]:
    """`row` with the instructions per particle-step of each rank's callgrind file."""
    split = [_split_callgrind(f) for f in files]
    n = row["particles"] * row["steps"]
    return {
        **row,
        "kernel_ir_per_particle_step": [s[0] / n for s in split],
        "mpi_ir_per_particle_step": [s[1] / n for s in split],
        "total_ir_per_particle_step": [s[2] / n for s in split],
        "pair_ir_per_particle_step": [s[3] / n for s in split],
    }


def main() -> int:
    """Parse the arguments, run the measurement for every rank count, print the JSON."""
    if len(sys.argv) > 1 and sys.argv[1] == "--latency-worker":
        return _latency_worker(int(sys.argv[2]), Path(sys.argv[3]))
    if len(sys.argv) > 1 and sys.argv[1] == "--run-worker":
        return _run_worker(int(sys.argv[2]), int(sys.argv[3]), Path(sys.argv[4]))
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("what", choices=("latency", "counts", "callgrind"))
    parser.add_argument("--ranks", type=int, nargs="+", default=[2])
    parser.add_argument("--steps", type=int, default=100)
    parser.add_argument("--warmup", type=int, default=10)
    parser.add_argument("--reps", type=int, default=2000)
    parser.add_argument("--json", type=Path, default=None)
    parser.add_argument("--keep", type=Path, default=None, help="callgrind: keep the output files here")
    parser.add_argument(
        "--reprocess",
        action="store_true",
        help="callgrind: recount the files kept in --keep for the rows of --json (no new run)",
    )
    args = parser.parse_args()
    rows: list[dict[str, Any]] = []
    if args.reprocess:
        old = json.loads(args.json.read_text())
        rows = [
            _per_particle_step(r, [args.keep / f"callgrind.np{r['ranks']}.{k}" for k in range(r["ranks"])])
            for r in old
        ]
        args.json.write_text(json.dumps(rows, indent=1) + "\n")
        print(json.dumps(rows))
        return 0
    for p in args.ranks:
        if args.what == "latency":
            rows.append(latency(p, args.reps))
        elif args.what == "counts":
            rows.append(counts(p, args.steps, args.warmup))
        else:
            rows.append(callgrind(p, args.steps, args.keep))
        print(json.dumps(rows[-1]), flush=True)
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
