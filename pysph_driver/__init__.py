"""sphdrive: 2-D SPH for near-shore wave breaking (SPHysics-compatible).

The public API: case files in, legacy SPHysics files and NetCDF out.
"""

from __future__ import annotations

__version__ = "0.1.0"

__all__ = ["__version__"]
