"""sphdrive: 2-D SPH for near-shore wave breaking (SPHysics-compatible).

The public API: case files in, legacy SPHysics files and NetCDF out.
`open_gauges` opens a run's gauge files with xarray (time in float seconds,
gauges indexed by name).
"""

from __future__ import annotations

from importlib.metadata import version as _dist_version
from typing import Any

__version__ = _dist_version("sphdrive")
"""The installed version; written only in meson.build's ``project()`` (pyproject.toml's
version is dynamic: meson-python takes it from there)."""

__all__ = ["__version__", "open_gauges"]


def __getattr__(name: str) -> Any:  # xarray is imported only when open_gauges is asked for
    if name == "open_gauges":
        from .netcdf.datasets import open_gauges

        return open_gauges
    raise AttributeError(f"module 'pysph_driver' has no attribute {name!r}")
