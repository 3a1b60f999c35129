"""Standing-wave damping of the low-dissipation scheme, piece by piece (issue 16 items 2-3).

The channel of validation/standing_wave (2.48 m periodic, 0.34 m deep, T = 1.51 s,
a = 0.03 m; `pysph_driver.experiments.standing_wave`) with the Wendland kernel at h = 1.3 sqrt(2) dx,
laminar viscosity nu = 1e-6 m2/s and no density filter, on the repulsive bed and on the
dynamic-boundary bed. Each variant adds one piece of ``--numerics modern``
(`pysph_driver.solver.numerics.MODERN`): density diffusion (dd), the corrected pressure gradient
(pg), and the whole preset (both; also without XSPH, and with the difference form).

Usage::

    python validation/modern_scheme/run.py [--tmax 3] [--jobs 2] [--only NAME ...] [--table]

Each variant writes ``data/NAME.json`` (gamma, loss per period, the peaks); ``--table``
(also after every run) writes ``results.md`` from all of ``data/``.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from pysph_driver.experiments.standing_wave import StandingWaveCase, run_standing_wave  # noqa: E402
from pysph_driver.solver.core import set_num_threads  # noqa: E402
from pysph_driver.solver.numerics import MODERN  # noqa: E402

HERE = Path(__file__).resolve().parent
DATA = HERE / "data"
BASE = dict(kernel=5, h_coefficient=1.3, density_filter=0, viscosity=2)
FREE_SLIP = {"visc_wall": 0.0}
DD = {"i_density_diffusion": 1}
PG = {"i_pressure_gradient": 1}


def _case(boundary: int, dx: float = 0.02, **overrides: float) -> StandingWaveCase:
    return StandingWaveCase(**BASE, boundary=boundary, dx=dx, overrides={**FREE_SLIP, **overrides})


VARIANTS: dict[str, tuple[str, StandingWaveCase]] = {
    "rep-baseline": ("repulsive bed: Wendland, laminar, no filter, XSPH", _case(1)),
    "rep-dd": ("+ density diffusion", _case(1, **DD)),
    "rep-pg": ("+ corrected pressure gradient", _case(1, **PG)),
    "rep-preset": ("--numerics modern (both)", _case(1, **MODERN)),
    "rep-preset-eps0": ("the same without XSPH", _case(1, **MODERN, eps=0.0)),
    "rep-preset-difference": (
        "the same, difference form (i_pressure_gradient = 2)",
        _case(1, **{**MODERN, "eps": 0.0, "i_pressure_gradient": 2}),
    ),
    "dbc-baseline": ("dynamic bed: Wendland, laminar, no filter, XSPH", _case(2)),
    "dbc-dd": ("+ density diffusion", _case(2, **DD)),
    "dbc-pg": ("+ corrected pressure gradient", _case(2, **PG)),
    "dbc-preset": ("--numerics modern (both)", _case(2, **MODERN)),
    "dbc-preset-eps0": ("the same without XSPH", _case(2, **MODERN, eps=0.0)),
    "dbc-preset-delta0.03": (
        "--numerics modern with delta_sph = 0.03",
        _case(2, **{**MODERN, "delta_sph": 0.03}),
    ),
    "dbc-baseline-dx0.01": ("dbc-baseline at dx = 0.01 m", _case(2, dx=0.01)),
    "dbc-preset-dx0.01": ("--numerics modern at dx = 0.01 m", _case(2, dx=0.01, **MODERN)),
}


def _run(name: str, tmax: float) -> str:
    """One variant on one OpenMP thread; its numbers go to data/NAME.json."""
    set_num_threads(1)
    wall0 = time.perf_counter()
    label, case = VARIANTS[name]
    try:
        res = run_standing_wave(case, tmax)
        record = {
            "gamma": res.gamma,
            "loss_per_period": res.loss_per_period,
            "period_ratio": res.period_sph / res.period_theory,
            "peak_times": res.peak_times.tolist(),
            "peaks": res.peaks.tolist(),
            "n_fluid": res.n_fluid,
            "steps": res.steps,
        }
    except Exception as exc:  # noqa: BLE001 - an unstable variant stays in the table
        record = {"error": str(exc)}
    record.update(name=name, label=label, tmax=tmax, dx=case.dx, wall_s=time.perf_counter() - wall0)
    DATA.mkdir(exist_ok=True)
    (DATA / f"{name}.json").write_text(json.dumps(record, indent=1) + "\n")
    return name


def table() -> str:
    """results.md from data/*.json, in the order of VARIANTS."""
    rows = [
        "| variant | change | dx [m] | T sph / T linear | gamma [1/s] | loss per period |",
        "|---|---|---|---|---|---|",
    ]
    for name in VARIANTS:
        path = DATA / f"{name}.json"
        if not path.is_file():
            continue
        r = json.loads(path.read_text())
        if "error" in r:
            rows.append(f"| {name} | {r['label']} | {r['dx']} | - | - | failed: {r['error'][:60]} |")
            continue
        rows.append(
            f"| {name} | {r['label']} | {r['dx']} | {r['period_ratio']:.3f} | {r['gamma']:.4f} | "
            f"{r['loss_per_period']:.1%} |"
        )
    text = (
        "# Low-dissipation scheme on the standing wave: results\n\n"
        "Written by `python validation/modern_scheme/run.py` from `data/` (one process or thread per\n"
        "variant, one OpenMP thread each). gamma is fitted to the half-period maxima of the mode\n"
        "amplitude over the run (tmax in each data/NAME.json).\n\n" + "\n".join(rows) + "\n"
    )
    (HERE / "results.md").write_text(text)
    return text


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tmax", type=float, default=3.0)
    parser.add_argument("--only", nargs="+", choices=sorted(VARIANTS), help="run only these variants")
    parser.add_argument("--jobs", type=int, default=1, help="variants run side by side (one core each)")
    parser.add_argument("--table", action="store_true", help="only rewrite results.md from data/")
    args = parser.parse_args()
    if not args.table:
        names = args.only or list(VARIANTS)
        with ThreadPoolExecutor(max_workers=args.jobs) as pool:
            for name in pool.map(_run, names, [args.tmax] * len(names)):
                print("done", name, flush=True)
    print(table())


if __name__ == "__main__":
    main()
