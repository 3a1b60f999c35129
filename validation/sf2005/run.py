"""Stansby & Feng (2005) surf-zone flume: validation of a full ``inputs/SF2005.txt`` run.

Runs the case (or takes an existing run directory), then:

1. ``sphdrive analyze`` of the 24 gauges of the paper's Table 2 over the last periods;
2. a dense line of extra gauges (every 0.1 m, by ``convert_run`` on the PART files) for
   H(x), set-up(x) and the break point, and gauges on the flat bed for the phase speed;
3. the numbers of issues 5 and 6: generated H and T at gauges 1-2 vs 0.105 m and 2.42 s,
   phase speed vs linear dispersion, break point vs the breaker criteria of
   ``validation_reference.md`` §4, set-down/set-up, undertow (the paper's Table 3),
   crest celerity in the inner surf zone, shoreward mass-transport velocity;
4. the paper's figures (``figures/``) and ``README.md`` with the numbers.

Usage::

    python validation/sf2005/run.py [--run runs/SF2005] [--threads 2] [--periods 6]
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from pysph_driver.analysis import analyze, analyze_files, write_analysis  # noqa: E402
from pysph_driver.constants import G  # noqa: E402
from pysph_driver.legacy import read_indat  # noqa: E402
from pysph_driver.plots import plot_all  # noqa: E402
from pysph_driver.plots.gauges import plot_gauge_timeseries, plot_height_setup  # noqa: E402
from pysph_driver.run.convert import convert_run  # noqa: E402
from pysph_driver.run.runner import run_case  # noqa: E402

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
H0, T0, X_PADDLE, X_TOE, SLOPE = 0.34, 2.42, 0.12, 1.92, 0.05


def wavenumber(period: float, depth: float) -> float:
    omega = 2 * np.pi / period
    k = omega / np.sqrt(G * depth)
    for _ in range(60):
        f = G * k * np.tanh(k * depth) - omega**2
        k -= f / (G * np.tanh(k * depth) + G * k * depth / np.cosh(k * depth) ** 2)
    return float(k)


def depth_at(x_abs: np.ndarray) -> np.ndarray:
    return np.where(x_abs <= X_TOE, H0, H0 - SLOPE * (x_abs - X_TOE))


def write_gauges(path: Path, xs: np.ndarray, prefix: str) -> Path:
    path.write_text("name,x\n" + "".join(f"{prefix}{i:03d},{x:.3f}\n" for i, x in enumerate(xs)))
    return path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run", type=Path, default=REPO / "runs" / "SF2005")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--periods", type=int, default=6, help="analysis window: the last N periods")
    parser.add_argument(
        "--dest",
        type=Path,
        default=HERE,
        help="folder for numbers.md, the CSV files and figures/ (default: here)",
    )
    args = parser.parse_args()
    run = args.run
    dest = args.dest
    dest.mkdir(parents=True, exist_ok=True)
    if not (run / "EPART").exists():
        run_case(REPO / "inputs" / "SF2005.txt", run, threads=args.threads, overwrite=True)
    out = dest / "out"
    out.mkdir(exist_ok=True)
    figs = dest / "figures"
    figs.mkdir(exist_ok=True)
    summary = json.loads((run / "run.json").read_text())
    indat = read_indat(run / "INDAT")

    # 1. the paper's 24 gauges
    an = analyze_files(run / "gauges.nc", out / "analysis.nc", period=T0, n_periods=args.periods)
    t0, t1 = float(an.attrs["analysis_t_start"]), float(an.attrs["analysis_t_end"])

    # 2. dense gauges along the flume and on the flat bed (absolute x)
    dense_x = np.round(np.arange(0.5, 8.41, 0.1), 3)
    dense_nc, _ = convert_run(run, write_gauges(out / "dense.csv", dense_x, "D"), out / "dense.nc")
    with (
        xr.open_dataset(dense_nc, decode_times=False) as eta_dense,
        xr.open_dataset(out / "dense_profiles.nc", decode_times=False) as prof_dense,
    ):
        dense = analyze(eta_dense.load(), prof_dense.load(), period=T0, t_start=t0, t_end=t1)
    write_analysis(dense, out / "dense_analysis.nc", out / "dense_analysis.csv")
    # Crest speed: least-squares slope of the crest arrival time over a stretch of the dense
    # gauge line (0.5 m spans are noisy at this output rate). On the flat bed the stretch
    # starts 0.9 m (2.5 depths) from the paddle, beyond its evanescent near field.
    xd_all, arrival = dense.x.values, dense.crest_arrival.values

    def crest_speed(x_lo: float, x_hi: float) -> float:
        sel = (xd_all >= x_lo) & (xd_all <= x_hi) & np.isfinite(arrival)
        return float(1.0 / np.polyfit(xd_all[sel], arrival[sel], 1)[0])

    c_flat = crest_speed(X_PADDLE + 0.9, X_TOE)
    c_inner = crest_speed(X_PADDLE + 6.8, X_PADDLE + 7.6)
    d_inner = float(depth_at(np.array([X_PADDLE + 7.2]))[0])
    k0 = wavenumber(T0, H0)
    c_linear = 2 * np.pi / k0 / T0

    # 3. numbers
    names = [str(n) for n in an.gauge_name.values]
    H = an.H_mean.values
    g12 = [names.index("G01"), names.index("G02")]
    T_sph = an.T_mean.values[g12]
    xd = dense.x.values
    Hd, setup_d = dense.H_mean.values, dense.setup.values
    ib = int(np.nanargmax(Hd))
    x_b, H_b = xd[ib], Hd[ib]
    h_b = float(depth_at(np.array([x_b]))[0])
    setdown = float(np.nanmin(setup_d[: ib + 3]))
    offshore = float(np.nanmean(setup_d[(xd >= X_PADDLE + 0.9) & (xd <= X_TOE)]))
    setup_min_i = int(np.nanargmin(setup_d))
    wet = np.isfinite(setup_d)
    setup_last_x, setup_last = float(xd[wet][-1]), float(setup_d[wet][-1])
    inner = [names.index(n) for n in ("G21", "G22", "G23")]
    surf = [names.index(n) for n in names if 6.0 <= an.x.values[names.index(n)] - X_PADDLE <= 7.2]
    und = an.undertow.values
    mt = an.mass_transport_velocity.values
    cr = an.celerity_ratio.values
    rows = [
        (
            n,
            float(x - X_PADDLE),
            float(an.still_water_depth.values[i]),
            H[i],
            an.setup.values[i],
            und[i],
            mt[i],
            cr[i],
        )
        for i, (n, x) in enumerate(zip(names, an.x.values, strict=True))
    ]
    table = "\n".join(
        f"| {n} | {x:.2f} | {d:.3f} | {h:.4f} | {1000 * s:+.1f} | {u:+.3f} | {m:+.3f} | {c:.2f} |"
        for n, x, d, h, s, u, m, c in rows
    )
    mt_break = float(np.nanmean(mt[[names.index("G08"), names.index("G10")]]))
    und_lo, und_hi = float(np.nanmin(und[surf])), float(np.nanmax(und[surf]))

    # 4. figures
    plot_all(out / "analysis.nc", run / "gauges.nc", figs, run_dir=run, formats=("png",))
    plot_height_setup(out / "dense_analysis.nc", figs / "height_setup_dense", formats=("png",))
    plot_gauge_timeseries(
        run / "gauges.nc",
        figs / "eta_gauges_8_10_21_23",
        gauges=["G08", "G10", "G21", "G23"],
        formats=("png",),
    )
    shutil.copyfile(out / "analysis.csv", dest / "gauges_analysis.csv")
    shutil.copyfile(out / "dense_analysis.csv", dest / "dense_analysis.csv")

    def pct(a: float, b: float) -> str:
        return f"{100 * (a / b - 1):+.1f} %"

    preset = summary.get("numerics_preset", "sphysics")
    numerics_flag = f" --numerics {preset}" if preset != "sphysics" else ""
    text = f"""# Stansby & Feng (2005) surf-zone flume: sphdrive validation

Run: `sphdrive run inputs/SF2005.txt{numerics_flag}` (tmax {summary["tmax"]:.0f} s, {summary["np"]} particles,
{summary["steps"]} steps, {summary["wall_time_s"]:.0f} s wall on {summary["threads"]} thread(s),
{summary["particle_steps_per_s"] / 1e6:.2f} M particle-steps/s, {summary["particles_lost"]} particles lost);
analysis: `python validation/sf2005/run.py`, window t = {t0:.2f}-{t1:.2f} s ({args.periods} periods of
T = {T0} s). x is measured from the paddle's mean position (toe of the 1:20 slope at 1.80 m,
still-water shoreline at 8.60 m); dx = {indat.dx} m, h = {indat.h:.4f} m.

## Generation and propagation (issue 5)

| quantity | sphdrive | target | difference |
|---|---|---|---|
| H at gauge 1 (x = 1.1 m) | {H[g12[0]]:.4f} m | 0.105 m | {pct(H[g12[0]], 0.105)} |
| H at gauge 2 (x = 2.4 m, shoaled by 1-2 %) | {H[g12[1]]:.4f} m | 0.105 m | {pct(H[g12[1]], 0.105)} |
| wave period at gauges 1-2 | {T_sph[0]:.3f}, {T_sph[1]:.3f} s | 2.42 s | {pct(T_sph.mean(), T0)} |
| crest speed on the flat bed (x = 0.9-1.8 m) | {c_flat:.3f} m/s | {c_linear:.3f} m/s (linear dispersion) |
{pct(c_flat, c_linear)} |

## Breaking (validation_reference.md §4)

| quantity | sphdrive | expected band |
|---|---|---|
| break point (max H, 0.1-m gauges) from the toe | {x_b - X_TOE:.2f} m (x = {x_b - X_PADDLE:.2f} m) | 3.3-4.4
m |
| depth at breaking h_b | {h_b:.3f} m | 0.12-0.17 m |
| breaker height H_b | {H_b:.4f} m | 0.12-0.16 m |
| breaker index H_b/h_b | {H_b / h_b:.2f} | 0.78-1.07 |
| mean level on the flat bed (x = 0.9-1.8 m) | {1000 * offshore:.1f} mm | ≈ 0 (slightly negative in a closed
flume) |
| set-down near breaking, relative to SWL / to the flat-bed level | {1000 * setdown:.1f} / {
        1000 * (setdown - offshore):.1f} mm | -5 to -9 mm |
| lowest mean level at x = {xd[setup_min_i] - X_PADDLE:.2f} m, then rising to | {1000 * setup_last:.1f} mm at
x = {setup_last_x - X_PADDLE:.2f} m | rising to 20-40 mm near the shoreline |

## Surf-zone kinematics (issue 6, the paper's Table 3 and text)

| quantity | sphdrive | paper |
|---|---|---|
| depth-averaged undertow below trough, x = 6.0-7.2 m | {und_lo:+.3f} to {und_hi:+.3f} m/s | 0.016-0.023 m/s
seaward |
| crest celerity / sqrt(g d), inner surf (x = 6.8-7.6 m, dense gauges) | {c_inner / np.sqrt(G * d_inner):.2f}
({c_inner:.3f} m/s, d = {d_inner:.3f} m) | 0.70-0.80 |
| the same from the per-gauge estimate (0.5-m span), G21-G23 | {np.nanmean(cr[inner]):.2f} | 0.70-0.80 |
| mass-transport velocity above trough, near breaking (G08, G10) | {mt_break:+.3f} m/s | ≈ 0.27 m/s |
| same, inner surf (G21-G23) | {np.nanmean(mt[inner]):+.3f} m/s | ≈ 0.55 m/s |

Per gauge (undertow negative = seaward; NaN where the gauge is too often dry):

| gauge | x [m] | d [m] | H [m] | set-up [mm] | undertow [m/s] | mass-transport vel. [m/s] | c/sqrt(gd) |
|---|---|---|---|---|---|---|---|
{table}

## Figures

![H and set-up, dense gauges](figures/height_setup_dense.png)
![eta at gauges 8, 10, 21, 23](figures/eta_gauges_8_10_21_23.png)
![particles at t = 15 s](figures/fig1_particles.png)

All figures of `sphdrive plot` are in `figures/`.
"""
    (dest / "numbers.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
