"""sphdrive: 2-D SPH for near-shore wave breaking (SPHysics-compatible).

The public API: case files in, legacy SPHysics files and NetCDF out. The pipeline's stages are
the subpackages (``casefile``, ``check``, ``generator``, ``legacy``, ``solver``, ``run``,
``gauges``, ``netcdf``, ``paraview``, ``analysis``, ``plots``); the names below are their
everyday entry points, imported on first use (``import pysph_driver`` loads neither the
compiled kernel nor xarray). `open_gauges` opens a run's gauge files with xarray (time in float
seconds, gauges indexed by name).
"""

from __future__ import annotations

from importlib.metadata import version as _dist_version
from typing import TYPE_CHECKING

from ._lazy import lazy_exports

__version__ = _dist_version("sphdrive")
"""The installed version; written only in meson.build's ``project()`` (pyproject.toml's
version is dynamic: meson-python takes it from there)."""

if TYPE_CHECKING:
    from .analysis import analyze_files
    from .casefile import parse_case_file
    from .check import check_case_file
    from .errors import SphdriveError
    from .generator import generate_all
    from .netcdf import open_gauges
    from .particles import ParticleSet
    from .plots import plot_all
    from .run import RunControls, convert_run, generate_case_directory, resume_run, run_case, solve_directory
    from .solver import Solver, SolverConfig

_PUBLIC = {
    # the pipeline, case file to figures
    "parse_case_file": ".casefile",
    "check_case_file": ".check",
    "generate_all": ".generator",
    "generate_case_directory": ".run",
    "run_case": ".run",
    "solve_directory": ".run",
    "resume_run": ".run",
    "RunControls": ".run",
    "convert_run": ".run",
    "open_gauges": ".netcdf",
    "analyze_files": ".analysis",
    "plot_all": ".plots",
    # the solver and its data
    "Solver": ".solver",
    "SolverConfig": ".solver",
    "ParticleSet": ".particles",
    # errors (every class is in pysph_driver.errors)
    "SphdriveError": ".errors",
}
__all__ = [
    "ParticleSet",
    "RunControls",
    "Solver",
    "SolverConfig",
    "SphdriveError",
    "__version__",
    "analyze_files",
    "check_case_file",
    "convert_run",
    "generate_all",
    "generate_case_directory",
    "open_gauges",
    "parse_case_file",
    "plot_all",
    "resume_run",
    "run_case",
    "solve_directory",
]
__getattr__, __dir__ = lazy_exports(__name__, _PUBLIC)
