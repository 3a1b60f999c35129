"""Benchmark: the dam break from ~5 k to ~1 M particles, 1 and 2 OpenMP threads.

Reports particle-steps per second (every particle, boundaries included, once
per time step), wall-clock seconds per simulated second, the memory per
particle, and how the cost per particle-step scales with the particle count.

The case is ``inputs/dambreak.txt`` rescaled to a 0.2 x 0.4 m column
(Martin & Moyce n^2 = 2, a = 0.2 m) in a 1.0 x 0.5 m box, at the spacing of
each size (``SIZES``): Wendland kernel, predictor-corrector (two rate
evaluations per step), Shepard filter every 30 steps, dynamic boundaries,
artificial viscosity. The same box and column at every size: only dx changes.

How one measurement is made: a fresh ``python`` subprocess generates the
particles, sets the thread count (``set_num_threads``), resets the process's
peak-RSS mark (``/proc/self/clear_refs``, so that the generator's temporaries
do not hide the solver's memory), reads ``getrusage(RUSAGE_SELF).ru_maxrss``,
creates the ``Solver``, runs ``warmup`` steps from the start of the collapse,
then times ``steps`` steps with ``time.perf_counter`` around one
``solver.step(steps)`` call, and reads ``ru_maxrss`` again. Bytes per particle
are (peak after - RSS before) / particles; they include fixed costs (OpenMP
thread stacks, the cell grid), so the summary also fits bytes = a + b N over
the sizes and prints the slope b. The log-log slope of the cost per
particle-step (wall / (particles * steps)) against the particle count is 0 for
ideal O(N) scaling; the spread is max/min - 1 of that cost over the sizes.

One row per size and thread count: particles, threads, steps, M particle-steps/s,
wall s per simulated s, wall s of the timed steps, bytes per particle, and
``others``: the cores that other processes used meanwhile (busy CPU time of the
machine from ``/proc/stat`` minus this benchmark's own, over the measurement's
wall time; a warning is printed above 0.1, the timings are then not those of an
idle machine). ``--repeat N`` measures each row N times and keeps the fastest.
Then the slope, spread and memory fit per thread count. ``--json`` writes all
of it (machine, sizes and steps, every row, slopes, memory fit); ``--plot`` draws
M particle-steps/s against the particle count.

``OMP_WAIT_POLICY``: sphdrive sets ``GOMP_SPINCOUNT=1000`` (a short spin) on
import unless ``OMP_WAIT_POLICY`` is set. ``--wait-policy default`` leaves the
environment as it is (so the short spin unless you exported something else);
``passive``/``active`` set it in the measuring subprocess. The policy that was in effect is printed.

Usage::

    python benchmarks/bench_dambreak.py [--sizes 5k 20k 200k 1M] [--threads 1 2]
        [--steps N] [--warmup N] [--repeat 1] [--wait-policy {default,passive,active}]
        [--json out.json] [--plot out.png]

``--steps``/``--warmup`` override the per-size defaults (``SIZES``) for every size.
"""

from __future__ import annotations

import argparse
import datetime
import gc
import json
import os
import re
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

REPO = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Size:
    """One benchmark size: particle spacing and default step counts."""

    dx: float
    """Particle spacing dx = dz [m]."""
    steps: int
    """Timed steps (default)."""
    warmup: int
    """Untimed steps before them (default)."""


SIZES: dict[str, Size] = {
    "5k": Size(0.0045, 1000, 50),  # 4 763 particles
    "20k": Size(0.0022, 400, 50),  # 18 292
    "200k": Size(0.00064, 100, 20),  # 201 251
    "1M": Size(0.00028, 40, 10),  # 1 034 595
}
WAIT_POLICIES: dict[str, str | None] = {"default": None, "passive": "PASSIVE", "active": "ACTIVE"}


def case_text(dx: float) -> str:
    """inputs/dambreak.txt with a 0.2 x 0.4 m column in a 1.0 x 0.5 m box at spacing dx.

    Parameters
    ----------
    dx
        Particle spacing dx = dz [m].

    Returns
    -------
    str
        The case-file text.
    """
    text = (REPO / "inputs" / "dambreak.txt").read_text()
    subs = {
        r"^0\.2 (\s+Maximum Depth)": r"0.4 \1",
        r"^0\.6,0\.3 ": "1.0,0.5 ",
        r"^0\.005,0\.005 ": f"{dx},{dx} ",
        r"^0\.005,0\.1 ": f"{dx},0.2 ",
        r"^0\.005,0\.2 ": f"{dx},0.4 ",
    }
    return substitute(text, subs)


def substitute(text: str, subs: dict[str, str]) -> str:
    """Apply regular-expression substitutions that must each match exactly one line.

    Parameters
    ----------
    text
        Case-file text (``inputs/dambreak.txt``).
    subs
        Pattern (multiline mode) to replacement.

    Returns
    -------
    str
        The substituted text.

    Raises
    ------
    RuntimeError
        When a pattern does not match exactly once (the input file changed).
    """
    lines = text.splitlines(keepends=True)
    new = list(lines)
    for pattern, repl in subs.items():  # each matched against the original lines, so that a
        # replacement cannot be matched again by a later pattern (dx = 0.005 is the file's own)
        hits = [k for k, line in enumerate(lines) if re.match(pattern, line)]
        if len(hits) != 1:
            raise RuntimeError(f"inputs/dambreak.txt changed: pattern {pattern!r} matched {len(hits)} times")
        new[hits[0]] = re.sub(pattern, repl, lines[hits[0]], count=1)
    return "".join(new)


from bench_machine import (  # noqa: E402 - the sibling module (machine, CPU accounting)
    OtherCpu,
    _maxrss_bytes,
    _reset_peak_rss,
    fmt_cores,
    machine_info,
    warn_if_busy,
)


def measure_case(text: str, threads: int, steps: int, warmup: int) -> dict[str, Any]:
    """Generate a case, step it and time it, in this process.

    Meant for a fresh process (`run_measurement`), so that the peak RSS belongs to this run.

    Parameters
    ----------
    text
        Case-file text.
    threads
        OpenMP threads.
    steps
        Timed steps.
    warmup
        Untimed steps before them.

    Returns
    -------
    dict
        particles, fluid, threads, steps, warmup, wall_s, particle_steps_per_s,
        wall_s_per_sim_s, dt_mean_s, rss_before_bytes, rss_peak_bytes,
        bytes_per_particle, peak_reset, omp_wait_policy, sphdrive (package directory).
    """
    import pysph_driver
    from pysph_driver.casefile import parse_case_text
    from pysph_driver.generator import generate
    from pysph_driver.solver.core import Solver, SolverConfig, get_num_threads, set_num_threads

    indat, particles = generate(parse_case_text(text, "bench_case.txt"))
    set_num_threads(threads)
    gc.collect()
    peak_reset = _reset_peak_rss()
    rss_before = _maxrss_bytes()
    solver = Solver(SolverConfig.from_indat(indat), particles)
    solver.step(warmup)
    t0_sim = solver.time
    t0 = time.perf_counter()
    solver.step(steps)
    wall = time.perf_counter() - t0
    sim = solver.time - t0_sim
    rss_peak = _maxrss_bytes()
    n = solver.np
    return {
        "particles": n,
        "fluid": particles.n_fluid,
        "threads": get_num_threads(),
        "steps": steps,
        "warmup": warmup,
        "wall_s": wall,
        "particle_steps_per_s": n * steps / wall,
        "wall_s_per_sim_s": wall / sim,
        "dt_mean_s": sim / steps,
        "rss_before_bytes": rss_before,
        "rss_peak_bytes": rss_peak,
        "bytes_per_particle": (rss_peak - rss_before) / n,
        "peak_reset": peak_reset,
        "omp_wait_policy": os.environ.get("OMP_WAIT_POLICY"),
        "sphdrive": str(Path(pysph_driver.__file__).resolve().parent),
    }


def run_measurement(
    text: str, threads: int, steps: int, warmup: int, wait_policy: str | None = None, timeout: float = 3600
) -> dict[str, Any]:
    """Run `measure_case` in a fresh subprocess of this Python.

    Parameters
    ----------
    text
        Case-file text.
    threads
        OpenMP threads (also exported as ``OMP_NUM_THREADS`` to the subprocess).
    steps, warmup
        Timed and untimed steps.
    wait_policy
        ``OMP_WAIT_POLICY`` for the subprocess; None leaves the environment as it is.
    timeout
        Seconds before the subprocess is killed.

    Returns
    -------
    dict
        What `measure_case` returns.

    Raises
    ------
    RuntimeError
        When the subprocess fails (its stderr is in the message).
    """
    env = dict(os.environ)
    env["OMP_NUM_THREADS"] = str(threads)
    env.setdefault("OPENBLAS_NUM_THREADS", "1")  # idle BLAS threads would spin against OpenMP
    if wait_policy is not None:
        env["OMP_WAIT_POLICY"] = wait_policy
    spec = json.dumps({"text": text, "threads": threads, "steps": steps, "warmup": warmup})
    proc = subprocess.run(
        [sys.executable, str(Path(__file__).resolve()), "--worker"],
        input=spec,
        capture_output=True,
        text=True,
        env=env,
        timeout=timeout,
        check=False,
    )
    if proc.returncode != 0:
        raise RuntimeError(f"sphdrive measurement failed (exit {proc.returncode}):\n{proc.stderr[-4000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def _worker() -> None:
    """Subprocess entry: a JSON spec on stdin, the result as one JSON line on stdout."""
    spec = json.loads(sys.stdin.read())
    result = measure_case(spec["text"], spec["threads"], spec["steps"], spec["warmup"])
    print(json.dumps(result), flush=True)


# ----------------------------------------------------------------------------------------------
# summaries
# ----------------------------------------------------------------------------------------------


def scaling(rows: list[dict[str, Any]]) -> dict[str, dict[str, float | None]]:
    """Log-log slope and spread of the cost per particle-step, per thread count.

    Parameters
    ----------
    rows
        Measurements (`measure_case` results).

    Returns
    -------
    dict
        ``{threads: {"slope": s, "spread": max/min - 1, "sizes": k}}``; slope is the
        polyfit of log(wall / particle-step) on log(particles), None with fewer than two sizes.
    """
    out: dict[str, dict[str, float | None]] = {}
    for threads in sorted({r["threads"] for r in rows}):
        sel = sorted((r for r in rows if r["threads"] == threads), key=lambda r: r["particles"])
        n = np.array([r["particles"] for r in sel], dtype=float)
        cost = np.array([1.0 / r["particle_steps_per_s"] for r in sel])
        slope = float(np.polyfit(np.log(n), np.log(cost), 1)[0]) if len(sel) >= 2 else None
        out[str(threads)] = {"slope": slope, "spread": float(cost.max() / cost.min() - 1), "sizes": len(sel)}
    return out


def memory_fit(rows: list[dict[str, Any]]) -> dict[str, dict[str, float | None]]:
    """Fit peak-RSS growth = fixed + per_particle * N over the sizes, per thread count.

    Parameters
    ----------
    rows
        Measurements (`measure_case` results).

    Returns
    -------
    dict
        ``{threads: {"bytes_per_particle": b, "fixed_bytes": a}}`` (None with fewer than two sizes).
    """
    out: dict[str, dict[str, float | None]] = {}
    for threads in sorted({r["threads"] for r in rows}):
        sel = [r for r in rows if r["threads"] == threads]
        if len({r["particles"] for r in sel}) < 2:
            out[str(threads)] = {"bytes_per_particle": None, "fixed_bytes": None}
            continue
        n = np.array([r["particles"] for r in sel], dtype=float)
        growth = np.array([r["rss_peak_bytes"] - r["rss_before_bytes"] for r in sel], dtype=float)
        b, a = np.polyfit(n, growth, 1)
        out[str(threads)] = {"bytes_per_particle": float(b), "fixed_bytes": float(a)}
    return out


def plot(rows: list[dict[str, Any]], path: Path, machine: dict[str, Any], date: str) -> None:
    """M particle-steps/s against the particle count (log x), one line per thread count.

    Parameters
    ----------
    rows
        Measurements.
    path
        PNG file to write.
    machine
        `machine_info` result (the title names the CPU).
    date
        Date for the title.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for threads in sorted({r["threads"] for r in rows}):
        sel = sorted((r for r in rows if r["threads"] == threads), key=lambda r: r["particles"])
        ax.plot(
            [r["particles"] for r in sel],
            [r["particle_steps_per_s"] / 1e6 for r in sel],
            "o-",
            label=f"{threads} thread{'s' if threads > 1 else ''}",
        )
    ax.set_xscale("log")
    ax.set_ylim(bottom=0)
    ax.set_xlabel("particles (fluid + boundary)")
    ax.set_ylabel("M particle-steps / s")
    ax.set_title(f"sphdrive dam break - {machine['cpu']}, {machine['cores']} cores - {date}", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


# ----------------------------------------------------------------------------------------------
# main
# ----------------------------------------------------------------------------------------------


def main() -> None:
    """Command-line entry point."""
    if len(sys.argv) > 1 and sys.argv[1] == "--worker":
        _worker()
        return
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", nargs="+", default=list(SIZES), choices=list(SIZES))
    parser.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    parser.add_argument(
        "--steps",
        type=int,
        default=None,
        help="timed steps for every size "
        "(default per size: " + ", ".join(f"{k} {v.steps}" for k, v in SIZES.items()) + ")",
    )
    parser.add_argument(
        "--warmup",
        type=int,
        default=None,
        help="untimed steps first (default per size: "
        + ", ".join(f"{k} {v.warmup}" for k, v in SIZES.items())
        + ")",
    )
    parser.add_argument(
        "--wait-policy",
        choices=list(WAIT_POLICIES),
        default="default",
        help="OMP_WAIT_POLICY of the measuring subprocess (default: leave the environment; "
        "sphdrive then sets GOMP_SPINCOUNT=1000 unless it is set)",
    )
    parser.add_argument(
        "--repeat",
        type=int,
        default=1,
        help="measure each size and thread count this many times, keep the fastest",
    )
    parser.add_argument("--json", type=Path, default=None, help="also write the results here")
    parser.add_argument("--plot", type=Path, default=None, help="also plot M particle-steps/s to this PNG")
    args = parser.parse_args()

    machine = machine_info()
    date = datetime.datetime.now().astimezone().isoformat(timespec="seconds")
    print(f"# sphdrive dam-break benchmark, {date}")
    print(f"# machine: {machine['description']}")
    print("# others = cores used by other processes during the measurement (0 on an idle machine)")
    print(
        f"{'size':>5} {'particles':>9} {'threads':>7} {'steps':>5} {'Mpart-steps/s':>13} "
        f"{'wall/sim s':>10} {'wall s':>7} {'B/particle':>10} {'others':>6}",
        flush=True,
    )
    rows: list[dict[str, Any]] = []
    for size in args.sizes:
        s = SIZES[size]
        steps = args.steps if args.steps is not None else s.steps
        warmup = args.warmup if args.warmup is not None else s.warmup
        for threads in args.threads:
            runs = []
            for _ in range(args.repeat):
                others = OtherCpu()
                runs.append(
                    run_measurement(case_text(s.dx), threads, steps, warmup, WAIT_POLICIES[args.wait_policy])
                )
                runs[-1]["other_cpu_cores"] = others.cores()
            r = max(runs, key=lambda run: run["particle_steps_per_s"])
            r["repeats_particle_steps_per_s"] = [run["particle_steps_per_s"] for run in runs]
            r["repeats_other_cpu_cores"] = [run["other_cpu_cores"] for run in runs]
            r["size"] = size
            r["dx"] = s.dx
            rows.append(r)
            print(
                f"{size:>5} {r['particles']:>9} {r['threads']:>7} {steps:>5} "
                f"{r['particle_steps_per_s'] / 1e6:>13.3f} {r['wall_s_per_sim_s']:>10.1f} "
                f"{r['wall_s']:>7.2f} {r['bytes_per_particle']:>10.0f} "
                f"{fmt_cores(r['other_cpu_cores']):>6}",
                flush=True,
            )
    slopes = scaling(rows)
    memory = memory_fit(rows)
    policies = sorted({str(r["omp_wait_policy"]) for r in rows})
    print(f"# OMP_WAIT_POLICY: {', '.join(policies)} (--wait-policy {args.wait_policy})")
    print(f"# sphdrive package: {', '.join(sorted({r['sphdrive'] for r in rows}))}")
    warn_if_busy([r["other_cpu_cores"] for r in rows])
    for threads, sl in slopes.items():
        slope = "n/a" if sl["slope"] is None else f"{sl['slope']:+.3f}"
        mem = memory[threads]
        mem_txt = (
            "n/a"
            if mem["bytes_per_particle"] is None
            else f"{mem['bytes_per_particle']:.0f} B/particle + {mem['fixed_bytes'] / 2**20:.1f} MiB fixed"
        )
        print(
            f"# {threads} thread(s): log-log slope of cost per particle-step vs particles {slope}, "
            f"spread {sl['spread'] * 100:.1f} % over {sl['sizes']} sizes; memory fit {mem_txt}"
        )
    if not all(r["peak_reset"] for r in rows):
        print("# note: the peak-RSS mark could not be reset; bytes/particle may be underestimated")
    if args.json:
        payload = {
            "benchmark": "dambreak",
            "date": date,
            "machine": machine,
            "threads": args.threads,
            "repeat": args.repeat,
            "sizes": {
                k: {
                    "dx": SIZES[k].dx,
                    "steps": args.steps if args.steps is not None else SIZES[k].steps,
                    "warmup": args.warmup if args.warmup is not None else SIZES[k].warmup,
                }
                for k in args.sizes
            },
            "wait_policy": {"option": args.wait_policy, "effective": policies},
            "results": rows,
            "slopes": slopes,
            "memory_fit": memory,
        }
        args.json.write_text(json.dumps(payload, indent=2) + "\n")
    if args.plot:
        plot(rows, args.plot, machine, date[:10])
        print(f"# plot: {args.plot}")


if __name__ == "__main__":
    main()
