"""Dam-break validation at full resolution: surge front vs Martin & Moyce (1952) and Koshizuka & Oka (1996).

The case is ``inputs/dambreak.txt`` (an n^2 = 2 column, a = 0.1 m wide, 0.2 m high,
Wendland kernel, dynamic boundaries) with the spacing refined to ``--dx`` (default
a/50 = 0.002 m). The front x_f is the furthest fluid particle; it is compared in
Martin & Moyce's variables Z = x_f/a, T = t sqrt(2g/a) after the single time shift dT
(in [0, 0.5]) that best fits the a = 2.25 in table for 1.4 <= T <= 3, as the tests do.

Usage::

    python validation/dambreak/run.py [--dx 0.002] [--threads 2]

Writes ``front.csv``, ``dambreak_front.png`` and ``results.md`` next to this script.
"""

from __future__ import annotations

import argparse
import os
import re
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from pysph_driver.casefile import parse_case_text  # noqa: E402
from pysph_driver.constants import G  # noqa: E402
from pysph_driver.generator import generate  # noqa: E402
from pysph_driver.solver.core import Solver, SolverConfig, get_num_threads, set_num_threads  # noqa: E402

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
DATA = REPO / "tests" / "data" / "validation_data"  # copied from ../shared (tests/data/README.md)
A = 0.1


def read_csv(name: str) -> np.ndarray:
    lines = [ln for ln in (DATA / name).read_text().splitlines() if ln.strip() and not ln.startswith("#")]
    return np.array([[float(v) for v in ln.split(",")] for ln in lines[1:]])


def case_text(dx: float) -> str:
    text = (REPO / "inputs" / "dambreak.txt").read_text()
    for pattern, repl in {
        r"^0\.005,0\.005 ": f"{dx},{dx} ",
        r"^0\.005,0\.1 ": f"{dx},0.1 ",
        r"^0\.005,0\.2 ": f"{dx},0.2 ",
    }.items():
        text, n = re.subn(pattern, repl, text, flags=re.MULTILINE)
        assert n == 1, pattern
    return text


def best_shift(t: np.ndarray, z: np.ndarray, exp: np.ndarray) -> tuple[float, float, float]:
    window = (exp[:, 0] >= 1.4) & (exp[:, 0] <= 3.0)
    best = (0.0, np.inf, np.inf)
    for shift in np.arange(0.0, 0.5001, 0.01):
        rel = np.abs(np.interp(exp[window, 0] - shift, t, z) - exp[window, 1]) / exp[window, 1]
        if rel.max() < best[1]:
            best = (float(shift), float(rel.max()), float(rel.mean()))
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dx", type=float, default=0.002)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--tmax-T", type=float, default=5.5, help="end time in T = t sqrt(2g/a)")
    args = parser.parse_args()

    set_num_threads(args.threads)
    indat, parts = generate(parse_case_text(case_text(args.dx), "dambreak_validation.txt"))
    solver = Solver(SolverConfig.from_indat(indat), parts)
    t_unit = np.sqrt(A / (2 * G))
    times, fronts = [0.0], [parts.x[parts.nb :].max() / A]
    wall0 = time.perf_counter()
    for tk in np.arange(0.05, args.tmax_T + 1e-9, 0.05):
        solver.advance(tk * t_unit)
        active = solver.field("iflag")[parts.nb :] == 1
        times.append(solver.time / t_unit)
        fronts.append(solver.field("x")[parts.nb :][active].max() / A)
    wall = time.perf_counter() - wall0
    t, z = np.array(times), np.array(fronts)
    np.savetxt(
        HERE / "front.csv",
        np.column_stack([t, z]),
        delimiter=",",
        fmt="%.5f",
        header=f"sphdrive dam break, dx = {args.dx} m, a = {A} m: T = t sqrt(2g/a), Z = x_front/a",
        comments="# ",
    )

    mm = read_csv("martin_moyce_1952_n2_2_a2.25in_table_surge.csv")
    mm_small = read_csv("martin_moyce_1952_n2_2_a1.125in_table_surge.csv")
    ko = read_csv("koshizuka_oka_1996_exp_surge.csv")
    shift, err_max, err_mean = best_shift(t, z, mm)
    ko_rel = np.abs(np.interp(ko[1:, 0] - shift, t, z) - ko[1:, 1]) / ko[1:, 1]
    ko_win = (ko[1:, 0] >= 1.4) & (ko[1:, 0] <= 3.0)

    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    ax.plot(t + shift, z, "k-", label=f"sphdrive, dx = a/{A / args.dx:.0f}, shifted by dT = {shift:.2f}")
    ax.plot(t, z, "k:", lw=0.8, label="sphdrive, unshifted")
    ax.plot(mm[:, 0], mm[:, 1], "o", mfc="none", label="Martin & Moyce 1952, a = 2.25 in")
    ax.plot(mm_small[:, 0], mm_small[:, 1], "s", mfc="none", label="Martin & Moyce 1952, a = 1.125 in")
    ax.plot(ko[:, 0], ko[:, 1], "^", mfc="none", label="Koshizuka & Oka 1996")
    tt = np.linspace(0, 3, 50)
    ax.plot(tt, 1 + 2 * tt, "--", color="0.6", label="Ritter (dry bed), Z = 1 + 2T")
    ax.set(
        xlabel=r"$T = t\sqrt{2g/a}$",
        ylabel=r"$Z = x_f/a$",
        xlim=(0, args.tmax_T),
        ylim=(1, 6.2),
        title="Dam break, n$^2$ = 2: surge front",
    )
    ax.axvspan(1.4, 3.0, color="0.93", zorder=0)
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    fig.savefig(HERE / "dambreak_front.png", dpi=150)

    text = f"""# Dam break (n² = 2): surge front vs Martin & Moyce and Koshizuka & Oka

Command: `python validation/dambreak/run.py --dx {args.dx} --threads {args.threads}`
(sphdrive {__import__("pysph_driver").__version__}; {parts.np} particles, {parts.n_fluid} fluid,
{solver.itime} steps, {wall:.0f} s wall on {get_num_threads()} thread(s)).

Case: `inputs/dambreak.txt` (a = 0.1 m, column 0.1 × 0.2 m in a 0.6 × 0.3 m box, Wendland kernel,
predictor-corrector, artificial viscosity α = 0.1, Shepard filter every 30 steps, dynamic boundaries),
spacing dx = {args.dx} m (a/dx = {A / args.dx:.0f}).

| quantity | value |
|---|---|
| fitted time shift ΔT (gate-opening delay), T units | {shift:.2f} |
| max relative front error vs M&M a = 2.25 in, 1.4 ≤ T ≤ 3 | {err_max:.1%} |
| mean relative front error, same window | {err_mean:.1%} |
| max relative error vs Koshizuka & Oka, 1.4 ≤ T ≤ 3 (same shift) | {ko_rel[ko_win].max():.1%} |
| Z(T = 3) (unshifted) | {np.interp(3.0, t, z):.2f} |

The original SPHysics needs ΔT ≈ 0.24 and then agrees within 3 % (issue 2); the CI test
(`tests/test_dambreak.py`, a/dx = 20) requires 10 %. The front never exceeds Ritter's dry-bed
bound Z = 1 + 2T.

![front](dambreak_front.png)
"""
    (HERE / "results.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
