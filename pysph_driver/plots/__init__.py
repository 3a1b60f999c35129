"""Figures of a surf-zone run after Makris, Memos & Krestenitis (Figs. 1-7), with matplotlib.

Figures are drawn on :class:`matplotlib.figure.Figure` objects (Agg canvas, no pyplot,
no display needed) and saved as PNG and PDF (``formats``). Every function takes the
analysis (an :class:`xarray.Dataset` from :func:`pysph_driver.analysis.analyze`, or the
path of its NetCDF file), an output stem (``out/fig2`` gives ``out/fig2.png`` and
``out/fig2.pdf``) and returns the paths written.

=============================  ==========================================================
:func:`plot_particle_speed`    particles coloured by speed (Fig. 1 style; PART file)
:func:`plot_height_setup`      H and set-up vs x over the bed (Fig. 2)
:func:`plot_phase_eta`         phase-averaged eta at chosen gauges (Fig. 3)
:func:`plot_velocity_snapshot` instantaneous velocity vectors (Fig. 4; PART file)
:func:`plot_phase_velocity`    phase-averaged depth-averaged velocity (Fig. 5)
:func:`plot_mean_velocity_vectors`  time-averaged velocity vectors (Fig. 6)
:func:`plot_mean_profiles`     time-averaged u and vorticity profiles (Fig. 7)
:func:`plot_turbulence_profiles`  k and u'w' profiles
:func:`plot_gauge_timeseries`  eta records with the analysis window shaded
:func:`plot_all`               all of the above that the inputs allow
=============================  ==========================================================
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path

import xarray as xr

from ._common import FIG3_GAUGES, FIG6_GAUGES, Formats, MissingDataError, load
from .gauges import plot_gauge_timeseries, plot_height_setup, plot_phase_eta, plot_phase_velocity
from .particles import Snapshot, find_snapshot, plot_particle_speed, plot_velocity_snapshot
from .profiles import plot_mean_profiles, plot_mean_velocity_vectors, plot_turbulence_profiles

__all__ = [
    "FIG3_GAUGES",
    "FIG6_GAUGES",
    "MissingDataError",
    "Snapshot",
    "find_snapshot",
    "plot_all",
    "plot_gauge_timeseries",
    "plot_height_setup",
    "plot_mean_profiles",
    "plot_mean_velocity_vectors",
    "plot_particle_speed",
    "plot_phase_eta",
    "plot_phase_velocity",
    "plot_turbulence_profiles",
    "plot_velocity_snapshot",
]

PathLike = str | os.PathLike[str]


def plot_all(
    analysis: xr.Dataset | PathLike,
    gauges_nc: xr.Dataset | PathLike | None,
    out_dir: PathLike,
    *,
    run_dir: PathLike | None = None,
    gauges: Iterable[str | int] | None = None,
    snapshot_time: float | None = None,
    formats: Formats = ("png", "pdf"),
) -> list[Path]:
    """Draw every figure the inputs allow into ``out_dir``.

    Parameters
    ----------
    analysis
        The analysis dataset or its NetCDF file.
    gauges_nc
        The ``timeSeries`` gauge file (for the time series and the instantaneous eta of Fig. 3).
    out_dir
        Output folder (created).
    run_dir
        Run directory with INDAT and PART_#### files, for the particle figures (Figs. 1, 4).
    gauges
        Gauges (names or indices) for Figs. 3, 5, 6, 7 (default: the paper's).
    snapshot_time
        Time of the particle snapshot [s] (default 15 s, the paper's, or the last PART file).
    formats
        File formats.

    Returns
    -------
    list of Path
        Files written: ``fig1_particles``, ``fig2_height_setup``, ``fig3_phase_eta``,
        ``fig4_velocity_snapshot``, ``fig5_phase_velocity``, ``fig6_mean_velocity``,
        ``fig7_mean_profiles``, ``turbulence_profiles``, ``gauge_timeseries`` (each format).
    """
    ds = load(analysis)
    if "setup" not in ds or "H_mean" not in ds:
        raise MissingDataError(
            f"{analysis if not isinstance(analysis, xr.Dataset) else 'the dataset'} is "
            "not an analysis (no H_mean and setup): make one with sphdrive analyze"
        )
    eta = load(gauges_nc) if gauges_nc is not None else None
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    g = list(gauges) if gauges is not None else None
    paths = plot_height_setup(ds, out / "fig2_height_setup", formats=formats)
    paths += plot_phase_eta(ds, out / "fig3_phase_eta", gauges=g, eta=eta, formats=formats)
    if "u_mean" in ds:
        paths += plot_phase_velocity(ds, out / "fig5_phase_velocity", gauges=g, formats=formats)
        paths += plot_mean_velocity_vectors(ds, out / "fig6_mean_velocity", gauges=g, formats=formats)
        paths += plot_mean_profiles(ds, out / "fig7_mean_profiles", gauges=g, formats=formats)
        paths += plot_turbulence_profiles(ds, out / "turbulence_profiles", gauges=g, formats=formats)
    if eta is not None:
        window = None
        if "analysis_t_start" in ds.attrs:
            window = (float(ds.attrs["analysis_t_start"]), float(ds.attrs["analysis_t_end"]))
        paths += plot_gauge_timeseries(eta, out / "gauge_timeseries", window=window, formats=formats)
    if run_dir is not None:
        snap = find_snapshot(run_dir, snapshot_time)
        paths += plot_particle_speed(snap, out / "fig1_particles", formats=formats)
        paths += plot_velocity_snapshot(snap, out / "fig4_velocity_snapshot", formats=formats)
    return paths
