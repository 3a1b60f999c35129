"""The summary table of a sweep: ``summary.csv`` and ``summary.nc`` (dimension ``run``).

One row per run: its index and name, the case, every parameter, how it ended
(``status``, ``exit_code``, ``error``), from its ``run.json`` the particles, steps,
simulated and wall time and lost particles, and from its ``gauges.nc`` (if the run has
gauges) per gauge, over ``t >= t_start``:

- ``eta_max``, ``eta_min``: the highest and lowest free-surface elevation [m];
- ``eta_range``: their difference [m], the wave height of a regular wave train once
  the window holds whole waves only (a run still starting up gives less);
- ``eta_mean``: the mean elevation (set-up / set-down) [m];
- ``H_mean``, ``H_rms``, ``T_mean``, ``n_waves``: the zero-upcrossing wave statistics of
  `pysph_driver.analysis.waves.wave_statistics` (NaN, and 0 waves, before a whole wave).

The NetCDF file has ``eta_*(run, gauge)`` over the union of the runs' gauges (NaN where
a run has no such gauge); the CSV flattens them to ``eta_range_<gauge>`` columns.
``xarray.open_dataset("summary.nc")`` gives the runs along ``run``, with ``name`` and
the parameters as variables (``ds.eta_range.sel(gauge="G1")``,
``ds.where(ds.status == "completed")``).
"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

import numpy as np

from ..legacy._common import atomic_write_text
from ..run.rundir import Manifest
from .state import RunState, SweepState

__all__ = ["SUMMARY_CSV", "SUMMARY_NC", "gauge_statistics", "summary_rows", "write_summary"]

SUMMARY_CSV = "summary.csv"
SUMMARY_NC = "summary.nc"
_RUN_FIELDS = ("np", "n_fluid", "steps", "sim_time", "wall_time_s", "particles_lost", "n_part_files")
_STATS = ("eta_max", "eta_min", "eta_range", "eta_mean", "H_mean", "H_rms", "T_mean", "n_waves")
_UNITS = {"sim_time": "s", "wall_time_s": "s", "T_mean": "s", **{s: "m" for s in _STATS[:6]}}


def gauge_statistics(gauges_nc: Path, t_start: float = 0.0) -> dict[str, dict[str, float]]:
    """``{gauge: {eta_max, eta_min, eta_range, eta_mean}}`` of a run's ``gauges.nc`` (see module)."""
    from ..analysis.waves import wave_statistics
    from ..netcdf.datasets import open_gauges

    ds = open_gauges(gauges_nc)
    keep = np.asarray(ds.time.values) >= t_start
    t = np.asarray(ds.time.values, dtype=np.float64)[keep]
    out: dict[str, dict[str, float]] = {}
    for name in (str(g) for g in np.asarray(ds.gauge.values)):
        eta = np.asarray(ds.eta.sel(gauge=name).values, dtype=np.float64)[keep]
        wet = eta[np.isfinite(eta)]
        if wet.size == 0:
            out[name] = dict.fromkeys(_STATS, math.nan) | {"n_waves": 0.0}
            continue
        hi, lo = float(wet.max()), float(wet.min())
        waves = wave_statistics(t, eta[:, None])
        out[name] = {
            "eta_max": hi,
            "eta_min": lo,
            "eta_range": hi - lo,
            "eta_mean": float(wet.mean()),
            "H_mean": float(waves.H_mean[0]),
            "H_rms": float(waves.H_rms[0]),
            "T_mean": float(waves.T_mean[0]),
            "n_waves": float(waves.n_waves[0]),
        }
    return out


def summary_rows(state: SweepState) -> tuple[list[dict], dict[int, dict[str, dict[str, float]]]]:
    """The scalar row of every run, and its gauge statistics (by run index)."""
    rows: list[dict] = []
    stats: dict[int, dict[str, dict[str, float]]] = {}
    for run in state.runs:
        rows.append(_row(state, run))
        nc = state.run_dir(run) / "gauges.nc"
        if run.status == "completed" and nc.is_file():
            try:
                stats[run.index] = gauge_statistics(nc, state.t_start)
            except (OSError, ValueError, KeyError) as exc:  # a damaged file: said in the row, not fatal
                rows[-1]["error"] = f"gauges.nc unreadable: {exc}"
    return rows, stats


def _row(state: SweepState, run: RunState) -> dict:
    info = state.run_json(run)
    row: dict = {"run": run.index, "name": run.name, "case": Path(run.case).stem}
    row.update(run.parameters)
    row.update(status=run.status, exit_code=-1 if run.exit_code is None else run.exit_code)
    for key in _RUN_FIELDS:
        value = info.get(key)
        row[key] = value if isinstance(value, int | float) and not isinstance(value, bool) else math.nan
    if run.status != "completed" and not info:
        row["wall_time_s"] = run.wall_time_s
    row["error"] = run.error
    return row


def _columns(rows: list[dict]) -> list[str]:
    columns: list[str] = []
    for row in rows:
        columns += [k for k in row if k not in columns and k != "error"]
    return [*columns, "error"]


def write_summary(state: SweepState) -> tuple[Path, Path]:
    """Write ``summary.csv`` and ``summary.nc`` into the sweep directory (atomically)."""
    import xarray as xr

    rows, stats = summary_rows(state)
    columns = _columns(rows)
    gauges: list[str] = []
    for per_gauge in stats.values():
        gauges += [g for g in per_gauge if g not in gauges]
    text = io.StringIO()
    writer = csv.writer(text, lineterminator="\n")
    writer.writerow(columns[:-1] + [f"{s}_{g}" for g in gauges for s in _STATS] + ["error"])
    for row in rows:
        extra = [stats.get(row["run"], {}).get(g, {}).get(s, math.nan) for g in gauges for s in _STATS]
        cells = [_cell(row.get(c, "")) for c in columns[:-1]] + [_cell(v) for v in extra]
        writer.writerow([*cells, row["error"]])
    directory = state.directory
    Manifest(directory).add([SUMMARY_CSV, SUMMARY_NC])
    csv_path = atomic_write_text(directory / SUMMARY_CSV, text.getvalue())

    data: dict = {}
    for column in columns:
        if column == "run":
            continue
        values = [row.get(column) for row in rows]
        if all(isinstance(v, str) for v in values):
            data[column] = ("run", np.array(values, dtype=object))
        else:
            data[column] = ("run", np.array([math.nan if v is None else v for v in values], dtype=np.float64))
            if all(isinstance(v, int) and not isinstance(v, bool) for v in values):
                data[column] = ("run", np.array(values, dtype=np.int64))
    for s in _STATS:
        table = [[stats.get(row["run"], {}).get(g, {}).get(s, math.nan) for g in gauges] for row in rows]
        data[s] = (("run", "gauge"), np.array(table, dtype=np.float64).reshape(len(rows), len(gauges)))
    ds = xr.Dataset(
        data, coords={"run": [row["run"] for row in rows], "gauge": np.array(gauges, dtype=object)}
    )
    for name, units in _UNITS.items():
        if name in ds:
            ds[name].attrs["units"] = units
    ds.attrs.update(title="sphdrive sweep summary", source=state.spec, t_start=state.t_start)
    nc_path = directory / SUMMARY_NC
    tmp = nc_path.with_name(f".{nc_path.name}.tmp")
    ds.to_netcdf(tmp, engine="netcdf4")
    tmp.replace(nc_path)
    return csv_path, nc_path


def _cell(value: object) -> str:
    if isinstance(value, float):
        return "" if math.isnan(value) else repr(value)
    return str(value)
