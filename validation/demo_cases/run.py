"""The seven SPHysics 2-D demo cases run with ``sphdrive run`` (issue 12 item 8).

Each demo case file of the original distribution (``tests/data/legacy_sphysics/demo_cases``,
with the data files they name) is run with `pysph_driver.run.runner.run_case`, to its own tmax
or to ``--tmax`` if given (a shorter check), and the script records the simulated time,
steps, particles lost, wall time and particle-steps per second, and draws a particle
snapshot of the last PART file (fluid coloured by speed).

Usage::

    python validation/demo_cases/run.py [--tmax T] [--threads 2] [--only Case1 Case4]
        [--workdir runs/demo_cases]

Writes ``results.json``, ``results.md`` and ``<case>_snapshot.png`` next to this script.
A case that fails (a blow-up, a refusal) is recorded with its message; the others go on.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import matplotlib  # noqa: E402

matplotlib.use("Agg")

from pysph_driver.errors import SphdriveError  # noqa: E402
from pysph_driver.plots.particles import find_snapshot, plot_particle_speed  # noqa: E402
from pysph_driver.run.runner import run_case  # noqa: E402

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
DEMO = REPO / "tests" / "data" / "legacy_sphysics" / "demo_cases"
CASES = ("Case1", "Case2", "Case3", "Case4", "Case6", "Case7", "Case8")


def run_one(name: str, workdir: Path, tmax: float | None, threads: int) -> dict:
    """Run one demo case; return its record (``error`` set when it failed)."""
    out = workdir / name
    t0 = time.perf_counter()
    record: dict = {"case": name, "tmax_asked": tmax}
    try:
        s = run_case(DEMO / f"{name}.txt", out, tmax=tmax, threads=threads, overwrite=True, progress=False)
        record |= {
            "np": s.np,
            "sim_time": s.sim_time,
            "tmax": s.tmax,
            "steps": s.steps,
            "particles_lost": s.particles_lost,
            "wall_time_s": s.wall_time_s,
            "particle_steps_per_s": s.particle_steps_per_s,
            "completed": s.completed,
            "error": "",
        }
        snap = find_snapshot(out)
        plot_particle_speed(snap, HERE / f"{name}_snapshot", formats=("png",))
    except SphdriveError as exc:
        record |= {"completed": False, "error": str(exc), "wall_time_s": time.perf_counter() - t0}
    return record


def write_report(records: list[dict], threads: int) -> None:
    """results.json and a Markdown table."""
    (HERE / "results.json").write_text(
        json.dumps(
            {"machine": platform.processor() or platform.machine(), "threads": threads, "cases": records},
            indent=2,
        )
        + "\n"
    )
    lines = [
        "| case | particles | simulated / tmax [s] | steps | lost | wall [s] | M particle-steps/s | result |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in records:
        if r.get("error") and "np" not in r:
            lines.append(f"| {r['case']} | | | | | {r['wall_time_s']:.1f} | | {r['error']} |")
            continue
        result = "completed" if r["completed"] else f"**failed**: {r['error']}"
        lines.append(
            f"| {r['case']} | {r['np']} | {r['sim_time']:.3f} / {r['tmax']:g} | {r['steps']} | "
            f"{r['particles_lost']} | {r['wall_time_s']:.1f} | {r['particle_steps_per_s'] / 1e6:.2f} "
            f"| {result} |"
        )
    (HERE / "results.md").write_text("\n".join(lines) + "\n")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--tmax", type=float, default=None, help="end time of every case (default: its own)")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--only", nargs="*", default=None, metavar="CASE")
    parser.add_argument("--workdir", type=Path, default=REPO / "runs" / "demo_cases")
    args = parser.parse_args()
    records = [run_one(name, args.workdir, args.tmax, args.threads) for name in (args.only or CASES)]
    write_report(records, args.threads)
    print((HERE / "results.md").read_text())


if __name__ == "__main__":
    main()
