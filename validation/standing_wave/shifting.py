"""Standing-wave damping with particle shifting on and off (issue 16 item 2).

The channel of ``run.py`` (2.48 m X-periodic, depth 0.34 m, T = 1.51 s, amplitude 0.03 m,
dx = 0.02 m) with the numerics of ``inputs/SF2005.txt`` and with the Wendland set of
``run.py`` (kernel 5, h = 1.3 sqrt(2) dx), each without and with particle shifting
(``i_shifting = 1``: Fickian shift, free-surface treatment, ALE corrections; sph_shift).

Usage::

    python validation/standing_wave/shifting.py [--tmax 4] [--jobs 2] [--only NAME ...]

Writes ``shifting.md`` next to this script.
"""

from __future__ import annotations

import argparse
import os
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from pysph_driver.experiments.standing_wave import StandingWaveCase, StandingWaveResult, run_standing_wave  # noqa: E402
from pysph_driver.solver.core import set_num_threads  # noqa: E402

HERE = Path(__file__).resolve().parent
WENDLAND = dict(kernel=5, h_coefficient=1.3)
SHIFT = {"i_shifting": 1}

VARIANTS: dict[str, tuple[str, StandingWaveCase]] = {
    "sf2005": ("numerics of inputs/SF2005.txt", StandingWaveCase()),
    "sf2005-shifting": ("the same with shifting", StandingWaveCase(overrides=SHIFT)),
    "wendland-h1.3": ("Wendland kernel, h = 1.3 sqrt(2) dx", StandingWaveCase(**WENDLAND)),
    "wendland-h1.3-shifting": ("the same with shifting", StandingWaveCase(overrides=SHIFT, **WENDLAND)),
}


def _run(name: str, tmax: float) -> tuple[str, StandingWaveResult, float]:
    set_num_threads(1)
    wall0 = time.perf_counter()
    res = run_standing_wave(VARIANTS[name][1], tmax)
    return name, res, time.perf_counter() - wall0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tmax", type=float, default=4.0)
    parser.add_argument("--only", nargs="+", choices=sorted(VARIANTS), help="run only these variants")
    parser.add_argument("--jobs", type=int, default=1, help="variants run side by side (one core each)")
    args = parser.parse_args()
    names = args.only or list(VARIANTS)
    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        done = list(pool.map(_run, names, [args.tmax] * len(names)))
    lines = [
        "| variant | change | T sph / T linear | gamma [1/s] | loss per period | loss per wavelength | wall [s] |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, r, wall in done:
        lines.append(
            f"| {name} | {VARIANTS[name][0]} | {r.period_sph / r.period_theory:.3f} | {r.gamma:.3f} | "
            f"{r.loss_per_period:.1%} | {r.loss_per_wavelength:.1%} | {wall:.0f} |"
        )
    text = (
        "# Standing-wave damping with and without particle shifting\n\n"
        f"Command: `python validation/standing_wave/shifting.py --tmax {args.tmax:g} --jobs {args.jobs}"
        f"{' --only ' + ' '.join(names) if args.only else ''}` (dx = 0.02 m; wall times on a shared "
        "2-core VM, not comparable).\n\n" + "\n".join(lines) + "\n"
    )
    out = HERE / ("shifting.md" if not args.only else f"shifting_{'_'.join(names)}.md")
    out.write_text(text)
    print(text)


if __name__ == "__main__":
    main()
