"""Particle clumping in an SF2005 run: how many fluid particles sit almost on top of another one.

The SF2005 flume stops at t = 36-38 s because fluid particles in the surf zone collapse into
clusters (several particles within a few hundredths of dx of each other) that the continuity
density does not see; such a cluster's density then oscillates with a growing amplitude until one
of its particles falls below 0.5 rho0 (README.md, "Why SF2005 stops"). This script counts, in every
``--stride``-th PART file of one or more run directories, the fluid particles whose nearest fluid
neighbour is closer than 0.3 dx and than 0.05 dx, and the median number of fluid neighbours
within the kernel support 2h (20 on the initial lattice), and writes ``clumping.json`` and
``clumping.png`` next to this script.

Usage::

    python validation/long_run/clumping.py LABEL=RUNDIR [LABEL=RUNDIR ...] [--stride 10] [--merge]

``--merge`` keeps the runs already in ``clumping.json`` (a label given again is replaced) and
draws them all.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from pysph_driver.legacy import read_indat  # noqa: E402
from pysph_driver.legacy.particles_io import read_particle_file  # noqa: E402

HERE = Path(__file__).resolve().parent
CLOSE, COINCIDENT = 0.3, 0.05  # nearest-neighbour distances [dx]


def frame_stats(x: np.ndarray, z: np.ndarray, dx: float, h: float) -> tuple[int, int, float]:
    """(#particles with a neighbour < 0.3 dx, # < 0.05 dx, median neighbour count within 2h)."""
    nearest = np.full(x.size, np.inf)
    count = np.zeros(x.size, dtype=int)
    for k0 in range(0, x.size, 1024):  # blocks of rows keep the distance matrix small
        r = np.hypot(x[k0 : k0 + 1024, None] - x[None, :], z[k0 : k0 + 1024, None] - z[None, :])
        r[np.arange(r.shape[0]), np.arange(k0, k0 + r.shape[0])] = np.inf
        nearest[k0 : k0 + 1024] = r.min(axis=1)
        count[k0 : k0 + 1024] = (r < 2.0 * h).sum(axis=1)
    return int((nearest < CLOSE * dx).sum()), int((nearest < COINCIDENT * dx).sum()), float(np.median(count))


def run_stats(run_dir: Path, stride: int) -> dict:
    """The counts of every ``stride``-th PART file of one run directory."""
    indat = read_indat(run_dir / "INDAT")
    parts = sorted(run_dir.glob("PART_[0-9][0-9][0-9][0-9]"))[stride - 1 :: stride]
    t, close, coincident, median = [], [], [], []
    for path in parts:
        tab = read_particle_file(path)[indat.nb :]
        c, cc, m = frame_stats(tab[:, 0], tab[:, 1], indat.dx, indat.h)
        t.append(indat.trec_ini + int(path.name[5:]) * indat.out)
        close.append(c)
        coincident.append(cc)
        median.append(m)
    return {"t": t, "close_0.3dx": close, "coincident_0.05dx": coincident, "median_neighbours_2h": median}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+", help="LABEL=RUNDIR")
    ap.add_argument("--stride", type=int, default=10, help="every N-th PART file")
    ap.add_argument("--merge", action="store_true", help="keep the other runs of clumping.json")
    args = ap.parse_args()
    out = HERE / "clumping.json"
    results = json.loads(out.read_text()) if args.merge and out.is_file() else {}
    for item in args.runs:
        label, _, path = item.rpartition("=")
        results[label] = run_stats(Path(path), args.stride)
        s = results[label]
        print(
            f"{label}: t = {s['t'][-1]:.2f} s: {s['close_0.3dx'][-1]} particles < 0.3 dx, "
            f"{s['coincident_0.05dx'][-1]} < 0.05 dx, median {s['median_neighbours_2h'][-1]:.0f} neighbours"
        )
    out.write_text(json.dumps(results, indent=1) + "\n")
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.5))
    for label, s in results.items():
        axes[0].semilogy(s["t"], np.maximum(s["close_0.3dx"], 0.5), lw=0.9, label=f"{label}: < 0.3 dx")
        axes[0].semilogy(
            s["t"], np.maximum(s["coincident_0.05dx"], 0.5), lw=0.9, ls="--", label=f"{label}: < 0.05 dx"
        )
        axes[1].plot(s["t"], s["median_neighbours_2h"], lw=0.9, label=label)
    axes[0].set(
        xlabel="t [s]", ylabel="fluid particles", title="SF2005: particles with a neighbour that close"
    )
    axes[1].set(
        xlabel="t [s]",
        ylabel="median neighbours within 2h",
        title="number density (20 on the initial lattice)",
    )
    axes[0].legend(fontsize=7)
    axes[1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(HERE / "clumping.png", dpi=90)
    plt.close(fig)


if __name__ == "__main__":
    main()
