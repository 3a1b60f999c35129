"""Eulerian gauges from SPH particles: definitions, bed, free surface and profiles.

The same :class:`GaugeSampler` serves in-situ sampling during a run and
``sphdrive convert`` of PART files (design guide §6).
"""

from __future__ import annotations

from .bed import bed_elevation
from .definitions import Gauge, GaugeFileError, read_gauges, write_gauges
from .sampler import PROFILE_FIELDS, GaugeSampler, SamplerParams, surface_offset
from .still_water import filled_water_level, still_water_sampler

__all__ = [
    "PROFILE_FIELDS",
    "Gauge",
    "GaugeFileError",
    "GaugeSampler",
    "SamplerParams",
    "bed_elevation",
    "filled_water_level",
    "read_gauges",
    "still_water_sampler",
    "surface_offset",
    "write_gauges",
]
