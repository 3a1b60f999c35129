"""The surf-zone analysis of a run's two gauge files: :func:`analyze` and :func:`analyze_files`."""

from __future__ import annotations

import datetime as _dt
import os
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr
from numpy.typing import NDArray

from .. import __version__
from ..errors import InputPathError, SphdriveWarning
from ..netcdf import cf
from .attributes import VARIABLES
from .profiles import (
    depth_averaged_velocity,
    mass_transport,
    mass_transport_velocity,
    time_mean_profile,
    turbulence,
    undertow,
)
from .waves import celerity, crest_phase, estimate_period, mean_level, phase_average, wave_statistics
from .window import AnalysisConfig, AnalysisError, Window, resolve_window, start_up, time_seconds

__all__ = ["analyze", "analyze_files", "profiles_path_for", "run_bathymetry", "wavemaker_period"]


def _var(dims: tuple[str, ...], data: Any, name: str) -> xr.Variable:
    return xr.Variable(dims, np.asarray(data), attrs=dict(VARIABLES[name]))


def _gauge_values(ds: xr.Dataset, name: str) -> NDArray[np.float64]:
    return np.asarray(ds[name].values, dtype=np.float64)


def _names(ds: xr.Dataset) -> NDArray[np.str_]:
    # gauge files name the gauges in the ``gauge`` coordinate; older files and analyses in gauge_name
    raw = np.asarray(ds["gauge_name" if "gauge_name" in ds.variables else "gauge"].values)
    if raw.dtype.kind == "S" or raw.dtype == object:
        raw = np.array([v.decode() if isinstance(v, bytes) else str(v) for v in raw.ravel()])
    return raw.astype(str)


def _align(eta_ds: xr.Dataset, prof: xr.Dataset | None) -> tuple[NDArray[np.float64], int]:
    """Sample times shared by both files (a crashed run may leave one record more in one)."""
    t = time_seconds(eta_ds)
    if prof is None:
        return t, t.size
    tp = time_seconds(prof)
    n = min(t.size, tp.size)
    if prof.sizes["gauge"] != eta_ds.sizes["gauge"] or not np.allclose(t[:n], tp[:n], rtol=0, atol=1e-9):
        raise AnalysisError("the eta and profile files do not belong together (gauges or times differ)")
    return t[:n], n


def _estimation_range(
    t: NDArray[np.float64], t_start: float | None, t_end: float | None
) -> NDArray[np.bool_]:
    lo = t[0] + (t[-1] - t[0]) / 3 if t_start is None else t_start
    hi = t[-1] if t_end is None else t_end
    return (t >= lo) & (t <= hi)


def analyze(
    eta_ds: xr.Dataset,
    profiles_ds: xr.Dataset | None = None,
    *,
    period: float | None = None,
    n_periods: int | None = None,
    t_start: float | None = None,
    t_end: float | None = None,
    config: AnalysisConfig | None = None,
    period_source: str | None = None,
    bathymetry: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None,
) -> xr.Dataset:
    """Wave, mean-flow and turbulence statistics per gauge over a window of whole periods.

    Parameters
    ----------
    eta_ds
        The ``timeSeries`` gauge file (``eta(time, gauge)``), opened with xarray (times
        decoded or not).
    profiles_ds
        The ``timeSeriesProfile`` file (``u, w, vorticity (time, gauge, z)``); without it only
        the free-surface quantities are computed.
    period
        Wave period T [s]; default: estimated from the zero up-crossings of all gauges.
    n_periods, t_start, t_end
        The window (see :func:`~pysph_driver.analysis.resolve_window`); default: the last
        ``config.default_n_periods`` full periods after a start-up of ``config.spinup_periods``.
    config
        :class:`AnalysisConfig` (phase bins, wet-fraction thresholds, ...).
    period_source
        Text for the ``analysis_period_source`` attribute (default ``"given"`` or ``"estimated"``).
    bathymetry
        The bed along the flume, ``(x, z_b)`` [m] (:func:`run_bathymetry`), stored as
        ``bed_profile(bed_x)`` for the figures; ``None``: not stored.

    Returns
    -------
    xarray.Dataset
        Dimensions ``gauge``, ``z``, ``phase``; every variable carries CF ``units`` and
        ``long_name``; NaN where undefined (dry gauge, level out of the water). Global
        attributes: those of ``eta_ds`` plus ``analysis_*`` (window, period, bins).

    Raises
    ------
    AnalysisError
        (a ``ValueError``) for a window shorter than one period, limits outside the record,
        mismatched files, or a period that cannot be estimated.
    """
    cfg = config or AnalysisConfig()
    t, n = _align(eta_ds, profiles_ds)
    eta = np.asarray(eta_ds["eta"].transpose("time", "gauge").values, dtype=np.float64)[:n]
    if period is None:
        sel = _estimation_range(t, t_start, t_end)
        period = estimate_period(t[sel], eta[sel])
        source = period_source or "estimated (median zero-upcrossing period of all gauges)"
    else:
        source = period_source or "given"
    win = resolve_window(
        t, float(period), n_periods=n_periods, t_start=t_start, t_end=t_end, config=cfg, period_source=source
    )
    m = win.mask(t)
    tw, ew = t[m], eta[m]
    if tw.size < 4:
        raise AnalysisError(f"the analysis window holds only {tw.size} samples")
    T, nb = win.period, cfg.n_phase_bins
    x = _gauge_values(eta_ds, "x")
    bed = _gauge_values(eta_ds, "bed_elevation")
    depth = _gauge_values(eta_ds, "still_water_depth")
    swl = bed + depth

    setup, wet = mean_level(ew, min_wet_fraction=cfg.min_wet_fraction)
    stats = wave_statistics(tw, ew, level=setup)
    dry = ~np.isfinite(setup)
    pa = phase_average(tw, ew, T, t0=win.t_start, n_bins=nb, min_fraction=cfg.phase_min_wet_fraction)
    eta_phase = pa.mean
    crest, trough = eta_phase.max(axis=0), eta_phase.min(axis=0)
    c, tau = celerity(x, eta_phase, T, span=cfg.celerity_span)
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = np.where(depth > 0, c / np.sqrt(cfg.g * np.abs(depth)), np.nan)

    G, P = ("gauge",), ("phase", "gauge")
    nan_if_dry = {k: np.where(dry, np.nan, v) for k, v in stats._asdict().items() if k != "n_waves"}
    data: dict[str, xr.Variable] = {
        "gauge_name": _var(G, _names(eta_ds), "gauge_name"),
        "bed_elevation": _var(G, bed, "bed_elevation"),
        "still_water_depth": _var(G, depth, "still_water_depth"),
        "setup": _var(G, setup, "setup"),
        "wet_fraction": _var(G, wet, "wet_fraction"),
        **{k: _var(G, v, k) for k, v in nan_if_dry.items()},
        "n_waves": _var(G, stats.n_waves.astype(np.int32), "n_waves"),
        "H_phase": _var(G, crest - trough, "H_phase"),
        "eta_crest": _var(G, crest, "eta_crest"),
        "eta_trough": _var(G, trough, "eta_trough"),
        "z_trough": _var(G, swl + trough, "z_trough"),
        "crest_phase": _var(G, crest_phase(eta_phase), "crest_phase"),
        "crest_arrival": _var(G, tau, "crest_arrival"),
        "celerity": _var(G, c, "celerity"),
        "celerity_ratio": _var(G, ratio, "celerity_ratio"),
        "eta_phase": _var(P, eta_phase, "eta_phase"),
    }
    coords: dict[str, xr.Variable] = {
        "x": _var(G, x, "x"),
        "phase": _var(("phase",), pa.phase, "phase"),
        "time": xr.Variable(
            (), 0.5 * (win.t_start + win.t_end), {**VARIABLES["time"], "units": cf.TIME_UNITS}
        ),
    }
    if profiles_ds is not None:
        data.update(_profile_variables(profiles_ds, m, n, tw, win, cfg, swl + trough, swl + crest, bed))
        coords["z"] = _var(("z",), np.asarray(profiles_ds["z"].values, dtype=np.float64), "z")
    if bathymetry is not None:
        coords["bed_x"] = _var(("bed_x",), np.asarray(bathymetry[0], dtype=np.float64), "bed_x")
        data["bed_profile"] = _var(("bed_x",), np.asarray(bathymetry[1], dtype=np.float64), "bed_profile")
    ds = xr.Dataset(data, coords=coords)
    ds.attrs = _global_attributes(eta_ds.attrs, win, cfg)
    settled, text = start_up(dict(eta_ds.attrs), win, float(t[0]), cfg)
    ds.attrs["analysis_settled_start"] = np.int32(settled)
    ds.attrs["analysis_start_up"] = text
    if not settled and win.t_start - float(t[0]) < cfg.spinup_periods * win.period:
        warnings.warn(f"analysis: {text}", SphdriveWarning, stacklevel=2)
    return ds


def _profile_variables(
    prof: xr.Dataset,
    m: NDArray[np.bool_],
    n: int,
    tw: NDArray[np.float64],
    win: Window,
    cfg: AnalysisConfig,
    z_trough: NDArray[np.float64],
    z_crest: NDArray[np.float64],
    bed: NDArray[np.float64],
) -> dict[str, xr.Variable]:
    def field(name: str) -> NDArray[np.float64]:
        return np.asarray(prof[name].transpose("time", "gauge", "z").values[:n][m], dtype=np.float64)

    z = np.asarray(prof["z"].values, dtype=np.float64)
    u, w, vort = field("u"), field("w"), field("vorticity")
    pm = cfg.profile_min_wet_fraction
    u_mean, wet = time_mean_profile(u, min_wet_fraction=pm)
    w_mean = time_mean_profile(w, min_wet_fraction=pm)[0]
    vort_mean = time_mean_profile(vort, min_wet_fraction=pm)[0]
    turb = turbulence(
        tw,
        u,
        w,
        win.period,
        t0=win.t_start,
        n_bins=cfg.n_phase_bins,
        min_wet_fraction=pm,
        phase_min_fraction=cfg.phase_min_wet_fraction,
    )
    ud = phase_average(
        tw,
        depth_averaged_velocity(u, z),
        win.period,
        t0=win.t_start,
        n_bins=cfg.n_phase_bins,
        min_fraction=cfg.phase_min_wet_fraction,
    ).mean
    U = undertow(u_mean, z, z_trough)
    G, GZ, PG, PGZ = ("gauge",), ("gauge", "z"), ("phase", "gauge"), ("phase", "gauge", "z")
    return {
        "u_depth_phase": _var(PG, ud, "u_depth_phase"),
        "u_phase": _var(PGZ, turb.u_phase, "u_phase"),
        "w_phase": _var(PGZ, turb.w_phase, "w_phase"),
        "u_mean": _var(GZ, u_mean, "u_mean"),
        "w_mean": _var(GZ, w_mean, "w_mean"),
        "vorticity_mean": _var(GZ, vort_mean, "vorticity_mean"),
        "profile_wet_fraction": _var(GZ, wet, "profile_wet_fraction"),
        "u_var": _var(GZ, turb.u_var, "u_var"),
        "w_var": _var(GZ, turb.w_var, "w_var"),
        "tke": _var(GZ, turb.tke, "tke"),
        "reynolds_stress": _var(GZ, turb.reynolds_stress, "reynolds_stress"),
        "undertow": _var(G, U, "undertow"),
        "undertow_flux": _var(G, U * (z_trough - bed), "undertow_flux"),
        "mass_transport": _var(G, mass_transport(u, z, z_trough), "mass_transport"),
        "mass_transport_velocity": _var(
            G, mass_transport_velocity(u_mean, z, z_trough, z_crest), "mass_transport_velocity"
        ),
    }


def _global_attributes(source: dict[str, Any], win: Window, cfg: AnalysisConfig) -> dict[str, Any]:
    attrs = {k: v for k, v in source.items() if k not in ("featureType", "title", "history")}
    stamp = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    history = str(source.get("history", "")).strip()
    line = f"{stamp}: surf-zone analysis by sphdrive {__version__} (pysph_driver.analysis.analyze)"
    attrs.update(
        {
            "Conventions": cf.CONVENTIONS,
            "title": "sphdrive surf-zone analysis of SPH gauge records",
            "history": f"{history}\n{line}" if history else line,
            "comment": (
                "Velocities positive shoreward (+x) and upward; time means over the window "
                "[analysis_t_start, analysis_t_end) of analysis_n_periods whole wave periods."
            ),
            "analysis_t_start": np.float64(win.t_start),
            "analysis_t_end": np.float64(win.t_end),
            "analysis_period": np.float64(win.period),
            "analysis_n_periods": np.int32(win.n_periods),
            "analysis_period_source": win.period_source,
            "analysis_n_phase_bins": np.int32(cfg.n_phase_bins),
            "analysis_gravity": np.float64(cfg.g),
            "analysis_min_wet_fraction": np.float64(cfg.min_wet_fraction),
            "analysis_profile_min_wet_fraction": np.float64(cfg.profile_min_wet_fraction),
        }
    )
    attrs.setdefault("institution", cf.INSTITUTION)
    attrs.setdefault("references", cf.REFERENCES)
    return attrs


def _require_gauge_file(path: Path) -> Path:
    """``path`` if it is a surface-elevation gauge file; else a clear `InputPathError`/`AnalysisError`."""
    if path.is_dir():
        hint = f"; give its gauge file: {path / 'gauges.nc'}" if (path / "gauges.nc").is_file() else ""
        raise InputPathError(f"{path} is a directory, not a gauge file (gauges.nc){hint}")
    if not path.exists():
        raise InputPathError(f"{path}: no such gauge file")
    try:
        with xr.open_dataset(path, decode_times=False) as ds:
            feature = str(ds.attrs.get("featureType", ""))
            has_eta = "eta" in ds.variables
    except (OSError, ValueError) as exc:
        raise AnalysisError(f"{path} is not a NetCDF gauge file ({type(exc).__name__})") from None
    if not has_eta:
        if feature == "timeSeriesProfile":
            raise AnalysisError(
                f"{path} is a profiles file; give the surface-elevation gauge file "
                "(gauges.nc): its _profiles.nc companion is read with it"
            )
        raise AnalysisError(f"{path} has no surface elevation 'eta': not a sphdrive gauge file")
    return path


def profiles_path_for(gauges_nc: str | os.PathLike[str]) -> Path:
    """The profile companion of a gauge file: ``<stem>_profiles.nc`` next to it."""
    p = Path(gauges_nc)
    return p.with_name(f"{p.stem}_profiles{p.suffix or '.nc'}")


def wavemaker_period(directory: str | os.PathLike[str]) -> float | None:
    """The paddle period of a one-frequency ``wavemaker`` file in ``directory`` (else ``None``)."""
    path = Path(directory) / "wavemaker"
    if not path.is_file():
        return None
    from ..legacy import read_wavemaker

    try:
        wm = read_wavemaker(path)
    except (OSError, ValueError):
        return None
    if wm.iopt_wavemaker != 1 or wm.Nfreq != 1 or not wm.components[0].Period > 0:
        return None
    return float(wm.components[0].Period)


def run_bathymetry(
    directory: str | os.PathLike[str],
) -> tuple[NDArray[np.float64], NDArray[np.float64]] | None:
    """The bed along the flume from the run's initial particles (INDAT with IPART, else PART_0001).

    ``None`` when ``directory`` holds no readable INDAT and particle file (e.g. a gauge file
    moved away from its run): the figures then mark the bed at the gauges only.
    """
    from ..gauges.bed import bed_profile
    from ..legacy import read_indat, read_particle_file

    d = Path(directory)
    try:
        indat = read_indat(d / "INDAT")
        for name in ("IPART", "PART_0001"):
            if (d / name).is_file():
                ps = read_particle_file(d / name, indat.nb, indat.nbf, n_particles=indat.np)
                x, z = bed_profile(ps, float(indat.dx), float(indat.h))
                return (x, z) if x.size > 1 else None
    except (OSError, ValueError):
        return None
    return None


def analyze_files(
    gauges_nc: str | os.PathLike[str],
    out_nc: str | os.PathLike[str] | None = None,
    *,
    csv_path: str | os.PathLike[str] | None = None,
    period: float | None = None,
    n_periods: int | None = None,
    t_start: float | None = None,
    t_end: float | None = None,
    config: AnalysisConfig | None = None,
) -> xr.Dataset:
    """Analyse a gauge file and its ``<stem>_profiles.nc`` companion (if present).

    Without ``period`` the paddle period of a one-frequency paddle is used, from the gauge
    file's ``paddle_period`` attribute (or a ``wavemaker`` file next to a gauge file that has
    none), else the period is estimated from the record. With ``out_nc`` the
    result is written (:func:`write_analysis`) together with a CSV summary (``csv_path``,
    default ``out_nc`` with suffix ``.csv``).

    Returns
    -------
    xarray.Dataset
        The analysis (loaded into memory; the input files are closed).
    """
    from .output import write_analysis

    gauges_nc = _require_gauge_file(Path(gauges_nc))
    prof_path = profiles_path_for(gauges_nc)
    source = None
    with xr.open_dataset(gauges_nc, decode_times=False) as eta_ds:
        if period is None and (period := cf.paddle_period(eta_ds.attrs)) is not None:
            source = "gauge file (paddle_period of the wavemaker)"
        if period is None and (period := wavemaker_period(gauges_nc.parent)) is not None:
            source = "wavemaker file (paddle period)"  # a gauge file of an earlier sphdrive
        prof = xr.open_dataset(prof_path, decode_times=False) if prof_path.is_file() else None
        try:
            ds = analyze(
                eta_ds,
                prof,
                period=period,
                n_periods=n_periods,
                t_start=t_start,
                t_end=t_end,
                config=config,
                period_source=source,
                bathymetry=run_bathymetry(gauges_nc.parent),
            ).load()
        finally:
            if prof is not None:
                prof.close()
    if out_nc is not None:
        out_nc = Path(out_nc)
        write_analysis(ds, out_nc, Path(csv_path) if csv_path is not None else out_nc.with_suffix(".csv"))
    return ds
