"""Boundary-particle layouts of the BOX geometry (docs/spec/generator.md §layout,
docs/spec/generator.md §beach).

Dynamic boundaries (iBC = 2) use two staggered layers; the repulsive boundary
(iBC = 1) one layer. With ``N = nint(vlx/dx)``, ``L = nint(vlz/dz)`` and the
floor ``z = x tan(beta)``, the iBC = 2 layout (checked against the Case1 IPART) is

* left wall:   inner ``(0, k dz)``, outer ``(-dx/2, (k - 1/2) dz)``, ``k = 0..L``;
* right wall:  inner ``(N dx, k dz)``, outer ``(N dx + dx/2, (k - 1/2) dz)``,
  ``k = k0..L`` with ``k0 = nint(N dx tan(beta) / dz)``;
* floor:       inner ``(i dx, i dx tan(beta))`` for ``i = 1..N-1``,
  outer ``((i + 1/2) dx, i dx tan(beta) - dz/2)`` for ``i = 0..N-1``;

in the order left inner, left outer, right inner, right outer, floor inner,
floor outer. For iBC = 1 only the inner layers are built (left, right, floor),
each a chain with neighbour pointers (the left wall's run downwards so that its
normal points into the box): this layout is *not* checked against a reference.

With X-periodicity (``iperX = 1``) the left and right walls are left out and the
inner floor runs over ``i = 1..N`` (it takes the right wall's foot), the outer over
``i = 0..N-1``, as in the original's Case8 IPART (rows 1-266: 0.03..3.99 and
0.015..3.975 for dx = 0.03, N = 133); so the floor is uniform over the period ``N dx``.
The iBC = 1 periodic floor (``i = 1..N``) follows the same rule, unchecked.

Extra walls (``Xwall / Zwall``) are vertical columns from the floor to ``Zwall``,
laid out like a gate (docs/spec/motion.md §gate): ``(Xwall, k dz)`` for floor < ``k dz`` <= Zwall and,
for iBC = 2, ``(Xwall + dx/2, (k + 1/2) dz)``. Also not checked against a reference.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from ..casefile.model import BoxGeometry, Wall
from ..options import BoundaryCondition
from .lattice import nint, tan_deg
from .segments import Boundary

Points = tuple[NDArray[np.float64], NDArray[np.float64]]


def _column(x: float, k: NDArray[np.int64], dz: float, shift: float = 0.0) -> Points:
    return np.full(k.shape, x, dtype=np.float64), (k.astype(np.float64) + shift) * dz


def box_walls(g: BoxGeometry, ibc: int, b: Boundary) -> None:
    """Append the left wall, right wall and floor of a BOX to ``b``, in SPHysics order."""
    dx, dz = g.dx, g.dz
    tanb = tan_deg(g.beta_deg)
    n, top = nint(g.vlx / dx), nint(g.vlz / dz)
    k0 = nint(n * dx * tanb / dz)
    x_right = n * dx
    k_left = np.arange(0, top + 1)
    k_right = np.arange(k0, top + 1)
    periodic = g.periodic[0] == 1
    i_in = np.arange(1, n + 1) if periodic else np.arange(1, n)
    floor_in = (i_in * dx, i_in * dx * tanb)
    if ibc == BoundaryCondition.REPULSIVE:
        if not periodic:
            b.add(_column(0.0, k_left, dz), chain=True, reverse=True)
            b.add(_column(x_right, k_right, dz), chain=True)
        b.add(floor_in, chain=True)
        return
    i_out = np.arange(0, n)
    floor_out = ((i_out + 0.5) * dx, i_out * dx * tanb - 0.5 * dz)
    if not periodic:
        b.add(_column(0.0, k_left, dz))
        b.add(_column(-0.5 * dx, k_left, dz, -0.5))
        b.add(_column(x_right, k_right, dz))
        b.add(_column(x_right + 0.5 * dx, k_right, dz, -0.5))
    b.add(floor_in)
    b.add(floor_out)


def extra_wall(w: Wall, g: BoxGeometry, ibc: int, b: Boundary) -> None:
    """Append a vertical wall at ``Xwall`` from the floor up to ``Zwall`` (see module docstring)."""
    dz = g.dz
    z_floor = w.x_wall * tan_deg(g.beta_deg)
    k_in = np.arange(math.floor(z_floor / dz + 1e-9) + 1, nint(w.z_wall / dz) + 1)
    k_in = k_in[(k_in * dz > z_floor + 1e-9 * dz) & (k_in * dz <= w.z_wall * (1 + 1e-9))]
    b.add(_column(w.x_wall, k_in, dz), chain=ibc == BoundaryCondition.REPULSIVE, reverse=True)
    if ibc != BoundaryCondition.REPULSIVE:
        k_out = np.arange(math.floor(z_floor / dz), nint(w.z_wall / dz) + 1)
        k_out = k_out[((k_out + 0.5) * dz > z_floor) & ((k_out + 0.5) * dz <= w.z_wall * (1 + 1e-9))]
        b.add(_column(w.x_wall + 0.5 * g.dx, k_out, dz, 0.5))
