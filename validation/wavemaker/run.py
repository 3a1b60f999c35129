"""Piston wavemaker vs Biesel's transfer function, for two wave periods.

A 16 m flume, still-water depth h = 0.34 m on a flat bed for 12 m, then a 1:10 beach that
breaks the waves (little reflection in the measuring window), piston paddle at x = 0.12 m,
dx = 0.02 m, the numerics of ``inputs/SF2005.txt`` (quadratic kernel, laminar + SPS,
repulsive boundaries). Gauges at one, one and a half and two wavelengths from the paddle.
The generated height is the mean zero-upcrossing height over the waves that pass a gauge
after the first two (the front of a paddle-started train is not yet periodic), up to the
end of the run; linear theory (Biesel & Suquet 1951) gives H/S = 4 sinh^2 kh / (sinh 2kh + 2kh).

Usage::

    python validation/wavemaker/run.py [--threads 2] [--periods 2.42 1.5]

Writes ``results.md``, ``wavemaker.png`` and ``heights.csv`` next to this script; the runs go
to ``--workdir`` (default ``runs/validation_wavemaker``).
"""

from __future__ import annotations

import argparse
import csv
import os
import time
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


def case_text(period: float, amplitude: float, tmax: float) -> str:
    text = (REPO / "inputs" / "SF2005.txt").read_text().splitlines()
    values = {
        16: ("16.0,0.6", "Box dimension LX, LZ: 16 m flume, 0.6 m high"),
        18: ("12.0", "Length of the flat bed [m]"),
        19: ("5.7106", "Slope of the absorbing beach: 1:10"),
        28: (f"{amplitude}", "Piston amplitude [m] (S/2)"),
        29: (f"{period}", "Period [s]"),
        37: ("0, 12.0", "Water over the flat bed: XMin, XMax [m]"),
        40: ("12.02, 16.0", "Water over the beach: XMin, XMax [m]"),
        43: (f"{tmax},0.05", "tmax and out [s]"),
    }
    out = [values[i][0] + "\t\t\t" + values[i][1] if i in values else line for i, line in enumerate(text)]
    return "\n".join(out) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--periods", type=float, nargs="+", default=[2.42, 1.5])
    parser.add_argument("--workdir", type=Path, default=REPO / "runs" / "validation_wavemaker")
    args = parser.parse_args()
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
        tmax = round(xs[-1] / cg + 8 * period, 1)
        name = f"T{period:g}"
        case = args.workdir / f"{name}.txt"
        case.write_text(case_text(period, amp, tmax))
        gauges = args.workdir / f"{name}.gauges.csv"
        gauges.write_text("name,x_from_paddle\n" + "".join(f"L{f:g},{x:.4f}\n" for f, x in
                                                            zip((1.0, 1.5, 2.0), xs, strict=True)))
        wall0 = time.perf_counter()
        summary = run_case(case, args.workdir / name, threads=args.threads, overwrite=True, progress=False)
        wall = time.perf_counter() - wall0
        ds = xr.open_dataset(args.workdir / name / "gauges.nc", decode_times=False)
        t = ds.time.values
        for j, x in enumerate(xs):
            eta = ds.eta.values[:, j]
            waves = zero_upcrossing(t, eta, level=0.0)
            keep = waves.crossings[:-1] > x / cg + 2 * period
            h = waves.heights[keep]
            rows.append(dict(period=period, x_from_paddle=round(x, 3), x_over_L=x / length,
                             n_waves=int(h.size), H_sph=float(h.mean()), H_biesel=h_theory,
                             ratio=float(h.mean() / h_theory), T_sph=float(waves.periods[keep].mean()),
                             kh=kh, particles=summary.np, wall_s=wall))
            ax.plot(t, eta, lw=0.8, label=f"x = {x / length:.1f} L")
        ax.axhline(h_theory / 2, color="k", ls="--", lw=0.8, label="Biesel ±H/2")
        ax.axhline(-h_theory / 2, color="k", ls="--", lw=0.8)
        ax.set(title=f"T = {period} s, kh = {kh:.2f}, S = {2 * amp:.3f} m", xlabel="t [s]", ylabel="η [m]")
        ax.legend(fontsize=7, ncol=4, loc="lower left")
    fig.tight_layout()
    fig.savefig(HERE / "wavemaker.png", dpi=140)

    with open(HERE / "heights.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    lines = ["| T [s] | kh | x/L | waves | H sphdrive [m] | H Biesel [m] | ratio | T sphdrive [s] |",
             "|---|---|---|---|---|---|---|---|"]
    lines += [f"| {r['period']} | {r['kh']:.3f} | {r['x_over_L']:.1f} | {r['n_waves']} | {r['H_sph']:.4f} | "
              f"{r['H_biesel']:.4f} | {r['ratio']:.3f} | {r['T_sph']:.3f} |" for r in rows]
    worst = max(abs(r["ratio"] - 1) for r in rows)
    text = f"""# Piston wavemaker vs Biesel

Command: `python validation/wavemaker/run.py --threads {args.threads}`; sphdrive
{__import__('pysph_driver').__version__}, {rows[0]['particles']} particles, dx = 0.02 m, h = 0.34 m.

{chr(10).join(lines)}

Largest deviation from Biesel's linear transfer function: {worst:.1%} (issue 4 asks for 10 %
at one to two wavelengths from the paddle).

![eta](wavemaker.png)
"""
    (HERE / "results.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
