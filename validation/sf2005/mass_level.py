"""Mass-based mean water level of a run over a stretch of flume, from its PART files.

The fluid area per metre, sum of m/rho over the fluid particles with x0 + XMIN <= x < x0 + XMAX
(x0 the paddle's mean position, from gauges.nc), averaged over the PART files at t >= T_START,
minus the same at IPART. Unlike the gauges' surface (the height where the kernel sum drops to
0.5), it does not depend on how the particles are arranged under the surface.

    python validation/sf2005/mass_level.py runs/SF2005 runs/SF2005-modern --t-start 10.48
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import xarray as xr

from pysph_driver.legacy import read_dt, read_indat, read_particle_file


def mean_level_change(run: Path, x_min: float, x_max: float, t_start: float) -> tuple[float, int]:
    """Mean level change [m] over the window and the number of PART files in it."""
    nb = read_indat(run / "INDAT").nb
    with xr.open_dataset(run / "gauges.nc") as ds:
        x0 = float(ds.attrs["paddle_x_mean"])
    lo, hi = x0 + x_min, x0 + x_max

    def depth(path: Path) -> float:
        fluid = read_particle_file(path)[nb:]
        inside = (fluid[:, 0] >= lo) & (fluid[:, 0] < hi)
        return float(np.sum(fluid[inside, 6] / fluid[inside, 4]) / (hi - lo))

    times = read_dt(run / "DT").time  # row k belongs to PART_k (the last row to EPART)
    parts = sorted(run.glob("PART_*"))
    levels = [depth(p) for p, t in zip(parts, times, strict=False) if t >= t_start]
    return float(np.mean(levels)) - depth(run / "IPART"), len(levels)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("runs", type=Path, nargs="+")
    parser.add_argument("--x-min", type=float, default=0.9, help="from the paddle's mean position [m]")
    parser.add_argument("--x-max", type=float, default=1.8)
    parser.add_argument("--t-start", type=float, default=10.48)
    args = parser.parse_args()
    for run in args.runs:
        change, n = mean_level_change(run, args.x_min, args.x_max, args.t_start)
        print(f"{run}: mass-based mean level change {1000 * change:+.1f} mm over {n} PART files")


if __name__ == "__main__":
    main()
