"""Time-averaged profile figures: velocity vectors (Fig. 6), u and vorticity profiles (Fig. 7), turbulence."""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.ticker import FuncFormatter, MaxNLocator

from ._common import (
    FIG6_GAUGES,
    GAUGE_LABEL,
    Formats,
    MissingDataError,
    bathymetry,
    gauge_names,
    legend,
    load,
    new_figure,
    save,
    select,
    share_limits,
)

__all__ = ["plot_mean_profiles", "plot_mean_velocity_vectors", "plot_turbulence_profiles"]

PathLike = str | os.PathLike[str]


def _need(ds: xr.Dataset, *names: str) -> None:
    missing = [n for n in names if n not in ds]
    if missing:
        raise MissingDataError(f"the analysis lacks {', '.join(missing)}; analyse with the profile file")


def plot_mean_velocity_vectors(
    analysis: xr.Dataset | PathLike,
    stem: PathLike,
    *,
    gauges: Iterable[str | int] | None = None,
    min_wet_fraction: float = 0.2,
    formats: Formats = ("png", "pdf"),
) -> list[Path]:
    """Time-averaged velocity vectors (u_mean, w_mean) at each level of chosen gauges (the paper's Fig. 6).

    The bed, the still-water level, the mean water level and the phase-averaged trough level are
    drawn along the gauges. Levels in the water for less than ``min_wet_fraction`` of the
    window (near the crests, where the wet-conditional mean is noisy) are left out.
    """
    ds = load(analysis)
    _need(ds, "u_mean", "w_mean", "z")
    idx = sorted(select(ds, gauges, FIG6_GAUGES, 12), key=lambda i: float(ds["x"].values[i]))
    x = ds["x"].values[idx]
    z = ds["z"].values
    u = ds["u_mean"].values[idx]
    w = ds["w_mean"].values[idx]
    fig = new_figure(10.0, 4.5)
    ax = fig.subplots()
    X = np.broadcast_to(x[:, None], u.shape)
    Z = np.broadcast_to(z[None, :], u.shape)
    ok = np.isfinite(u) & np.isfinite(w)
    if "profile_wet_fraction" in ds:
        ok &= ds["profile_wet_fraction"].values[idx] >= min_wet_fraction
    umax = float(np.nanmax(np.hypot(u, w)[ok])) if ok.any() else 1.0
    ref = float(f"{max(umax, 1e-6):.1g}")
    dx = float(np.median(np.diff(np.unique(x)))) if np.unique(x).size > 1 else 0.2
    q = ax.quiver(
        X[ok],
        Z[ok],
        u[ok],
        w[ok],
        color=np.where(u[ok] < 0, "tab:blue", "tab:red"),
        angles="xy",
        scale_units="xy",
        scale=ref / (0.9 * dx),
        width=0.0025,
    )
    ax.quiverkey(q, 0.88, 1.03, ref, f"{ref:g} m/s", labelpos="E", coordinates="axes")
    bed = ds["bed_elevation"].values[idx]
    swl = float(np.nanmedian(bed + ds["still_water_depth"].values[idx]))
    lo = float(np.nanmin(bed)) - 0.03
    margin = 0.6 * dx
    prof = bathymetry(ds)
    if prof is not None:
        bx, bz = prof
        near = (bx >= x.min() - margin) & (bx <= x.max() + margin)
        ax.fill_between(bx[near], lo, bz[near], color="tan", alpha=0.6, lw=0, label="bed")
        lo = min(lo, float(bz[near].min()) - 0.01) if near.any() else lo
    else:
        ax.plot(x, bed, "s", color="saddlebrown", ms=3, label="bed at the gauges")
    ax.axhline(swl, color="0.4", lw=0.8, label="still-water level")
    ax.plot(
        x,
        swl + ds["setup"].values[idx],
        "o--",
        ms=2.5,
        color="tab:green",
        lw=1,
        label="mean water level (at the gauges)",
    )
    if "z_trough" in ds:
        ax.plot(
            x, ds["z_trough"].values[idx], "o:", ms=2.5, color="k", lw=1, label="trough level (at the gauges)"
        )
    names = gauge_names(ds)
    for xi, i in zip(x, idx, strict=True):
        ax.annotate(
            names[i],
            (xi, lo),
            fontsize=6,
            ha="center",
            va="bottom",
            rotation=90,
            textcoords="offset points",
            xytext=(0, 2),
            gid=GAUGE_LABEL,
        )
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")
    ax.set_title("Time-averaged velocity (red shoreward, blue seaward)", fontsize=10, loc="left")
    legend(ax, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.set_xlim(x.min() - margin, x.max() + margin)
    ax.set_ylim(lo, None)
    ax.grid(alpha=0.3)
    return save(fig, stem, formats)


def _compact(value: float, _pos: int | None = None) -> str:
    """A tick label of two significant digits and no offset text (narrow panels side by side)."""
    return f"{value:.2g}".replace("-", "\u2212")


def _profile_row(
    ds: xr.Dataset,
    idx: list[int],
    left: tuple[str, str, str, str],
    right: tuple[str, str, str, str],
    title: str,
) -> Figure:
    """One panel per gauge on common scales: ``left`` on the bottom x axis, ``right`` on a top x axis.

    ``left`` and ``right`` are (variable, style, colour, axis label with units). The horizontal
    lines are the mean water level (dashed), the trough level (dotted) and the bed (brown).
    """
    z = ds["z"].values
    names = gauge_names(ds)
    fig = new_figure(max(1.45 * len(idx), 5.0), 5.0)
    axes = list(np.atleast_1d(fig.subplots(1, len(idx), sharex=True, sharey=True, squeeze=False)).ravel())
    tops: list[Axes] = []
    for k, (ax, i) in enumerate(zip(axes, idx, strict=True)):
        var, style, color, label = left
        ax.plot(ds[var].values[i], z, style, color=color, ms=2.5, lw=0.8, label=label.split(" [")[0])
        ax.axvline(0.0, color="0.7", lw=0.6)
        ax.tick_params(axis="x", labelsize=6, colors=color)
        ax.xaxis.set_major_locator(MaxNLocator(4, symmetric=True, prune="both"))
        ax.xaxis.set_major_formatter(FuncFormatter(_compact))  # no offset text to overprint
        ax.set_xlabel(label, fontsize=7, color=color)
        top = ax.twiny()
        if tops:
            top.sharex(tops[0])
        tops.append(top)
        var2, style2, color2, label2 = right
        top.plot(ds[var2].values[i], z, style2, color=color2, ms=2.5, lw=0.8, label=label2.split(" [")[0])
        top.tick_params(axis="x", labelsize=6, colors=color2)
        top.xaxis.set_major_locator(MaxNLocator(4, symmetric=True, prune="both"))
        top.xaxis.set_major_formatter(FuncFormatter(_compact))  # no offset text to overprint
        top.set_xlabel(label2, fontsize=7, color=color2)
        swl = float(ds["bed_elevation"].values[i] + ds["still_water_depth"].values[i])
        ax.axhline(
            swl + float(ds["setup"].values[i]), color="tab:green", ls="--", lw=0.7, label="mean water level"
        )
        if "z_trough" in ds:
            ax.axhline(float(ds["z_trough"].values[i]), color="k", ls=":", lw=0.7, label="trough level")
        ax.axhline(float(ds["bed_elevation"].values[i]), color="saddlebrown", lw=2, label="bed")
        ax.set_title(names[i], fontsize=8)
        if k == 0:
            ax.set_ylabel("z [m]")
        else:
            ax.yaxis.set_tick_params(labelleft=False)
    share_limits(tops, "x")
    legend(fig, *tops, *axes, loc="outside lower center", ncol=5, fontsize=7)
    fig.suptitle(title, fontsize=10)
    return fig


def _ylim(ds: xr.Dataset, idx: list[int], var: str) -> tuple[float, float]:
    z = ds["z"].values
    wet = np.isfinite(ds[var].values[idx]).any(axis=0)
    lo = float(np.min(ds["bed_elevation"].values[idx]))
    hi = float(z[wet].max()) if wet.any() else float(z.max())
    return lo - 0.01, hi + 0.02


def plot_mean_profiles(
    analysis: xr.Dataset | PathLike,
    stem: PathLike,
    *,
    gauges: Iterable[str | int] | None = None,
    formats: Formats = ("png", "pdf"),
) -> list[Path]:
    """Time-averaged horizontal velocity (blue circles) and vorticity (magenta squares) profiles
    at chosen gauges (the paper's Fig. 7); dashed: mean water level, dotted: trough level."""
    ds = load(analysis)
    _need(ds, "u_mean", "vorticity_mean", "z")
    idx = sorted(select(ds, gauges, FIG6_GAUGES, 12), key=lambda i: float(ds["x"].values[i]))
    fig = _profile_row(
        ds,
        idx,
        ("u_mean", "o-", "tab:blue", "mean u [m/s]"),
        ("vorticity_mean", "s-", "m", "mean vorticity [1/s]"),
        "Time-averaged horizontal velocity (bottom axes) and vorticity (top axes)",
    )
    fig.axes[0].set_ylim(*_ylim(ds, idx, "u_mean"))
    return save(fig, stem, formats)


def plot_turbulence_profiles(
    analysis: xr.Dataset | PathLike,
    stem: PathLike,
    *,
    gauges: Iterable[str | int] | None = None,
    formats: Formats = ("png", "pdf"),
) -> list[Path]:
    """Turbulent kinetic energy k (bottom axes) and Reynolds stress u'w' (top axes) profiles."""
    ds = load(analysis)
    _need(ds, "tke", "reynolds_stress", "z")
    idx = sorted(select(ds, gauges, FIG6_GAUGES, 12), key=lambda i: float(ds["x"].values[i]))
    fig = _profile_row(
        ds,
        idx,
        ("tke", "o-", "tab:orange", "k [m²/s²]"),
        ("reynolds_stress", "s-", "tab:purple", "u'w' [m²/s²]"),
        "Turbulence about the phase average: k (bottom axes) and u'w' (top axes)",
    )
    fig.axes[0].set_ylim(*_ylim(ds, idx, "tke"))
    return save(fig, stem, formats)
