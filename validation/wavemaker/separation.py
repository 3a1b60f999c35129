"""Incident and reflected first harmonics at the wavemaker flume's gauges (three-gauge arrays).

For each measuring position x (1, 1.5, 2 L from the paddle) the PART files are sampled at
x, x + L/10 and x + L/4, the spacings that Mansard & Funke (1980) recommend
(x12 = L/10, L/6 < x13 < L/3), and `pysph_driver.analysis.separate_reflection` splits the
first harmonic into the wave travelling away from the paddle and the one travelling back,
both at x. The window is that of `run.measure` for the farthest gauge of the array: whole
periods from its front arrival plus ``settle`` periods to the end of the run or, without a
beach, to the return of the end wall's reflection at that gauge (whichever is first).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import xarray as xr

from pysph_driver.analysis import separate_reflection
from pysph_driver.run.convert import convert_run

OFFSETS = (0.0, 0.1, 0.25)  # gauge offsets of an array [wavelengths]


def separate_at(
    run_dir: Path,
    fractions: tuple[float, ...],
    period: float,
    k: float,
    cg: float,
    window_end: Callable[[float], float],
    settle: float,
) -> list[dict[str, float]]:
    """H1 of the incident and reflected waves and Kr at each ``fractions`` x/L (NaN: no window).

    Returns one dict per position: ``H1_inc``, ``H1_ref`` [m], ``Kr``, ``misfit``, ``n_periods``,
    and the window ``t0``, ``t1`` [s].
    """
    length = 2 * np.pi / k
    names, xs = [], []
    for f in fractions:
        for off in OFFSETS:
            names.append(f"A{f:g}_{off:g}")
            xs.append((f + off) * length)
    csv_path = run_dir / "separation_gauges.csv"
    csv_path.write_text(
        "name,x_from_paddle\n" + "".join(f"{n},{x:.4f}\n" for n, x in zip(names, xs, strict=True))
    )
    out = run_dir / "separation.nc"
    convert_run(run_dir, csv_path, out)
    with xr.open_dataset(out, decode_times=False) as ds:
        t, eta = ds.time.values, ds.eta.values
    omega = 2 * np.pi / period
    rows = []
    for i in range(len(fractions)):
        x = np.array(xs[3 * i : 3 * i + 3])
        t0 = x[-1] / cg + settle * period
        n = int((min(t[-1], window_end(x[-1])) - t0) // period)
        row = dict(n_periods=max(n, 0), t0=t0, t1=t0 + max(n, 0) * period)
        if n < 1:
            rows.append({**row, "H1_inc": np.nan, "H1_ref": np.nan, "Kr": np.nan, "misfit": np.nan})
            continue
        sel = (t >= t0) & (t < t0 + n * period)
        split = separate_reflection(t[sel], eta[sel, 3 * i : 3 * i + 3], x, omega, k)
        rows.append(
            {
                **row,
                "H1_inc": split.height_incident,
                "H1_ref": split.height_reflected,
                "Kr": split.coefficient,
                "misfit": split.misfit,
            }
        )
    return rows
