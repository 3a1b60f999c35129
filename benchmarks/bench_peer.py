"""Benchmark: sphdrive against PySPH on PySPH's own 2-D dam break, side by side in one run.

What runs
---------
PySPH 1.0b2 (pip, in its own cached venv; ``PYSPH_SPEC`` and ``PYSPH_PINS``),
its example ``pysph.examples.dam_break_2d`` with the default scheme ``wcsph``:
``WCSPHScheme`` (Tait EoS, continuity, momentum with artificial viscosity
alpha = 0.1, XSPH eps = 0.5, Ferrari smoothing-length update, Hughes-Graham
boundary correction), ``WendlandQuintic`` kernel, ``PECIntegrator`` (one rate
evaluation per step), adaptive time step, ``LinkedListNNPS``, ``--openmp``
(schedule dynamic,64). Geometry: a 1 x 2 m column (``get_2d_block``,
``int(1/dx) + 1`` by ``int(2/dx) + 1`` particles, lower-left particle at
(dx, dx)) in an open 4 x 4 m tank (``get_2d_tank``: 4 layers of boundary
particles on a dx lattice, the innermost on the walls x = 0, x = 4, y = 0,
the side walls up to y = 4 + 3 dx), h = 1.3 dx, c0 = 10 sqrt(2 g 2 m) = 62.6 m/s.

The example as shipped sets every particle's h and mass from its module
constant dx = 0.03 whatever ``--dx`` says (h = 0.039 m, m = 0.9 kg), so at any
other dx it runs with h != 1.3 dx (at dx = 0.015: h = 2.6 dx, about four times
the neighbours and 9 times the mass; at dx = 0.015 it segfaults within 100
steps, with or without OpenMP). The benchmark therefore runs the example's
application class through a driver that only resets h = 1.3 dx and
m = rho0 dx^2 on both arrays after the example's own ``create_particles``;
``--pysph-as-shipped`` runs it unchanged.

sphdrive runs the same geometry as an SPHysics case file built from
``inputs/dambreak.txt`` (Wendland kernel, predictor-corrector = two rate
evaluations per step, Shepard filter every 30 steps, dynamic boundaries,
artificial viscosity alpha = 0.1, XSPH eps = 0.5, CFL 0.2): box 4 x 4 m, the
same fluid lattice (the same nx * nz particles, lower-left at (dx, dx), the
same dx), h = (1.3 / sqrt 2) sqrt(dx^2 + dz^2) = 1.3 dx, and c0 = 62.6 m/s (the
speed-of-sound coefficient is set so that sqrt(B gamma / rho0) matches PySPH's
c0 with h_SWL = the column top). Its boundaries are SPHysics' own: 2 layers,
dx/2 apart, each with particles every dx, staggered by dx/2, the inner one on
the walls x = 0, x = 4, z = 0 (up to z = 4), so it has about half PySPH's
boundary particles at the same dx (both counts are printed; every particle
counts in the rates).

How each side is measured
-------------------------
Particle-steps per second = particles (fluid + boundary) x time steps / wall
seconds, for each side at the same dx and the same thread count, one after
the other in this invocation.

* PySPH: one untimed run of 2 steps first (it compiles the generated Cython
  into ``~/.pysph/source`` when the cache is cold; its setup time is printed).
  Then two runs with ``--max-steps S`` and ``--max-steps S + N`` (S =
  ``--warmup``, N = ``--steps``), ``--tf 1000 -q --pfreq 10**9`` (output only at
  the start and the end), ``OMP_NUM_THREADS`` = threads. Each run's integration
  time is the ``cpu_time`` of its ``.info`` file, which is the wall time of
  ``solver.solve()`` (setup and compilation excluded); the step counts, the
  simulated times and the particle counts are read from its log ("Writing
  output at time t, iteration n", "No of particles"). The rate is particles x
  (n_long - n_short) / (cpu_long - cpu_short): the start-up, the first
  acceleration evaluation and the two output dumps cancel.
* sphdrive: a fresh subprocess of this Python (``bench_dambreak.run_measurement``)
  generates the case, runs S untimed steps, then times ``solver.step(N)`` with
  ``time.perf_counter``.

One row per dx and thread count: each side's fluid + boundary particles,
M particle-steps/s and wall seconds per simulated second, the ratio, the
ratio per rate evaluation, and ``others``: the cores that other processes used
while PySPH / sphdrive ran (a warning is printed above 0.1). ``--repeat N``
measures each side N times, alternating, and keeps the fastest of each.

The ratio is sphdrive / PySPH in particle-steps/s. Because a sphdrive step
evaluates the rates twice and a PySPH PEC step once, the ratio per rate
evaluation (2 x the ratio) is printed too.

``OMP_WAIT_POLICY`` is the same for both sides: ``ACTIVE`` by default
(``--wait-policy active``: waiting threads spin, as docs/benchmarks.md advises
for a dedicated machine), or ``passive``. ``--wait-policy default`` leaves the
environment, so that each side runs with its own default: a short spin for
sphdrive (GOMP_SPINCOUNT=1000, set on import), libgomp's spin-then-sleep for PySPH. It matters: on the
project's 2-core VM at dx = 0.015 on 2 threads, PASSIVE cost each code about
20-25 % against ACTIVE (sphdrive before the kernel rewrite). With spinning
waiters a competing process slows both sides a lot: the ``others`` column shows
how many cores other processes used during each measurement.

Usage::

    python benchmarks/bench_peer.py [--threads 1 2] [--dx 0.03 0.015] [--steps 2000]
        [--warmup 100] [--repeat 1] [--wait-policy {active,passive,default}] [--json out.json]
        [--reinstall] [--cache DIR] [--pysph-as-shipped]

The PySPH venv lives in ``${SPHDRIVE_BENCH_CACHE:-~/.cache/sphdrive-bench}/pysph-venv``
(created on first use, a few minutes; reused afterwards; ``--reinstall`` rebuilds
it). The project's own environment is never changed.
"""

from __future__ import annotations

import argparse
import datetime
import json
import math
import sys
import tempfile
from collections.abc import Iterable
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench_dambreak as bd  # noqa: E402  (the sibling benchmark: sphdrive measurement, machine)
from peer_pysph import (  # noqa: E402 - the sibling module: the PySPH side
    _DRIVER,
    C0,
    COLUMN_H,
    COLUMN_W,
    HDX,
    PYSPH_PINS,
    PYSPH_SPEC,
    TANK_H,
    TANK_W,
    WAIT_POLICIES,
    G,
    cache_dir,
    ensure_pysph_venv,
    measure_pysph,
    run_pysph,
)

# ----------------------------------------------------------------------------------------------
# the sphdrive side
# ----------------------------------------------------------------------------------------------


def fluid_lattice(dx: float) -> tuple[int, int]:
    """Fluid particles along x and z of dam_break_2d's column (``get_2d_block``)."""
    return int(COLUMN_W / dx) + 1, int(COLUMN_H / dx) + 1


def peer_case_text(dx: float) -> str:
    """SPHysics case text of PySPH's dam_break_2d geometry for sphdrive at spacing dx.

    ``inputs/dambreak.txt`` (Wendland, predictor-corrector, Shepard every 30 steps,
    dynamic boundaries, artificial viscosity) with a 4 x 4 m box, the column's
    ``nx x nz`` lattice from (dx, dx), h = 1.3 dx and c0 = 10 sqrt(2 g 2 m).

    Parameters
    ----------
    dx
        Particle spacing dx = dz [m].

    Returns
    -------
    str
        The case-file text.
    """
    nx, nz = fluid_lattice(dx)
    top = nz * dx  # z of the top row: the fill is cut at h_SWL (SPHYSICSgen2D's fill_part)
    coef = C0 / math.sqrt(G * top)  # c0 = coef sqrt(g h_SWL)
    text = (bd.REPO / "inputs" / "dambreak.txt").read_text()
    subs = {
        r"^0\.2 (\s+Maximum Depth)": rf"{top:.12g} \1",
        r"^10 (\s+Coefficient of speed of sound)": rf"{coef:.12g} \1",
        r"^0\.6,0\.3 ": f"{TANK_W},{TANK_H} ",
        r"^0\.005,0\.005 ": f"{dx!r},{dx!r} ",
        r"^0\.005,0\.1 ": f"{dx!r},{(nx + 0.25) * dx:.12g} ",  # kept: x < 0.999 XMax + dx/2
        r"^0\.005,0\.2 ": f"{dx!r},{top:.12g} ",
        r"^0\.5,0\.02 ": "1000,1000 ",
        r"^0\.92 (\s+h=coefficient)": rf"{HDX / math.sqrt(2.0):.12g} \1",
    }
    return bd.substitute(text, subs)


def measure_sphdrive(
    dx: float, threads: int, steps: int, warmup: int, wait_policy: str | None
) -> dict[str, Any]:
    """Particle-steps/s of sphdrive on the matched case (fresh subprocess).

    Parameters
    ----------
    dx
        Particle spacing [m].
    threads
        OpenMP threads.
    steps, warmup
        Timed and untimed steps.
    wait_policy
        ``OMP_WAIT_POLICY`` or None.

    Returns
    -------
    dict
        `bench_dambreak.measure_case` results plus ``boundary``.

    Raises
    ------
    RuntimeError
        When the generated fluid is not the column's nx x nz lattice.
    """
    r = bd.run_measurement(peer_case_text(dx), threads, steps, warmup, wait_policy)
    nx, nz = fluid_lattice(dx)
    if r["fluid"] != nx * nz:
        raise RuntimeError(f"sphdrive case at dx={dx}: {r['fluid']} fluid particles, expected {nx} x {nz}")
    r["boundary"] = r["particles"] - r["fluid"]
    return r


def best(runs: Iterable[dict[str, Any]]) -> dict[str, Any]:
    """The fastest of repeated measurements, with every repeat's rate in ``repeats_particle_steps_per_s``."""
    runs = list(runs)
    fastest = dict(max(runs, key=lambda r: r["particle_steps_per_s"]))
    fastest["repeats_particle_steps_per_s"] = [r["particle_steps_per_s"] for r in runs]
    fastest["repeats_other_cpu_cores"] = [r.get("other_cpu_cores") for r in runs]
    return fastest


# ----------------------------------------------------------------------------------------------
# main
# ----------------------------------------------------------------------------------------------


def main() -> None:
    """Command-line entry point."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    parser.add_argument(
        "--dx",
        type=float,
        nargs="+",
        default=[0.03, 0.015],
        help="particle spacing(s) [m], >= 0.002 (0.03: 3.9 k PySPH particles, 0.015: 12 k)",
    )
    parser.add_argument("--steps", type=int, default=2000, help="timed steps (each side)")
    parser.add_argument("--warmup", type=int, default=100, help="untimed steps first (each side)")
    parser.add_argument(
        "--wait-policy",
        choices=list(WAIT_POLICIES),
        default="active",
        help="OMP_WAIT_POLICY for both sides (default: active; 'default' leaves the "
        "environment: sphdrive then spins briefly, PySPH's libgomp spins longer, "
        "then sleeps)",
    )
    parser.add_argument(
        "--repeat",
        type=int,
        default=1,
        help="measure each side this many times (alternating), keep the fastest of each",
    )
    parser.add_argument("--json", type=Path, default=None, help="also write the results here")
    parser.add_argument("--reinstall", action="store_true", help="rebuild the cached PySPH venv")
    parser.add_argument(
        "--cache",
        type=Path,
        default=None,
        help="cache directory (default: $SPHDRIVE_BENCH_CACHE or ~/.cache/sphdrive-bench)",
    )
    parser.add_argument(
        "--pysph-as-shipped",
        action="store_true",
        help="run dam_break_2d unchanged (h and m of dx = 0.03 at every --dx)",
    )
    args = parser.parse_args()
    wait_policy = WAIT_POLICIES[args.wait_policy]

    venv = ensure_pysph_venv(args.cache or cache_dir(), args.reinstall)
    machine = bd.machine_info()
    date = datetime.datetime.now().astimezone().isoformat(timespec="seconds")
    versions = venv["versions"]
    scheme = "wcsph (WCSPHScheme, WendlandQuintic, PECIntegrator)"
    print(f"# sphdrive vs PySPH dam break, {date}")
    print(f"# machine: {machine['description']}")
    print(
        f"# PySPH {versions['pysph']} (numpy {versions['numpy']}, Cython {versions['Cython']}), "
        f"pysph.examples.dam_break_2d, scheme {scheme}"
        f"{', as shipped' if args.pysph_as_shipped else ', h = 1.3 dx and m = rho0 dx^2 reset'}"
    )
    print(
        f"# PySPH venv: {venv['python']} ({'reused' if venv['reused'] else 'created'}; "
        f"install took {venv['install_s']:.0f} s)"
    )
    print(
        "# others = cores used by other processes while PySPH / sphdrive ran (0 on an idle machine)",
        flush=True,
    )

    rows: list[dict[str, Any]] = []
    with tempfile.TemporaryDirectory(prefix="sphdrive-bench-peer-") as tmp:
        work = Path(tmp)
        driver = work / "pysph_dam_break_2d.py"
        driver.write_text(_DRIVER.format(patch=not args.pysph_as_shipped))
        warm = run_pysph(venv["python"], driver, work / "warm", args.dx[0], 1, 2, wait_policy)
        print(
            f"# PySPH warm-up run: setup {warm.setup_s:.1f} s "
            f"({'compiled its generated code' if warm.compiled else 'compile cache was warm'})"
        )
        print(
            f"{'dx':>6} {'thr':>3} | {'PySPH fluid+bound':>17} {'Mp-steps/s':>10} {'wall/sim':>8} | "
            f"{'sphdrive fluid+bound':>20} {'Mp-steps/s':>10} {'wall/sim':>8} | "
            f"{'ratio':>5} {'per eval':>8} {'others':>9}",
            flush=True,
        )
        for threads in args.threads:
            for dx in args.dx:
                p_runs, s_runs = [], []
                for _ in range(args.repeat):  # alternating, so that a busy spell hits both sides
                    others = bd.OtherCpu()
                    p_runs.append(
                        measure_pysph(
                            venv["python"], driver, work, dx, threads, args.steps, args.warmup, wait_policy
                        )
                    )
                    p_runs[-1]["other_cpu_cores"] = others.cores()
                    others = bd.OtherCpu()
                    s_runs.append(measure_sphdrive(dx, threads, args.steps, args.warmup, wait_policy))
                    s_runs[-1]["other_cpu_cores"] = others.cores()
                p, s = best(p_runs), best(s_runs)
                ratio = s["particle_steps_per_s"] / p["particle_steps_per_s"]
                rows.append(
                    {
                        "dx": dx,
                        "threads": threads,
                        "pysph": p,
                        "sphdrive": s,
                        "ratio": ratio,
                        "ratio_per_evaluation": 2 * ratio,
                    }
                )
                print(
                    f"{dx:>6g} {threads:>3} | {p['fluid']:>8}+{p['boundary']:<8} "
                    f"{p['particle_steps_per_s'] / 1e6:>10.3f} {p['wall_s_per_sim_s']:>8.1f} | "
                    f"{s['fluid']:>10}+{s['boundary']:<9} {s['particle_steps_per_s'] / 1e6:>10.3f} "
                    f"{s['wall_s_per_sim_s']:>8.1f} | {ratio:>5.2f} {2 * ratio:>8.2f} "
                    f"{bd.fmt_cores(p['other_cpu_cores']):>4}/{bd.fmt_cores(s['other_cpu_cores']):<4}",
                    flush=True,
                )
    print(
        f"# OMP_WAIT_POLICY: PySPH {sorted({r['pysph']['omp_wait_policy'] for r in rows})}, "
        f"sphdrive {sorted({str(r['sphdrive']['omp_wait_policy']) for r in rows})} "
        f"(--wait-policy {args.wait_policy})"
    )
    print(f"# sphdrive package: {', '.join(sorted({r['sphdrive']['sphdrive'] for r in rows}))}")
    bd.warn_if_busy([r[side]["other_cpu_cores"] for r in rows for side in ("pysph", "sphdrive")])
    print(
        "# ratio = sphdrive / PySPH particle-steps/s; 'per eval' = 2 x ratio (sphdrive's predictor-"
        "corrector evaluates the rates twice per step, PySPH's PEC once)"
    )
    if args.json:
        payload = {
            "benchmark": "peer",
            "date": date,
            "machine": machine,
            "threads": args.threads,
            "dx": args.dx,
            "steps": args.steps,
            "warmup": args.warmup,
            "repeat": args.repeat,
            "pysph": {
                "versions": versions,
                "spec": PYSPH_SPEC,
                "pins": list(PYSPH_PINS),
                "example": "pysph.examples.dam_break_2d",
                "scheme": scheme,
                "as_shipped": args.pysph_as_shipped,
                "install_s": venv["install_s"],
                "warm_setup_s": warm.setup_s,
                "warm_compiled": warm.compiled,
            },
            "geometry": {
                "column_m": [COLUMN_W, COLUMN_H],
                "tank_m": [TANK_W, TANK_H],
                "hdx": HDX,
                "c0_m_s": C0,
            },
            "wait_policy": args.wait_policy,
            "results": rows,
        }
        args.json.write_text(json.dumps(payload, indent=2) + "\n")


if __name__ == "__main__":
    main()
