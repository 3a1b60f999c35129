"""Opening sphdrive's gauge files with xarray the way a user expects.

``xarray.open_dataset("gauges.nc")`` already gives the gauge names as the
``gauge`` index (``ds.eta.sel(gauge="G01")``); CF requires the time coordinate
to be "seconds since <date>", so plain xarray decodes it to datetimes from a
nominal epoch. `open_gauges` opens either file (``gauges.nc`` or
``gauges_profiles.nc``) with the time as float seconds of simulated time.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import xarray as xr

from ..errors import InputPathError

__all__ = ["open_gauges"]


def open_gauges(path: str | os.PathLike[str]) -> xr.Dataset:
    """A sphdrive gauge file, loaded into memory: time in float seconds, gauges indexed by name.

    Parameters
    ----------
    path
        ``gauges.nc`` (``eta(time, gauge)``) or ``gauges_profiles.nc``
        (``u, w, p, vorticity (time, gauge, z)``), from a run or ``sphdrive convert``.

    Returns
    -------
    xarray.Dataset
        ``time`` in seconds since the start of the simulation (float64; the first record is
        the initial state at t = 0, the last one the final state, whose ``output`` is
        ``EPART``), ``gauge`` the gauge names. The file is closed on return.

    Examples
    --------
    >>> ds = open_gauges("runs/SF2005/gauges.nc")  # doctest: +SKIP
    >>> ds.eta.sel(gauge="G10").plot()  # doctest: +SKIP
    """
    path = Path(path)
    if not path.is_file():
        raise InputPathError(f"{path}: no such gauge file" if not path.exists() else f"{path} is not a file")
    with xr.open_dataset(path, decode_times=False) as ds:
        ds = ds.load()
    if "gauge_name" in ds.variables and "gauge" not in ds.variables:  # a file of an earlier sphdrive
        attrs = dict(ds.gauge_name.attrs)
        names = [v.decode() if isinstance(v, bytes) else str(v) for v in np.asarray(ds.gauge_name.values)]
        ds = ds.drop_vars("gauge_name").assign_coords(gauge=("gauge", names, attrs))
    if "output" in ds.variables:
        ds = ds.set_coords("output")
    ds["time"] = ds["time"].astype(np.float64)  # the file's CF units ("seconds since ...") stay as attrs
    return ds
