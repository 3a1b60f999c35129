"""Write an analysis: a CF-1.8 NetCDF file and a one-row-per-gauge CSV summary."""

from __future__ import annotations

import csv
import math
import os
from pathlib import Path

import numpy as np
import xarray as xr

from ..netcdf import cf

__all__ = ["SUMMARY_COLUMNS", "summary_rows", "write_analysis", "write_summary_csv"]

SUMMARY_COLUMNS: tuple[tuple[str, str | None, str], ...] = (
    ("name", "gauge_name", ""),
    ("x", "x", "m"),
    ("depth", "still_water_depth", "m"),
    ("H_mean", "H_mean", "m"),
    ("H_rms", "H_rms", "m"),
    ("H_phase", "H_phase", "m"),
    ("T", "T_mean", "s"),
    ("n_waves", "n_waves", "1"),
    ("setup", "setup", "m"),
    ("undertow", "undertow", "m/s"),
    ("mass_transport", "mass_transport", "m2/s"),
    ("mass_transport_velocity", "mass_transport_velocity", "m/s"),
    ("celerity", "celerity", "m/s"),
    ("celerity_ratio", "celerity_ratio", "1"),
)
"""CSV column, analysis variable, units. Missing variables (no profile file) and NaN are written ``NaN``."""


def summary_rows(ds: xr.Dataset) -> list[dict[str, str]]:
    """The CSV summary as text rows, one per gauge (NaN for undefined values)."""
    rows = []
    for g in range(ds.sizes["gauge"]):
        row: dict[str, str] = {}
        for col, var, _ in SUMMARY_COLUMNS:
            if var not in ds.variables and var not in ds.coords:
                row[col] = "NaN"
                continue
            v = ds[var].values[g]
            if col == "name":
                row[col] = v.decode() if isinstance(v, bytes) else str(v)
            elif np.issubdtype(np.asarray(v).dtype, np.integer):
                row[col] = str(int(v))
            else:
                row[col] = "NaN" if not math.isfinite(float(v)) else f"{float(v):.6g}"
        rows.append(row)
    return rows


def write_summary_csv(ds: xr.Dataset, path: str | os.PathLike[str]) -> Path:
    """Write the per-gauge summary table (columns :data:`SUMMARY_COLUMNS`)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=[c for c, _, _ in SUMMARY_COLUMNS])
        writer.writeheader()
        writer.writerows(summary_rows(ds))
    return path


def _encoding(ds: xr.Dataset) -> dict[str, dict[str, object]]:
    enc: dict[str, dict[str, object]] = {}
    for key, var in ds.variables.items():
        name = str(key)
        if name == "gauge_name":
            enc[name] = {"dtype": "S1", "char_dim_name": cf.NAME_STRLEN}
        elif var.dtype.kind == "f":
            enc[name] = {"_FillValue": None if name in ds.coords else cf.FILL_VALUE, "dtype": "f8"}
        elif var.dtype.kind in "iu":
            enc[name] = {"_FillValue": None, "dtype": "i4"}
    return enc


def write_analysis(
    ds: xr.Dataset,
    nc_path: str | os.PathLike[str],
    csv_path: str | os.PathLike[str] | None = None,
) -> tuple[Path, Path | None]:
    """Write the analysis to CF-1.8 NetCDF-4 (NaN stored as ``_FillValue``) and a CSV summary.

    Parameters
    ----------
    ds
        The result of :func:`~pysph_driver.analysis.analyze`.
    nc_path
        NetCDF file (overwritten).
    csv_path
        CSV summary (overwritten); ``None``: none.

    Returns
    -------
    (nc_path, csv_path)
    """
    nc_path = Path(nc_path)
    nc_path.parent.mkdir(parents=True, exist_ok=True)
    out = ds.copy()
    if "gauge_name" in out:
        out["gauge_name"] = out["gauge_name"].astype(str)
    out.to_netcdf(nc_path, format="NETCDF4", engine="netcdf4", encoding=_encoding(out))
    csv_out = write_summary_csv(ds, csv_path) if csv_path is not None else None
    return nc_path, csv_out
