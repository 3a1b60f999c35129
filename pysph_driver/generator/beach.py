"""Bed and walls of the BEACH geometry (docs/spec/generator.md §layout, docs/spec/generator.md §beach).

With ``N = nint(vlx/dx)``, ``N1 = nint(vlx1/dx)``, ``L = nint(vlz/dz)`` and the
slope ``tan(beta)``:

iBC = 1 (one layer, each part a chain with neighbour pointers; checked against
the Case3 IPART and NORMALS.init)

* left wall (only without a wavemaker): ``(0, k dz)``, ``k = 0..L`` (the corner
  ``(0, 0)`` is also the first flat-bed point), pointers reversed so the normal is +x;
* right wall: ``(N dx, k dz)`` for ``k = nint((N - N1) dx tan(beta) / dz)..L``;
* flat bed: ``(i dx, 0)`` for ``i = 0..int(vlx1/dx)``;
* slope: ``(i dx, (i - Ns) dx tan(beta))`` for ``i = Ns..N``, ``Ns = int(vlx1/dx) + 1``.

iBC = 2 (two staggered layers, no pointers)

* left wall: inner ``(0, k dz)``, outer ``(-dx/2, (k - 1/2) dz)``, ``k = 0..L``;
* right wall: inner ``(N dx, k dz)``, outer ``(N dx + dx/2, (k - 1/2) dz)``, ``k = k0..L``;
* flat bed: inner ``(i dx, 0)``, ``i = 1..N1``; outer ``((i + 1/2) dx, -dz/2)``, ``i = 0..N1-1``;
* slope: inner ``(i dx, (i - N1) dx tan(beta))``, ``i = N1+1..N-1``; outer
  ``((i + 1/2) dx, (i - N1) dx tan(beta) - dz/2)``, ``i = N1..N-1``.

The order is left wall, right wall, flat bed, slope (inner before outer).
"""

from __future__ import annotations

import math

import numpy as np

from ..casefile.model import BeachGeometry
from ..options import BoundaryCondition
from .lattice import fint, nint, tan_deg
from .segments import Boundary


def flat_end(g: BeachGeometry) -> int:
    """``int(vlx1/dx)`` with ``vlx1`` a single-precision REAL, as in SPHYSICSgen2D.

    ``beach_bcc_dx025_b`` (vlx1 = 1.2, dx = 0.025) has its last flat-bed point at
    48 dx: float32(1.2)/0.025 = 48.000002, where the double quotient is 47.99999.
    """
    return fint(float(np.float32(g.vlx1)) / g.dx)


def bed_height(g: BeachGeometry, x: np.ndarray | float) -> np.ndarray:
    """Height of the bed surface at ``x`` for the iBC = 1 layout (0 on the flat part)."""
    tanb = tan_deg(g.beta_deg)
    ns = flat_end(g) + 1
    return np.maximum((np.asarray(x, dtype=np.float64) - ns * g.dx) * tanb, 0.0)


def right_wall(g: object) -> float:
    """x of a BEACH's right wall, ``nint(vlx/dx) dx`` (``inf`` for a BOX: no such rule there)."""
    if not isinstance(g, BeachGeometry):
        return math.inf
    return nint(g.vlx / g.dx) * g.dx


def beach_boundary(g: BeachGeometry, ibc: int, b: Boundary) -> None:
    """Append the walls and bed of a BEACH to ``b`` in SPHysics order."""
    dx, dz = g.dx, g.dz
    tanb = tan_deg(g.beta_deg)
    n, n1, top = nint(g.vlx / dx), nint(g.vlx1 / dx), nint(g.vlz / dz)
    k0 = nint((n - n1) * dx * tanb / dz)
    left = not g.wavemakers
    if ibc == BoundaryCondition.REPULSIVE:
        if left:
            k = np.arange(0, top + 1)
            b.add((np.zeros(len(k)), k * dz), chain=True, reverse=True)
        k = np.arange(k0, top + 1)
        b.add((np.full(len(k), n * dx), k * dz), chain=True)
        nflat = flat_end(g)
        i = np.arange(0, nflat + 1)
        b.add((i * dx, np.zeros(len(i))), chain=True)
        i = np.arange(nflat + 1, n + 1)
        b.add((i * dx, (i - (nflat + 1)) * dx * tanb), chain=True)
        return
    if left:
        k = np.arange(0, top + 1)
        b.add((np.zeros(len(k)), k * dz))
        b.add((np.full(len(k), -0.5 * dx), (k - 0.5) * dz))
    k = np.arange(k0, top + 1)
    b.add((np.full(len(k), n * dx), k * dz))
    b.add((np.full(len(k), n * dx + 0.5 * dx), (k - 0.5) * dz))
    i = np.arange(1, n1 + 1)
    b.add((i * dx, np.zeros(len(i))))
    i = np.arange(0, n1)
    b.add(((i + 0.5) * dx, np.full(len(i), -0.5 * dz)))
    i = np.arange(n1 + 1, n)
    b.add((i * dx, (i - n1) * dx * tanb))
    i = np.arange(n1, n)
    b.add(((i + 0.5) * dx, (i - n1) * dx * tanb - 0.5 * dz))
