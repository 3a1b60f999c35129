"""Free-surface statistics: zero-upcrossing waves, mean level, phase averages, crest celerity.

Conventions: ``eta`` is the elevation above the still-water level [m], NaN
where the gauge is dry; arrays are ``(time, gauge)`` (or ``(time, ...)``).
Phase is the fraction of a period since the window start, in ``[0, 1)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .window import AnalysisError

__all__ = [
    "PhaseAverage",
    "WaveStatistics",
    "ZeroCrossingWaves",
    "celerity",
    "crest_phase",
    "estimate_period",
    "mean_level",
    "phase_average",
    "phase_bins",
    "phase_interpolate",
    "phase_lag_xcorr",
    "wave_statistics",
    "zero_upcrossing",
]

F64 = NDArray[np.float64]


@dataclass(frozen=True)
class ZeroCrossingWaves:
    """The individual waves of one record, between consecutive zero up-crossings.

    Attributes
    ----------
    crossings : up-crossing times [s] (linear interpolation), one more than waves
    heights : crest-to-trough heights [m] (NaN-free: waves with a dry sample are dropped)
    periods : up-crossing periods [s], matching ``heights``
    """

    crossings: F64
    heights: F64
    periods: F64

    @property
    def n_waves(self) -> int:
        """Number of complete waves."""
        return int(self.heights.size)


def zero_upcrossing(t: ArrayLike, eta: ArrayLike, *, level: float | None = None) -> ZeroCrossingWaves:
    """Split a 1-D record into zero-upcrossing waves.

    Parameters
    ----------
    t, eta
        Sample times [s] and elevations [m] (NaN when dry).
    level
        Reference level for the crossings (default: the mean of the wet samples).

    Returns
    -------
    ZeroCrossingWaves
        Waves that contain a NaN sample are left out (a crossing hidden in a dry gap
        would merge two waves).
    """
    t = np.asarray(t, dtype=np.float64)
    e = np.asarray(eta, dtype=np.float64)
    if t.shape != e.shape or t.ndim != 1:
        raise AnalysisError(f"t and eta must be 1-D of one length, got {t.shape} and {e.shape}")
    empty = ZeroCrossingWaves(np.empty(0), np.empty(0), np.empty(0))
    if not np.isfinite(e).any():
        return empty
    e = e - (np.nanmean(e) if level is None else level)
    with np.errstate(invalid="ignore"):
        up = np.flatnonzero((e[:-1] < 0) & (e[1:] >= 0))
    if up.size < 2:
        return ZeroCrossingWaves(t[up] if up.size else np.empty(0), np.empty(0), np.empty(0))
    frac = -e[up] / (e[up + 1] - e[up])
    crossings = t[up] + frac * (t[up + 1] - t[up])
    seg = up + 1  # wave k: samples seg[k] .. seg[k+1]-1 (NaN propagates through max/min)
    heights = (np.maximum.reduceat(e, seg) - np.minimum.reduceat(e, seg))[:-1]
    periods = np.diff(crossings)
    ok = np.isfinite(heights)
    return ZeroCrossingWaves(crossings, heights[ok], periods[ok])


class WaveStatistics(NamedTuple):
    """Per-gauge zero-upcrossing statistics (NaN where no complete wave)."""

    H_mean: F64
    H_rms: F64
    H_max: F64
    T_mean: F64
    n_waves: NDArray[np.int64]


def wave_statistics(t: ArrayLike, eta: ArrayLike, *, level: ArrayLike | None = None) -> WaveStatistics:
    """Mean and rms zero-upcrossing height, maximum height and mean period per gauge.

    Parameters
    ----------
    t : (time,) sample times [s]
    eta : (time, gauge) elevations [m], NaN when dry
    level : (gauge,) crossing levels (default: each gauge's mean wet elevation)
    """
    e = np.atleast_2d(np.asarray(eta, dtype=np.float64).T).T
    n_g = e.shape[1]
    lev = np.full(n_g, np.nan) if level is None else np.broadcast_to(np.asarray(level, float), (n_g,))
    out = np.full((4, n_g), np.nan)
    n = np.zeros(n_g, dtype=np.int64)
    for j in range(n_g):
        waves = zero_upcrossing(t, e[:, j], level=None if np.isnan(lev[j]) else float(lev[j]))
        n[j] = waves.n_waves
        if n[j]:
            h = waves.heights
            out[:, j] = h.mean(), math.sqrt(float(np.mean(h**2))), h.max(), waves.periods.mean()
    return WaveStatistics(out[0], out[1], out[2], out[3], n)


def mean_level(eta: ArrayLike, *, min_wet_fraction: float = 0.9) -> tuple[F64, F64]:
    """Mean water level (set-down < 0, set-up > 0) and wet fraction per gauge.

    Parameters
    ----------
    eta : (time, gauge) elevations above the still-water level [m], NaN when dry
    min_wet_fraction : gauges wet for less of the record get NaN

    Returns
    -------
    setup, wet_fraction : (gauge,) arrays
    """
    e = np.asarray(eta, dtype=np.float64)
    wet = np.isfinite(e)
    frac = wet.mean(axis=0) if e.shape[0] else np.zeros(e.shape[1:])
    total = np.where(wet, e, 0.0).sum(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        setup = total / wet.sum(axis=0)
    return np.where((frac >= min_wet_fraction) & (frac > 0), setup, np.nan), frac


def estimate_period(t: ArrayLike, eta: ArrayLike) -> float:
    """Wave period [s] from the record: the median of every zero-upcrossing period of every gauge.

    The median over all individual waves is robust to the odd extra crossing of a noisy
    or breaking record. Raises :class:`AnalysisError` when no gauge holds two full waves.
    """
    e = np.atleast_2d(np.asarray(eta, dtype=np.float64).T).T
    periods = [zero_upcrossing(t, e[:, j]).periods for j in range(e.shape[1])]
    periods = [p for p in periods if p.size >= 2]
    if not periods:
        raise AnalysisError(
            "cannot estimate the wave period: no gauge records two complete waves; give the period"
        )
    return float(np.median(np.concatenate(periods)))


def phase_bins(t: ArrayLike, period: float, *, t0: float = 0.0, n_bins: int = 40) -> NDArray[np.intp]:
    """Phase bin ``0 .. n_bins-1`` of each sample time: ``floor(n_bins * frac((t - t0) / T))``."""
    phase = np.mod((np.asarray(t, dtype=np.float64) - t0) / period, 1.0)
    return np.minimum((phase * n_bins).astype(np.intp), n_bins - 1)


class PhaseAverage(NamedTuple):
    """Ensemble average over periods: ``phase`` (bin centres, fraction of T), ``mean``, ``count``."""

    phase: F64
    mean: F64
    count: F64  # type: ignore[assignment]  # shadows tuple.count, as the public name it has been


def phase_average(
    t: ArrayLike,
    x: ArrayLike,
    period: float,
    *,
    t0: float = 0.0,
    n_bins: int = 40,
    min_fraction: float = 0.0,
) -> PhaseAverage:
    """Phase (ensemble) average of ``x`` over wave periods (Nadaoka et al. 1989).

    Each sample goes to the bin of its phase ``(t - t0) / T mod 1``; a bin's value is the
    mean of its finite samples.

    Parameters
    ----------
    t : (time,) sample times [s]; pass only the window's samples
    x : (time, ...) values, NaN when out of the water
    period : wave period T [s]
    t0 : time of phase 0 [s]
    n_bins : bins per period
    min_fraction : a bin with fewer finite samples than this fraction of the mean number
        of samples per bin (``time / n_bins``) is NaN; empty bins are always NaN

    Returns
    -------
    PhaseAverage
        ``mean`` and ``count`` have shape ``(n_bins, ...)``.
    """
    t = np.asarray(t, dtype=np.float64)
    x = np.asarray(x, dtype=np.float64)
    if x.shape[:1] != t.shape:
        raise AnalysisError(f"x must have the time axis first: {x.shape} vs {t.shape}")
    flat = x.reshape(t.size, -1)
    valid = np.isfinite(flat)
    onehot = (phase_bins(t, period, t0=t0, n_bins=n_bins)[None, :] == np.arange(n_bins)[:, None]).astype(
        np.float64
    )
    sums = onehot @ np.where(valid, flat, 0.0)
    count = onehot @ valid.astype(np.float64)
    need = max(min_fraction * t.size / n_bins, 1.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(count >= need - 1e-9, sums / count, np.nan)
    shape = (n_bins, *x.shape[1:])
    phase = (np.arange(n_bins) + 0.5) / n_bins
    return PhaseAverage(phase, mean.reshape(shape), count.reshape(shape))


def phase_interpolate(phase_mean: ArrayLike, t: ArrayLike, period: float, *, t0: float = 0.0) -> F64:
    """Evaluate a phase average at sample times: periodic linear interpolation between bin centres.

    ``phase_mean`` is ``(n_bins, ...)`` (bin centres at ``(k + 0.5) / n_bins``); the result is
    ``(time, ...)``, NaN where a neighbouring bin is NaN. Subtracting it from the samples gives
    fluctuations free of the within-bin variation of the wave itself.
    """
    pm = np.asarray(phase_mean, dtype=np.float64)
    n = pm.shape[0]
    pos = np.mod((np.asarray(t, dtype=np.float64) - t0) / period, 1.0) * n - 0.5
    lo = np.floor(pos)
    frac = (pos - lo).reshape(-1, *([1] * (pm.ndim - 1)))
    i0 = lo.astype(np.intp) % n
    return pm[i0] * (1.0 - frac) + pm[(i0 + 1) % n] * frac


def _parabolic_peak(y: F64, i: NDArray[np.intp]) -> F64:
    """Sub-bin offset (-0.5 .. 0.5) of the peak at bin ``i`` of each column of periodic ``y``."""
    n = y.shape[0]
    cols = np.arange(y.shape[1])
    ym, y0, yp = y[(i - 1) % n, cols], y[i, cols], y[(i + 1) % n, cols]
    denom = ym - 2.0 * y0 + yp
    with np.errstate(invalid="ignore", divide="ignore"):
        off = np.where(denom < 0, 0.5 * (ym - yp) / denom, 0.0)
    return np.clip(np.nan_to_num(off), -0.5, 0.5)


def crest_phase(eta_phase: ArrayLike) -> F64:
    """Phase (fraction of T, in [0, 1)) of the crest of each phase-averaged record.

    ``eta_phase`` is ``(n_bins, gauge)`` with bin centres at ``(k + 0.5) / n_bins``; the peak
    is refined by a periodic parabola through the highest bin and its neighbours. NaN for a
    gauge with an undefined (NaN) bin.
    """
    y = np.atleast_2d(np.asarray(eta_phase, dtype=np.float64).T).T
    n = y.shape[0]
    ok = np.isfinite(y).all(axis=0)
    yy = np.where(ok, y, 0.0)
    i = np.argmax(yy, axis=0)
    phase = np.mod((i + 0.5 + _parabolic_peak(yy, i)) / n, 1.0)
    return np.where(ok, phase, np.nan)


def phase_lag_xcorr(a: ArrayLike, b: ArrayLike) -> float:
    """Lag of periodic record ``b`` behind ``a`` (fraction of a period, in [-0.5, 0.5)).

    From the peak of their circular cross-correlation (FFT), refined by a parabola; NaN if
    either holds a NaN.
    """
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    if not (np.isfinite(a).all() and np.isfinite(b).all()):
        return math.nan
    n = a.size
    xc = np.fft.irfft(np.conj(np.fft.rfft(a - a.mean())) * np.fft.rfft(b - b.mean()), n)
    i = int(np.argmax(xc))
    lag = (i + float(_parabolic_peak(xc[:, None], np.array([i]))[0])) / n
    return float(np.mod(lag + 0.5, 1.0) - 0.5)


def celerity(
    x: ArrayLike,
    eta_phase: ArrayLike,
    period: float,
    *,
    method: Literal["crest", "xcorr"] = "crest",
    span: float = 0.5,
) -> tuple[F64, F64]:
    """Crest celerity at each gauge from the phase lags of the phase-averaged surface.

    The lag between neighbouring gauge positions (sorted by x; gauges at one x share a
    value) is wrapped to (-T/2, T/2] and summed into an arrival time tau(x); the celerity
    at a position is ``1 / (d tau / dx)`` of a least-squares line through the positions
    within ``span / 2`` of it (at least its two neighbours). Neighbouring gauges must
    be less than half a wavelength apart.

    Parameters
    ----------
    x : (gauge,) positions [m]
    eta_phase : (n_bins, gauge) phase-averaged elevation
    period : wave period [s]
    method : ``"crest"`` (lag of the crests, :func:`crest_phase`) or ``"xcorr"``
        (circular cross-correlation of whole records, :func:`phase_lag_xcorr`)
    span : fitting span [m]

    Returns
    -------
    celerity, arrival : (gauge,) crest speed [m/s] (positive shoreward, +x) and the
        arrival time tau [s] relative to the first defined position; NaN where undefined.
    """
    x = np.asarray(x, dtype=np.float64)
    y = np.atleast_2d(np.asarray(eta_phase, dtype=np.float64).T).T
    if y.shape[1] != x.size:
        raise AnalysisError(f"eta_phase has {y.shape[1]} gauges, x has {x.size}")
    ok = np.isfinite(y).all(axis=0) & np.isfinite(x)
    c_out = np.full(x.size, np.nan)
    tau_out = np.full(x.size, np.nan)
    xs, first = np.unique(np.where(ok, x, np.inf), return_index=True)
    keep = np.isfinite(xs)
    xs, first = xs[keep], first[keep]
    if xs.size < 2:
        return c_out, tau_out
    if method == "crest":
        lags = np.diff(crest_phase(y[:, first]))
        lags = np.mod(lags + 0.5, 1.0) - 0.5
    elif method == "xcorr":
        lags = np.array(
            [phase_lag_xcorr(y[:, i], y[:, j]) for i, j in zip(first[:-1], first[1:], strict=True)]
        )
    else:
        raise AnalysisError(f"unknown celerity method {method!r} (use 'crest' or 'xcorr')")
    tau = period * np.concatenate([[0.0], np.cumsum(lags)])
    c = np.full(xs.size, np.nan)
    for k in range(xs.size):
        near = np.abs(xs - xs[k]) <= span / 2 + 1e-12
        near[max(k - 1, 0) : k + 2] = True
        slope = np.polyfit(xs[near], tau[near], 1)[0]
        c[k] = 1.0 / slope if slope != 0 else np.nan
    pos = np.searchsorted(xs, x)
    mapped = ok & (pos < xs.size)
    c_out[mapped] = c[pos[mapped]]
    tau_out[mapped] = tau[pos[mapped]]
    return c_out, tau_out
