"""Surf-zone analysis of sphdrive gauge records (Makris, Memos & Krestenitis; Stansby & Feng 2005).

Input: the two CF gauge files of a run, opened with xarray -- ``gauges.nc``
(``eta(time, gauge)``) and ``gauges_profiles.nc`` (``u, w, p, vorticity (time, gauge, z)``).
Output: an :class:`xarray.Dataset` on dimensions ``gauge``, ``z`` and ``phase``.

Quantities, all over one window of whole wave periods (:class:`Window`):

* wave height (zero-upcrossing mean, rms, max; crest-trough of the phase average) and period;
* mean water level (set-down / set-up);
* phase (ensemble) averages of eta, u(z), w(z) and the depth-averaged velocity
  (Nadaoka et al. 1989), ``n_phase_bins`` bins per period;
* undertow: depth-averaged time-mean velocity below trough level (the paper's Table 3), and
  the shoreward mass transport above it (volume flux and mean velocity);
* time-mean u, w and vorticity profiles (the paper's Figs. 6-7);
* turbulence about the phase average: ``u'^2``, ``w'^2``, ``k``, ``u'w'``;
* incident and reflected waves from a gauge array (`separate_reflection`);
* crest celerity from the lags of the phase-averaged crests, and its ratio to ``sqrt(g d)``.

Dry samples (NaN) never become zeros: a statistic that cannot be formed is NaN in
memory and ``_FillValue`` on disk.

Examples
--------
>>> from pysph_driver.analysis import analyze_files, write_analysis  # doctest: +SKIP
>>> ds = analyze_files("runs/SF2005/gauges.nc", "runs/SF2005/analysis.nc", period=2.42)  # doctest: +SKIP
"""

from __future__ import annotations

from .core import analyze, analyze_files, profiles_path_for, run_bathymetry, wavemaker_period
from .output import SUMMARY_COLUMNS, summary_rows, write_analysis, write_summary_csv
from .profiles import (
    Turbulence,
    depth_averaged_velocity,
    level_thickness,
    mass_transport,
    mass_transport_velocity,
    time_mean_profile,
    turbulence,
    undertow,
)
from .reflection import ReflectionSplit, harmonic_amplitude, separate_reflection
from .waves import (
    PhaseAverage,
    WaveStatistics,
    ZeroCrossingWaves,
    celerity,
    crest_phase,
    estimate_period,
    mean_level,
    phase_average,
    phase_bins,
    phase_interpolate,
    phase_lag_xcorr,
    wave_statistics,
    zero_upcrossing,
)
from .window import AnalysisConfig, AnalysisError, Window, resolve_window, time_seconds

__all__ = [
    "SUMMARY_COLUMNS",
    "AnalysisConfig",
    "AnalysisError",
    "PhaseAverage",
    "ReflectionSplit",
    "Turbulence",
    "WaveStatistics",
    "Window",
    "ZeroCrossingWaves",
    "analyze",
    "analyze_files",
    "celerity",
    "crest_phase",
    "depth_averaged_velocity",
    "estimate_period",
    "harmonic_amplitude",
    "level_thickness",
    "mass_transport",
    "mass_transport_velocity",
    "mean_level",
    "phase_average",
    "phase_bins",
    "phase_interpolate",
    "phase_lag_xcorr",
    "profiles_path_for",
    "resolve_window",
    "run_bathymetry",
    "separate_reflection",
    "summary_rows",
    "time_mean_profile",
    "time_seconds",
    "turbulence",
    "undertow",
    "wave_statistics",
    "wavemaker_period",
    "write_analysis",
    "write_summary_csv",
    "zero_upcrossing",
]
