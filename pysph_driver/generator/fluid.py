"""Fluid particles of the fill regions, with object clearances, densities and masses
(docs/spec/formats.md §IPART, docs/spec/generator.md §beach)."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import NDArray

from ..casefile.model import Fill
from .fill import fill_candidates, fill_top, partner_points
from .lattice import hydrostatic, nint, single

KeepMask = Callable[[NDArray[np.float64], NDArray[np.float64]], NDArray[np.bool_]]
"""``keep(x, z) -> mask``: which candidate fluid points an object leaves alone."""


def fluid_region(
    f: Fill,
    *,
    dx: float,
    dz: float,
    h_swl: float,
    beta_deg: float,
    lattice: int,
    ibc: int,
    b: float,
    keeps: Sequence[KeepMask],
    legacy_precision: bool,
    partner_keeps: Sequence[KeepMask] = (),
    x_wall: float = math.inf,
) -> tuple[NDArray[np.float64], ...]:
    """Points of one fill region outside every object, with hydrostatic ``rho`` and ``p``.

    ``partner_keeps`` (a paddle) test a BCC point at its SC partner (:func:`.fill.partner_points`);
    ``x_wall``: the BEACH's right wall (:class:`.fill.FillLattice`).

    Returns
    -------
    x, z, rho, p : arrays, in SPHysics order
    """
    x, z, sub = fill_candidates(f, dx, dz, h_swl, beta_deg, lattice, ibc, x_wall)
    mask = np.ones(len(x), dtype=bool)
    for keep in keeps:
        mask &= keep(x, z)
    if partner_keeps:
        xp, zp = partner_points(x, z, sub, dx, dz)
        for keep in partner_keeps:
            mask &= keep(xp, zp)
    x, z = x[mask], z[mask]
    rho, p = hydrostatic(z, fill_top(f, dz, h_swl), b, legacy_precision)
    return x, z, rho, p


def in_box(x: NDArray[np.float64], z: NDArray[np.float64], f: Fill) -> NDArray[np.bool_]:
    """Points inside the closed rectangle of a fill region."""
    return (x >= f.x_min) & (x <= f.x_max) & (z >= f.z_min) & (z <= f.z_max)


def in_water_box(
    x: NDArray[np.float64], z: NDArray[np.float64], f: Fill, dx: float, dz: float, h_swl: float
) -> NDArray[np.bool_]:
    """Boundary particles that get hydrostatic densities: at a column
    ``nint(XXmin/dx) <= nint(x/dx) <= nint(XXmax/dx)`` and a row ``nint(z/dz) >= nint(ZZmin/dz)``
    of the last fill, and not above its water, ``z <= Zt``.

    Case7's last fill ends at XXmax = 9.915 (dx = 0.02) and the original corrects its bed
    particle at x = 9.92 (IPART row 509), the same column.

    The original's inputs fix these bounds: Case3 (ZZmin = 0.025, dz = 0.01) corrects the bed
    from z = 0.02519 but not at 0.02444, Case4 (ZZmin = dz = 0.05) already at 0.049999997, the
    BCC beaches (ZZmin = dz = 0.025) from 0.0131 but not at 0.0122; none above Zt (Case4's
    right wall and wedge above the 3 m water keep rho0).
    """
    row = np.sign(z / dz) * np.floor(np.abs(z / dz) + 0.5)  # Fortran nint
    col = np.sign(x / dx) * np.floor(np.abs(x / dx) + 0.5)
    in_x = (col >= nint(f.x_min / dx)) & (col <= nint(f.x_max / dx))
    return in_x & (row >= nint(f.z_min / dz)) & (z <= fill_top(f, dz, h_swl))


def boundary_state(
    x: NDArray[np.float64],
    z: NDArray[np.float64],
    *,
    last_fill: Fill | None,
    correct: bool,
    dx: float,
    dz: float,
    h_swl: float,
    b: float,
    legacy_precision: bool,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Boundary densities and pressures: ``rho0, 0``, or hydrostatic inside the last fill
    (docs/spec/formats.md §IPART,
    bounds in :func:`in_water_box`)."""
    rho = np.full(len(x), 1000.0)
    p = np.zeros(len(x))
    if correct and last_fill is not None:
        inside = in_water_box(x, z, last_fill, dx, dz, h_swl)
        rho[inside], p[inside] = hydrostatic(
            z[inside], fill_top(last_fill, dz, h_swl), b, legacy_precision, boundary=True
        )
    return rho, p


def masses(
    rho: NDArray[np.float64], factor: NDArray[np.float64] | float, dx: float, dz: float, legacy: bool
) -> NDArray[np.float64]:
    """``factor * rho * dx * dz``, rounded to single precision as in SPHysicsgen2D."""
    return single(factor * rho * dx * dz, legacy)
