"""Long-run stability: two still tanks and the SF2005 flume, each for 60 s of simulated time.

Cases
-----
``still_tank_dynamic.txt`` and ``still_tank_repulsive.txt`` (next to this script): a 1 m wide
tank with 0.5 m of water at rest, dx = 0.02 m (1225 fluid particles), Wendland kernel,
predictor-corrector, Shepard filter every 30 steps, artificial viscosity alpha = 0.1, Tait with
c0 = 10 sqrt(g h); dynamic boundaries (iBC = 2) and repulsive walls (iBC = 1).
``still_tank_repulsive_sf2005.txt`` is the repulsive tank with the numerics of
``inputs/SF2005.txt`` (quadratic kernel, laminar + SPS viscosity, wall viscosity 1e-5). They run in one
`Solver` each (the kernel takes the same steps as in ``sphdrive run``, whose output loop only
decides when files are written), sampled every ``--sample`` seconds.

``inputs/SF2005.txt`` (the headline flume, piston paddle, 5095 particles) runs through
`run_case` with ``tmax = 60`` exactly as a user runs it; its PART files (every 0.05 s) are then
read back, every ``--stride``-th one.

``--numerics modern`` runs the ``*_modern`` variants instead (``tank_dynamic_modern``,
``tank_repulsive_modern``, ``sf2005_modern``): the same case files with the low-dissipation
preset `pysph_driver.solver.numerics.MODERN` over their numerics (``--numerics modern`` of
``sphdrive run``), judged by the same tolerances; ``--numerics sphysics`` the legacy cases only,
and without the option both.

Measured
--------
- particles lost (the kernel's count, and fluid particles found outside the domain box);
- fluid volume V = sum(m / rho) over the fluid particles, relative to its initial value;
- still tanks: the largest fluid speed over time, the free-surface level (mean height of the
  top particle of each column + dz/2) and the pressure at the bed: the row-averaged pressure
  of the rows at least 3h below the surface, time-averaged over the last 10 s, fitted with a
  straight line and extrapolated to z = 0, against rho0 g H.

Usage::

    python validation/long_run/run_long.py --out runs/long [--threads 2] [--only tank_dynamic]
    python validation/long_run/run_long.py --out runs/long --numerics modern [--only tank_dynamic_modern]
    python validation/long_run/run_long.py --out runs/long --plot-only   # figures + JSON again

Writes ``<out>/<case>/series.npz`` (time series and final snapshot) per case, then
``results.json`` and the figures (``max_speed.png``, ``volume_drift.png``, ``snapshots.png``)
next to this script.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import time
from collections import deque
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from pysph_driver.casefile import parse_case_file  # noqa: E402
from pysph_driver.constants import G  # noqa: E402
from pysph_driver.errors import SphdriveError  # noqa: E402
from pysph_driver.generator import generate_all  # noqa: E402
from pysph_driver.legacy import read_indat  # noqa: E402
from pysph_driver.legacy.particles_io import read_particle_file  # noqa: E402
from pysph_driver.run.runner import run_case  # noqa: E402
from pysph_driver.solver.core import Solver, SolverConfig, get_num_threads, set_num_threads  # noqa: E402
from pysph_driver.solver.numerics import modern_config  # noqa: E402

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
RHO0 = 1000.0
TANKS = {
    "tank_dynamic": HERE / "still_tank_dynamic.txt",
    "tank_repulsive": HERE / "still_tank_repulsive.txt",
    "tank_repulsive_sf2005": HERE / "still_tank_repulsive_sf2005.txt",
}
SF2005 = REPO / "inputs" / "SF2005.txt"
LEGACY_CASES = (*TANKS, "sf2005")
#: ``--numerics modern``: the same case files with the low-dissipation preset
#: (`pysph_driver.solver.numerics.MODERN`) over their numerics, written as ``<case>_modern``.
MODERN_SUFFIX = "_modern"
MODERN_CASES = ("tank_dynamic", "tank_repulsive", "sf2005")
CASES = (*LEGACY_CASES, *(n + MODERN_SUFFIX for n in MODERN_CASES))


def base_case(name: str) -> tuple[str, str]:
    """The case file key and the numerics preset of a case name (``tank_dynamic_modern`` -> modern)."""
    if name.endswith(MODERN_SUFFIX):
        return name[: -len(MODERN_SUFFIX)], "modern"
    return name, "sphysics"


# Tolerances (justified in README.md).
VOLUME_TOL = 0.005  # |V/V0 - 1|: the whole hydrostatic compression of the column, g H / (2 c0^2)
SPEED_FRACTION = 0.02  # still tank: max |u| after T_SETTLE below 2 % of sqrt(g H)
T_SETTLE = 1.0  # [s] start-up transient excluded from the speed bound
PRESSURE_TOL = 0.03  # bed pressure vs rho0 g H: the CI hydrostatic tolerance (tests/test_hydrostatic.py)
SURFACE_TOL = 0.5  # free-surface level drift, in units of dz


def source_version() -> str:
    """The commit the run was made with, ``+modified`` when fortran/ or pysph_driver/ differ from it."""

    def git(*args: str) -> str:
        try:
            return subprocess.run(
                ["git", *args], cwd=REPO, capture_output=True, text=True, check=True
            ).stdout.strip()
        except (OSError, subprocess.CalledProcessError):
            return ""

    head = git("rev-parse", "--short=10", "HEAD") or "unknown"
    return head + ("+modified" if git("status", "--porcelain", "--", "fortran", "pysph_driver") else "")


def fluid_volume(mass: np.ndarray, rho: np.ndarray) -> float:
    """V = sum(m / rho) [m^2 per unit width] over the given (fluid) particles."""
    return float(np.sum(mass / rho))


def surface_level(x: np.ndarray, z: np.ndarray, dx: float, dz: float) -> float:
    """Mean over columns (width dx) of the top particle's height, plus dz/2 (the SPH free surface)."""
    cols = np.round(x / dx).astype(int)
    order = np.lexsort((z, cols))
    c, zz = cols[order], z[order]
    last = np.r_[c[1:] != c[:-1], True]
    return float(zz[last].mean() + 0.5 * dz)


def outside(x: np.ndarray, z: np.ndarray, lx: float, lz: float, margin: float) -> int:
    """Fluid particles outside the domain box [0, lx] x [0, lz + margin], widened by ``margin`` sideways."""
    return int(np.count_nonzero((x < -margin) | (x > lx + margin) | (z < -margin) | (z > lz + margin)))


def run_tank(name: str, out: Path, tmax: float, sample: float, save_every: float = 1.0) -> None:
    """Run one still tank in a `Solver`, sampling it every ``sample`` s; write ``series.npz``.

    A ``*_modern`` name runs the case file with the modern numerics preset over its numerics.
    ``series.npz`` is rewritten every ``save_every`` simulated seconds with the samples so far
    (``completed`` false), so that a run stopped early, by a numerical instability (whose
    message is kept in ``error``) or by hand, is analysed up to where it got; the bed pressure
    is then the mean over the last 10 s reached.
    """
    source = source_version()
    base, numerics = base_case(name)
    gen = generate_all(parse_case_file(TANKS[base]))
    indat, parts = gen.indat, gen.particles
    nb = parts.nb
    config = SolverConfig.from_indat(indat)
    if numerics == "modern":
        config = modern_config(config)
    solver = Solver(config, parts, normals=gen.normals)
    times = np.arange(0.0, tmax + 0.5 * sample, sample)
    n = len(times)
    vmax, vol, surf, lost, out_box, p_bed = (np.zeros(n) for _ in range(6))
    keep = max(1, round(10.0 / sample))  # the samples of the last 10 s, for the time-averaged p(z)
    z_hist: deque[np.ndarray] = deque(maxlen=keep)
    p_hist: deque[np.ndarray] = deque(maxlen=keep)
    wall0 = time.perf_counter()
    error = ""
    every = max(1, round(save_every / sample))

    def save(count: int, completed: bool) -> None:
        final = solver.particles()
        (out / name).mkdir(parents=True, exist_ok=True)
        np.savez_compressed(
            out / name / "series.npz",
            t=times[:count],
            vmax=vmax[:count],
            vol=vol[:count],
            surf=surf[:count],
            lost=lost[:count],
            out_box=out_box[:count],
            p_bed=p_bed[:count],
            z_last=np.mean(z_hist, axis=0),
            p_last=np.mean(p_hist, axis=0),
            x_end=final.x,
            z_end=final.z,
            speed_end=np.hypot(final.u, final.w),
            nb=nb,
            dx=indat.dx,
            dz=indat.dz,
            h=indat.h,
            lx=indat.vlx,
            lz=indat.vlz,
            steps=solver.itime,
            sim_time=solver.time,
            wall_s=time.perf_counter() - wall0,
            threads=get_num_threads(),
            np_total=parts.np,
            n_fluid=parts.n_fluid,
            c0=indat.coef * np.sqrt(G * indat.h_SWL),
            source=source,
            numerics=numerics,
            completed=completed,
            error=error,
            tmax=tmax,
            t_last_frame=times[count - 1],
        )

    count = 0
    for k, t in enumerate(times):
        if k:
            try:
                solver.advance(t)
            except SphdriveError as exc:
                error = str(exc)
                print(f"{name}: stopped: {exc}", flush=True)
                break
        x, z = solver.field("x")[nb:], solver.field("z")[nb:]
        u, w = solver.field("u")[nb:], solver.field("w")[nb:]
        rho, mass = solver.field("rho")[nb:], solver.field("mass")[nb:]
        vmax[k] = np.hypot(u, w).max()
        vol[k] = fluid_volume(mass, rho)
        surf[k] = surface_level(x, z, indat.dx, indat.dz)
        lost[k] = solver.nlost
        p_bed[k] = pressure_fit(z, solver.field("p")[nb:], indat.dx, indat.h, surf[k])[
            "p_bed_fit_over_rho_g_H"
        ]
        out_box[k] = outside(x, z, indat.vlx, indat.vlz, indat.dx)
        z_hist.append(z.copy())
        p_hist.append(solver.field("p")[nb:].copy())
        count = k + 1
        if k % max(1, round(5.0 / sample)) == 0:
            print(
                f"{name}: t = {solver.time:7.3f} s, step {solver.itime}, max |u| = {vmax[k]:.4f} m/s, "
                f"V/V0 - 1 = {vol[k] / vol[0] - 1:+.2e}",
                flush=True,
            )
        if k and k % every == 0:
            save(count, completed=False)
    save(count, completed=not error and count == n)


def run_sf2005(out: Path, tmax: float, stride: int, reuse: bool = False, name: str = "sf2005") -> None:
    """Run the SF2005 flume with `run_case` and read its PART files back; write ``series.npz``.

    A run that stops early (a numerical instability) is analysed up to its last PART file, and
    the error is kept. With ``reuse``, an existing run directory (its ``run.json``) is analysed
    without running again. ``name`` ``sf2005_modern`` runs it with ``--numerics modern``.
    """
    numerics = base_case(name)[1]
    run_dir = out / name / "run"
    source = source_version()
    if reuse and (run_dir / "run.json").exists():
        source = "unknown (an earlier run directory analysed again)"
    else:
        try:
            run_case(
                SF2005, run_dir, tmax=tmax, overwrite=run_dir.exists(), progress=False, numerics=numerics
            )
        except SphdriveError as exc:
            print(f"sf2005: stopped: {exc}", flush=True)
    summary = json.loads((run_dir / "run.json").read_text())
    indat = read_indat(run_dir / "INDAT")
    nb, nbf = indat.nb, indat.nbf
    parts = sorted(run_dir.glob("PART_[0-9][0-9][0-9][0-9]"))
    chosen = [run_dir / "IPART"] + parts[stride - 1 :: stride]
    # PART_k is written at the end of the first step starting at or after k*out; time ~ k*out
    times = [0.0] + [indat.trec_ini + int(p.name[5:]) * indat.out for p in parts[stride - 1 :: stride]]
    if (run_dir / "EPART").exists():
        chosen.append(run_dir / "EPART")
        times.append(summary["sim_time"])
    elif parts and chosen[-1] != parts[-1]:
        chosen.append(parts[-1])
        times.append(indat.trec_ini + int(parts[-1].name[5:]) * indat.out)
    n = len(chosen)
    vmax, vol, out_box = np.zeros(n), np.zeros(n), np.zeros(n)
    last = None
    for k, path in enumerate(chosen):
        tab = read_particle_file(path)
        f = tab[nb:]
        vmax[k] = np.hypot(f[:, 2], f[:, 3]).max()
        vol[k] = fluid_volume(f[:, 6], f[:, 4])
        out_box[k] = outside(f[:, 0], f[:, 1], indat.vlx, indat.vlz, indat.dx)
        last = tab
    assert last is not None
    np.savez_compressed(
        out / name / "series.npz",
        t=np.array(times),
        vmax=vmax,
        vol=vol,
        out_box=out_box,
        lost=np.full(n, np.nan),
        lost_final=summary["particles_lost"],
        x_end=last[:, 0],
        z_end=last[:, 1],
        speed_end=np.hypot(last[:, 2], last[:, 3]),
        nb=nb,
        nbf=nbf,
        dx=indat.dx,
        dz=indat.dz,
        lx=indat.vlx,
        lz=indat.vlz,
        steps=summary["steps"],
        sim_time=summary["sim_time"],
        wall_s=summary["wall_time_s"],
        threads=summary["threads"],
        np_total=summary["np"],
        n_fluid=summary["n_fluid"],
        completed=summary["completed"],
        error=summary.get("error", ""),
        tmax=tmax,
        t_last_frame=times[-1],
        c0=indat.coef * np.sqrt(G * indat.h_SWL),
        source=source,
        numerics=numerics,
    )


def bed_pressure(s: dict, surface: float) -> dict:
    """Row-averaged, time-averaged pressure of the last 10 s; linear fit extrapolated to the bed z = 0."""
    return pressure_fit(s["z_last"], s["p_last"], float(s["dx"]), float(s["h"]), surface)


def pressure_fit(z: np.ndarray, p: np.ndarray, dx: float, h: float, surface: float) -> dict:
    """Fit p(z) over the particle rows at least 3h below ``surface``: p at z = 0 and dp/dz, against rho0 g."""
    rows = np.round(z / dx).astype(int)
    zr, pr = [], []
    for r in np.unique(rows):
        sel = rows == r
        if sel.sum() < 5:
            continue
        zr.append(z[sel].mean())
        pr.append(p[sel].mean())
    zr, pr = np.array(zr), np.array(pr)
    deep = surface - zr >= 3 * h
    slope, intercept = np.polyfit(zr[deep], pr[deep], 1)
    bottom = int(np.argmin(zr))
    return {
        "p_bed_fit_over_rho_g_H": float(intercept / (RHO0 * G * surface)),
        "dp_dz_over_rho_g": float(-slope / (RHO0 * G)),
        "p_lowest_row_over_hydrostatic": float(pr[bottom] / (RHO0 * G * (surface - zr[bottom]))),
        "lowest_row_z_m": float(zr[bottom]),
    }


def summarise(out: Path, names: tuple[str, ...] | list[str] = CASES) -> dict:
    """The numbers of the cases ``names`` found under ``out``, with their pass/fail against the tolerances."""
    results: dict = {
        "tolerances": {
            "volume_rel": VOLUME_TOL,
            "speed_fraction_of_sqrt_gH": SPEED_FRACTION,
            "t_settle_s": T_SETTLE,
            "bed_pressure_rel": PRESSURE_TOL,
            "surface_drift_dz": SURFACE_TOL,
        },
        "cases": {},
    }
    for name in names:
        path = out / name / "series.npz"
        if not path.exists():
            continue
        s = dict(np.load(path))
        vol_rel = s["vol"] / s["vol"][0] - 1.0
        lost = int(s["lost_final"]) if "lost_final" in s else int(s["lost"][-1])
        r = {
            "sim_time_s": float(s["sim_time"]),
            "steps": int(s["steps"]),
            "wall_s": round(float(s["wall_s"]), 1),
            "threads": int(s["threads"]),
            "particles": int(s["np_total"]),
            "fluid": int(s["n_fluid"]),
            "samples": len(s["t"]),
            "particles_lost": lost,
            "fluid_outside_box_max": int(s["out_box"].max()),
            "volume_drift_final": float(vol_rel[-1]),
            "volume_drift_max_abs": float(np.abs(vol_rel).max()),
            "max_speed_m_s": float(s["vmax"].max()),
            "source": str(s.get("source", "unknown")),
            "numerics": str(s.get("numerics", "sphysics")),
        }
        checks = {
            "no_particle_lost": lost == 0 and r["fluid_outside_box_max"] == 0,
            "volume": r["volume_drift_max_abs"] <= VOLUME_TOL,
        }
        if base_case(name)[0] in TANKS:
            depth = float(s["surf"][0])
            settled = s["t"] >= T_SETTLE
            bound = SPEED_FRACTION * np.sqrt(G * depth)
            r.update(
                {
                    "depth_H_m": depth,
                    "sqrt_gH_m_s": float(np.sqrt(G * depth)),
                    "speed_bound_m_s": float(bound),
                    "max_speed_after_settle_m_s": float(s["vmax"][settled].max()),
                    "max_speed_last_10s_m_s": float(s["vmax"][s["t"] >= s["t"][-1] - 10.0].max()),
                    "max_speed_after_10s_m_s": float(np.max(s["vmax"][s["t"] >= 10.0], initial=0.0)),
                    "max_speed_before_settle_m_s": float(s["vmax"][~settled].max()),
                    "surface_drift_m": float(s["surf"][-1] - depth),
                    "surface_drift_max_abs_m": float(np.abs(s["surf"] - depth).max()),
                    "area_below_surface_drift_final": float(s["surf"][-1] / depth - 1.0),
                }
            )
            if "p_bed" in s:
                late = s["t"] >= s["t"][-1] - 10.0
                r["p_bed_fit_over_rho_g_H_t2s"] = float(s["p_bed"][(s["t"] >= 1.0) & (s["t"] <= 3.0)].mean())
                r["p_bed_fit_over_rho_g_H_last10s_instantaneous_mean"] = float(s["p_bed"][late].mean())
            r.update(bed_pressure(s, float(s["surf"][-1])))
            if "completed" in s:  # a run that stopped early (numerical instability, or by hand)
                r["completed"] = bool(s["completed"])
                r["error"] = str(s["error"])
                r["last_frame_analysed_s"] = float(s["t_last_frame"])
                checks["completed"] = r["completed"]
            checks["speed_bounded"] = r["max_speed_after_settle_m_s"] <= bound
            checks["surface"] = r["surface_drift_max_abs_m"] <= SURFACE_TOL * float(s["dz"])
            checks["bed_pressure"] = abs(r["p_bed_fit_over_rho_g_H"] - 1.0) <= PRESSURE_TOL
        else:
            r["completed"] = bool(s["completed"])
            r["error"] = str(s["error"])
            r["tmax_s"] = float(s["tmax"])
            r["last_frame_analysed_s"] = float(s["t_last_frame"])
            checks["completed"] = r["completed"]
        r["checks"] = {k: bool(v) for k, v in checks.items()}
        r["pass"] = all(r["checks"].values())
        results["cases"][name] = r
    return results


LABELS = {
    "tank_dynamic": "still tank, dynamic walls (iBC = 2)",
    "tank_repulsive": "still tank, repulsive walls (iBC = 1)",
    "tank_repulsive_sf2005": "still tank, repulsive walls, SF2005 numerics",
    "sf2005": "SF2005 flume (waves)",
    "tank_dynamic_modern": "still tank, dynamic walls, --numerics modern",
    "tank_repulsive_modern": "still tank, repulsive walls, --numerics modern",
    "sf2005_modern": "SF2005 flume, --numerics modern",
}


SHORT = {
    "tank_dynamic": "tank, dynamic walls",
    "tank_repulsive": "tank, repulsive walls",
    "tank_repulsive_sf2005": "tank, repulsive, SF2005 numerics",
    "tank_dynamic_modern": "tank, dynamic, modern",
    "tank_repulsive_modern": "tank, repulsive, modern",
}
TANK_CASES = tuple(n for n in CASES if base_case(n)[0] in TANKS)


def plot(out: Path, results: dict, suffix: str = "") -> None:
    """``max_speed.png``, ``volume_drift.png``, ``bed_pressure.png`` and ``snapshots.png`` next to
    this script, of the cases in ``results``; ``suffix`` is added to each name (``_modern``)."""
    series = {name: dict(np.load(out / name / "series.npz")) for name in results["cases"]}
    fig, ax = plt.subplots(figsize=(7, 3.6))
    for name in TANK_CASES:
        if name in series:
            s = series[name]
            ax.semilogy(s["t"][1:], s["vmax"][1:], lw=0.7, label=LABELS[name])
            ax.axhline(results["cases"][name]["speed_bound_m_s"], color="k", ls="--", lw=0.8)
    ax.text(
        0.99,
        0.97,
        "dashed: bound 0.02 sqrt(g H) for t >= 1 s",
        ha="right",
        va="top",
        transform=ax.transAxes,
        fontsize=8,
    )
    ax.set(xlabel="t [s]", ylabel="max fluid speed [m/s]", title="Still tanks: largest particle speed")
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    fig.savefig(HERE / f"max_speed{suffix}.png", dpi=90)
    plt.close(fig)

    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6))
    for name, s in series.items():
        axes[0].plot(s["t"], 100 * (s["vol"] / s["vol"][0] - 1.0), lw=0.8, label=LABELS[name])
        if "surf" in s:
            axes[1].plot(s["t"], 100 * (s["surf"] / s["surf"][0] - 1.0), lw=0.8, label=LABELS[name])
    for sign in (-1, 1):
        axes[0].axhline(sign * 100 * VOLUME_TOL, color="k", ls="--", lw=0.8)
    axes[0].set(
        xlabel="t [s]", ylabel="V / V0 - 1 [%]", title="sum(m/rho) over the fluid (dashed: tolerance)"
    )
    axes[1].set(xlabel="t [s]", ylabel="H / H0 - 1 [%]", title="still tanks: area below the free surface")
    axes[0].legend(fontsize=7)
    axes[1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(HERE / f"volume_drift{suffix}.png", dpi=90)
    plt.close(fig)

    with_p = [n for n in series if "p_bed" in series[n]]
    if with_p:
        fig, ax = plt.subplots(figsize=(7, 3.4))
        for name in with_p:
            s = series[name]
            k = max(1, round(1.0 / float(s["t"][1] - s["t"][0])))  # 1-s running mean (acoustic jitter)
            ax.plot(
                s["t"][k - 1 :], np.convolve(s["p_bed"], np.ones(k) / k, "valid"), lw=0.8, label=LABELS[name]
            )
        for v in (1 - PRESSURE_TOL, 1 + PRESSURE_TOL):
            ax.axhline(v, color="k", ls="--", lw=0.8)
        ax.set(
            xlabel="t [s]",
            ylabel="p(z = 0) / (rho0 g H)",
            title="bed pressure (fit of the rows >= 3h deep, 1-s mean; dashed: 3 %)",
        )
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(HERE / f"bed_pressure{suffix}.png", dpi=90)
        plt.close(fig)

    tanks = [n for n in series if n in TANK_CASES]
    flume = [n for n in series if n not in TANK_CASES]
    fig = plt.figure(figsize=(max(11, 2.6 * len(tanks)), 3.4 + 2.8 * len(flume)))
    grid = fig.add_gridspec(1 + len(flume), max(len(tanks), 1))
    panels = [(fig.add_subplot(grid[0, k]), n) for k, n in enumerate(tanks)]
    panels += [(fig.add_subplot(grid[1 + k, :]), n) for k, n in enumerate(flume)]
    for ax, name in panels:
        s = series[name]
        nb = int(s["nb"])
        ax.scatter(s["x_end"][:nb], s["z_end"][:nb], s=1, c="0.4", marker="s", linewidths=0)
        sc = ax.scatter(
            s["x_end"][nb:], s["z_end"][nb:], s=1.5, c=s["speed_end"][nb:], cmap="viridis", linewidths=0
        )
        fig.colorbar(sc, ax=ax, label="|u| [m/s]", pad=0.01, shrink=0.75 if name in TANK_CASES else 1.0)
        ax.set_aspect("equal" if name in TANK_CASES else "auto")
        t_shown = float(s.get("t_last_frame", s["sim_time"]))
        title = f"{SHORT.get(name, LABELS[name])}, t = {t_shown:.2f} s"
        bad = re.search(r"particle (\d+)", str(s.get("error", "")))
        if bad:  # the particle the run stopped on (1-based index)
            k = int(bad.group(1)) - 1
            ax.plot(s["x_end"][k], s["z_end"][k], "o", mfc="none", mec="r", ms=9)
            title += f" (last PART before the stop; red: particle {k + 1})"
        ax.set_title(title, fontsize=8 if name in TANK_CASES else 10)
        ax.set(xlabel="x [m]", ylabel="z [m]")
    fig.tight_layout()
    fig.savefig(HERE / f"snapshots{suffix}.png", dpi=90)
    plt.close(fig)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument(
        "--out", type=Path, default=REPO / "runs" / "long", help="run directory (default runs/long)"
    )
    ap.add_argument("--tmax", type=float, default=60.0, help="simulated time of every case [s]")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--sample", type=float, default=0.01, help="still-tank sampling interval [s]")
    ap.add_argument("--stride", type=int, default=2, help="read every N-th PART file of SF2005")
    ap.add_argument(
        "--only", action="append", choices=CASES, default=None, help="run only this case (repeatable)"
    )
    ap.add_argument(
        "--numerics",
        choices=("sphysics", "modern"),
        default=None,
        help="run the legacy cases (sphysics) or their *_modern variants (modern); default: both",
    )
    ap.add_argument("--reuse", action="store_true", help="analyse an existing SF2005 run directory again")
    ap.add_argument(
        "--plot-only", action="store_true", help="no runs: JSON and figures from <out>/*/series.npz"
    )
    ap.add_argument("--results", type=Path, default=HERE / "results.json")
    args = ap.parse_args()
    set_num_threads(args.threads)
    if not args.plot_only:
        names = args.only or CASES
        if args.numerics is not None:
            names = [n for n in names if base_case(n)[1] == args.numerics]
        for name in names:
            t0 = time.perf_counter()
            if base_case(name)[0] in TANKS:
                run_tank(name, args.out, args.tmax, args.sample)
            else:
                run_sf2005(args.out, args.tmax, args.stride, reuse=args.reuse, name=name)
            print(f"{name}: done in {time.perf_counter() - t0:.0f} s", flush=True)
    # --numerics NAME: only that scheme's cases are summarised, into the results file's other
    # cases (kept as they are: the legacy rows stay those of their own runs), and its figures
    # get the suffix _NAME (max_speed_modern.png, ...)
    chosen = [n for n in CASES if args.numerics is None or base_case(n)[1] == args.numerics]
    results = summarise(args.out, chosen)
    command = "python validation/long_run/run_long.py " + " ".join(
        a for a in sys.argv[1:] if a not in ("--plot-only", "--reuse")
    )
    results["command"] = command
    suffix = ""
    if args.numerics is not None:
        suffix = "" if args.numerics == "sphysics" else "_" + args.numerics
        kept = json.loads(args.results.read_text()) if args.results.exists() else {"cases": {}}
        cases = {**kept["cases"], **results["cases"]}
        results = {**kept, "tolerances": results["tolerances"], "cases": cases}
        results["commands"] = {**kept.get("commands", {}), args.numerics: command}
    args.results.write_text(json.dumps(results, indent=2) + "\n")
    plot(args.out, {"cases": {n: results["cases"][n] for n in chosen if n in results["cases"]}}, suffix)
    for name, r in results["cases"].items():
        print(f"{name}: {'PASS' if r['pass'] else 'FAIL'} {r['checks']}")


if __name__ == "__main__":
    main()
