"""Shared helpers of the figure modules: figures without pyplot, saving, gauge selection."""

from __future__ import annotations

import os
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from ..analysis.window import AnalysisError
from ..errors import InputPathError

__all__ = [
    "MissingDataError",
    "FIG3_GAUGES",
    "FIG6_GAUGES",
    "Formats",
    "gauge_names",
    "load",
    "new_figure",
    "save",
    "select",
]

Formats = Sequence[str]
FIG3_GAUGES = ("G08", "G10", "G21", "G23")
"""Gauges of the paper's Figs. 3 and 5: incipient breaking (8, 10) and inner surf zone (21, 23)."""
FIG6_GAUGES = ("G08", "G10", "G11", "G12", "G13", "G14", "G15", "G17", "G18", "G19", "G21", "G23")
"""Gauges of the paper's Figs. 6 and 7."""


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
