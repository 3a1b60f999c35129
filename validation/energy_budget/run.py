"""Energy budget of the standing wave and the piston flume: which term removes the energy.

Every variant runs with the kernel's energy budget on (``SolverConfig(i_budget=1)``,
`pysph_driver.solver.energy_budget`): once per step the work of every term of the momentum and
continuity equations, plus the jumps of the density filter, is added up, and each reading
compares the sum with the change of E = kinetic + potential + elastic energy. Standing wave:
`pysph_driver.experiments.standing_wave` (2.48 m X-periodic channel, 0.34 m deep, a = 0.03 m, dx = 0.02 m),
the numerics of ``inputs/SF2005.txt`` with laminar viscosity only and the variants of issue 16's
table, plus a deep channel (depth L/2, kd = pi: the bed moves at 9 % of the surface velocity)
and the repulsive bed without wall viscosity (free slip: the repulsive force is normal to the
wall). Piston flume: ``validation/wavemaker``'s flume without a beach (T = 1.5 s, S/2 = 0.05 m),
4 m of flat bed then 4 m more and a wall, SF2005 numerics.

Usage::

    python validation/energy_budget/run.py [--jobs 2] [--only NAME ...] [--periods 2] [--analyse-only]

Writes ``data/<name>.npz`` (the readings), ``results.md``, ``powers.png`` and ``losses.png``
next to this script.
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib.util
import os
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from pysph_driver.casefile import parse_case_text  # noqa: E402
from pysph_driver.constants import G  # noqa: E402
from pysph_driver.experiments.standing_wave import StandingWaveCase, dispersion, run_standing_wave  # noqa: E402
from pysph_driver.generator import generate_all  # noqa: E402
from pysph_driver.solver.core import Solver, SolverConfig, set_num_threads  # noqa: E402
from pysph_driver.solver.energy_budget import ENERGIES, TERMS, BudgetReading, read_budget  # noqa: E402
from pysph_driver.solver.motion import paddle_from_wavemaker  # noqa: E402

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
DATA = HERE / "data"
RHO0 = 1000.0
ON = {"i_budget": 1}
LAMINAR = dict(viscosity=2)

#: name -> (description, case); every case has the budget on.
VARIANTS: dict[str, tuple[str, StandingWaveCase]] = {
    "laminar": ("SF2005 numerics, laminar only", StandingWaveCase(**LAMINAR, overrides=ON)),
    "sps": ("SF2005 numerics (laminar + SPS)", StandingWaveCase(overrides=ON)),
    "no-filter": ("laminar, no density filter", StandingWaveCase(**LAMINAR, density_filter=0, overrides=ON)),
    "eps0": ("laminar, no XSPH (eps = 0)", StandingWaveCase(**LAMINAR, overrides={**ON, "eps": 0.0})),
    "free-slip": (
        "laminar, no wall viscosity (free-slip repulsive bed)",
        StandingWaveCase(**LAMINAR, overrides={**ON, "visc_wall": 0.0}),
    ),
    "dynamic-bed": ("laminar, dynamic-boundary bed", StandingWaveCase(**LAMINAR, boundary=2, overrides=ON)),
    "wendland": (
        "laminar, Wendland, h = 1.3 sqrt(2) dx",
        StandingWaveCase(**LAMINAR, kernel=5, h_coefficient=1.3, overrides=ON),
    ),
    "deep": (
        "laminar, deep water (depth 1.24 m = L/2)",
        StandingWaveCase(**LAMINAR, depth=1.24, overrides=ON),
    ),
}
#: The same channels at rest (a = 1e-12 m: the mode's start without a wave): the background that
#: the generated lattice, the filter and the walls exchange without any wave, subtracted term by
#: term from the wave run to attribute the wave's own loss.
STILL: dict[str, tuple[str, StandingWaveCase]] = {
    f"{k}-still": (f"{v[0]}, still water", dataclasses.replace(v[1], amplitude=1e-12))
    for k, v in VARIANTS.items()
}
ALL_WAVES = {**VARIANTS, **STILL}
FLUME = "flume"
DESCRIPTIONS = {
    **{k: v[0] for k, v in ALL_WAVES.items()},
    FLUME: "piston flume, T = 1.5 s, S/2 = 0.05 m, no beach, SF2005 numerics",
}


def _store(name: str, readings: list[BudgetReading], extra: dict[str, np.ndarray]) -> None:
    DATA.mkdir(exist_ok=True)
    np.savez_compressed(
        DATA / f"{name}.npz",
        time=np.array([r.time for r in readings]),
        work=np.array([[r.work[k] for k in TERMS] for r in readings]),
        energy=np.array([[r.energy[k] for k in ENERGIES] for r in readings]),
        mismatch=np.array([max(r.mismatch, r.mismatch_rho) for r in readings]),
        steps=np.array([r.steps for r in readings]),
        **extra,
    )


def run_variant(name: str, periods: float) -> tuple[str, float]:
    """Run one standing-wave variant with the budget read every 0.01 s."""
    set_num_threads(1)
    case = ALL_WAVES[name][1]
    omega, _ = dispersion(case.wavelength, case.depth)
    period = 2 * np.pi / omega
    readings: list[BudgetReading] = []
    wall0 = time.perf_counter()
    res = run_standing_wave(
        case, round(periods * period, 2) + 0.02, on_sample=lambda s: readings.append(read_budget(s))
    )
    amp = np.interp([r.time for r in readings], res.times, res.amplitude)
    e_wave = 0.25 * RHO0 * G * (case.amplitude * amp) ** 2 * case.wavelength  # 1/4 rho g a^2 L
    _store(
        name,
        readings,
        dict(amplitude=amp, wave_energy=e_wave, period=np.array(period), gamma=np.array(res.gamma)),
    )
    return name, time.perf_counter() - wall0


def _wavemaker_module():  # noqa: ANN202 - a script loaded as a module
    spec = importlib.util.spec_from_file_location(
        "wavemaker_run", REPO / "validation" / "wavemaker" / "run.py"
    )
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def run_flume(periods: float) -> tuple[str, float]:
    """The piston flume without a beach, budget read every 0.02 s (one period more than
    the standing waves: the first is the paddle's start-up)."""
    set_num_threads(1)
    wm = _wavemaker_module()
    period = 1.5
    tmax = round((periods + 1) * period, 2)
    text = wm.case_text(period, wm.AMPLITUDES[period], tmax, "sf2005", 0.02, 4.0, False)
    gen = generate_all(parse_case_text(text, "<flume>"))
    config = SolverConfig.from_indat(gen.indat, i_budget=1)
    solver = Solver(config, gen.particles, normals=gen.normals, paddle=paddle_from_wavemaker(gen.wavemaker))
    readings = [read_budget(solver)]
    wall0 = time.perf_counter()
    for i in range(1, int(round(tmax / 0.02)) + 1):
        solver.advance(i * 0.02)
        readings.append(read_budget(solver))
    _store(FLUME, readings, dict(period=np.array(period)))
    return FLUME, time.perf_counter() - wall0


def envelope(t: np.ndarray, amp: np.ndarray, period: float) -> np.ndarray:
    """The wave amplitude at times t: log-linear through the maxima of the mode amplitude near
    each half period (as `run_standing_wave` fits gamma; A itself oscillates as |cos omega t|,
    and the SPH period is 1-4 % shorter than the linear one, so A(nT) is not the envelope)."""
    half = 0.5 * period
    pt, pa = [0.0], [float(amp[0])]
    for j in range(1, int(t[-1] / half) + 1):
        sel = np.abs(t - j * half) < half / 4
        if sel.sum() > 2:
            i = int(np.argmax(amp[sel]))
            pt.append(float(t[sel][i]))
            pa.append(float(amp[sel][i]))
    return np.exp(np.interp(t, pt, np.log(pa)))


def per_period(name: str) -> list[dict[str, float]]:
    """The budget over each whole period of a stored run: dE, the works, the closure, and for
    the standing waves the wave energy 1/4 rho g a^2 L from the amplitude envelope."""
    d = np.load(DATA / f"{name}.npz")
    t, period = d["time"], float(d["period"])
    e_mech = d["energy"][:, [ENERGIES.index(k) for k in ("Ek", "Ep", "Eel", "Eel_bound")]].sum(axis=1)
    ewall = d["energy"][:, ENERGIES.index("Ewall")]
    e_wave = None
    if "wave_energy" in d:
        env = envelope(t, d["amplitude"], period)
        e_wave = float(d["wave_energy"][0] / d["amplitude"][0] ** 2) * env**2
    rows = []
    for n in range(int(t[-1] / period + 1e-6)):
        i0 = int(np.argmin(abs(t - n * period)))
        i1 = int(np.argmin(abs(t - (n + 1) * period)))
        work = {k: float(d["work"][i1, j] - d["work"][i0, j]) for j, k in enumerate(TERMS)}
        de = float(e_mech[i1] - e_mech[i0])
        row = dict(
            period=n + 1,
            t0=float(t[i0]),
            t1=float(t[i1]),
            dE=de,
            **work,
            dEwall=float(ewall[i1] - ewall[i0]),
            residual=de - sum(work.values()),
            mismatch=float(d["mismatch"][i1]),
        )
        row["closure"] = abs(row["residual"]) / abs(de) if de else float("inf")
        if e_wave is not None:
            row["E_wave"] = float(e_wave[i0])
            row["dE_wave"] = float(e_wave[i1] - e_wave[i0])
            row["amp_loss"] = float(1 - np.sqrt(e_wave[i1] / e_wave[i0]))
        rows.append(row)
    return rows


#: Table columns: (header, function of a row) — the terms grouped as the README explains.
def _columns(flume: bool) -> list[tuple[str, object]]:
    def w(*keys: str):  # noqa: ANN202
        return lambda r: sum(r[k] for k in keys)

    cols = [
        ("dE", lambda r: r["dE"]),
        (
            "pressure net",
            w(
                "pressure",
                "pressure_wall",
                "pressure_moving",
                "compression",
                "compression_wall",
                "compression_bound",
            ),
        ),
        ("laminar", w("laminar")),
        ("SPS", w("sps")),
        ("AV", w("artificial")),
        ("wall force at rest + dEwall", lambda r: r["wall_force"] + r["dEwall"]),
        ("wall stiffness c(rho)", w("wall_stiffness")),
        ("wall damping (eps_u)", w("wall_damping")),
        ("wall viscosity", w("wall_viscosity")),
        ("DBC friction", w("wall_friction")),
        ("filter", w("filter")),
        ("DBC clamp", w("clamp")),
        ("XSPH", w("xsph")),
        ("PC positions", w("integrator")),
        ("-dEwall", lambda r: -r["dEwall"]),
    ]
    if flume:
        cols.insert(1, ("paddle input", w("moving_force", "moving_viscosity", "moving_friction")))
    return cols


def write_results(names: list[str]) -> None:
    """results.md: per variant and period, each term's work [J/m] (and % of the wave energy)."""
    lines = [
        "# Energy budget: results",
        "",
        "Command: `python validation/energy_budget/run.py` (see README.md for the terms and the closure).",
        "Works over each whole period [J/m]; negative removes energy. Closure = |dE - sum of all terms| / |dE|.",
        "",
    ]
    for name in names:
        if not (DATA / f"{name}.npz").is_file():
            continue
        rows = per_period(name)
        cols = _columns(name == FLUME)
        wave = name in VARIANTS
        lines += [f"## {name}: {DESCRIPTIONS[name]}", ""]
        head = ["period", "t [s]", *(c[0] for c in cols), "closure", "term mismatch"]
        if wave:
            head[2:2] = ["E_wave [J/m]", "amplitude loss", "dE_wave [J/m]", "to noise: dE - dE_wave"]
        lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for r in rows:
            cells = [str(r["period"]), f"{r['t0']:.2f}-{r['t1']:.2f}"]
            if wave:
                cells += [
                    f"{r['E_wave']:.3f}",
                    f"{100 * r['amp_loss']:.1f}%",
                    f"{r['dE_wave']:+.4f}",
                    f"{r['dE'] - r['dE_wave']:+.4f}",
                ]
            for _, f in cols:
                v = f(r)
                pct = f" ({100 * v / r['E_wave']:+.1f}%)" if wave and abs(v) > 5e-3 * r["E_wave"] else ""
                cells.append(f"{v:+.4f}{pct}")
            cells += [f"{100 * r['closure']:.3f}%", f"{r['mismatch']:.1e}"]
            lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
    lines[5:5] = write_wave_share(list(VARIANTS))
    (HERE / "results.md").write_text("\n".join(lines) + "\n")


WAVE_COLUMNS = [
    "dE",
    "pressure net",
    "laminar",
    "SPS",
    "wall force at rest + dEwall",
    "wall stiffness c(rho)",
    "wall damping (eps_u)",
    "wall viscosity",
    "DBC friction",
    "filter",
    "DBC clamp",
    "XSPH",
    "PC positions",
]


def wave_share(name: str) -> list[dict[str, float]] | None:
    """Per period: each column of the wave run minus the same of its still-water run, and the
    wave energy lost (from the amplitude envelope); None without a still run."""
    if not (DATA / f"{name}-still.npz").is_file() or not (DATA / f"{name}.npz").is_file():
        return None
    cols = dict(_columns(False))
    out = []
    for r, q in zip(per_period(name), per_period(f"{name}-still"), strict=False):
        row = {c: cols[c](r) - cols[c](q) for c in WAVE_COLUMNS}
        row.update(period=r["period"], E_wave=r["E_wave"], dE_wave=r["dE_wave"], amp_loss=r["amp_loss"])
        out.append(row)
    return out


def write_wave_share(names: list[str]) -> list[str]:
    """The wave's share: wave run minus still run, % of the wave energy at the period's start."""
    lines = [
        "## The wave's share: wave run minus still-water run",
        "",
        "Each column: the work over the period in the wave run minus the same in the still channel "
        "(a = 1e-12 m), in % of the wave energy E_wave = rho g a^2 L / 4 at the period's start. "
        "dE_wave: the wave energy lost by the envelope of the mode amplitude.",
        "",
    ]
    head = ["variant", "period", "amplitude loss", "dE_wave", *WAVE_COLUMNS]
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for name in names:
        rows = wave_share(name)
        for r in rows or []:
            cells = [
                name,
                str(r["period"]),
                f"{100 * r['amp_loss']:.1f}%",
                f"{100 * r['dE_wave'] / r['E_wave']:+.1f}%",
            ]
            cells += [f"{100 * r[c] / r['E_wave']:+.1f}%" for c in WAVE_COLUMNS]
            lines.append("| " + " | ".join(cells) + " |")
    return lines + [""]


def plot(names: list[str]) -> None:
    """powers.png (mean power of the main terms per 0.1 s) and losses.png (first period)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    present = [n for n in names if (DATA / f"{n}.npz").is_file()]
    fig, axes = plt.subplots(len(present), 1, figsize=(9, 2.4 * len(present)), sharex=False, squeeze=False)
    groups = {
        "pressure net": (
            "pressure",
            "pressure_wall",
            "pressure_moving",
            "compression",
            "compression_wall",
            "compression_bound",
        ),
        "viscosity": ("laminar", "sps", "artificial"),
        "wall damping (eps_u)": ("wall_damping",),
        "wall: stiffness, viscosity, DBC": ("wall_stiffness", "wall_viscosity", "wall_friction", "clamp"),
        "filter": ("filter",),
        "paddle": ("moving_force", "moving_viscosity", "moving_friction"),
    }
    for ax, name in zip(axes[:, 0], present, strict=True):
        d = np.load(DATA / f"{name}.npz")
        t, step = d["time"], 10 if name != FLUME else 5
        idx = np.arange(0, t.size, step)
        tm = 0.5 * (t[idx][1:] + t[idx][:-1])
        dt = np.diff(t[idx])
        for label, keys in groups.items():
            cols = [TERMS.index(k) for k in keys]
            p = np.diff(d["work"][idx][:, cols].sum(axis=1)) / dt
            if np.abs(p).max() > 1e-6:
                ax.plot(tm, p, label=label)
        ew = d["energy"][idx, ENERGIES.index("Ewall")]
        p = (np.diff(d["work"][idx][:, TERMS.index("wall_force")]) + np.diff(ew)) / dt
        if np.abs(p).max() > 1e-6:
            ax.plot(tm, p, label="wall at rest + dEwall/dt")
        e = d["energy"][:, :4].sum(axis=1)
        ax.plot(tm, np.diff(e[idx]) / dt, "k--", lw=1, label="dE/dt")
        ax.set_title(f"{name}: {DESCRIPTIONS[name]}", fontsize=9)
        ax.set_ylabel("power [W/m]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, ncol=3)
    axes[-1, 0].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(HERE / "powers.png", dpi=110)
    plt.close(fig)

    waves = [n for n in VARIANTS if wave_share(n)]
    fig, ax = plt.subplots(figsize=(10, 4.5))
    labels = [
        "dE",
        "laminar",
        "SPS",
        "wall force at rest + dEwall",
        "wall stiffness c(rho)",
        "wall damping (eps_u)",
        "wall viscosity",
        "DBC friction",
        "filter",
        "pressure net",
    ]
    width = 0.8 / (len(labels) + 1)
    for k, label in enumerate(["dE_wave", *labels]):
        vals = [100 * wave_share(n)[-1][label] / wave_share(n)[-1]["E_wave"] for n in waves]
        ax.bar(
            np.arange(len(waves)) + k * width,
            vals,
            width,
            label=label,
            color="k" if label == "dE_wave" else None,
        )
    ax.set_xticks(np.arange(len(waves)) + 0.4, waves)
    ax.set_ylabel("wave run - still run, last period\n[% of the wave energy]")
    ax.axhline(0, color="k", lw=0.5)
    ax.legend(fontsize=7, ncol=3)
    ax.grid(alpha=0.3, axis="y")
    fig.tight_layout()
    fig.savefig(HERE / "losses.png", dpi=110)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    names = [*VARIANTS, FLUME, *STILL]
    parser.add_argument("--only", nargs="+", choices=names, help="run only these")
    parser.add_argument("--periods", type=float, default=2.0, help="wave periods per run")
    parser.add_argument("--jobs", type=int, default=1, help="runs side by side (one core each)")
    parser.add_argument("--analyse-only", action="store_true", help="tables and figures from data/")
    args = parser.parse_args()
    todo = args.only or names
    if not args.analyse_only:
        with ThreadPoolExecutor(max_workers=max(args.jobs, 1)) as pool:
            futures = [
                pool.submit(
                    run_flume if n == FLUME else run_variant,
                    *((args.periods,) if n == FLUME else (n, args.periods)),
                )
                for n in todo
            ]
            for fut in futures:
                name, wall = fut.result()
                print(f"{name}: {wall:.0f} s wall")
    write_results(names)
    plot(names)


if __name__ == "__main__":
    main()
