"""Particles of a BEACH's solitary wave (``i_wave = 1``; docs/spec/generator.md §solitary-wave).

The wave is a column of water over ``XXmin <= x <= XXmax`` from ``ZZmin`` up to the local
surface ``D + eta(x)``, with the first-order (Boussinesq) profile

    eta(x) = A sech^2((x - x0) / l),   l = sqrt(4 D^3 / (3 A))

(Dean & Dalrymple 1991, Eq. 4.87; Synolakis 1987, Eq. 2), the long-wave velocity
``u = eta sqrt(g / D)`` uniform over the depth and ``w = 0`` (the original's choice, the
linear long-wave relation), and hydrostatic densities below the local surface. It is added
after the fills; the fills must leave its region free (the generator's overlap check
reports a particle on top of another otherwise). Rows lie at ``ZZmin + k dz``, columns at
``XXmin + i dx``; a point is kept up to the surface, above the bed (the fill's bed test,
``z > 1.001 bed(x) + 0.25 dz``) and short of the right wall; BCC adds the point
``(+dx/2, +dz/2)`` under the same tests. Columns outer, rows inner, the BCC point after its
SC point.

The original (SPHYSICSgen2D v2.2) builds something else, reproduced under
``sphysics_compat`` (docs/spec/compat.md §defects): its row loop ends at ``nint(h/dz)`` with
the smoothing length ``h`` still 0, so it makes the rows ``nint(ZZmin/dz) .. 0`` only (one
row at ``ZZmin`` when ``ZZmin`` is about 0); its length scale is ``sqrt(3 D^3 / (4 A))``;
columns ``i = nint(XXmin/dx) .. nint(XXmax/dx)`` are placed at ``XXmin + (i - i0) dx`` but
``eta`` is evaluated at ``i dx``; every point gets a partner at ``(+dx/2, +dz/2)`` whatever
the lattice, kept if ``x <= 1.01 XXmax`` and ``z <= 1.01 ZZmax`` of the last fill; there is
no bed test (the Case3 variant of the reference put its 102 particles under the sloping
bed). The partner takes the velocity and density of its point (the reference does not
record the partner's state; stated here as sphdrive's reading).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial

import numpy as np
from numpy.typing import NDArray

from ..casefile.model import BeachGeometry, SolitaryWave
from ..constants import G
from ..options import Lattice
from .beach import bed_height, right_wall
from .counting import true_rows
from .lattice import hydrostatic, nint

_EPS = 1e-9
"""Relative slack of the column and surface tests (a point exactly on XXmax or on the surface is kept)."""


def length_scale(depth: float, amplitude: float, sphysics_compat: bool = False) -> float:
    """Length ``l`` of the sech^2 profile [m]: ``sqrt(4 D^3/(3 A))``; compat ``sqrt(3 D^3/(4 A))``."""
    if sphysics_compat:
        return math.sqrt(3.0 * depth**3 / (4.0 * amplitude))
    return math.sqrt(4.0 * depth**3 / (3.0 * amplitude))


def elevation(
    wave: SolitaryWave, x: NDArray[np.float64] | float, sphysics_compat: bool = False
) -> NDArray[np.float64]:
    """Surface elevation ``eta(x) = A sech^2((x - x0)/l)`` above the depth D [m]."""
    ell = length_scale(wave.depth, wave.amplitude, sphysics_compat)
    return wave.amplitude / np.cosh((np.asarray(x, dtype=np.float64) - wave.x0) / ell) ** 2


def wave_speed(wave: SolitaryWave) -> float:
    """First-order celerity ``c = sqrt(g (D + A))`` [m/s] (Dean & Dalrymple 1991, Eq. 4.88)."""
    return math.sqrt(G * (wave.depth + wave.amplitude))


@dataclass(frozen=True)
class WaveLattice:
    """Candidate columns and rows of the wave and the tests that keep a point (module docstring)."""

    wave: SolitaryWave
    g: BeachGeometry
    lattice: int

    @property
    def dx(self) -> float:
        """Column spacing [m]."""
        return self.g.dx

    @property
    def dz(self) -> float:
        """Row spacing [m]."""
        return self.g.dz

    @property
    def ni(self) -> int:
        """Number of candidate columns: ``XXmin + i dx <= XXmax``."""
        span = (self.wave.x_max - self.wave.x_min) / self.dx
        return max(math.floor(span * (1.0 + _EPS) + _EPS) + 1, 0)

    @property
    def nk(self) -> int:
        """Number of candidate rows: up to the highest surface ``D + A`` (and one more)."""
        top = self.wave.depth + abs(self.wave.amplitude)
        return max(math.ceil((top - self.wave.z_min) / self.dz) + 2, 0)

    @property
    def sublattices(self) -> tuple[int, ...]:
        """``(0,)`` for SC, ``(0, 1)`` for BCC (1: the points shifted by half a spacing)."""
        return (0, 1) if self.lattice == Lattice.BCC else (0,)

    def x(self, i: NDArray[np.float64], sub: int) -> NDArray[np.float64]:
        """x of columns ``i``."""
        return self.wave.x_min + (i + 0.5 * sub) * self.dx

    def z(self, k: NDArray[np.float64], sub: int) -> NDArray[np.float64]:
        """z of rows ``k``."""
        return self.wave.z_min + (k + 0.5 * sub) * self.dz

    def surface(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """Local free surface ``D + eta(x)`` [m]."""
        return self.wave.depth + elevation(self.wave, x)

    def column_ok(self, x: NDArray[np.float64]) -> NDArray[np.bool_]:
        """``x <= XXmax`` and short of the right wall."""
        return (x <= self.wave.x_max + _EPS * self.dx) & (x < right_wall(self.g) - 0.1 * self.dx)

    def top_ok(self, x: NDArray[np.float64], z: NDArray[np.float64]) -> NDArray[np.bool_]:
        """Below the local surface (true on the lower rows)."""
        return z <= self.surface(x) + _EPS * self.dz

    def bed_ok(self, x: NDArray[np.float64], z: NDArray[np.float64]) -> NDArray[np.bool_]:
        """Above the bed, as a fill's bed test (true on the upper rows)."""
        return z > 1.001 * bed_height(self.g, x) + 0.25 * self.dz

    def keep(self, x: NDArray[np.float64], z: NDArray[np.float64]) -> NDArray[np.bool_]:
        """Every test of a candidate point."""
        return self.column_ok(x) & self.top_ok(x, z) & self.bed_ok(x, z)


def _points(lat: WaveLattice) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    shape = (lat.ni, lat.nk)
    i = np.arange(lat.ni, dtype=np.float64)[:, None]
    k = np.arange(lat.nk, dtype=np.float64)[None, :]
    xs, zs, ms = [], [], []
    for sub in lat.sublattices:
        x = np.broadcast_to(lat.x(i, sub), shape)
        z = np.broadcast_to(lat.z(k, sub), shape)
        xs.append(x)
        zs.append(z)
        ms.append(lat.keep(x, z))
    m = np.stack(ms, axis=-1).ravel()
    return np.stack(xs, axis=-1).ravel()[m], np.stack(zs, axis=-1).ravel()[m]


def _compat_points(
    wave: SolitaryWave, g: BeachGeometry, zz_max: float
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """The original's points and the x at which each one's eta is taken (module docstring)."""
    dx, dz = g.dx, g.dz
    i0, k0 = nint(wave.x_min / dx), nint(wave.z_min / dz)
    cols = np.arange(i0, nint(wave.x_max / dx) + 1, dtype=np.float64)
    rows = np.arange(k0, 0 + 1, dtype=np.float64)  # nint(h/dz) with h = 0
    x = np.repeat(wave.x_min + (cols - i0) * dx, len(rows))
    x_eta = np.repeat(cols * dx, len(rows))
    z = np.tile(wave.z_min + (rows - k0) * dz, len(cols))
    xp, zp = x + 0.5 * dx, z + 0.5 * dz
    partner = (xp <= 1.01 * wave.x_max) & (zp <= 1.01 * zz_max)
    keep = np.stack([np.ones(len(x), bool), partner], axis=-1).ravel()
    both = lambda a, b: np.stack([a, b], axis=-1).ravel()[keep]  # noqa: E731
    return both(x, xp), both(z, zp), both(x_eta, x_eta)


def wave_particles(
    wave: SolitaryWave,
    g: BeachGeometry,
    *,
    lattice: int,
    b: float,
    zz_max: float,
    legacy_precision: bool,
    sphysics_compat: bool = False,
) -> tuple[NDArray[np.float64], ...]:
    """The wave's particles ``x, z, u, w, rho, p`` in generator order.

    Parameters
    ----------
    wave, g
        The wave and its BEACH.
    lattice
        1 SC, 2 BCC.
    b
        Tait coefficient B [Pa].
    zz_max
        ``ZZmax`` of the last fill (the original's partner test).
    legacy_precision
        Round densities and pressures as SPHYSICSgen2D does.
    sphysics_compat
        Build the original's (defective) wave instead (module docstring).
    """
    if sphysics_compat:
        x, z, x_eta = _compat_points(wave, g, zz_max)
    else:
        x, z = _points(WaveLattice(wave, g, lattice))
        x_eta = x
    eta = elevation(wave, x_eta, sphysics_compat)
    u = eta * math.sqrt(G / wave.depth)
    rho, p = hydrostatic(z, wave.depth + eta, b, legacy_precision)
    return x, z, u, np.zeros(len(x)), rho, p


def _row_test(
    lat: WaveLattice,
    test: Callable[[NDArray[np.float64], NDArray[np.float64]], NDArray[np.bool_]],
    sub: int,
    xs: NDArray[np.float64],
    k: NDArray[np.int64],
) -> NDArray[np.bool_]:
    return test(xs, lat.z(k.astype(np.float64), sub))


def count_wave(
    wave: SolitaryWave, g: BeachGeometry, lattice: int, zz_max: float, sphysics_compat: bool = False
) -> int:
    """Number of particles :func:`wave_particles` makes, counted column by column (no 2-D arrays)."""
    if sphysics_compat:
        ncol = max(nint(wave.x_max / g.dx) - nint(wave.x_min / g.dx) + 1, 0)
        nrow = max(0 - nint(wave.z_min / g.dz) + 1, 0)
        return len(_compat_points(wave, g, zz_max)[0]) if ncol * nrow < 10**7 else 2 * ncol * nrow
    lat = WaveLattice(wave, g, lattice)
    total = 0
    cols = np.arange(lat.ni, dtype=np.float64)
    for sub in lat.sublattices:
        x = lat.x(cols, sub)
        lo = np.zeros(lat.ni, np.int64)
        hi = np.where(lat.column_ok(x), lat.nk, 0).astype(np.int64)
        for test in (lat.top_ok, lat.bed_ok):
            t_lo, t_hi = true_rows(partial(_row_test, lat, test, sub), x, lat.nk)
            lo, hi = np.maximum(lo, t_lo), np.minimum(hi, t_hi)
        total += int(np.maximum(hi - lo, 0).sum())
    return total
