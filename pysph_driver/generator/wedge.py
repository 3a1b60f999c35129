"""The Raichlen sliding wedge (BEACH only; docs/spec/motion.md §wedge, docs/spec/motion.md §gate,
docs/spec/formats.md §objects).

With ``bslope = tan(beta)`` (single precision), ``x_b = (int(vlx1/dx) + 1) dx`` the
first slope point, ``top = h_SWL + bigDelta``,
``x_s = x_b + h_SWL/bslope - (H_b - bigDelta)/bslope``, ``x_e = x_s + block_length``
and ``z_s = (x_s - x_b) bslope``, the block is two faces of particles at the
spacing ``dxW, dzW`` (``dx, dz`` for iBC = 2):

* front face: ``x = (int(x_s/dxW) + 1) dxW``, ``z = k dzW`` for
  ``k = int(z_s/dzW) + 1 .. int(top/dzW) + 1``;
* top face: ``z = (int(top/dzW) + 1) dzW``, ``x = i dxW`` for
  ``i = int(x_s/dxW) + 1 .. int(x_e/dxW) + 1`` (the front-top corner is doubled);
* iBC = 2: after each point a second one at ``(+dxW/2, +dzW/2)``.

iBC = 1 pointers: the front face is a chain (up the face); every top point points
to its index neighbours ``n - 1, n + 1``, so the first top point links to the last
front point. The original's last top point links to ``nb + 1``, the first fluid
particle, which gives it a wrong normal (Case4 BP 317: (0.347, -0.938)); sphdrive's
points to itself (normal (0, 1)). Fluid is kept ``0.75 dz`` away from the block.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ..casefile.model import BeachGeometry, Case, Wedge
from ..legacy import objects as legacy
from ..options import BoundaryCondition
from .beach import flat_end
from .lattice import fint, single, tan_deg
from .segments import Boundary

CLEARANCE = 0.75
"""Fluid is kept ``0.75 dz`` away from the block."""


@dataclass(frozen=True)
class PlacedWedge:
    """The block's position on the slope: its particle faces and the slope."""

    spec: Wedge
    x_front: float
    """x of the front face (and of the first top point)."""
    x_back: float
    """x of the last top point."""
    k_front: tuple[int, int]
    """First and last row ``k`` of the front face (``z = k dzW``)."""
    z_top: float
    """z of the top face."""
    tanb: float
    dxw: float
    dzw: float
    dz: float
    x_toe: float
    """x where the slope starts."""

    def keep_fluid(self, x: NDArray[np.float64], z: NDArray[np.float64]) -> NDArray[np.bool_]:
        """Mask of fluid points outside the block (with the clearance)."""
        m = CLEARANCE * self.dz
        bed = (x - self.x_toe) * self.tanb
        inside = (x > self.x_front - m) & (z < self.z_top + m) & (z > bed - m)
        return ~inside

    def faces(self) -> tuple[NDArray[np.float64], ...]:
        """``x, z`` of the front face then of the top face."""
        k = np.arange(self.k_front[0], self.k_front[1] + 1, dtype=np.float64)
        i0, i1 = round(self.x_front / self.dxw), round(self.x_back / self.dxw)
        i = np.arange(i0, i1 + 1, dtype=np.float64)
        return (
            np.full(len(k), self.x_front, dtype=np.float64),
            k * self.dzw,
            i * self.dxw,
            np.full(len(i), self.z_top, dtype=np.float64),
        )


def make_wedge(case: Case, g: BeachGeometry) -> PlacedWedge:
    """Place the wedge of a BEACH case (module docstring)."""
    w = g.wedge
    assert w is not None
    bslope = tan_deg(g.beta_deg)
    x_b = (flat_end(g) + 1) * g.dx
    h_swl, delta = float(single(case.numerics.h_SWL)), float(single(w.big_delta))
    height, length = float(single(w.block_height)), float(single(w.block_length))
    top = float(single(h_swl + delta))
    x_s = x_b + h_swl / bslope - (height - delta) / bslope
    x_e = x_s + length
    z_s = (x_s - x_b) * bslope
    dxw = w.dx_w if w.dx_w > 0 else g.dx
    dzw = w.dz_w if w.dz_w > 0 else g.dz
    x_front = (fint(x_s / dxw) + 1) * dxw
    x_back = (fint(x_e / dxw) + 1) * dxw
    k_front = (fint(z_s / dzw) + 1, fint(top / dzw) + 1)
    z_top = (fint(top / dzw) + 1) * dzw
    return PlacedWedge(w, x_front, x_back, k_front, z_top, bslope, dxw, dzw, g.dz, x_b)


def wedge_particles(p: PlacedWedge, ibc: int, b: Boundary) -> tuple[int, int]:
    """Append the wedge BPs (front face, then top) to ``b``; return the 0-based range."""
    xf, zf, xt, zt = p.faces()
    start = b.count
    if ibc == BoundaryCondition.REPULSIVE:
        b.add((xf, zf), chain=True)
        first, _ = b.add((xt, zt), chain=True)
        if b.minus:  # (a CountingBoundary keeps no pointers)
            b.minus[-1][0] = first - 1  # the first top point links to the last front point
        return start, b.count
    for xs, zs in ((xf, zf), (xt, zt)):
        x = np.column_stack([xs, xs + 0.5 * p.dxw]).ravel()
        z = np.column_stack([zs, zs + 0.5 * p.dzw]).ravel()
        b.add((x, z))
    return start, b.count


def initial_positions_text(x: NDArray[np.float64], z: NDArray[np.float64]) -> str:
    """``Benchmark_4_initialPositions.dat``: x, z of each wedge BP, format ``(3e18.10)``
    (docs/spec/formats.md §objects)."""
    from ..legacy.fortran_format import format_e

    return format_e(np.column_stack([x, z]), 18, 10) if len(x) else ""


def wedge_table_beside(case: Case) -> Path | None:
    """``Benchmark_4_run30.txt`` beside the case file or in the current directory, if there."""
    from ..solver.motion import WEDGE_TABLE

    here = [Path(case.path).parent / WEDGE_TABLE] if case.path else []
    return next((c for c in [*here, Path.cwd() / WEDGE_TABLE] if c.is_file()), None)


def legacy_tsunami(p: PlacedWedge | None) -> legacy.TsunamiLandslide:
    """The ``Tsunami_Landslide.txt`` contents."""
    if p is None:
        return legacy.TsunamiLandslide(0)
    return legacy.TsunamiLandslide(1, float(single(p.tanb)))
