"""Fluid particles of the fill regions, with object clearances, densities and masses (§4.2, §6.3)."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import NDArray

from ..casefile.model import Fill
from .fill import fill_candidates, fill_top, partner_points
from .lattice import hydrostatic, single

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


def in_box(
    x: NDArray[np.float64], z: NDArray[np.float64], f: Fill, z_below: float = 0.0
) -> NDArray[np.bool_]:
    """Points inside the closed rectangle of a fill region (its bottom lowered by ``z_below``)."""
    return (x >= f.x_min) & (x <= f.x_max) & (z >= f.z_min - z_below) & (z <= f.z_max)


def boundary_state(
    x: NDArray[np.float64],
    z: NDArray[np.float64],
    *,
    last_fill: Fill | None,
    correct: bool,
    dz: float,
    h_swl: float,
    b: float,
    legacy_precision: bool,
    lattice: int = 1,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Boundary densities and pressures: ``rho0, 0``, or hydrostatic inside the last fill (§4.2).

    With the BCC lattice the box reaches ``dz/2`` below ``ZZmin``: the original's BCC beach
    inputs (``beach_bcc_dx025_a``, ``_b``: ZZmin = dz = 0.025 m) correct the bed particles from
    z = 0.0125 m up, the SC ones (Case3, Case4) from ZZmin.
    """
    rho = np.full(len(x), 1000.0)
    p = np.zeros(len(x))
    if correct and last_fill is not None:
        inside = in_box(x, z, last_fill, 0.5 * dz if lattice == 2 else 0.0)
        rho[inside], p[inside] = hydrostatic(
            z[inside], fill_top(last_fill, dz, h_swl), b, legacy_precision, boundary=True
        )
    return rho, p


def masses(
    rho: NDArray[np.float64], factor: NDArray[np.float64] | float, dx: float, dz: float, legacy: bool
) -> NDArray[np.float64]:
    """``factor * rho * dx * dz``, rounded to single precision as in SPHysicsgen2D."""
    return single(factor * rho * dx * dz, legacy)
