"""Piston wavemaker vs Biesel's transfer function, for two wave periods.

A 16 m flume, still-water depth h = 0.34 m on a flat bed for 12 m, then a 1:10 beach that
breaks the waves (little reflection in the measuring window), piston paddle at x = 0.12 m,
dx = 0.02 m, the laminar + SPS viscosity and repulsive boundaries of ``inputs/SF2005.txt``.
Gauges at one, one and a half and two wavelengths from the paddle. The generated height is
the mean crest-to-trough height per paddle period over the waves that pass a gauge after
the first two (the front of a paddle-started train is not yet periodic), up to the end of
the run (see `measure`); linear theory (Biesel & Suquet 1951) gives
H/S = 4 sinh^2 kh / (sinh 2kh + 2kh).

Usage::

    python validation/wavemaker/run.py [--threads 2] [--periods 2.42 1.5] [--numerics wendland]
        [--dx 0.02] [--flat 12] [--periods-after 8]

``--numerics sf2005`` uses the options of ``inputs/SF2005.txt`` (quadratic kernel,
h = 0.92 sqrt(2) dx); ``--numerics wendland`` (default) the Wendland kernel with h = 1.3 sqrt(2) dx,
the least dissipative SPHysics set found by ``validation/standing_wave``. Writes
``results_<numerics>.md``, ``wavemaker_<numerics>.png`` and ``heights_<numerics>.csv`` next to this
script; the runs go to ``--workdir`` (default ``runs/validation_wavemaker``).
"""

from __future__ import annotations

import argparse
import csv
import json
import os
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from pysph_driver.analysis import zero_upcrossing  # noqa: E402
from pysph_driver.runner import run_case  # noqa: E402

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
G, DEPTH, X_PADDLE = 9.81, 0.34, 0.12
AMPLITUDES = {2.42: 0.1045, 1.5: 0.05}   # piston amplitudes S/2 [m]


def wavenumber(period: float, depth: float = DEPTH) -> float:
    """Linear dispersion omega^2 = g k tanh(k h), by Newton iteration."""
    omega = 2 * np.pi / period
    k = omega / np.sqrt(G * depth)
    for _ in range(50):
        f = G * k * np.tanh(k * depth) - omega**2
        df = G * np.tanh(k * depth) + G * k * depth / np.cosh(k * depth) ** 2
        k -= f / df
    return float(k)


def biesel(kh: float) -> float:
    """Piston H/S (Biesel & Suquet 1951)."""
    return 4 * np.sinh(kh) ** 2 / (np.sinh(2 * kh) + 2 * kh)


NUMERICS = {
    # the numerics of inputs/SF2005.txt (Makris et al.: quadratic kernel, h = 0.92 sqrt(2) dx)
    "sf2005": {},
    # the least dissipative SPHysics option set found with validation/standing_wave
    "wendland": {
        1: ("5", "Kernel: 5 = Wendland quintic"),
        48: ("1.3", "h = coefficient*sqrt(dx*dx+dz*dz): h = 1.84 dx"),
    },
}


def case_text(period: float, amplitude: float, tmax: float, numerics: str = "sf2005",
              dx: float = 0.02, flat: float = 12.0) -> str:
    """The case file: inputs/SF2005.txt with the flume, wave, spacing and numerics replaced."""
    text = (REPO / "inputs" / "SF2005.txt").read_text().splitlines()
    values = {
        16: (f"{flat + 4.0:g},0.6", f"Box dimension LX, LZ: {flat + 4.0:g} m flume, 0.6 m high"),
        17: (f"{dx:g},{dx:g}", "Spacing dx, dz [m]"),
        18: (f"{flat:g}", "Length of the flat bed [m]"),
        19: ("5.7106", "Slope of the absorbing beach: 1:10"),
        28: (f"{amplitude}", "Piston amplitude [m] (S/2)"),
        29: (f"{period}", "Period [s]"),
        37: (f"0, {flat:g}", "Water over the flat bed: XMin, XMax [m]"),
        38: (f"{dx:g}, 0.34", "ZMin, ZMax [m]"),
        40: (f"{flat + dx:g}, {flat + 4.0:g}", "Water over the beach: XMin, XMax [m]"),
        41: (f"{dx:g}, 0.34", "ZMin, ZMax [m]"),
        43: (f"{tmax},0.05", "tmax and out [s]"),
        **NUMERICS[numerics],
    }
    out = [values[i][0] + "\t\t\t" + values[i][1] if i in values else line for i, line in enumerate(text)]
    return "\n".join(out) + "\n"


def measure(t: np.ndarray, eta: np.ndarray, start: float, period: float) -> dict[str, float]:
    """Wave height and period of a regular train from ``start`` on, in whole periods.

    H is the mean crest-to-trough height per paddle period (robust to the secondary
    crests of a nonlinear train, which zero-crossing analysis counts as extra waves),
    H1 twice the first-harmonic amplitude (least squares over the same periods), T the
    mean zero-upcrossing period of the waves longer than T/2.
    """
    n = int((t[-1] - start) // period)
    heights = [np.ptp(eta[(t >= start + i * period) & (t < start + (i + 1) * period)]) for i in range(n)]
    sel = (t >= start) & (t < start + n * period)
    omega = 2 * np.pi / period
    basis = np.column_stack([np.ones(sel.sum())] + [f(m * omega * t[sel]) for m in (1, 2, 3)
                                                    for f in (np.cos, np.sin)])
    coef = np.linalg.lstsq(basis, eta[sel], rcond=None)[0]
    waves = zero_upcrossing(t[sel], eta[sel], level=0.0)
    periods = waves.periods[waves.periods > 0.5 * period]
    return dict(n_waves=n, H_sph=float(np.mean(heights)), H1_sph=float(2 * np.hypot(coef[1], coef[2])),
                T_sph=float(periods.mean()) if periods.size else float("nan"))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--periods", type=float, nargs="+", default=[2.42, 1.5])
    parser.add_argument("--workdir", type=Path, default=REPO / "runs" / "validation_wavemaker")
    parser.add_argument("--numerics", choices=sorted(NUMERICS), default="wendland",
                        help="SPHysics options: those of inputs/SF2005.txt or the Wendland set")
    parser.add_argument("--dx", type=float, default=0.02, help="particle spacing [m]")
    parser.add_argument("--flat", type=float, default=12.0, help="length of the flat bed [m]")
    parser.add_argument("--analyse-only", action="store_true",
                        help="reuse the finished runs in --workdir instead of running them again")
    parser.add_argument("--periods-after", type=float, default=8.0,
                        help="run length after the wave front reaches the last gauge [periods]")
    args = parser.parse_args()
    tag = args.numerics + ("" if args.dx == 0.02 else f"_dx{args.dx:g}")
    args.workdir.mkdir(parents=True, exist_ok=True)

    rows = []
    fig, axes = plt.subplots(len(args.periods), 1, figsize=(7, 2.6 * len(args.periods)), squeeze=False)
    for ax, period in zip(axes[:, 0], args.periods, strict=True):
        amp = AMPLITUDES.get(period, 0.05)
        k = wavenumber(period)
        length = 2 * np.pi / k
        kh = k * DEPTH
        cg = 0.5 * (1 + 2 * kh / np.sinh(2 * kh)) * (2 * np.pi / period) / k
        h_theory = 2 * amp * biesel(kh)
        xs = [1.0 * length, 1.5 * length, 2.0 * length]
        tmax = round(xs[-1] / cg + args.periods_after * period, 1)
        name = f"{tag}_T{period:g}"
        case = args.workdir / f"{name}.txt"
        case.write_text(case_text(period, amp, tmax, args.numerics, args.dx, args.flat))
        gauges = args.workdir / f"{name}.gauges.csv"
        gauges.write_text("name,x_from_paddle\n" + "".join(f"L{f:g},{x:.4f}\n" for f, x in
                                                            zip((1.0, 1.5, 2.0), xs, strict=True)))
        if not (args.analyse_only and (args.workdir / name / "run.json").exists()):
            run_case(case, args.workdir / name, threads=args.threads, overwrite=True, progress=False)
        summary = json.loads((args.workdir / name / "run.json").read_text())
        n_particles, wall = summary["np"], summary["wall_time_s"]
        ds = xr.open_dataset(args.workdir / name / "gauges.nc", decode_times=False)
        t = ds.time.values
        for j, x in enumerate(xs):
            eta = ds.eta.values[:, j]
            m = measure(t, eta, x / cg + 2 * period, period)
            rows.append(dict(period=period, x_from_paddle=round(x, 3), x_over_L=x / length, **m,
                             H_biesel=h_theory, ratio=m["H_sph"] / h_theory, ratio1=m["H1_sph"] / h_theory,
                             kh=kh, particles=n_particles, wall_s=wall))
            ax.plot(t, eta, lw=0.8, label=f"x = {x / length:.1f} L")
        ax.axhline(h_theory / 2, color="k", ls="--", lw=0.8, label="Biesel ±H/2")
        ax.axhline(-h_theory / 2, color="k", ls="--", lw=0.8)
        ax.set(title=f"T = {period} s, kh = {kh:.2f}, S = {2 * amp:.3f} m", xlabel="t [s]", ylabel="η [m]")
        ax.legend(fontsize=7, ncol=4, loc="lower left")
    fig.tight_layout()
    fig.savefig(HERE / f"wavemaker_{tag}.png", dpi=140)

    with open(HERE / f"heights_{tag}.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    lines = ["| T [s] | kh | x/L | periods | H sphdrive [m] | H Biesel [m] | H / Biesel | H1 / Biesel | "
             "T sphdrive [s] |", "|---|---|---|---|---|---|---|---|---|"]
    lines += [f"| {r['period']} | {r['kh']:.3f} | {r['x_over_L']:.1f} | {r['n_waves']} | {r['H_sph']:.4f} | "
              f"{r['H_biesel']:.4f} | {r['ratio']:.3f} | {r['ratio1']:.3f} | {r['T_sph']:.3f} |" for r in rows]
    worst = max(abs(r["ratio"] - 1) for r in rows)
    defaults = parser.parse_args([])
    command = " ".join([f"--numerics {args.numerics}"] + [
        f"--{name.replace('_', '-')} {getattr(args, name):g}" for name in ("dx", "flat", "periods_after")
        if getattr(args, name) != getattr(defaults, name)] + (
        [] if args.periods == defaults.periods else ["--periods " + " ".join(f"{p:g}" for p in args.periods)]))
    text = f"""# Piston wavemaker vs Biesel: numerics `{tag}`

Command: `python validation/wavemaker/run.py {command}`; sphdrive
{__import__('pysph_driver').__version__}, {rows[0]['particles']} particles, dx = {args.dx:g} m, h = 0.34 m,
flat bed {args.flat:g} m, then the 1:10 beach.

{chr(10).join(lines)}

H is the mean crest-to-trough height per period after the first two waves, H1 twice the
first-harmonic amplitude. Largest deviation of H from Biesel's linear transfer function:
{worst:.1%} (issue 4 asks for 10 % at one to two wavelengths from the paddle).

![eta](wavemaker_{tag}.png)
"""
    (HERE / f"results_{tag}.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
