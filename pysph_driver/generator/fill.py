"""Fluid particles of a fill rectangle (``fill_part``; docs/spec/generator.md §beach).

The lattice is anchored at ``x = XXmin`` and at ``z = k dz`` (k = 0, 1, ...);
``ZZmin`` does not move it. A lattice point is kept when

* ``z > 1.001 hk + 0.25 dz`` with ``hk = (x - nint(XXmin/dx) dx) tan(beta)`` (bed test),
* ``z < 1.001 Zt`` with ``Zt = min(nint(ZZmax/dz) dz, h_SWL)``,
* ``x > 0.999 XXmin`` and ``x < 0.999 XXmax + 0.5 dx``.

The BCC lattice adds ``(x + dx/2, z + dz/2)`` after each lattice point (order: x
columns outer, z inner, the BCC point after its SC point). BCC points pass the
same z and ``x > 0.999 XXmin`` tests, but must satisfy ``x < 0.999 XXmax``
(no ``+ dx/2`` slack: this is what the Case1 reference shows, 33 SC columns
and 32 BCC columns); with iBC = 2 they skip the bed test. A BCC point is kept
clear of a paddle by its SC partner's test (:func:`partner_points`): the
original's BCC beach inputs (``beach_bcc_dx025_a``, ``_b``) have no BCC column
between the paddle and the first SC column that passes ``x > x_paddle + dx/2``.

sphdrive's own rule (not the original's): no point on the BEACH's right wall,
``x < x_wall - 0.1 dx`` with ``x_wall = nint(vlx/dx) dx``. A fill that reaches
``XXmax = vlx`` above the bed's end otherwise puts fluid particles exactly on
wall particles; the original generates them (its overlap check misses them:
``beach_bcc_dx025_b`` has fluid 3933, 3934 on wall BPs 2, 3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..casefile.model import Fill
from ..options import BoundaryCondition, Lattice
from .lattice import nint, tan_deg


def fill_top(f: Fill, dz: float, h_swl: float) -> float:
    """Free-surface height Zt of a fill region: ``min(nint(ZZmax/dz) dz, h_SWL)``."""
    return min(nint(f.z_max / dz) * dz, h_swl)


@dataclass(frozen=True)
class FillLattice:
    """The candidate lattice of one fill region and its tests (module docstring).

    Column ``i`` lies at ``x = XXmin + i dx`` (BCC: ``+ dx/2``), row ``k`` at ``z = k dz``
    (BCC: ``+ dz/2``), ``0 <= i < ni``, ``0 <= k < nk``. The generator
    (:func:`fill_points`) and the particle-count estimate
    (:mod:`pysph_driver.generator.counting`) use these same expressions, so that the
    count matches the generated particles exactly.
    """

    fill: Fill
    dx: float
    dz: float
    z_top: float
    tanb: float
    n_ini: int
    x_hi: float
    ni: int
    nk: int
    lattice: int
    ibc: int
    x_wall: float = math.inf
    """x of a wall the fluid stays 0.1 dx short of (the BEACH's right wall)."""

    @classmethod
    def of(
        cls,
        f: Fill,
        dx: float,
        dz: float,
        h_swl: float,
        beta_deg: float,
        lattice: int,
        ibc: int,
        x_wall: float = math.inf,
    ) -> FillLattice:
        """The lattice of fill ``f`` (arguments as for :func:`fill_points`)."""
        z_top = fill_top(f, dz, h_swl)
        x_hi = 0.999 * f.x_max + 0.5 * dx
        ni = max(math.ceil((x_hi - f.x_min) / dx) + 1, 0)
        nk = max(math.ceil(1.001 * z_top / dz) + 2, 0)
        return cls(f, dx, dz, z_top, tan_deg(beta_deg), nint(f.x_min / dx), x_hi, ni, nk, lattice, ibc,
                   x_wall)  # fmt: skip

    @property
    def sublattices(self) -> tuple[int, ...]:
        """``(0,)`` for SC, ``(0, 1)`` for BCC (1: the points shifted by half a spacing)."""
        return (0, 1) if self.lattice == Lattice.BCC else (0,)

    def x(self, i: NDArray[np.float64], sub: int) -> NDArray[np.float64]:
        """x of columns ``i`` (float array) of sublattice ``sub``."""
        x0 = self.fill.x_min + i * self.dx
        return x0 + 0.5 * self.dx if sub else x0

    def z(self, k: NDArray[np.float64], sub: int) -> NDArray[np.float64]:
        """z of rows ``k`` (float array) of sublattice ``sub``."""
        z0 = k * self.dz
        return z0 + 0.5 * self.dz if sub else z0

    def column_ok(self, x: NDArray[np.float64], sub: int) -> NDArray[np.bool_]:
        """The x tests: ``x > 0.999 XXmin`` and ``x < 0.999 XXmax (+ dx/2 for SC)``."""
        limit = 0.999 * self.fill.x_max if sub else self.x_hi
        return (x > 0.999 * self.fill.x_min) & (x < limit) & (x < self.x_wall - 0.1 * self.dx)

    def top_ok(self, z: NDArray[np.float64]) -> NDArray[np.bool_]:
        """The free-surface test ``z < 1.001 Zt`` (true for the lower rows)."""
        return z < 1.001 * self.z_top

    def has_bed_test(self, sub: int) -> bool:
        """BCC points skip the bed test for iBC = 2."""
        return sub == 0 or self.ibc == BoundaryCondition.REPULSIVE

    def bed_ok(self, x: NDArray[np.float64], z: NDArray[np.float64]) -> NDArray[np.bool_]:
        """The bed test ``z > 1.001 hk + 0.25 dz`` (true for the upper rows)."""
        return z > 1.001 * (x - self.n_ini * self.dx) * self.tanb + 0.25 * self.dz

    def keep(self, x: NDArray[np.float64], z: NDArray[np.float64], sub: int) -> NDArray[np.bool_]:
        """All tests of a candidate point of sublattice ``sub``."""
        ok = self.top_ok(z) & self.column_ok(x, sub)
        if self.has_bed_test(sub):
            ok &= self.bed_ok(x, z)
        return ok


def partner_points(
    x: NDArray[np.float64], z: NDArray[np.float64], sub: NDArray[np.int8], dx: float, dz: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The SC partner ``(x - dx/2, z - dz/2)`` of each BCC point (``sub = 1``); SC points unchanged."""
    return x - 0.5 * dx * sub, z - 0.5 * dz * sub


def fill_points(
    f: Fill,
    dx: float,
    dz: float,
    h_swl: float,
    beta_deg: float,
    lattice: int,
    ibc: int,
    x_wall: float = math.inf,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Positions of the fluid particles of one fill region, in SPHysics order.

    Parameters
    ----------
    f
        The fill rectangle.
    dx, dz
        Particle spacing [m].
    h_swl
        Maximum depth; the fill is cut there.
    beta_deg
        Bed slope used by the bed test [deg].
    lattice
        1 SC, 2 BCC.
    ibc
        Boundary type (BCC points skip the bed test for iBC = 2).
    x_wall
        x of the BEACH's right wall (points stay 0.1 dx short of it).

    Returns
    -------
    x, z : arrays
    """
    x, z, _ = fill_candidates(f, dx, dz, h_swl, beta_deg, lattice, ibc, x_wall)
    return x, z


def fill_candidates(
    f: Fill,
    dx: float,
    dz: float,
    h_swl: float,
    beta_deg: float,
    lattice: int,
    ibc: int,
    x_wall: float = math.inf,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.int8]]:
    """As :func:`fill_points`, with the sublattice of each point (0 SC, 1 BCC)."""
    lat = FillLattice.of(f, dx, dz, h_swl, beta_deg, lattice, ibc, x_wall)
    shape = (lat.ni, lat.nk)
    i = np.arange(lat.ni, dtype=np.float64)[:, None]
    k = np.arange(lat.nk, dtype=np.float64)[None, :]
    xs, zs, masks, subs = [], [], [], []
    for sub in lat.sublattices:
        x = np.broadcast_to(lat.x(i, sub), shape)
        z = np.broadcast_to(lat.z(k, sub), shape)
        xs.append(x)
        zs.append(z)
        masks.append(lat.keep(x, z, sub))
        subs.append(np.full(shape, sub, dtype=np.int8))
    x = np.stack(xs, axis=-1).ravel()
    z = np.stack(zs, axis=-1).ravel()
    m = np.stack(masks, axis=-1).ravel()
    s = np.stack(subs, axis=-1).ravel()
    return x[m], z[m], s[m]
