"""Shared helpers of the figure modules: figures without pyplot, saving, gauge selection."""

from __future__ import annotations

import os
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.collections import Collection
from matplotlib.figure import Figure
from matplotlib.legend import Legend
from matplotlib.lines import Line2D
from matplotlib.text import Text

from ..analysis.window import AnalysisError
from ..errors import InputPathError

__all__ = [
    "GAUGE_LABEL",
    "MissingDataError",
    "FIG3_GAUGES",
    "FIG6_GAUGES",
    "Formats",
    "bathymetry",
    "gauge_names",
    "legend",
    "load",
    "n_periods_text",
    "new_figure",
    "save",
    "select",
    "share_limits",
    "thin_labels",
]

Formats = Sequence[str]
FIG3_GAUGES = ("G08", "G10", "G21", "G23")
"""Gauges of the paper's Figs. 3 and 5: incipient breaking (8, 10) and inner surf zone (21, 23)."""
FIG6_GAUGES = ("G08", "G10", "G11", "G12", "G13", "G14", "G15", "G17", "G18", "G19", "G21", "G23")
"""Gauges of the paper's Figs. 6 and 7."""
GAUGE_LABEL = "gauge-label"
"""``gid`` of the gauge-name labels that :func:`save` thins out where they would overprint."""


class MissingDataError(AnalysisError, KeyError):
    """A gauge name or an analysis variable a figure needs is not in the data (exit code 7 in the CLI)."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


def new_figure(width: float = 8.0, height: float = 5.0) -> Figure:
    """A figure on matplotlib's Agg canvas (no pyplot, no GUI backend, thread-safe)."""
    return Figure(figsize=(width, height), layout="constrained")


def save(fig: Figure, stem: str | os.PathLike[str], formats: Formats = ("png", "pdf")) -> list[Path]:
    """Save ``fig`` as ``<stem>.<fmt>`` for each format; returns the paths."""
    stem = Path(stem)
    stem.parent.mkdir(parents=True, exist_ok=True)
    thin_labels(fig)
    paths = []
    for fmt in formats:
        path = stem.with_name(f"{stem.name}.{fmt.lstrip('.')}")
        fig.savefig(path, dpi=150)
        paths.append(path)
    return paths


def load(obj: xr.Dataset | str | os.PathLike[str], *, decode_times: bool = False) -> xr.Dataset:
    """A dataset as given, or read from a file into memory (the file is closed)."""
    if isinstance(obj, xr.Dataset):
        return obj
    path = Path(obj)
    if path.is_dir():
        raise InputPathError(f"{path} is a directory, not a NetCDF file")
    if not path.exists():
        raise InputPathError(f"{path}: no such file")
    try:
        with xr.open_dataset(path, decode_times=decode_times) as ds:
            return ds.load()
    except (OSError, ValueError) as exc:
        raise AnalysisError(f"{path} is not a readable NetCDF file ({type(exc).__name__})") from None


def gauge_names(ds: xr.Dataset) -> list[str]:
    """Gauge names as text (``G01``, ...; ``gauge <i>`` where the file has none)."""
    # gauge files name the gauges in the ``gauge`` coordinate, analyses (and older gauge files) in gauge_name
    key = "gauge_name" if "gauge_name" in ds.variables else "gauge" if "gauge" in ds.variables else None
    if key is None:
        return [f"gauge {i}" for i in range(ds.sizes["gauge"])]
    return [v.decode() if isinstance(v, bytes) else str(v) for v in np.asarray(ds[key].values)]


def select(
    ds: xr.Dataset, gauges: Iterable[str | int] | None, default: Sequence[str], n_max: int
) -> list[int]:
    """Indices of the chosen gauges: names or indices; default the paper's, else spread along x.

    Raises :class:`MissingDataError` (a ``KeyError``) for a name not in the file.
    """
    names = gauge_names(ds)
    if gauges is not None:
        out = []
        for g in gauges:
            if isinstance(g, (int, np.integer)):
                out.append(int(g))
            elif g in names:
                out.append(names.index(g))
            else:
                raise MissingDataError(f"no gauge {g!r} in the file (gauges: {', '.join(names)})")
        return out
    if default and all(d in names for d in default):
        return [names.index(d) for d in default]
    order = np.argsort(np.asarray(ds["x"].values), kind="stable")
    if order.size <= n_max:
        return [int(i) for i in order]
    return [int(order[i]) for i in np.linspace(0, order.size - 1, n_max).round().astype(int)]


def n_periods_text(n: int) -> str:
    """``"1 period"``, ``"10 periods"``."""
    return f"{n} period" if n == 1 else f"{n} periods"


def bathymetry(ds: xr.Dataset) -> tuple[np.ndarray, np.ndarray] | None:
    """The bed along the flume ``(x, z_b)`` stored by the analysis (``bed_profile``), else ``None``."""
    if "bed_profile" not in ds or "bed_x" not in ds.coords:
        return None
    x = np.asarray(ds["bed_x"].values, dtype=np.float64)
    z = np.asarray(ds["bed_profile"].values, dtype=np.float64)
    ok = np.isfinite(z)
    return (x[ok], z[ok]) if ok.sum() > 1 else None


def _drawn(artist: Artist) -> bool:
    """Whether an artist shows anything: a line with a finite point where it has markers, else with
    two consecutive finite points (a segment; a lone point between gaps draws nothing); a
    collection with a path or an offset."""
    if not artist.get_visible():
        return False
    if isinstance(artist, Line2D):
        x = np.asarray(artist.get_xdata(), dtype=np.float64)
        y = np.asarray(artist.get_ydata(), dtype=np.float64)
        ok = np.isfinite(x) & np.isfinite(y)
        if artist.get_marker() not in (None, "None", "none", "", " "):
            return bool(ok.any())
        return bool((ok[1:] & ok[:-1]).any()) and artist.get_linestyle() not in ("None", "none", "", " ")
    if isinstance(artist, Collection):
        paths = artist.get_paths()
        if paths:
            return any(np.asarray(p.vertices).size for p in paths)
        offsets = np.asarray(artist.get_offsets())
        return bool(offsets.size and np.isfinite(offsets).all(axis=-1).any())
    return True


def legend(ax: Axes | Figure, *more: Axes, **kwargs: Any) -> Legend | None:
    """A legend of the labelled artists that show something (none if there are none).

    ``legend(ax)`` puts it on ``ax``; ``legend(fig, ax1, ax2, ...)`` collects the artists of
    the axes given into one figure legend.
    """
    sources = list(more) if isinstance(ax, Figure) else [ax]
    keep: dict[str, Artist] = {}
    for a in sources:
        for h, lab in zip(*a.get_legend_handles_labels(), strict=True):
            if _drawn(h) and lab not in keep:
                keep[lab] = h
    if not keep:
        return None
    return ax.legend(list(keep.values()), list(keep.keys()), **kwargs)


def share_limits(axes: Sequence[Axes], axis: str = "y") -> None:
    """Give ``axes`` one common data range on ``axis`` ("x" or "y"): the union of their own."""
    if not axes:
        return
    lims = np.array([ax.get_ylim() if axis == "y" else ax.get_xlim() for ax in axes])
    lo, hi = float(lims.min()), float(lims.max())
    for ax in axes:
        if axis == "y":
            ax.set_ylim(lo, hi)
        else:
            ax.set_xlim(lo, hi)


def thin_labels(fig: Figure, pad: float = 2.0) -> None:
    """Hide the gauge labels (``gid`` :data:`GAUGE_LABEL`) that would overprint an earlier one.

    Labels are kept from left to right; one is hidden when its box (grown by ``pad`` pixels)
    meets a kept label's box.
    """
    labels = [t for t in fig.findobj(Text) if t.get_gid() == GAUGE_LABEL and t.get_visible()]
    if not labels:
        return
    fig.draw_without_rendering()
    boxes = [(t, t.get_window_extent().expanded(1.0, 1.0).padded(pad)) for t in labels]
    boxes.sort(key=lambda tb: tb[1].x0)
    kept: list = []
    for text, box in boxes:
        if any(box.overlaps(k) for k in kept):
            text.set_visible(False)
        else:
            kept.append(box)
