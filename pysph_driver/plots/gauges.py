"""Free-surface figures: H and set-up vs x (Fig. 2), phase-averaged eta (Fig. 3) and depth-averaged
velocity (Fig. 5), and gauge time series."""

from __future__ import annotations

import math
import os
from collections.abc import Iterable
from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from ..analysis.window import time_seconds
from ._common import (
    FIG3_GAUGES,
    GAUGE_LABEL,
    Formats,
    MissingDataError,
    bathymetry,
    gauge_names,
    legend,
    load,
    n_periods_text,
    new_figure,
    save,
    select,
)

__all__ = ["plot_gauge_timeseries", "plot_height_setup", "plot_phase_eta", "plot_phase_velocity"]

PathLike = str | os.PathLike[str]


def _window_text(ds: xr.Dataset) -> str:
    a = ds.attrs
    try:
        return (
            f"T = {float(a['analysis_period']):.3g} s, {n_periods_text(int(a['analysis_n_periods']))}, "
            f"t = {float(a['analysis_t_start']):.4g}-{float(a['analysis_t_end']):.4g} s"
        )
    except (KeyError, TypeError, ValueError):
        return ""


def _draw_bed(ax: Axes, ds: xr.Dataset, order: np.ndarray) -> None:
    """The bed from the bathymetry (``bed_profile``), the still-water level, the gauges marked on the bed.

    Without a bathymetry in the analysis only the bed under each gauge is marked (no line
    joins them: the bed between gauges is unknown to the analysis).
    """
    x = ds["x"].values[order]
    bed = ds["bed_elevation"].values[order]
    swl = float(np.nanmedian(bed + ds["still_water_depth"].values[order]))
    prof = bathymetry(ds)
    if prof is not None:
        bx, bz = prof
        ax.fill_between(
            bx,
            float(bz.min()) - 0.05 * max(float(np.ptp(bz)), 0.1),
            bz,
            color="tan",
            alpha=0.7,
            lw=0,
            label="bed",
        )
        ax.plot(bx, bz, color="saddlebrown", lw=0.8)
        ax.plot(x, bed, "|", color="k", ms=6, label="gauges")
    else:
        ax.plot(x, bed, "s", color="saddlebrown", ms=3, label="bed at the gauges")
    ax.axhline(swl, color="tab:blue", lw=1, label="still-water level")
    names = np.asarray(gauge_names(ds))[order]
    for xi, zi, name in zip(x, bed, names, strict=True):
        ax.annotate(
            name,
            (xi, zi),
            fontsize=6,
            textcoords="offset points",
            xytext=(0, 4),
            ha="center",
            va="bottom",
            rotation=90,
            gid=GAUGE_LABEL,
        )


def plot_height_setup(
    analysis: xr.Dataset | PathLike, stem: PathLike, *, formats: Formats = ("png", "pdf")
) -> list[Path]:
    """Wave height and mean water level against x, over the bed profile (the paper's Fig. 2).

    The bed is the run's bathymetry (``bed_profile`` of the analysis); gauge names that would
    overprint a neighbour's are left out.
    """
    ds = load(analysis)
    order = np.argsort(ds["x"].values, kind="stable")
    x = ds["x"].values[order]
    fig = new_figure(8.0, 7.5)
    ax_h, ax_s, ax_b = fig.subplots(3, 1, sharex=True, height_ratios=[3, 2, 1.6])
    for var, style, label in (
        ("H_mean", "o-", "mean H (zero up-crossing)"),
        ("H_rms", "s--", "rms H"),
        ("H_phase", "^:", "H of the phase average"),
    ):
        if var in ds:
            ax_h.plot(x, ds[var].values[order], style, ms=4, label=label)
    ax_h.set_ylabel("wave height H [m]")
    legend(ax_h, fontsize=8)
    window = _window_text(ds)
    ax_h.set_title("Wave height and set-up along the flume" + (f"\n{window}" if window else ""), fontsize=10)
    ax_s.axhline(0.0, color="0.6", lw=0.8)
    ax_s.plot(
        x,
        1e3 * ds["setup"].values[order],
        "o-",
        color="tab:red",
        ms=4,
        label="mean water level above still water",
    )
    ax_s.set_ylabel("set-up [mm]")
    legend(ax_s, fontsize=8)
    _draw_bed(ax_b, ds, order)
    ax_b.set_xlabel("x [m]")
    ax_b.set_ylabel("z [m]")
    legend(ax_b, fontsize=7, loc="lower right")
    for ax in (ax_h, ax_s, ax_b):
        ax.grid(alpha=0.3)
    return save(fig, stem, formats)


def _phase_panels(
    ds: xr.Dataset,
    var: str,
    ylabel: str,
    title: str,
    idx: list[int],
    extra: dict[int, tuple[np.ndarray, np.ndarray]] | None = None,
) -> Figure:
    """One panel per gauge, on one common y scale: the phase average over two cycles (and ``extra``)."""
    n = len(idx)
    ncol = 2 if n > 1 else 1
    nrow = math.ceil(n / ncol)
    fig = new_figure(4.2 * ncol, 2.8 * nrow + 0.8)
    axes = np.atleast_1d(fig.subplots(nrow, ncol, sharex=True, sharey=True, squeeze=False)).ravel()
    names = gauge_names(ds)
    phase = ds["phase"].values
    two = np.concatenate([phase, phase + 1.0])
    for ax, i in zip(axes, idx, strict=False):
        y = ds[var].values[:, i]
        ax.plot(two, np.concatenate([y, y]), "--", color="tab:red", lw=1.6, label="phase average (2 cycles)")
        if extra and i in extra:
            ph, val = extra[i]
            ax.plot(ph, val, color="k", lw=0.8, label="record, last period of the window")
        ax.axhline(0.0, color="0.6", lw=0.6)
        ax.set_title(f"{names[i]}  x = {float(ds['x'].values[i]):.2f} m", fontsize=9)
        ax.grid(alpha=0.3)
    for ax in axes[len(idx) :]:
        ax.set_visible(False)
    for r in range(nrow):
        axes[r * ncol].set_ylabel(ylabel)
    for k, ax in enumerate(axes[: len(idx)]):
        if k + ncol >= len(idx):  # the lowest visible panel of its column
            ax.set_xlabel("phase t/T [-]")
            ax.xaxis.set_tick_params(labelbottom=True)
    legend(axes[0], fontsize=7)
    window = _window_text(ds)
    fig.suptitle(title + (f"\n{window}" if window else ""), fontsize=10)
    return fig


def _last_period(
    eta_ds: xr.Dataset, ds: xr.Dataset, idx: list[int]
) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """Instantaneous eta over the last period of the window, against phase, for each gauge."""
    try:
        T = float(ds.attrs["analysis_period"])
        t0, t1 = float(ds.attrs["analysis_t_start"]), float(ds.attrs["analysis_t_end"])
    except (KeyError, TypeError, ValueError):
        return {}
    t = time_seconds(eta_ds)
    m = (t >= t1 - T - 1e-9) & (t < t1 + 1e-9)
    eta = eta_ds["eta"].transpose("time", "gauge").values
    ph = (t[m] - t0) / T - (round((t1 - t0) / T) - 1)
    return {i: (ph, eta[m, i]) for i in idx}


def plot_phase_eta(
    analysis: xr.Dataset | PathLike,
    stem: PathLike,
    *,
    gauges: Iterable[str | int] | None = None,
    eta: xr.Dataset | PathLike | None = None,
    formats: Formats = ("png", "pdf"),
) -> list[Path]:
    """Phase-averaged free surface at chosen gauges, two periods shown (the paper's Fig. 3).

    With ``eta`` (the gauge file) the instantaneous record of the window's last period is drawn too.
    """
    ds = load(analysis)
    idx = select(ds, gauges, FIG3_GAUGES, 4)
    extra = _last_period(load(eta), ds, idx) if eta is not None else None
    fig = _phase_panels(ds, "eta_phase", r"$\eta$ [m]", "Phase-averaged free-surface elevation", idx, extra)
    return save(fig, stem, formats)


def plot_phase_velocity(
    analysis: xr.Dataset | PathLike,
    stem: PathLike,
    *,
    gauges: Iterable[str | int] | None = None,
    formats: Formats = ("png", "pdf"),
) -> list[Path]:
    """Phase-averaged depth-averaged horizontal velocity at chosen gauges (the paper's Fig. 5)."""
    ds = load(analysis)
    if "u_depth_phase" not in ds:
        raise MissingDataError(
            "the analysis has no velocity profiles (u_depth_phase); analyse with the profile file"
        )
    idx = select(ds, gauges, FIG3_GAUGES, 4)
    fig = _phase_panels(ds, "u_depth_phase", "U [m/s]", "Phase-averaged depth-averaged velocity", idx)
    return save(fig, stem, formats)


def plot_gauge_timeseries(
    eta: xr.Dataset | PathLike,
    stem: PathLike,
    *,
    gauges: Iterable[str | int] | None = None,
    window: tuple[float, float] | None = None,
    formats: Formats = ("png", "pdf"),
) -> list[Path]:
    """Free-surface time series at chosen gauges (default: up to 6 spread along x), window shaded."""
    ds = load(eta)
    idx = select(ds, gauges, (), 6)
    t = time_seconds(ds)
    e = ds["eta"].transpose("time", "gauge").values
    names = gauge_names(ds)
    fig = new_figure(9.0, 1.5 * len(idx) + 1.0)
    axes = np.atleast_1d(fig.subplots(len(idx), 1, sharex=True, sharey=True, squeeze=False)).ravel()
    for ax, i in zip(axes, idx, strict=True):
        ax.plot(t, e[:, i], lw=0.8, color="tab:blue")
        if window is not None:
            ax.axvspan(*window, color="tab:orange", alpha=0.15, lw=0)
        ax.axhline(0.0, color="0.6", lw=0.6)
        ax.set_ylabel(r"$\eta$ [m]", fontsize=8)
        ax.set_title(f"{names[i]}  x = {float(ds['x'].values[i]):.2f} m", fontsize=8, loc="left")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("t [s]")
    fig.suptitle(
        "Free-surface elevation at the gauges" + (" (shaded: analysis window)" if window is not None else ""),
        fontsize=10,
    )
    return save(fig, stem, formats)
