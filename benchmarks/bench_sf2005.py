"""Benchmark: the Stansby & Feng (2005) flume, the headline case, as a user runs it.

Runs ``sphdrive run inputs/SF2005.txt`` through the public API (`run_case`) for a
short simulated time at each thread count, with everything a real run does: the
legacy outputs (a PART file every ``out`` = 0.05 s), the 24 in-situ NetCDF gauges
and run.json. Reports, from run.json, particle-steps per second (every particle
counted once per time step), wall seconds per simulated second and the share of
the wall time spent outside the Fortran time loop (Python: output, gauges).
``--dx`` reruns the case at another resolution (the case file's dx, dz and the
fill are rescaled by the generator; 0.01 m is four times the particles).

Usage::

    python benchmarks/bench_sf2005.py [--tmax 1.0] [--threads 1 2] [--dx 0.02] [--json out.json]
"""

from __future__ import annotations  # noqa: I001

import argparse
import json
import os
import platform
import re
import tempfile
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # idle BLAS threads would spin against OpenMP

from pysph_driver.run.runner import run_case

REPO = Path(__file__).resolve().parents[1]
CASE = REPO / "inputs" / "SF2005.txt"


def machine() -> str:
    """CPU model and core count, from /proc/cpuinfo where available."""
    model = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{model}, {os.cpu_count()} cores, {platform.system()}"


def case_with_dx(dx: float, workdir: Path) -> Path:
    """inputs/SF2005.txt with particle spacing dx (and its gauge file next to it)."""
    if dx == 0.02:
        return CASE
    text = CASE.read_text()
    text, n = re.subn(r"^0\.02,0\.02(\s)", f"{dx},{dx}\\1", text, flags=re.MULTILINE)
    if n != 1:
        raise RuntimeError("inputs/SF2005.txt changed: the 'dx, dz' line was not found")
    # the fill starts one spacing above the bed
    text, n = re.subn(r"^0\.02, 0\.34(\s)", f"{dx}, 0.34\\1", text, flags=re.MULTILINE)
    if n != 2:
        raise RuntimeError("inputs/SF2005.txt changed: the two fill 'ZMin, ZMax' lines were not found")
    path = workdir / "SF2005.txt"
    path.write_text(text)
    (workdir / "SF2005.gauges.csv").write_text((REPO / "inputs" / "SF2005.gauges.csv").read_text())
    return path


def measure(tmax: float, threads: int, dx: float) -> dict:
    """One short run; the numbers of its run.json."""
    with tempfile.TemporaryDirectory(prefix="sphdrive-bench-") as tmp:
        case = case_with_dx(dx, Path(tmp))
        summary = run_case(
            case, Path(tmp) / "run", tmax=tmax, threads=threads, overwrite=True, progress=False
        )
    return {
        "dx": dx,
        "particles": summary.np,
        "threads": summary.threads,
        "sim_time_s": summary.sim_time,
        "steps": summary.steps,
        "part_files": summary.n_part_files,
        "wall_s": summary.wall_time_s,
        "particle_steps_per_s": summary.particle_steps_per_s,
        "wall_s_per_sim_s": summary.wall_s_per_sim_s,
        "python_share": summary.python_share,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tmax", type=float, default=1.0, help="simulated seconds per run")
    parser.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--dx", type=float, default=0.02)
    parser.add_argument("--json", type=Path, default=None, help="also write the results here")
    args = parser.parse_args()

    rows = []
    waits = {k: os.environ[k] for k in ("OMP_WAIT_POLICY", "GOMP_SPINCOUNT") if k in os.environ}
    print(f"# sphdrive SF2005 benchmark on {machine()}, waiting threads: {waits}")
    print(
        f"{'particles':>9} {'threads':>7} {'steps':>6} {'Mpart-steps/s':>13} {'wall/sim s':>10} "
        f"{'python %':>8} {'wall s':>7}"
    )
    for threads in args.threads:
        r = measure(args.tmax, threads, args.dx)
        rows.append(r)
        rate = r["particle_steps_per_s"] / 1e6
        print(
            f"{r['particles']:>9} {r['threads']:>7} {r['steps']:>6} {rate:>13.2f} "
            f"{r['wall_s_per_sim_s']:>10.2f} {100 * r['python_share']:>8.2f} {r['wall_s']:>7.2f}",
            flush=True,
        )
    if args.json:
        args.json.write_text(json.dumps({"machine": machine(), "results": rows}, indent=2) + "\n")


if __name__ == "__main__":
    main()
