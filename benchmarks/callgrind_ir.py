"""Instructions per particle-step of the kernel, counted by callgrind (repeatable on a loaded machine).

Wall-clock timings on the shared 2-core machine vary by a factor of several with the load, and
``perf stat`` cannot count instructions in its KVM guest. callgrind counts the instructions
executed inside the kernel's step calls (``--toggle-collect=wrap_sph_api_advance*``: the Fortran
time loop only, no set-up, no Python) exactly and repeatably, so two builds can be compared on a
busy machine. The count says nothing about gathers, divisions or cache misses costing more
cycles than other instructions: confirm a gain with a wall-clock benchmark on an idle machine.

Usage::

    python benchmarks/callgrind_ir.py sf2005 --steps 30      # also: 5k, 20k (the dam break sizes)
    python benchmarks/callgrind_ir.py sf2005 --shifting      # with particle shifting (i_shifting = 1)
    python benchmarks/callgrind_ir.py sf2005 --sps dynamic   # the dynamic SPS model (i_sps = 1)

Runs one thread, from the initial state, about 1 minute per case under valgrind. Prints the
instructions per particle-step in the kernel and in the pair sums (``ac_rates``' parallel loop, into
which LTO inlines ``fluid_sums``, and the fused pair loops of ``sph_ac_fused``); ``--functions N``
adds the N costliest functions.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
CASES = ("sf2005", "5k", "20k", "200k", "1M")


def build_solver(case: str, shifting: bool = False, i_sps: int = 0) -> object:
    """The solver of a benchmark case at its initial state (SF2005 as `run_case` sets it up)."""
    from pysph_driver.casefile import parse_case_file, parse_case_text
    from pysph_driver.generator import generate, generate_all
    from pysph_driver.solver.core import Solver, SolverConfig

    if case == "sf2005":
        from pysph_driver.run.setup import RunSetup

        gen = generate_all(parse_case_file(REPO / "inputs" / "SF2005.txt"))
        setup = RunSetup.from_generated(gen)
        config = SolverConfig.from_indat(
            gen.indat, **setup.config_overrides, i_shifting=int(shifting), i_sps=i_sps
        )
        return Solver(
            config,
            gen.particles,
            normals=setup.normals,
            paddle=setup.paddle,
            gate=setup.gate,
            bodies=setup.bodies,
            wedge=setup.wedge,
        )  # type: ignore[arg-type]
    sys.path.insert(0, str(REPO / "benchmarks"))
    from bench_dambreak import SIZES, case_text

    indat, particles = generate(parse_case_text(case_text(SIZES[case].dx), "bench_case.txt"))
    return Solver(SolverConfig.from_indat(indat, i_shifting=int(shifting), i_sps=i_sps), particles)


def worker(case: str, steps: int, shifting: bool = False, i_sps: int = 0) -> None:
    """Step the case (run under valgrind by `main`) and print its particle count."""
    solver = build_solver(case, shifting, i_sps)
    solver.step(steps)  # type: ignore[attr-defined]
    print(f"np={solver.np}")  # type: ignore[attr-defined]


def main() -> int:
    """Run the worker under callgrind and print the instructions per particle-step."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("case", choices=CASES)
    parser.add_argument("--steps", type=int, default=30)
    parser.add_argument("--shifting", action="store_true", help="particle shifting on (i_shifting = 1)")
    parser.add_argument("--sps", choices=("static", "dynamic"), default="static", help="SPS model (sf2005)")
    parser.add_argument(
        "--functions",
        type=int,
        default=0,
        metavar="N",
        help="also print the N costliest functions per particle-step",
    )
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        worker(args.case, args.steps, args.shifting, int(args.sps == "dynamic"))
        return 0
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "callgrind.out"
        cmd = [
            "valgrind",
            "--tool=callgrind",
            "--toggle-collect=wrap_sph_api_advance*",
            f"--callgrind-out-file={out}",
            sys.executable,
            __file__,
            args.case,
            "--steps",
            str(args.steps),
            "--sps",
            args.sps,
            "--worker",
            *(["--shifting"] if args.shifting else []),
        ]
        run = subprocess.run(cmd, capture_output=True, text=True, env=env, check=False)
        found = re.search(r"np=(\d+)", run.stdout)
        if run.returncode != 0 or found is None or not out.exists():
            tail = run.stderr[-500:]
            print(f"callgrind_ir: the run failed (exit {run.returncode}): {tail}", file=sys.stderr)
            return 1
        text = out.read_text()
        total = int(re.search(r"^(?:summary|totals): (\d+)", text, re.MULTILINE).group(1))  # type: ignore[union-attr]
        annotate = subprocess.run(
            ["callgrind_annotate", str(out)], capture_output=True, text=True, check=False
        ).stdout
    # the pair sums: fluid_sums, or the parallel loop of ac_rates where LTO inlines it, and the
    # fused pair loops (sph_ac_fused and its generated modules sph_ac_fused_<kernel>)
    pattern = re.compile(
        r"^\s*([\d,]+)\s+(?:\([^)]*\)\s+)?\S*:"
        r"(?:__sph_ac_MOD_(?:fluid_sums|boundary_sums|ac_rates\._omp_fn\.\d+)|__sph_ac_fused\w*_MOD_\w+)\b",
        re.MULTILINE,
    )
    fluid = sum(int(m.group(1).replace(",", "")) for m in pattern.finditer(annotate))
    n = int(found.group(1)) * args.steps
    if args.functions > 0:
        rows = re.finditer(r"^\s*([\d,]+)\s+(?:\([^)]*\)\s+)?\S*:(\S+)", annotate, re.MULTILINE)
        for row in list(rows)[: args.functions]:
            print(f"{int(row.group(1).replace(',', '')) / n:8.0f}  {row.group(2)}")
    print(
        f"{args.case} ({args.sps} SPS{', shifting' if args.shifting else ''}): "
        f"{int(found.group(1))} particles, {args.steps} steps, 1 thread: "
        f"{total / n:.0f} instructions per particle-step in the kernel, "
        f"{fluid / n:.0f} in the pair sums (ac_rates)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
