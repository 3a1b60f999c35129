"""Piston wavemaker vs Biesel's transfer function, for two wave periods.

A 16 m flume, still-water depth h = 0.34 m on a flat bed for 12 m, then a 1:10 beach that
breaks the waves (it still reflects a few per cent of the T = 2.42 s waves), piston paddle at x = 0.12 m,
dx = 0.02 m, the laminar + SPS viscosity and repulsive boundaries of ``inputs/SF2005.txt``.
Gauges at one, one and a half and two wavelengths from the paddle. The generated height is
the mean crest-to-trough height per paddle period over the waves that pass a gauge after
the first two (the front of a paddle-started train is not yet periodic), up to the end of
the run (see `measure`); linear theory (Biesel & Suquet 1951) gives
H/S = 4 sinh^2 kh / (sinh 2kh + 2kh).

Usage::

    python validation/wavemaker/run.py [--threads 2] [--periods 2.42 1.5] [--numerics wendland]
        [--dx 0.02] [--flat 12] [--periods-after 8] [--amplitude-scale 1] [--no-beach] [--analyse-only]

``--no-beach`` replaces the beach by 4 m more flat bed and a vertical wall (no beach water
settling at the start; each gauge is measured before the wall's reflection is back);
``--amplitude-scale`` scales the piston amplitudes. Besides the three gauges, the PART files
are sampled every quarter wavelength to separate the generated height from the decay along
the flume (`decay_along_flume`).

``--numerics sf2005`` uses the options of ``inputs/SF2005.txt`` (quadratic kernel,
h = 0.92 sqrt(2) dx); ``--numerics wendland`` (default) the Wendland kernel with h = 1.3 sqrt(2) dx,
the least dissipative SPHysics set found by ``validation/standing_wave``. ``--numerics modern``
adds the solver preset ``--numerics modern`` (`pysph_driver.solver.numerics.MODERN`) to the
Wendland set, over the repulsive walls; ``modern-dbc`` the same over dynamic-boundary walls.
``--settle-periods`` (default 2) is the number of periods after a gauge's front arrival that
its window skips. The incident/reflected split at each of the three positions is in
``separation.py``; a run stopped with SIGTERM is analysed up to where it got. Writes
``results_<tag>.md``, ``wavemaker_<tag>.png`` and ``heights_<tag>.csv`` next to this script
(the tag is the numerics plus the options that differ from the defaults, and the periods when
not both are run); the runs go to ``--workdir`` (default ``runs/validation_wavemaker``).
"""

from __future__ import annotations

import argparse
import csv
import json
import os
from collections.abc import Callable
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402
from separation import separate_at  # noqa: E402  (validation/wavemaker/separation.py)

from pysph_driver.analysis import zero_upcrossing  # noqa: E402
from pysph_driver.constants import G  # noqa: E402
from pysph_driver.errors import Interrupted  # noqa: E402
from pysph_driver.run.convert import convert_run  # noqa: E402
from pysph_driver.run.runner import run_case  # noqa: E402

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
DEPTH, X_PADDLE = 0.34, 0.12
AMPLITUDES = {2.42: 0.1045, 1.5: 0.05}  # piston amplitudes S/2 [m]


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
    # the Wendland set with ``--numerics modern`` (pysph_driver.solver.numerics.MODERN) on top,
    # over the repulsive walls of SF2005.txt ...
    "modern": {
        1: ("5", "Kernel: 5 = Wendland quintic"),
        48: ("1.3", "h = coefficient*sqrt(dx*dx+dz*dz): h = 1.84 dx"),
    },
    # ... and over dynamic-boundary walls (bed, paddle and end wall)
    "modern-dbc": {
        1: ("5", "Kernel: 5 = Wendland quintic"),
        12: ("2", "Boundary Conditions: 2 = dynamic boundary particles"),
        13: ("1", "ndt_DBCPerform: boundary densities integrated every step"),
        48: ("1.3", "h = coefficient*sqrt(dx*dx+dz*dz): h = 1.84 dx"),
    },
}
#: the solver preset of each numerics (`pysph_driver.solver.numerics.PRESETS`)
PRESET = {"sf2005": "sphysics", "wendland": "sphysics", "modern": "modern", "modern-dbc": "modern"}


def case_text(
    period: float,
    amplitude: float,
    tmax: float,
    numerics: str = "sf2005",
    dx: float = 0.02,
    flat: float = 12.0,
    beach: bool = True,
) -> str:
    """The case file: inputs/SF2005.txt with the flume, wave, spacing and numerics replaced."""
    text = (REPO / "inputs" / "SF2005.txt").read_text().splitlines()
    values = {
        16: (f"{flat + 4.0:g},0.6", f"Box dimension LX, LZ: {flat + 4.0:g} m flume, 0.6 m high"),
        17: (f"{dx:g},{dx:g}", "Spacing dx, dz [m]"),
        18: (f"{flat:g}", "Length of the flat bed [m]"),
        19: ("5.7106", "Slope of the absorbing beach: 1:10")
        if beach
        else ("0", "No beach: the bed stays flat to the end wall"),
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


def measure(
    t: np.ndarray, eta: np.ndarray, start: float, period: float, end: float = np.inf
) -> dict[str, float]:
    """Wave height and period of a regular train from ``start`` to ``end``, in whole periods.

    H is the mean crest-to-trough height per paddle period (robust to the secondary
    crests of a nonlinear train, which zero-crossing analysis counts as extra waves),
    H1 twice the first-harmonic amplitude (least squares over the same periods), T the
    mean zero-upcrossing period of the waves longer than T/2.
    """
    n = int((min(t[-1], end) - start) // period)
    if n < 1:  # the run ended (or the reflection came back) before one whole period
        return dict(n_waves=0, H_sph=np.nan, H1_sph=np.nan, T_sph=np.nan)
    heights = [np.ptp(eta[(t >= start + i * period) & (t < start + (i + 1) * period)]) for i in range(n)]
    sel = (t >= start) & (t < start + n * period)
    omega = 2 * np.pi / period
    basis = np.column_stack(
        [np.ones(sel.sum())] + [f(m * omega * t[sel]) for m in (1, 2, 3) for f in (np.cos, np.sin)]
    )
    coef = np.linalg.lstsq(basis, eta[sel], rcond=None)[0]
    waves = zero_upcrossing(t[sel], eta[sel], level=0.0)
    periods = waves.periods[waves.periods > 0.5 * period]
    return dict(
        n_waves=n,
        H_sph=float(np.mean(heights)),
        H1_sph=float(2 * np.hypot(coef[1], coef[2])),
        T_sph=float(periods.mean()) if periods.size else float("nan"),
    )


def decay_along_flume(
    run_dir: Path,
    period: float,
    length: float,
    cg: float,
    h_theory: float,
    window_end: Callable[[float], float],
    settle: float = 2.0,
) -> dict[str, object]:
    """First-harmonic height every quarter wavelength from 0.25 to 2 L, and its spatial decay.

    The PART files are sampled at the extra gauges offline (`convert_run`, the in-situ gauge
    code). H1/Biesel at each gauge over the same window as `measure`; an exponential
    H1 = H0 exp(-k_i x) fitted from 0.5 L on gives the loss per wavelength 1 - exp(-k_i L)
    (to compare with validation/standing_wave) and H0/Biesel, the height the paddle made.
    """
    fractions = np.arange(1, 9) * 0.25
    csv_path = run_dir / "decay_gauges.csv"
    csv_path.write_text("name,x_from_paddle\n" + "".join(f"Q{f:g},{f * length:.4f}\n" for f in fractions))
    out = run_dir / "decay.nc"
    convert_run(run_dir, csv_path, out)
    with xr.open_dataset(out, decode_times=False) as ds:
        t, eta = ds.time.values, ds.eta.values
    ratios = []
    for j, f in enumerate(fractions):
        x = f * length
        ratios.append(
            measure(t, eta[:, j], x / cg + settle * period, period, window_end(x))["H1_sph"] / h_theory
        )
    ratios = np.array(ratios)
    fit = (fractions >= 0.5) & np.isfinite(ratios) & (ratios > 0)
    if fit.sum() < 2:
        return dict(fractions=fractions, ratios=ratios, loss_per_L=np.nan, h0_ratio=np.nan)
    slope, intercept = np.polyfit(fractions[fit] * length, np.log(ratios[fit]), 1)
    return dict(
        fractions=fractions,
        ratios=ratios,
        loss_per_L=float(1 - np.exp(slope * length)),
        h0_ratio=float(np.exp(intercept)),
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--periods", type=float, nargs="+", default=[2.42, 1.5])
    parser.add_argument("--workdir", type=Path, default=REPO / "runs" / "validation_wavemaker")
    parser.add_argument(
        "--numerics",
        choices=sorted(NUMERICS),
        default="wendland",
        help="SPHysics options: those of inputs/SF2005.txt or the Wendland set",
    )
    parser.add_argument("--dx", type=float, default=0.02, help="particle spacing [m]")
    parser.add_argument("--flat", type=float, default=12.0, help="length of the flat bed [m]")
    parser.add_argument(
        "--amplitude-scale",
        type=float,
        default=1.0,
        help="factor on the piston amplitudes (1: the SF2005 heights; < 1: more linear waves)",
    )
    parser.add_argument(
        "--no-beach",
        dest="beach",
        action="store_false",
        help="flat bed to a vertical end wall 4 m past --flat (no beach water that settles at "
        "the start); the heights are taken before the wall's reflection is back",
    )
    parser.add_argument(
        "--settle-periods",
        type=float,
        default=2.0,
        help="periods after the front's arrival (x / c_g) that a gauge's window skips",
    )
    parser.add_argument(
        "--analyse-only",
        action="store_true",
        help="reuse the finished runs in --workdir instead of running them again",
    )
    parser.add_argument(
        "--periods-after",
        type=float,
        default=8.0,
        help="run length after the wave front reaches the last gauge [periods]",
    )
    args = parser.parse_args()
    run_tag = (
        args.numerics
        + ("" if args.dx == 0.02 else f"_dx{args.dx:g}")
        + ("" if args.amplitude_scale == 1.0 else f"_a{args.amplitude_scale:g}")
        + ("" if args.beach else "_nobeach")
    )
    defaults = parser.parse_args([])
    # the result files of a run of only some periods do not overwrite those of the others
    tag = run_tag + (
        "" if args.periods == defaults.periods else "_T" + "_".join(f"{p:g}" for p in args.periods)
    )
    args.workdir.mkdir(parents=True, exist_ok=True)

    rows, decays = [], []
    t_reached: dict[float, float] = {}
    fig, axes = plt.subplots(len(args.periods), 1, figsize=(7, 2.6 * len(args.periods)), squeeze=False)
    for ax, period in zip(axes[:, 0], args.periods, strict=True):
        amp = round(AMPLITUDES.get(period, 0.05) * args.amplitude_scale, 5)
        k = wavenumber(period)
        length = 2 * np.pi / k
        kh = k * DEPTH
        cg = 0.5 * (1 + 2 * kh / np.sinh(2 * kh)) * (2 * np.pi / period) / k
        h_theory = 2 * amp * biesel(kh)
        xs = [1.0 * length, 1.5 * length, 2.0 * length]

        def window_end(x: float, cg: float = cg) -> float:
            # without a beach the end wall reflects everything: stop before it is back
            return np.inf if args.beach else (2 * (args.flat + 4.0) - X_PADDLE - x) / cg

        # nothing to measure once the wall's reflection is back at the first gauge
        tmax = round(min(xs[-1] / cg + args.periods_after * period, window_end(xs[0])), 1)
        name = f"{run_tag}_T{period:g}"
        case = args.workdir / f"{name}.txt"
        case.write_text(case_text(period, amp, tmax, args.numerics, args.dx, args.flat, args.beach))
        gauges = args.workdir / f"{name}.gauges.csv"
        gauges.write_text(
            "name,x_from_paddle\n"
            + "".join(f"L{f:g},{x:.4f}\n" for f, x in zip((1.0, 1.5, 2.0), xs, strict=True))
        )
        if not (args.analyse_only and (args.workdir / name / "run.json").exists()):
            try:
                run_case(
                    case,
                    args.workdir / name,
                    threads=args.threads,
                    overwrite=True,
                    progress=False,
                    numerics=PRESET[args.numerics],
                )
            except Interrupted as exc:  # a run stopped early (SIGTERM): analyse what it reached
                print(f"{name}: {exc}; analysing the outputs written so far")
        summary = json.loads((args.workdir / name / "run.json").read_text())
        n_particles, wall = summary.get("np"), summary.get("wall_time_s")
        ds = xr.open_dataset(args.workdir / name / "gauges.nc", decode_times=False)
        t = ds.time.values
        t_reached[period] = float(t[-1])
        settle = args.settle_periods
        decays.append(
            (period, decay_along_flume(args.workdir / name, period, length, cg, h_theory, window_end, settle))
        )
        splits = separate_at(args.workdir / name, (1.0, 1.5, 2.0), period, k, cg, window_end, settle)
        for j, x in enumerate(xs):
            eta = ds.eta.values[:, j]
            m = measure(t, eta, x / cg + settle * period, period, window_end(x))
            sep = splits[j]
            rows.append(
                dict(
                    period=period,
                    x_from_paddle=round(x, 3),
                    x_over_L=x / length,
                    **m,
                    H_biesel=h_theory,
                    ratio=m["H_sph"] / h_theory,
                    ratio1=m["H1_sph"] / h_theory,
                    ratio1_inc=sep["H1_inc"] / h_theory,
                    Kr=sep["Kr"],
                    misfit=sep["misfit"],
                    sep_periods=sep["n_periods"],
                    ursell=m["H_sph"] * length**2 / DEPTH**3,
                    kh=kh,
                    particles=n_particles,
                    wall_s=wall,
                )
            )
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
    lines = [
        "| T [s] | kh | x/L | periods | H sphdrive [m] | H Biesel [m] | H / Biesel | H1 / Biesel | "
        "T sphdrive [s] | Ursell | H1 incident / Biesel | Kr | misfit (periods) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    lines += [
        f"| {r['period']} | {r['kh']:.3f} | {r['x_over_L']:.1f} | {r['n_waves']} | {r['H_sph']:.4f} | "
        f"{r['H_biesel']:.4f} | {r['ratio']:.3f} | {r['ratio1']:.3f} | {r['T_sph']:.3f} | "
        f"{r['ursell']:.0f} | {r['ratio1_inc']:.3f} | {r['Kr']:.3f} | {r['misfit']:.3f} ({r['sep_periods']}) |"
        for r in rows
    ]
    finite = [abs(r["ratio"] - 1) for r in rows if np.isfinite(r["ratio"])]
    worst = max(finite) if finite else float("nan")
    reached = ", ".join(f"T = {p:g} s to t = {t:.2f} s" for p, t in t_reached.items())
    fractions = decays[0][1]["fractions"]
    decay_lines = [
        "| T [s] | " + " | ".join(f"{f:g} L" for f in fractions) + " | loss per L | H0 / Biesel |",
        "|---|" + "---|" * (len(fractions) + 2),
    ]
    decay_lines += [
        f"| {period} | "
        + " | ".join(f"{r:.3f}" for r in d["ratios"])
        + f" | {d['loss_per_L']:.1%} | {d['h0_ratio']:.3f} |"
        for period, d in decays
    ]
    command = " ".join(
        [f"--numerics {args.numerics}"]
        + [
            f"--{name.replace('_', '-')} {getattr(args, name):g}"
            for name in ("dx", "flat", "periods_after", "amplitude_scale", "settle_periods")
            if getattr(args, name) != getattr(defaults, name)
        ]
        + ([] if args.beach else ["--no-beach"])
        + (
            []
            if args.periods == defaults.periods
            else ["--periods " + " ".join(f"{p:g}" for p in args.periods)]
        )
    )
    text = f"""# Piston wavemaker vs Biesel: numerics `{tag}`

Command: `python validation/wavemaker/run.py {command}`; sphdrive
{__import__("pysph_driver").__version__}, {rows[0]["particles"]} particles, dx = {args.dx:g} m, h = 0.34 m,
flat bed {args.flat:g} m, then {"the 1:10 beach" if args.beach else "4 m more of flat bed and a vertical wall"};
solver preset `{PRESET[args.numerics]}`; the runs reached {reached}.

{chr(10).join(lines)}

H is the mean crest-to-trough height per period after the first {args.settle_periods:g} waves, H1 twice the
first-harmonic amplitude, Ursell = H L^2 / h^3 with the measured H. "H1 incident" and the
reflection coefficient Kr come from three gauges at x, x + L/10 and x + L/4 (Mansard & Funke
least squares, `separation.py`) over the whole periods that all three see (their number in
brackets; misfit: the relative residual of the three-gauge fit). Largest deviation of H from
Biesel's linear transfer function: {worst:.1%} (issue 4 asks for 10 % at one to two wavelengths
from the paddle).

H1 / Biesel every quarter wavelength (PART files sampled offline), with the exponential
decay fitted from 0.5 L on: the loss per wavelength, and H0, the height it extrapolates to at
the paddle.

{chr(10).join(decay_lines)}

![eta](wavemaker_{tag}.png)
"""
    (HERE / f"results_{tag}.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
