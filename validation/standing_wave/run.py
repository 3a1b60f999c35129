"""Numerical damping of a linear standing wave, option by option.

An X-periodic channel one wavelength (2.48 m) long, 0.34 m deep, the wave period
1.51 s (kh = 0.86, the shorter period of validation/wavemaker), amplitude 0.03 m
(`pysph_driver.experiments.standing_wave`). Each variant changes one thing from the SPHysics
numerics of ``inputs/SF2005.txt`` (quadratic kernel, h = 0.92 sqrt(2) dx, predictor-
corrector, Shepard every 30 steps, laminar + SPS, repulsive bed, XSPH eps = 0.5,
c0 = 10 sqrt(g h)) and reports the temporal damping rate gamma, the loss per period and
the loss a progressive wave of the same period would suffer per wavelength.

Usage::

    python validation/standing_wave/run.py [--tmax 4] [--quick] [--jobs 2] [--only NAME ...]

``--quick`` leaves out the dx = 0.01 m variants (about 6 and 12 minutes each on one core).
Writes ``results.md`` and ``damping.png`` next to this script.
"""

from __future__ import annotations

import argparse
import os
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from pysph_driver.experiments.standing_wave import (  # noqa: E402
    StandingWaveCase,
    StandingWaveResult,
    run_standing_wave,
)
from pysph_driver.solver.core import set_num_threads  # noqa: E402

HERE = Path(__file__).resolve().parent
WENDLAND = dict(kernel=5, h_coefficient=1.3)

VARIANTS: dict[str, tuple[str, StandingWaveCase]] = {
    "sf2005": ("numerics of inputs/SF2005.txt", StandingWaveCase()),
    "dx0.01": ("the same at dx = 0.01 m", StandingWaveCase(dx=0.01)),
    "a0.01": ("amplitude 0.01 m", StandingWaveCase(amplitude=0.01)),
    "a0.06": ("amplitude 0.06 m", StandingWaveCase(amplitude=0.06)),
    "no-filter": ("no density filter", StandingWaveCase(density_filter=0)),
    "mls": ("MLS filter every 30 steps", StandingWaveCase(density_filter=2)),
    "laminar": ("laminar viscosity only (no SPS)", StandingWaveCase(viscosity=2)),
    "eps0": ("no XSPH (eps = 0)", StandingWaveCase(overrides={"eps": 0.0})),
    "symplectic": ("symplectic integrator", StandingWaveCase(overrides={"i_algorithm": 3})),
    "cfl0.1": ("CFL 0.1", StandingWaveCase(overrides={"cfl": 0.1})),
    "c0x2": ("c0 = 20 sqrt(g h)", StandingWaveCase(sound_coefficient=20.0)),
    "dynamic-bed": ("dynamic boundary bed", StandingWaveCase(boundary=2)),
    "kgc": ("kernel gradient correction", StandingWaveCase(overrides={"i_kernel_correction": 2})),
    "h1.3": ("h = 1.3 sqrt(2) dx", StandingWaveCase(h_coefficient=1.3)),
    "cubic": ("cubic spline kernel", StandingWaveCase(kernel=3)),
    "wendland": ("Wendland kernel", StandingWaveCase(kernel=5)),
    "wendland-h1.3": ("Wendland kernel, h = 1.3 sqrt(2) dx", StandingWaveCase(**WENDLAND)),
    "wendland-h1.3-dx0.01": ("the same at dx = 0.01 m", StandingWaveCase(dx=0.01, **WENDLAND)),
}


def _run(name: str, tmax: float) -> tuple[str, StandingWaveResult, float]:
    """One variant, on one OpenMP thread (several run side by side as threads of this process:
    each is its own solver instance, and the kernel releases the GIL while it advances)."""
    set_num_threads(1)
    wall0 = time.perf_counter()
    res = run_standing_wave(VARIANTS[name][1], tmax)
    return name, res, time.perf_counter() - wall0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tmax", type=float, default=4.0)
    parser.add_argument("--quick", action="store_true", help="leave out the dx = 0.01 m variants")
    parser.add_argument("--only", nargs="+", choices=sorted(VARIANTS), help="run only these variants")
    parser.add_argument("--jobs", type=int, default=1, help="variants run side by side (one core each)")
    args = parser.parse_args()
    names = args.only or [n for n in VARIANTS if not (args.quick and "dx0.01" in n)]
    # the slow fine-resolution variants first, so that the pool stays busy
    order = sorted(names, key=lambda n: "dx0.01" not in n)
    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        done = {name: (res, wall) for name, res, wall in pool.map(_run, order, [args.tmax] * len(order))}
    rows = []
    fig, ax = plt.subplots(figsize=(7, 4))
    for name in names:
        res, wall = done[name]
        label = VARIANTS[name][0]
        rows.append((name, label, res, wall))
        print(
            f"{name:22s} gamma = {res.gamma:.3f} 1/s, loss per period {res.loss_per_period:.1%}, "
            f"per wavelength {res.loss_per_wavelength:.1%} ({wall:.0f} s)",
            flush=True,
        )
        ax.plot(res.peak_times, res.peaks, "o-", ms=3, lw=0.8, label=name)
    ax.set(xlabel="t [s]", ylabel="amplitude / initial", title="Standing wave, T = 1.51 s, kh = 0.86")
    ax.legend(fontsize=6, ncol=3)
    fig.tight_layout()
    fig.savefig(HERE / "damping.png", dpi=140)
    base = rows[0][2]
    lines = [
        "| variant | change | particles | T sph / T linear | gamma [1/s] | loss per period | "
        "loss per wavelength (progressive) |",
        "|---|---|---|---|---|---|---|",
    ]
    lines += [
        f"| {n} | {lab} | {r.n_fluid} | {r.period_sph / r.period_theory:.3f} | {r.gamma:.3f} | "
        f"{r.loss_per_period:.1%} | {r.loss_per_wavelength:.1%} |"
        for n, lab, r, _ in rows
    ]
    text = f"""# Standing-wave damping: results

Command: `python validation/standing_wave/run.py --tmax {args.tmax:g}{" --quick" if args.quick else ""} --jobs {args.jobs}`
(one thread per variant; {base.case.wavelength} m periodic channel, depth {base.case.depth} m,
linear period {base.period_theory:.3f} s, amplitude {base.case.amplitude} m unless stated).
gamma is fitted to the envelope of the half-period maxima up to t = {args.tmax:g} s; the
laminar damping of this wave at nu = 1e-6 m2/s is about 1e-3 1/s.

{chr(10).join(lines)}

![damping](damping.png)
"""
    (HERE / "results.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
