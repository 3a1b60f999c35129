"""Static vs dynamic Smagorinsky SPS on the Stansby & Feng (2005) flume (issue 16 item 4).

Takes two finished runs of ``inputs/SF2005.txt`` (dx = 0.02 m), one per SPS model::

    nice -n 10 sphdrive run inputs/SF2005.txt -o runs/sf_static  --sps static  --tmax 15
    nice -n 10 sphdrive run inputs/SF2005.txt -o runs/sf_dynamic --sps dynamic --tmax 15
    python validation/sps_dynamic/run.py --static runs/sf_static --dynamic runs/sf_dynamic

and writes ``numbers.md``, ``profiles.csv`` and ``figures/``:

1. wave height and mean level along the flume (the 24 gauges of the paper with
   ``analyze_files``, a dense line every 0.1 m with ``convert_run``, as validation/sf2005);
2. the eddy viscosity along the flume: for PART snapshots in the analysis window, the fluid
   particles are loaded into a fluid-only `Solver` (under the repulsive boundary of this case
   the velocity gradient sums over fluid neighbours only, so the gradient is the run's, from
   the PART file's 8-digit values) and evaluated once with the dynamic model: its
   coefficient C and nu_t = C dl^2 |S|; the static model's nu_t = C_s^2 dl^2 |S| from the
   same gradient. Each run is shown with the model it ran, and the dynamic C is also
   evaluated on the static run's states (same flow, other model);
3. the run times of run.json.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from pysph_driver.analysis import analyze, analyze_files  # noqa: E402
from pysph_driver.legacy import read_indat  # noqa: E402
from pysph_driver.legacy.particles_io import read_particle_file  # noqa: E402
from pysph_driver.legacy.text_outputs import read_dt  # noqa: E402
from pysph_driver.particles import ParticleSet  # noqa: E402
from pysph_driver.run.convert import convert_run  # noqa: E402
from pysph_driver.solver.core import Solver, SolverConfig  # noqa: E402

HERE = Path(__file__).resolve().parent
T0, X_PADDLE, X_TOE = 2.42, 0.12, 1.92
CS2 = 0.12**2
BINS = np.arange(0.0, 9.01, 0.25)  # absolute x [m]
ZONES = {"flat bed (x < 1.9 m)": (0.3, 1.9), "shoaling (1.9-4.5 m)": (1.9, 4.5), "surf (5-8 m)": (5.0, 8.0)}


@dataclasses.dataclass
class Snapshots:
    """Bin means over the snapshots: nu_t of each model and the dynamic C (per x bin)."""

    nut_static: np.ndarray
    nut_dynamic: np.ndarray
    c_dynamic: np.ndarray
    positive: np.ndarray  # fraction of particles with C > 0
    last: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]  # x, z, nu_t static, nu_t dynamic


def snapshots(run: Path, t0: float, t1: float, every: int = 4) -> Snapshots:
    """nu_t and C binned in x over the PART files between t0 and t1 (every ``every``-th)."""
    indat = read_indat(run / "INDAT")
    times = read_dt(run / "DT").time
    parts = sorted(run.glob("PART_*"))
    config = dataclasses.replace(SolverConfig.from_indat(indat), i_sps=1, i_density_filter=0)
    dl2 = 0.25 * (indat.dx**2 + indat.dz**2)
    sums = np.zeros((4, BINS.size - 1))
    count = np.zeros(BINS.size - 1)
    last = (np.zeros(0),) * 4
    for k, path in enumerate(parts):
        if not (t0 <= times[k] <= t1) or k % every:
            continue
        table = np.asarray(read_particle_file(path))[indat.nb :]
        fluid = ParticleSet(*(table[:, c].copy() for c in range(7)), nb=0, nbf=0)
        s = Solver(config, fluid)
        s.evaluate_rates()
        dudx, dudz, dwdx, dwdz = (s.field(n) for n in ("dudx", "dudz", "dwdx", "dwdz"))
        sxz = 0.5 * (dudz + dwdx)
        smag = np.sqrt(2.0 * (dudx**2 + dwdz**2 + 2.0 * sxz**2))
        c = s.field("sps_cdyn")
        b = np.digitize(fluid.x, BINS) - 1
        ok = (b >= 0) & (b < BINS.size - 1)
        for row, v in enumerate((CS2 * dl2 * smag, c * dl2 * smag, c, (c > 0).astype(float))):
            sums[row] += np.bincount(b[ok], weights=v[ok], minlength=BINS.size - 1)
        count += np.bincount(b[ok], minlength=BINS.size - 1)
        last = (fluid.x, fluid.z, CS2 * dl2 * smag, c * dl2 * smag)
        del s
    means = sums / np.maximum(count, 1)
    return Snapshots(*means, last=last)


def flume(run: Path, out: Path, periods: int, t_end: float | None) -> tuple[xr.Dataset, xr.Dataset]:
    """The 24-gauge analysis and the dense analysis (every 0.1 m) of one run: the last
    ``periods`` periods, or those before ``t_end``."""
    out.mkdir(parents=True, exist_ok=True)
    window = {"n_periods": periods} if t_end is None else {"t_start": t_end - periods * T0, "t_end": t_end}
    an = analyze_files(run / "gauges.nc", out / "analysis.nc", period=T0, **window)  # type: ignore[arg-type]
    t0, t1 = float(an.attrs["analysis_t_start"]), float(an.attrs["analysis_t_end"])
    dense_x = np.round(np.arange(0.5, 8.41, 0.1), 3)
    csv = out / "dense.csv"
    csv.write_text("name,x\n" + "".join(f"D{i:03d},{x:.3f}\n" for i, x in enumerate(dense_x)))
    dense_nc, _ = convert_run(run, csv, out / "dense.nc")
    with (
        xr.open_dataset(dense_nc, decode_times=False) as eta,
        xr.open_dataset(out / "dense_profiles.nc", decode_times=False) as prof,
    ):
        dense = analyze(eta.load(), prof.load(), period=T0, t_start=t0, t_end=t1)
    return an, dense


def zone_mean(values: np.ndarray, lo: float, hi: float) -> float:
    mid = 0.5 * (BINS[1:] + BINS[:-1])
    sel = (mid >= lo) & (mid <= hi)
    return float(np.mean(values[sel]))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--static", type=Path, required=True)
    parser.add_argument("--dynamic", type=Path, required=True)
    parser.add_argument("--periods", type=int, default=4, help="analysis window: the last N periods")
    parser.add_argument(
        "--t-end", type=float, default=None, help="end of the window (default: the run's end)"
    )
    args = parser.parse_args()
    runs = {"static": args.static, "dynamic": args.dynamic}
    figs = HERE / "figures"
    figs.mkdir(exist_ok=True)
    res = {}
    for name, run in runs.items():
        an, dense = flume(run, HERE / "out" / name, args.periods, args.t_end)
        t0, t1 = float(an.attrs["analysis_t_start"]), float(an.attrs["analysis_t_end"])
        res[name] = (an, dense, snapshots(run, t0, t1), json.loads((run / "run.json").read_text()))

    mid = 0.5 * (BINS[1:] + BINS[:-1])
    fig, ax = plt.subplots(3, 1, figsize=(8, 9), sharex=True)
    for name, (_an, dense, snap, _) in res.items():
        x = dense.x.values
        ax[0].plot(x, dense.H_mean.values, label=f"{name} SPS")
        ax[1].plot(x, 1000 * dense.setup.values, label=f"{name} SPS")
        nut = snap.nut_static if name == "static" else snap.nut_dynamic
        ax[2].semilogy(mid, np.maximum(nut, 1e-12), label=f"{name} SPS, its own run")
    ax[2].semilogy(
        mid, np.maximum(res["static"][2].nut_dynamic, 1e-12), "--", label="dynamic C on the static run's flow"
    )
    ax[0].set_ylabel("H [m]")
    ax[1].set_ylabel("mean level [mm]")
    ax[2].set_ylabel("mean nu_t [m²/s]")
    ax[2].set_xlabel("x (flume coordinate: paddle mean at 0.12 m, slope toe at 1.92 m) [m]")
    ax[2].set_ylim(1e-7, 3e-5)
    for a in ax:
        a.axvline(X_TOE, color="0.6", lw=0.8)
        a.legend(fontsize=8)
    ax[0].set_title("SF2005, dx = 0.02 m: static vs dynamic Smagorinsky SPS")
    fig.tight_layout()
    fig.savefig(figs / "height_setup_nut.png", dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(2, 1, figsize=(10, 5), sharex=True)
    for a, name in zip(ax, res, strict=True):
        x, z, nst, ndy = res[name][2].last
        nut = nst if name == "static" else ndy
        sc = a.scatter(x, z, c=np.log10(np.maximum(nut, 1e-9)), s=2, vmin=-9, vmax=-4, cmap="viridis")
        a.set_ylabel("z [m]")
        a.set_title(f"{name} SPS: log10 nu_t [m²/s] at the last snapshot of the window (1e-9: zero)")
        fig.colorbar(sc, ax=a)
    ax[1].set_xlabel("x [m]")
    fig.tight_layout()
    fig.savefig(figs / "nut_snapshot.png", dpi=120)
    plt.close(fig)

    lines = ["# Static vs dynamic SPS on SF2005 (written by validation/sps_dynamic/run.py)", ""]
    lines.append("| quantity | static | dynamic |")
    lines.append("|---|---|---|")

    def row(label: str, f: object) -> None:
        vals = [f(*res[n]) for n in ("static", "dynamic")]  # type: ignore[operator]
        lines.append(f"| {label} | {vals[0]} | {vals[1]} |")

    def gauge(an: xr.Dataset, name: str) -> float:
        return float(an.H_mean.values[[str(g) for g in an.gauge_name.values].index(name)])

    row(
        "analysis window [s]",
        lambda an, d, s, j: f"{an.attrs['analysis_t_start']:.2f}-{an.attrs['analysis_t_end']:.2f}",
    )
    for g in ("G01", "G02", "G08", "G10", "G14", "G21", "G23"):
        row(f"H at {g} [m]", lambda an, d, s, j, g=g: f"{gauge(an, g):.4f}")
    row(
        "H_b (dense max) [m] at x [m]",
        lambda an, d, s, j: (
            f"{np.nanmax(d.H_mean.values):.4f} at {float(d.x.values[int(np.nanargmax(d.H_mean.values))]):.2f}"
        ),
    )
    row("set-down min [mm]", lambda an, d, s, j: f"{1000 * np.nanmin(d.setup.values):+.1f}")
    row(
        "mean level, last wet dense gauge [mm]",
        lambda an, d, s, j: (
            f"{1000 * d.setup.values[np.isfinite(d.setup.values)][-1]:+.1f} at x = {float(d.x.values[np.isfinite(d.setup.values)][-1]):.1f}"
        ),
    )
    for name in res:
        res[name][3]["_name"] = name
    for zone, (lo, hi) in ZONES.items():
        row(
            f"mean nu_t of the model run, {zone} [m²/s]",
            lambda an, d, s, j, lo=lo, hi=hi: (
                f"{zone_mean(s.nut_static if j['_name'] == 'static' else s.nut_dynamic, lo, hi):.2e}"
            ),
        )
        row(
            f"mean dynamic C / C_s^2 on the run's flow, {zone}",
            lambda an, d, s, j, lo=lo, hi=hi: f"{zone_mean(s.c_dynamic, lo, hi) / CS2:.3f}",
        )
        row(
            f"particles with C > 0, {zone}",
            lambda an, d, s, j, lo=lo, hi=hi: f"{100 * zone_mean(s.positive, lo, hi):.0f} %",
        )
    row("steps", lambda an, d, s, j: f"{j['steps']}")
    row(
        "wall time [s] (1 thread, shared 2-core VM at load 8-16)",
        lambda an, d, s, j: f"{j['wall_time_s']:.0f}",
    )
    row("particle-steps per s", lambda an, d, s, j: f"{j['particle_steps_per_s'] / 1e6:.3f} M")
    (HERE / "numbers.md").write_text("\n".join(lines) + "\n")
    header = (
        "x_mid,nut_static_run_static,nut_dynamic_run_dynamic,C_dynamic_on_static_run,C_dynamic_on_dynamic_run"
    )
    rows = [
        f"{m:.3f},{a:.4e},{b:.4e},{c:.5f},{d:.5f}"
        for m, a, b, c, d in zip(
            mid,
            res["static"][2].nut_static,
            res["dynamic"][2].nut_dynamic,
            res["static"][2].c_dynamic,
            res["dynamic"][2].c_dynamic,
            strict=True,
        )
    ]
    (HERE / "profiles.csv").write_text(header + "\n" + "\n".join(rows) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
