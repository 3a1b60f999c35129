"""BOX fluid that is not a fill: a set of particles (``initial = 1``) and a drop (``initial = 3``).

docs/spec/generator.md §other-inputs:

* particle set: the listed ``x, z, u, w``; ``rho = rho0``, ``p = 0``; the boundary
  densities are not corrected;
* drop of radius R about ``(Xc, Zc)``: cells ``i = nint((Xc - R)/dx) .. nint((Xc + R)/dx)``,
  ``k = nint((Zc - R)/dz) .. nint((Zc + R)/dz)`` (columns outer); the point
  ``((i + 1/2) dx, (k + 1/2) dz)`` is kept when its distance to the centre is at most R, and
  with BCC followed by ``((i + 1) dx, (k + 1) dz)`` without the radius test; velocity
  ``(u, w)``; densities hydrostatic under ``Zt = nint((Zc + R)/dz) dz``.

Masses ``vnorm_mass rho dx dz`` as for fills (the caller).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..casefile.model import Drop, ParticleList
from ..options import Lattice
from .lattice import RHO0, hydrostatic, nint

Arrays = tuple[NDArray[np.float64], ...]


def particle_set(plist: ParticleList) -> Arrays:
    """``x, z, u, w, rho, p`` of a particle set (``rho0`` and 0 Pa)."""
    table = np.asarray(plist.particles, dtype=np.float64).reshape(-1, 4)
    n = len(table)
    return table[:, 0], table[:, 1], table[:, 2], table[:, 3], np.full(n, RHO0), np.zeros(n)


def _cells(centre: float, radius: float, step: float) -> NDArray[np.float64]:
    return np.arange(nint((centre - radius) / step), nint((centre + radius) / step) + 1, dtype=np.float64)


def drop_points(
    d: Drop, dx: float, dz: float, lattice: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Positions of a drop's particles, in the generator's order (module docstring)."""
    i, k = _cells(d.x_centre, d.radius, dx), _cells(d.z_centre, d.radius, dz)
    ii, kk = np.meshgrid(i, k, indexing="ij")
    x, z = ((ii + 0.5) * dx).ravel(), ((kk + 0.5) * dz).ravel()
    inside = np.hypot(x - d.x_centre, z - d.z_centre) <= d.radius
    x, z = x[inside], z[inside]
    if lattice == Lattice.BCC:
        x = np.stack([x, x + 0.5 * dx], axis=1).ravel()
        z = np.stack([z, z + 0.5 * dz], axis=1).ravel()
    return x, z


def drop_particles(d: Drop, dx: float, dz: float, lattice: int, b: float, legacy_precision: bool) -> Arrays:
    """``x, z, u, w, rho, p`` of a drop."""
    x, z = drop_points(d, dx, dz, lattice)
    rho, p = hydrostatic(z, nint((d.z_centre + d.radius) / dz) * dz, b, legacy_precision)
    return x, z, np.full(len(x), d.u), np.full(len(x), d.w), rho, p
