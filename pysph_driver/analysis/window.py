"""Analysis configuration, simulated time in seconds, and the averaging window.

Every average of the surf-zone analysis is taken over a whole number of wave
periods, ``[t_start, t_start + n T)``; this module resolves that window from
the user's choices (a period, a number of periods, explicit start/end times)
and rejects windows that hold less than one full period.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd
import xarray as xr
from numpy.typing import ArrayLike, NDArray

from ..constants import G
from ..errors import SphdriveError
from ..netcdf import cf

__all__ = ["AnalysisConfig", "AnalysisError", "Window", "resolve_window", "start_up", "time_seconds"]


class AnalysisError(SphdriveError, ValueError):
    """Gauge records that cannot be analysed as asked (window too short, no waves, bad input)."""

    exit_code = 7


@dataclass(frozen=True)
class AnalysisConfig:
    """Tunable settings of :func:`~pysph_driver.analysis.analyze`.

    Attributes
    ----------
    n_phase_bins : phase bins per wave period for ensemble (phase) averaging
    default_n_periods : periods averaged when neither ``n_periods`` nor ``t_start`` is given
    spinup_periods : periods skipped at the start of the record by the default window
    min_wet_fraction : a gauge whose eta is defined (wet) in less than this fraction of the
        window gets NaN wave statistics and set-up
    phase_min_wet_fraction : a phase bin holding fewer wet samples than this fraction of the
        mean number of samples per bin is NaN in the phase averages
    profile_min_wet_fraction : a profile level wet in less than this fraction of the window
        gets NaN time averages (``u_mean``, ``tke``, ...)
    celerity_span : [m] gauges within +-span/2 of a gauge (at least its neighbours) enter the
        local fit of crest arrival time against x that gives the celerity
    g : gravitational acceleration [m s-2]
    """

    n_phase_bins: int = 40
    default_n_periods: int = 10
    spinup_periods: float = 3.0
    min_wet_fraction: float = 0.9
    phase_min_wet_fraction: float = 0.5
    profile_min_wet_fraction: float = 0.05
    celerity_span: float = 0.5
    g: float = G

    def __post_init__(self) -> None:
        if self.n_phase_bins < 4:
            raise AnalysisError(f"n_phase_bins must be at least 4, got {self.n_phase_bins}")
        if self.default_n_periods < 1:
            raise AnalysisError(f"default_n_periods must be at least 1, got {self.default_n_periods}")
        for name in ("min_wet_fraction", "phase_min_wet_fraction", "profile_min_wet_fraction"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise AnalysisError(f"{name} must lie in [0, 1], got {getattr(self, name)}")


@dataclass(frozen=True)
class Window:
    """The averaging window ``[t_start, t_end)``, ``t_end = t_start + n_periods * period`` [s].

    ``period_source`` says where the period came from (``"given"``, ``"estimated"``, ...).
    Phase 0 of every phase average is ``t_start``.
    """

    t_start: float
    t_end: float
    period: float
    n_periods: int
    period_source: str = "given"

    def mask(self, t: ArrayLike) -> NDArray[np.bool_]:
        """Samples of ``t`` inside the half-open window (a tolerance of 1e-6 T at both ends)."""
        t = np.asarray(t, dtype=np.float64)
        tol = 1e-6 * self.period
        return (t >= self.t_start - tol) & (t < self.t_end - tol)


def time_seconds(ds: xr.Dataset | xr.DataArray) -> NDArray[np.float64]:
    """The ``time`` coordinate of a gauge dataset in seconds since the reference date.

    Works for files opened with or without ``decode_times``: datetime64 values are
    converted back using the ``units`` of the variable's encoding (default
    :data:`pysph_driver.netcdf.cf.TIME_UNITS`).
    """
    t = ds["time"]
    values = np.asarray(t.values)
    if np.issubdtype(values.dtype, np.datetime64):
        units = t.encoding.get("units") or t.attrs.get("units") or cf.TIME_UNITS
        ref = pd.Timestamp(units.split("since", 1)[1].strip()).to_datetime64()
        return (values - ref) / np.timedelta64(1, "ns") * 1e-9
    if np.issubdtype(values.dtype, np.timedelta64):
        return values / np.timedelta64(1, "ns") * 1e-9
    return values.astype(np.float64)


def resolve_window(
    t: ArrayLike,
    period: float,
    *,
    n_periods: int | None = None,
    t_start: float | None = None,
    t_end: float | None = None,
    config: AnalysisConfig | None = None,
    period_source: str = "given",
) -> Window:
    """Choose the averaging window: a whole number of periods inside the record ``t``.

    Parameters
    ----------
    t
        Sample times [s], increasing.
    period
        Wave period T [s].
    n_periods
        Number of periods to average. With ``t_start`` the window starts there, else it
        ends at ``t_end`` (default: the last sample).
    t_start, t_end
        Explicit limits [s]. With ``t_start`` and no ``n_periods``, every full period from
        ``t_start`` up to ``t_end`` is used.
    config
        Supplies the default (no ``t_start``, no ``n_periods``): the last
        ``default_n_periods`` full periods after skipping ``spinup_periods`` periods.

    Raises
    ------
    AnalysisError
        A bad period, limits outside the record, or a window shorter than one period.
    """
    cfg = config or AnalysisConfig()
    t = np.asarray(t, dtype=np.float64)
    if t.ndim != 1 or t.size < 2 or not np.all(np.isfinite(t)):
        raise AnalysisError("the gauge record needs at least two finite sample times")
    if not (math.isfinite(period) and period > 0):
        raise AnalysisError(f"the wave period must be positive, got {period}")
    if n_periods is not None and n_periods < 1:
        raise AnalysisError(f"n_periods must be at least 1, got {n_periods}")
    t_first, t_last = float(t[0]), float(t[-1])
    tol = 1e-6 * period
    end = t_last if t_end is None else float(t_end)
    if end > t_last + 0.5 * float(np.median(np.diff(t))) + tol:
        raise AnalysisError(f"t_end = {end:g} s lies after the last record (t = {t_last:g} s)")
    if t_start is not None:
        start = float(t_start)
        if start < t_first - tol:
            raise AnalysisError(f"t_start = {start:g} s lies before the first record (t = {t_first:g} s)")
        available = end - start
        n = n_periods if n_periods is not None else math.floor(available / period + 1e-6)
        if n * period > available + tol or n < 1:
            raise AnalysisError(
                f"the analysis window [{start:g}, {end:g}] s ({max(available, 0):g} s) is shorter than "
                f"{max(n, 1)} wave period(s) of T = {period:g} s"
            )
        return Window(start, start + n * period, float(period), int(n), period_source)
    if n_periods is not None:
        start = end - n_periods * period
        if start < t_first - tol:
            raise AnalysisError(
                f"{n_periods} wave period(s) of T = {period:g} s do not fit in the record "
                f"[{t_first:g}, {end:g}] s"
            )
        return Window(start, end, float(period), int(n_periods), period_source)
    lo = t_first + cfg.spinup_periods * period
    n = min(cfg.default_n_periods, math.floor((end - lo) / period + 1e-6))
    if n < 1:
        raise AnalysisError(
            f"the record [{t_first:g}, {end:g}] s minus a start-up of {cfg.spinup_periods:g} periods is "
            f"shorter than one wave period (T = {period:g} s); run longer, or give t_start / n_periods"
        )
    return Window(end - n * period, end, float(period), int(n), period_source)


def start_up(attrs: dict, win: Window, t_first: float, cfg: AnalysisConfig) -> tuple[int, str]:
    """Whether the record had a settled start, and the ``analysis_start_up`` text that says so.

    A run without a settled start (``case_settle_time`` absent or 0, `pysph_driver.run.settle`)
    begins with the generated lattice's adjustment, which raises the surface by a few mm
    at every gauge in the first tenths of a second; a window that starts less than
    ``cfg.spinup_periods`` periods into such a record includes it (the CLI warns).

    Returns
    -------
    (settled, text)
        ``settled`` is 1 for a settled start, 0 otherwise.
    """
    settle = float(attrs.get("case_settle_time", 0.0) or 0.0)
    if settle > 0:
        return 1, (
            f"settled start: the particles relaxed for {settle:g} s with the paddle at rest before "
            "t = 0, so the lattice's start-up adjustment is not in the record"
        )
    lead = (win.t_start - t_first) / win.period
    text = (
        "no settled start: the record begins with the generated lattice's start-up adjustment "
        f"(a few mm at the gauges); the window starts {lead:.3g} periods into the record"
    )
    if lead < cfg.spinup_periods:
        text += f", within the {cfg.spinup_periods:g}-period start-up: its set-up includes the adjustment"
    return 0, text
