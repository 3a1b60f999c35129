"""Synthetic gauge records (in memory) of a regular wave with known statistics.

Shared by the analysis, plot and CLI tests (formerly defined in ``tests/test_analysis.py``).
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from pysph_driver.netcdf import cf

G = 9.81
T, H, SETUP, C, DEPTH = 2.0, 0.1, 0.005, 1.2, 0.3
U_BELOW, U_ABOVE, U_OSC, VORT = -0.05, 0.3, 0.2, -0.4
X = (1.0, 1.5, 2.0, 2.0, 2.6, 3.0)
Z = np.arange(0.005, 0.5, 0.01)
NEAR_BED = 0.03


def synthetic(
    *,
    n_periods: int = 14,
    spp: int = 48,
    x: tuple[float, ...] = X,
    dry: int | None = None,
    swash: int | None = None,
    decode_times: bool = False,
) -> tuple[xr.Dataset, xr.Dataset]:
    """Gauge files (in memory) of a regular wave ``eta = SETUP + H/2 cos(2 pi (t/T - x/(C T)))``.

    Profiles: ``u = U_BELOW + U_OSC cos(...)`` below the trough, ``U_ABOVE`` above it (where wet),
    ``w = 0``, ``vorticity = VORT``; NaN above the surface and below ``NEAR_BED``. Gauge ``dry`` is
    never wet; gauge ``swash`` is dry whenever eta is below its mean minus H/4.
    """
    t = (np.arange(n_periods * spp) + 1) * T / spp
    xs = np.asarray(x)
    theta = 2 * np.pi * (t[:, None] / T - xs[None, :] / (C * T))
    eta = SETUP + 0.5 * H * np.cos(theta)
    surface = DEPTH + eta
    trough = DEPTH + SETUP - 0.5 * H
    zz = Z[None, None, :]
    u = np.where(zz < trough, U_BELOW + U_OSC * np.cos(theta)[:, :, None], U_ABOVE)
    out = (zz > surface[:, :, None]) | (zz < NEAR_BED)
    if dry is not None:
        eta[:, dry] = np.nan
        out[:, dry, :] = True
    if swash is not None:
        gone = eta[:, swash] < SETUP - 0.25 * H
        eta[gone, swash] = np.nan
        out[gone, swash, :] = True
    u = np.where(out, np.nan, u)
    w = np.where(out, np.nan, 0.0)
    vort = np.where(out, np.nan, VORT)
    n = xs.size
    time = xr.Variable(("time",), t, {"units": cf.TIME_UNITS, "calendar": "standard"})
    common = {
        "gauge_name": ("gauge", [f"G{i + 1:02d}" for i in range(n)]),
        "bed_elevation": ("gauge", np.zeros(n)),
        "still_water_depth": ("gauge", np.full(n, DEPTH)),
    }
    coords = {"time": time, "x": ("gauge", xs)}
    attrs = {"Conventions": "CF-1.8", "title": "synthetic", "history": "made by a test", "case_dx": 0.01}
    eta_ds = xr.Dataset(
        {**common, "eta": (("time", "gauge"), eta)},
        coords=coords,
        attrs={**attrs, "featureType": "timeSeries"},
    )
    prof = xr.Dataset(
        {**common, **{k: (("time", "gauge", "z"), v) for k, v in (("u", u), ("w", w), ("vorticity", vort))}},
        coords={**coords, "z": ("z", Z)},
        attrs={**attrs, "featureType": "timeSeriesProfile"},
    )
    if decode_times:
        eta_ds, prof = xr.decode_cf(eta_ds), xr.decode_cf(prof)
    return eta_ds, prof
