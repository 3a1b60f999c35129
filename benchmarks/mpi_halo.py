"""Halo sizes of a slab decomposition along x, from the real particle distributions of SF2005.

For a halo-exchange design (distributed storage: each rank holds its slab and ghost copies of
the particles within the halo width of its cuts), the bytes per evaluation are the ghosts per
rank times the bytes per ghost. This counts them on the initial particles of the flume
(``inputs/SF2005.txt``, generated at each ``--dx`` with the sweep's ``dx`` parameter, which sets
dx and dz together), for evenly balanced cuts: the cuts of ``sph_decomp_slabs::place_cuts``,
midway between the x of the (r n / P)-th and next particle in x order (equal particle counts).

For each dx and rank count P it reports the particles, the smoothing length, the halo width
(2h, the kernel's support; the current design's list radius is (1 + skin) 2h), the owned
particles per rank, the ghosts per rank (the particles of other slabs within the halo width of
the slab's cuts: mean and max; the JSON also has them for the list radius (1 + skin) 2h), the
narrowest slab against the halo width (a slab narrower than the width makes the halo reach past
the next rank), and the pair-work imbalance: with each particle's work its neighbours within 2h
(``Solver.neighbour_pairs``), the largest slab's work over the mean, for the equal-count cuts.

Usage::

    python benchmarks/mpi_halo.py --dx 0.02 0.01 0.005 --ranks 16 64 --json halo.json
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

REPO = Path(__file__).resolve().parents[1]
SKIN = 0.1  #: the neighbour list's skin (SolverConfig.skin): the list radius is (1 + SKIN) 2h


@dataclass(frozen=True)
class Halo:
    """The halo of P equal-count slabs of one particle distribution."""

    ranks: int
    width: float  #: halo width [m]
    owned_mean: float
    ghosts_mean: float
    ghosts_max: int
    ghost_ratio_max: float  #: the largest ghosts / owned of a rank
    narrowest_slab: float  #: [m]
    work_imbalance: float  #: largest slab's work / mean (1.0 = balanced; nan without weights)


def equal_count_cuts(x: NDArray[np.float64], ranks: int) -> NDArray[np.float64]:
    """The interior cuts of `ranks` slabs with equal particle counts (as ``place_cuts``)."""
    xs = np.sort(x)
    n = xs.size
    s = np.clip((np.arange(1, ranks) * n) // ranks, 1, n - 1)  # 1-based as in Fortran
    return np.asarray(0.5 * (xs[s - 1] + xs[s]))


def halo(x: NDArray[np.float64], ranks: int, width: float, work: NDArray[np.float64] | None = None) -> Halo:
    """Ghosts per rank of `ranks` equal-count slabs with halo `width`, and the work imbalance.

    A particle is a ghost on rank r when it lies outside r's slab [cut(r), cut(r+1)) and within
    `width` of it. `work` (one weight per particle) gives the imbalance of the summed weights.
    """
    cuts = equal_count_cuts(x, ranks)
    lo = np.concatenate([[-np.inf], cuts])
    hi = np.concatenate([cuts, [np.inf]])
    xs = np.sort(x)
    owned = np.searchsorted(xs, hi, side="left") - np.searchsorted(xs, lo, side="left")
    left = np.searchsorted(xs, lo, side="left") - np.searchsorted(xs, lo - width, side="left")
    right = np.searchsorted(xs, hi + width, side="left") - np.searchsorted(xs, hi, side="left")
    ghosts = left + right
    widths = np.diff(np.concatenate([[xs[0]], cuts, [xs[-1]]]))
    imbalance = float("nan")
    if work is not None:
        slab = np.searchsorted(cuts, x, side="right")
        sums = np.bincount(slab, weights=work, minlength=ranks)
        imbalance = float(sums.max() / sums.mean())
    return Halo(
        ranks=ranks,
        width=width,
        owned_mean=float(owned.mean()),
        ghosts_mean=float(ghosts.mean()),
        ghosts_max=int(ghosts.max()),
        ghost_ratio_max=float((ghosts / np.maximum(owned, 1)).max()),
        narrowest_slab=float(widths.min()),
        work_imbalance=imbalance,
    )


def sf2005_particles(dx: float) -> tuple[NDArray[np.float64], NDArray[np.float64], float, int, int]:
    """x and the neighbour counts within 2h of SF2005's initial particles at `dx`; h, np, fluid."""
    from pysph_driver.casefile import parse_case_file
    from pysph_driver.generator import generate_all
    from pysph_driver.run.setup import RunSetup
    from pysph_driver.solver.core import Solver, SolverConfig
    from pysph_driver.sweep.params import apply_parameter

    case = parse_case_file(REPO / "inputs" / "SF2005.txt")
    if dx != case.dx:
        case = apply_parameter(case, "dx", dx)
    gen = generate_all(case)
    setup = RunSetup.from_generated(gen)
    solver = Solver(
        SolverConfig.from_indat(gen.indat, **setup.config_overrides),
        gen.particles,
        normals=setup.normals,
        paddle=setup.paddle,
        gate=setup.gate,
        bodies=setup.bodies,
        wedge=setup.wedge,
    )  # type: ignore[arg-type]
    pairs = solver.neighbour_pairs()
    neighbours = np.bincount(pairs.ravel(), minlength=solver.np).astype(np.float64)
    x = np.asarray(gen.particles.x, dtype=np.float64)
    return x, neighbours, float(gen.indat.h), int(solver.np), int(gen.particles.n_fluid)


def main() -> int:
    """Count the halos for every dx and rank count; print a table (and ``--json``)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dx", type=float, nargs="+", default=[0.02, 0.01, 0.005])
    parser.add_argument("--ranks", type=int, nargs="+", default=[2, 16, 64])
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args()
    rows: list[dict[str, Any]] = []
    print("dx      np      fluid  h        P   owned  ghosts(mean,max)  max g/o  narrowest/2h  work max/mean")
    for dx in args.dx:
        x, work, h, n, fluid = sf2005_particles(dx)
        for p in args.ranks:
            r = halo(x, p, 2.0 * h, work)
            listed = halo(x, p, (1.0 + SKIN) * 2.0 * h)
            rows.append({"dx": dx, "particles": n, "fluid": fluid, "h": h, **asdict(r)})
            rows[-1]["list_width"] = listed.width
            rows[-1]["ghosts_mean_list"] = listed.ghosts_mean
            rows[-1]["ghosts_max_list"] = listed.ghosts_max
            print(
                f"{dx:<7g} {n:<7d} {fluid:<6d} {h:.5f}  {p:<3d} {r.owned_mean:6.0f} "
                f"{r.ghosts_mean:7.0f} {r.ghosts_max:6d}    {r.ghost_ratio_max:6.2f}  "
                f"{r.narrowest_slab / (2 * h):10.2f}  {r.work_imbalance:10.3f}",
                flush=True,
            )
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
