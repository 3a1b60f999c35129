"""Fluid particles of a fill rectangle (``fill_part``; ``sphysics_reference.md`` §6.3).

The lattice is anchored at ``x = XXmin`` and at ``z = k dz`` (k = 0, 1, ...);
``ZZmin`` does not move it. A lattice point is kept when

* ``z > 1.001 hk + 0.25 dz`` with ``hk = (x - nint(XXmin/dx) dx) tan(beta)`` (bed test),
* ``z < 1.001 Zt`` with ``Zt = min(nint(ZZmax/dz) dz, h_SWL)``,
* ``x > 0.999 XXmin`` and ``x < 0.999 XXmax + 0.5 dx``.

The BCC lattice adds ``(x + dx/2, z + dz/2)`` after each lattice point (order: x
columns outer, z inner, the BCC point after its SC point). BCC points pass the
same z and ``x > 0.999 XXmin`` tests, but must satisfy ``x < 0.999 XXmax``
(no ``+ dx/2`` slack: this is what the Case1 reference shows, 33 SC columns
and 32 BCC columns); with iBC = 2 they skip the bed test.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from ..casefile.model import Fill
from .lattice import nint, tan_deg


def fill_top(f: Fill, dz: float, h_swl: float) -> float:
    """Free-surface height Zt of a fill region: ``min(nint(ZZmax/dz) dz, h_SWL)``."""
    return min(nint(f.z_max / dz) * dz, h_swl)


def fill_points(
    f: Fill, dx: float, dz: float, h_swl: float, beta_deg: float, lattice: int, ibc: int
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

    Returns
    -------
    x, z : arrays
    """
    tanb = tan_deg(beta_deg)
    z_top = fill_top(f, dz, h_swl)
    x_hi = 0.999 * f.x_max + 0.5 * dx
    ni = max(math.ceil((x_hi - f.x_min) / dx) + 1, 0)
    nk = max(math.ceil(1.001 * z_top / dz) + 2, 0)
    i = np.arange(ni, dtype=np.float64)[:, None]
    k = np.arange(nk, dtype=np.float64)[None, :]
    x0 = f.x_min + i * dx + 0.0 * k
    z0 = k * dz + 0.0 * i
    n_ini = nint(f.x_min / dx)

    def keep(x: NDArray[np.float64], z: NDArray[np.float64], x_limit: float, bed: bool) -> NDArray[np.bool_]:
        ok = (z < 1.001 * z_top) & (x > 0.999 * f.x_min) & (x < x_limit)
        if bed:
            ok &= z > 1.001 * (x - n_ini * dx) * tanb + 0.25 * dz
        return ok

    xs, zs, masks = [x0], [z0], [keep(x0, z0, x_hi, True)]
    if lattice == 2:
        x1, z1 = x0 + 0.5 * dx, z0 + 0.5 * dz
        xs.append(x1)
        zs.append(z1)
        masks.append(keep(x1, z1, 0.999 * f.x_max, ibc == 1))
    x = np.stack(xs, axis=-1).ravel()
    z = np.stack(zs, axis=-1).ravel()
    m = np.stack(masks, axis=-1).ravel()
    return x[m], z[m]
