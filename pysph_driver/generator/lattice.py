"""Fortran rounding helpers and float32 emulation used by the generator.

SPHYSICSgen2D computes positions in double precision but densities, pressures
and masses in default (single-precision) REAL (docs/spec/generator.md §layout);
:func:`hydrostatic` reproduces that so generated rows match a legacy IPART.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from ..constants import G

"""Gravity [m/s^2] (fixed in SPHysics)."""
RHO0 = 1000.0
"""Reference density [kg/m^3] (fixed in SPHysics)."""
GAMMA = 7.0
"""Tait exponent (fixed in SPHysics)."""


def nint(value: float) -> int:
    """Fortran ``nint``: round half away from zero."""
    return int(math.floor(abs(value) + 0.5)) * (1 if value >= 0 else -1)


def fint(value: float) -> int:
    """Fortran ``int``: truncate towards zero."""
    return int(value)


def tait_b(coef: float, h_swl: float) -> float:
    """Tait coefficient ``B = coef^2 rho0 g h_SWL / gamma`` [Pa]."""
    return coef**2 * RHO0 * G * h_swl / GAMMA


def hydrostatic(
    z: NDArray[np.float64],
    z_top: float | NDArray[np.float64],
    b: float,
    legacy_precision: bool = True,
    boundary: bool = False,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Initial density and pressure under a free surface at ``z_top`` (docs/spec/formats.md §IPART).

    ``rho = rho0 (1 + rho0 g (Zt - z) / B)^(1/gamma)``, ``p = B ((rho/rho0)^gamma - 1)``.

    Parameters
    ----------
    z
        Particle heights [m].
    z_top
        Free-surface height Zt [m], one for all or one per particle.
    b
        Tait coefficient B [Pa].
    legacy_precision
        Round rho to float32 and compute p in float32, as SPHYSICSgen2D does.
    boundary
        Boundary particles (``correct_p_boundaries``): the power is taken in float32
        arithmetic (numpy's float32 ``**``), which matches the Case3 IPART boundary
        rows better (207 of 209 pressures to the printed digit) than the fluid's
        correctly rounded power does.
    """
    rho = RHO0 * (1.0 + RHO0 * G * (z_top - np.asarray(z, dtype=np.float64)) / b) ** (1.0 / GAMMA)
    if not legacy_precision:
        return rho, b * ((rho / RHO0) ** GAMMA - 1.0)
    r32 = rho.astype(np.float32)
    ratio = r32 / np.float32(RHO0)
    # powf is correctly rounded in glibc: evaluate in double, round once (numpy's float32 ** is not).
    power = ratio**7 if boundary else (ratio.astype(np.float64) ** GAMMA).astype(np.float32)
    p32 = np.float32(b) * (power - np.float32(1.0))
    return r32.astype(np.float64), p32.astype(np.float64)


def single(values: NDArray[np.float64] | float, legacy_precision: bool = True) -> NDArray[np.float64]:
    """Round to float32 (and back) when emulating the legacy precision."""
    arr = np.asarray(values, dtype=np.float64)
    return arr.astype(np.float32).astype(np.float64) if legacy_precision else arr


def tan_deg(deg: float) -> float:
    """``tan`` of an angle in degrees as SPHysicsgen2D computes it: in single precision.

    The slope of the beach (and of a box floor) is a default REAL; reproducing
    its rounding keeps the bed heights equal to a legacy IPART to the printed digit.
    """
    rad = np.float32(np.float32(deg) * np.float32(math.pi) / np.float32(180.0))
    return float(np.float32(math.tan(float(rad))))
