"""Short still-tank runs of the modern preset and its variants: speed and energy over time.

Measures why ``--numerics modern`` does not hold a still tank at rest (issue 16; README.md
"The modern preset in a still tank"). Each variant is the case file with
`pysph_driver.solver.numerics.MODERN` over its numerics and then the variant's own
`SolverConfig` overrides (JSON), run in one `Solver` on one thread and sampled every
``--every`` seconds:

- rms and max fluid speed [m/s];
- KE, and the changes of the potential energy (fluid m g z), of the fluid and of the DBC
  particles' elastic energy (e(rho) = int p/rho^2 drho, Tait) and of their sum E [J/m] since
  the second sample (the first one holds the start-up jump of the boundary densities).

Usage::

    python validation/long_run/still_tank_variants.py CASE TMAX [NAME=JSON ...] [--every 0.5]
    python validation/long_run/still_tank_variants.py validation/long_run/still_tank_dynamic.txt 3 \\
        preset='{}' no_corrected_gradient='{"i_pressure_gradient": 0}'
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from pysph_driver.casefile import parse_case_file  # noqa: E402
from pysph_driver.constants import G  # noqa: E402
from pysph_driver.generator import generate_all  # noqa: E402
from pysph_driver.solver.core import Solver, SolverConfig, set_num_threads  # noqa: E402
from pysph_driver.solver.numerics import modern_config  # noqa: E402


def elastic(rho: np.ndarray, b: float, gamma: float, rho0: float) -> np.ndarray:
    """Tait elastic energy per mass, e = int_rho0^rho p/rho'^2 drho' [J/kg]."""
    return b / ((gamma - 1.0) * rho0) * ((rho / rho0) ** (gamma - 1.0) - 1.0) + b * (1.0 / rho - 1.0 / rho0)


def run_variant(case: Path, tmax: float, overrides: dict, every: float) -> list[dict]:
    """One variant: the samples (t, rms, max speed, energies) as dicts."""
    gen = generate_all(parse_case_file(case))
    parts, nb = gen.particles, gen.particles.nb
    config = dataclasses.replace(modern_config(SolverConfig.from_indat(gen.indat)), **overrides)
    solver = Solver(config, parts, normals=gen.normals)
    rows: list[dict] = []
    ref: tuple[float, ...] | None = None
    for t in np.arange(every, tmax + 1e-9, every):
        solver.advance(float(t))
        u, w, z = solver.field("u"), solver.field("w"), solver.field("z")
        rho, mass = solver.field("rho"), solver.field("mass")
        speed = np.hypot(u[nb:], w[nb:])
        e = mass * elastic(rho, config.b_tait, config.gamma, config.rho0)
        ke = float(np.sum(0.5 * mass[nb:] * speed**2))
        pe, ef, eb = float(np.sum(mass[nb:] * G * z[nb:])), float(e[nb:].sum()), float(e[:nb].sum())
        if ref is None:
            ref = (ke, pe, ef, eb)
        rows.append(
            {
                "t": float(t),
                "rms": float(np.sqrt(np.mean(speed**2))),
                "max": float(speed.max()),
                "KE": ke,
                "dPE": pe - ref[1],
                "dE_fluid": ef - ref[2],
                "dE_bound": eb - ref[3],
                "dE": ke + pe + ef + eb - sum(ref),
                "lost": solver.nlost,
            }
        )
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("case", type=Path)
    ap.add_argument("tmax", type=float)
    ap.add_argument("variants", nargs="*", default=["preset={}"], help="NAME=JSON overrides")
    ap.add_argument("--every", type=float, default=0.5)
    ap.add_argument("--json", type=Path, default=None, help="also write the samples here")
    args = ap.parse_args()
    set_num_threads(1)
    out = {}
    for spec in args.variants:
        name, _, text = spec.partition("=")
        rows = run_variant(args.case, args.tmax, json.loads(text or "{}"), args.every)
        out[name] = rows
        print(f"== {name} {text}")
        for r in rows:
            print(
                f"t = {r['t']:5.2f} s  rms {r['rms']:.4f}  max {r['max']:.4f} m/s  KE {r['KE']:7.3f}  "
                f"dPE {r['dPE']:+8.3f}  dE {r['dE']:+8.3f} J/m  lost {r['lost']}",
                flush=True,
            )
    if args.json:
        args.json.write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main()
