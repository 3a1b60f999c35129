"""The two mean-level estimators of validation/sf2005 on flume states whose mean level is known.

validation/sf2005 found the flat-bed mean level of the SF2005 flume read two ways in
disagreement (SPHysics scheme: gauges -3.4 mm, fluid area per metre +18.2 mm; modern scheme:
+11.7 / -0.4 mm). Here both are applied to a no-beach piston flume of validation/wavemaker
(`run.py --no-beach`), in two windows with a known answer:

* **still water ahead of the wave front**: a stretch of flume that no disturbance has reached
  yet (the front of the paddle's start-up travels at most at sqrt(g h)), from t = 0.5 s on;
  the mean level there is the still-water level, 0 to within the water's compression under
  the start-up (a few 0.1 mm);
* **a regular train**: one wavelength centred at 1 L from the paddle over whole periods once
  the train is there (``settle`` periods after its front, at c_g) and before the end wall's
  reflection is back. Second-order theory puts the mean level under a uniform progressive
  train a little below the still level: -k a^2 / (2 sinh 2kh) (the local set-down of Stokes'
  second-order wave without a mean current) to -a^2 (2n - 1/2) / (2h) (the radiation-stress
  balance of Longuet-Higgins & Stewart 1962 with the still level far ahead); here both are
  of order -1 to -3 mm, so an estimator that reads +10 mm is wrong.

The estimators: the gauges' mean eta (the kernel-sum surface at 0.5 with the still-lattice
offset, `pysph_driver.gauges`, sampled offline every 0.1 m over the stretch with `convert_run`)
and the fluid area per metre, sum m/rho over the stretch minus the same at IPART
(`validation/sf2005/mass_level.py`, extended here to a time window).

    python validation/wavemaker/mean_level.py runs/validation_wavemaker/modern-dbc_nobeach_T1.5 \
        --period 1.5 --wall 7.5
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from pysph_driver.constants import G  # noqa: E402
from pysph_driver.legacy import read_dt, read_indat, read_particle_file  # noqa: E402
from pysph_driver.run.convert import convert_run  # noqa: E402

DEPTH = 0.34


def area_level(run: Path, lo: float, hi: float, t0: float, t1: float) -> tuple[float, int]:
    """Mean of (sum m/rho over lo <= x < hi) / (hi - lo) over the PART files in [t0, t1), minus IPART's."""
    nb = read_indat(run / "INDAT").nb

    def depth(path: Path) -> float:
        fluid = read_particle_file(path)[nb:]
        inside = (fluid[:, 0] >= lo) & (fluid[:, 0] < hi)
        return float(np.sum(fluid[inside, 6] / fluid[inside, 4]) / (hi - lo))

    times = read_dt(run / "DT").time  # row k belongs to PART_k
    parts = sorted(run.glob("PART_*"))
    levels = [depth(p) for p, t in zip(parts, times, strict=False) if t0 <= t < t1]
    return (float(np.mean(levels)) - depth(run / "IPART") if levels else float("nan")), len(levels)


def gauge_level(run: Path, lo: float, hi: float, t0: float, t1: float, x0: float) -> float:
    """Mean gauge eta over gauges every 0.1 m in [lo, hi) and the samples in [t0, t1) [m]."""
    xs = np.arange(lo + 0.05, hi, 0.1)
    csv_path = run / "level_gauges.csv"
    csv_path.write_text("name,x_from_paddle\n" + "".join(f"M{i},{x - x0:.4f}\n" for i, x in enumerate(xs)))
    out = run / "level.nc"
    convert_run(run, csv_path, out)
    with xr.open_dataset(out, decode_times=False) as ds:
        t, eta = ds.time.values, ds.eta.values
    sel = (t >= t0) & (t < t1)
    return float(np.nanmean(eta[sel])) if sel.any() else float("nan")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", type=Path, nargs="+")
    parser.add_argument("--period", type=float, default=1.5)
    parser.add_argument("--wall", type=float, required=True, help="x of the end wall [m]")
    parser.add_argument("--settle", type=float, default=1.0, help="periods skipped after the front")
    args = parser.parse_args()
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from run import AMPLITUDES, X_PADDLE, biesel, wavenumber

    k = wavenumber(args.period)
    length, kh = 2 * np.pi / k, k * DEPTH
    n = 0.5 * (1 + 2 * kh / np.sinh(2 * kh))
    cg = n * (2 * np.pi / args.period) / k
    a = AMPLITUDES.get(args.period, 0.05) * biesel(kh)  # Biesel amplitude H/2
    print(
        f"theory: set-down {-k * a**2 / (2 * np.sinh(2 * kh)) * 1e3:.2f} to {-(a**2) * (2 * n - 0.5) / (2 * DEPTH) * 1e3:.2f} mm"
    )
    for run in args.runs:
        t_end = float(read_dt(run / "DT").time[-1])
        # still: the last 1.5 m before the wall, until the fastest disturbance (sqrt(g h)) arrives;
        # the ends lie between two lattice columns (a column on an end flips in and out with
        # sub-millimetre motion: 17 particles are 4.5 mm of level over 1.5 m)
        lo, hi = args.wall - 1.61, args.wall - 0.11
        t_still = (lo - X_PADDLE) / np.sqrt(G * DEPTH)
        windows = {"still": (lo, hi, 0.5, t_still)}
        x1 = X_PADDLE + length
        t0 = (x1 + length / 2 - X_PADDLE) / cg + args.settle * args.period
        t_back = (2 * args.wall - x1 - length / 2 - X_PADDLE) / cg
        t1 = t0 + args.period * ((min(t_end, t_back) - t0) // args.period)
        windows["train"] = (x1 - length / 2, x1 + length / 2, t0, t1)
        for name, (lo, hi, ta, tb) in windows.items():
            area, nparts = area_level(run, lo, hi, ta, tb)
            gauge = gauge_level(run, lo, hi, ta, tb, X_PADDLE)
            print(
                f"{run.name} {name}: x {lo:.2f}-{hi:.2f} m, t {ta:.2f}-{tb:.2f} s ({nparts} frames): "
                f"gauges {gauge * 1e3:+.2f} mm, area per metre {area * 1e3:+.2f} mm"
            )


if __name__ == "__main__":
    main()
