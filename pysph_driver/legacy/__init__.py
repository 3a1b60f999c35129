"""Readers and writers of the legacy SPHysics 2-D files (docs/spec/formats.md §inputs,
docs/spec/formats.md §outputs).

Pure Python/numpy; every reader raises :class:`~pysph_driver.errors.LegacyFormatError`
(file, 1-based row, what is wrong) for malformed input, every writer replaces its
file atomically.
"""

from __future__ import annotations

from .fortran_format import format_e, format_es, parse_fortran_float, parse_fortran_int
from .indat import INDAT_FIELDS, Indat, format_indat, read_indat, write_indat
from .normals import Normals, read_normals, write_normals
from .objects import (
    FloatingBodies,
    FloatingBody,
    Gate,
    Matlabin,
    Obstacle,
    RectObstacle,
    TsunamiLandslide,
    WaveComponent,
    Wavemaker,
    read_floating_bodies,
    read_gate,
    read_matlabin,
    read_obstacle,
    read_tsunami_landslide,
    read_wavemaker,
    write_floating_bodies,
    write_gate,
    write_matlabin,
    write_obstacle,
    write_tsunami_landslide,
    write_wavemaker,
)
from .particles_io import format_particle_table, read_particle_file, read_particle_table, write_particle_file
from .run_dir import RunDirectory, find_part_files, read_run_directory
from .text_outputs import (
    DtLog,
    EnergyLog,
    Restart,
    read_dt,
    read_energy,
    read_restart,
    read_vort,
    write_dt,
    write_energy,
    write_restart,
    write_vort,
)

__all__ = [
    "INDAT_FIELDS",
    "DtLog",
    "EnergyLog",
    "FloatingBodies",
    "FloatingBody",
    "Gate",
    "Indat",
    "Matlabin",
    "Normals",
    "Obstacle",
    "RectObstacle",
    "Restart",
    "RunDirectory",
    "TsunamiLandslide",
    "WaveComponent",
    "Wavemaker",
    "find_part_files",
    "format_e",
    "format_es",
    "format_indat",
    "format_particle_table",
    "parse_fortran_float",
    "parse_fortran_int",
    "read_dt",
    "read_energy",
    "read_floating_bodies",
    "read_gate",
    "read_indat",
    "read_matlabin",
    "read_normals",
    "read_obstacle",
    "read_particle_file",
    "read_particle_table",
    "read_restart",
    "read_run_directory",
    "read_tsunami_landslide",
    "read_vort",
    "read_wavemaker",
    "write_dt",
    "write_energy",
    "write_floating_bodies",
    "write_gate",
    "write_indat",
    "write_matlabin",
    "write_normals",
    "write_obstacle",
    "write_particle_file",
    "write_restart",
    "write_tsunami_landslide",
    "write_vort",
    "write_wavemaker",
]
