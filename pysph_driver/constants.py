"""Physical constants, defined once for the package, the validation scripts and the benchmarks."""

from __future__ import annotations

__all__ = ["G"]

G = 9.81
"""Acceleration of gravity [m/s^2], SPHysics' value (the Fortran default ``sph_config%g``)."""
