"""Volume, speed, lost particles and clumping of one SF2005 run directory, frame by frame.

The quantities of ``run_long.py`` for the SF2005 flume (fluid volume sum(m/rho), largest fluid
speed, fluid particles outside the domain box, the kernel's lost count) and of ``clumping.py``
(particles with a fluid neighbour closer than 0.3 dx and 0.05 dx, median neighbours in 2h) for
a run made with ``sphdrive run`` (e.g. with ``--shifting``), read from every ``--stride``-th
PART file. Prints a table and writes ``RUNDIR/series.json`` (never into this folder).

Usage::

    python validation/long_run/sf2005_series.py RUNDIR [--stride 100]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from clumping import frame_stats
from run_long import fluid_volume, outside

from pysph_driver.legacy import read_indat
from pysph_driver.legacy.particles_io import read_particle_file


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run", type=Path)
    ap.add_argument("--stride", type=int, default=100, help="every N-th PART file")
    args = ap.parse_args()
    indat = read_indat(args.run / "INDAT")
    nb = indat.nb
    summary = json.loads((args.run / "run.json").read_text())
    frames = [(0.0, args.run / "IPART")]
    parts = sorted(args.run.glob("PART_[0-9][0-9][0-9][0-9]"))
    chosen = parts[args.stride - 1 :: args.stride]
    if parts and (not chosen or chosen[-1] != parts[-1]):
        chosen.append(parts[-1])
    frames += [(indat.trec_ini + int(p.name[5:]) * indat.out, p) for p in chosen]
    rows = []
    v0 = None
    for t, path in frames:
        f = read_particle_file(path)[nb:]
        vol = fluid_volume(f[:, 6], f[:, 4])
        v0 = vol if v0 is None else v0
        close, coincident, median = frame_stats(f[:, 0], f[:, 1], indat.dx, indat.h)
        rows.append(
            {
                "t": t,
                "volume_drift": vol / v0 - 1.0,
                "max_speed": float(np.hypot(f[:, 2], f[:, 3]).max()),
                "outside_box": outside(f[:, 0], f[:, 1], indat.vlx, indat.vlz, indat.dx),
                "close_0.3dx": close,
                "coincident_0.05dx": coincident,
                "median_neighbours_2h": median,
            }
        )
        r = rows[-1]
        print(
            f"t = {t:6.2f} s  V/V0 - 1 = {r['volume_drift']:+.4%}  max|u| = {r['max_speed']:.2f} m/s  "
            f"outside {r['outside_box']}  < 0.3 dx: {close}  < 0.05 dx: {coincident}  median {median:.0f}",
            flush=True,
        )
    result = {
        "run": str(args.run),
        "sim_time": summary["sim_time"],
        "steps": summary["steps"],
        "status": summary["status"],
        "error": summary.get("error", ""),
        "particles_lost": summary["particles_lost"],
        "wall_time_s": summary["wall_time_s"],
        "frames": rows,
    }
    (args.run / "series.json").write_text(json.dumps(result, indent=1) + "\n")


if __name__ == "__main__":
    main()
