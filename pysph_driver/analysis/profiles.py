"""Velocity-profile statistics: time means, depth averages, undertow, mass transport, turbulence.

Arrays are ``(time, gauge, z)`` with NaN out of the water (above the surface,
and below ``bed + 1.5 h`` where the gauges do not sample); ``z`` is the height
of the profile levels above the flume datum [m]. Velocities are positive
shoreward (+x) and upward.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .waves import phase_average, phase_interpolate
from .window import AnalysisError

__all__ = [
    "Turbulence",
    "depth_averaged_velocity",
    "level_thickness",
    "mass_transport",
    "mass_transport_velocity",
    "time_mean_profile",
    "turbulence",
    "undertow",
]

F64 = NDArray[np.float64]


def level_thickness(z: ArrayLike) -> F64:
    """Thickness [m] each profile level stands for (``np.gradient`` of the level heights)."""
    z = np.asarray(z, dtype=np.float64)
    if z.size < 2:
        return np.ones_like(z)
    return np.abs(np.gradient(z))


def _weighted_mean(v: F64, dz: F64, select: NDArray[np.bool_]) -> F64:
    """dz-weighted mean over the last axis of ``v`` where ``select`` and finite (NaN if none)."""
    use = select & np.isfinite(v)
    w = np.where(use, dz, 0.0)
    total = w.sum(axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(total > 0, (np.where(use, v, 0.0) * w).sum(axis=-1) / total, np.nan)


def depth_averaged_velocity(u: ArrayLike, z: ArrayLike) -> F64:
    """Depth average over the wet levels of each profile: ``sum(u dz) / sum(dz)`` [m/s].

    ``u`` is ``(..., z)``; the result drops the last axis and is NaN for a dry profile.
    """
    u = np.asarray(u, dtype=np.float64)
    return _weighted_mean(u, level_thickness(z), np.ones(u.shape, dtype=bool))


def time_mean_profile(x: ArrayLike, *, min_wet_fraction: float = 0.05) -> tuple[F64, F64]:
    """Time mean over the wet samples of each level, and the wet fraction.

    Parameters
    ----------
    x : (time, gauge, z) samples of the window
    min_wet_fraction : levels wet for less of the window get NaN (a level above the
        trough is wet only part of each period; its mean is conditional on being wet)

    Returns
    -------
    mean, wet_fraction : (gauge, z)
    """
    x = np.asarray(x, dtype=np.float64)
    wet = np.isfinite(x)
    n = wet.sum(axis=0)
    frac = n / max(x.shape[0], 1)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(wet, x, 0.0).sum(axis=0) / n
    return np.where((n > 0) & (frac >= min_wet_fraction), mean, np.nan), frac


def undertow(u_mean: ArrayLike, z: ArrayLike, z_trough: ArrayLike) -> F64:
    """Depth-averaged time-mean velocity below trough level (undertow, Table 3 of Makris et al.).

    Parameters
    ----------
    u_mean : (gauge, z) time-mean horizontal velocity [m/s]
    z : (z,) level heights [m]
    z_trough : (gauge,) height of the trough level above the datum [m]

    Returns
    -------
    (gauge,) the dz-weighted mean of ``u_mean`` over the defined levels below ``z_trough``
    [m/s]: negative is seaward. NaN where the trough or every level is undefined.
    """
    u_mean = np.asarray(u_mean, dtype=np.float64)
    zt = np.asarray(z_trough, dtype=np.float64)[:, None]
    z = np.asarray(z, dtype=np.float64)
    with np.errstate(invalid="ignore"):
        below = z[None, :] < zt
    return _weighted_mean(u_mean, level_thickness(z), below)


def mass_transport(u: ArrayLike, z: ArrayLike, z_trough: ArrayLike) -> F64:
    """Time-mean volume flux above trough level [m2 s-1] (shoreward mass transport).

    ``mean_t sum_{z_k >= z_trough} u(t, z_k) dz_k``: a level out of the water (NaN) carries
    no flux. ``u`` is ``(time, gauge, z)``; NaN for a gauge with an undefined trough.
    """
    u = np.asarray(u, dtype=np.float64)
    z = np.asarray(z, dtype=np.float64)
    zt = np.asarray(z_trough, dtype=np.float64)
    with np.errstate(invalid="ignore"):
        above = z[None, :] >= zt[:, None]
    flux = (np.where(np.isfinite(u) & above[None], u, 0.0) * level_thickness(z)).sum(axis=-1)
    return np.where(np.isfinite(zt), flux.mean(axis=0) if u.shape[0] else np.nan, np.nan)


def mass_transport_velocity(u_mean: ArrayLike, z: ArrayLike, z_trough: ArrayLike, z_crest: ArrayLike) -> F64:
    """Depth average of the (wet-conditional) time-mean velocity between trough and crest [m/s].

    The quantity Makris et al. call the depth-averaged Stokes drift velocity above trough level.
    """
    u_mean = np.asarray(u_mean, dtype=np.float64)
    z = np.asarray(z, dtype=np.float64)[None, :]
    zt = np.asarray(z_trough, dtype=np.float64)[:, None]
    zc = np.asarray(z_crest, dtype=np.float64)[:, None]
    with np.errstate(invalid="ignore"):
        band = (z >= zt) & (z <= zc)
    return _weighted_mean(u_mean, level_thickness(z[0]), band)


class Turbulence(NamedTuple):
    """Phase averages and turbulent statistics of a velocity record.

    ``u_phase, w_phase`` are ``(n_bins, gauge, z)``; the rest ``(gauge, z)``: time means over
    the window of ``u'^2``, ``w'^2``, ``k = (u'^2 + w'^2) / 2`` and ``u'w'``, where
    ``u' = u - u_phase(t)``, the phase average interpolated (periodic, linear between bin
    centres) to the sample's phase.
    """

    u_phase: F64
    w_phase: F64
    u_var: F64
    w_var: F64
    tke: F64
    reynolds_stress: F64


def turbulence(
    t: ArrayLike,
    u: ArrayLike,
    w: ArrayLike,
    period: float,
    *,
    t0: float = 0.0,
    n_bins: int = 40,
    min_wet_fraction: float = 0.05,
    phase_min_fraction: float = 0.0,
) -> Turbulence:
    """Turbulent fluctuations about the phase average and their second moments.

    Parameters
    ----------
    t : (time,) the window's sample times [s]
    u, w : (time, gauge, z) velocities [m/s], NaN out of the water
    period, t0, n_bins : phase averaging (see :func:`~pysph_driver.analysis.phase_average`)
    min_wet_fraction : levels wet for less of the window get NaN moments
    phase_min_fraction : passed to :func:`phase_average` as ``min_fraction``

    Returns
    -------
    Turbulence
    """
    t = np.asarray(t, dtype=np.float64)
    u = np.asarray(u, dtype=np.float64)
    w = np.asarray(w, dtype=np.float64)
    if u.shape != w.shape or u.shape[:1] != t.shape:
        raise AnalysisError(f"u, w must be (time, ...) of one shape: {u.shape}, {w.shape}, t {t.shape}")
    up = phase_average(t, u, period, t0=t0, n_bins=n_bins, min_fraction=phase_min_fraction).mean
    wp = phase_average(t, w, period, t0=t0, n_bins=n_bins, min_fraction=phase_min_fraction).mean
    du = u - phase_interpolate(up, t, period, t0=t0)
    dw = w - phase_interpolate(wp, t, period, t0=t0)
    stats = [time_mean_profile(v, min_wet_fraction=min_wet_fraction)[0] for v in (du**2, dw**2, du * dw)]
    u_var, w_var, uw = stats
    return Turbulence(up, wp, u_var, w_var, 0.5 * (u_var + w_var), uw)
