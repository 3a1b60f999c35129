"""The CF NetCDF files of a run: their metadata, the gauge writer, and opening them with xarray.

:mod:`.cf` declares the CF metadata of every NetCDF file sphdrive writes (the one table),
:mod:`.gauge_writer` writes ``gauges.nc`` and ``gauges_profiles.nc`` record by record
(`GaugeRecorder`), :mod:`.datasets` opens them with xarray (`open_gauges`: time in float
seconds, gauges indexed by name). The names below are imported on first use: reading the
metadata table does not import netCDF4 or xarray.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .._lazy import lazy_exports

if TYPE_CHECKING:
    from .datasets import open_gauges
    from .gauge_writer import GaugeRecorder, metadata_from

_PUBLIC = {"GaugeRecorder": ".gauge_writer", "metadata_from": ".gauge_writer", "open_gauges": ".datasets"}
__all__ = ["GaugeRecorder", "metadata_from", "open_gauges"]
__getattr__, __dir__ = lazy_exports(__name__, _PUBLIC)
