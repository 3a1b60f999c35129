"""The Raichlen sliding wedge (BEACH only; ``sphysics_reference.md`` §6.2, §4.4).

The block is a right triangle lying on the slope: a horizontal top at
``z_top = h_SWL + bigDelta`` of length ``block_length`` whose back end sits on the
bed, and a vertical front face of height ``block_height`` down to the bed.
Its particles are the front face (bottom to top, spacing ``dzW``) then the top
(front to back, spacing ``dxW``), ``nint(length / spacing)`` intervals and
one point more each (the shared corner twice, like the sides of a floating
body); ``dxW, dzW`` default to ``dx, dz`` (iBC = 2). For iBC = 1 the
two faces form one chain running up the front and along the top, so the
normals point out of the block. Fluid is kept outside the block grown by 0.75 dz.

The layout is a reconstruction (no reference file); see the tests for the
particle count it gives for the demo Case4.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..casefile.model import BeachGeometry, Case, Wedge
from ..legacy import objects as legacy
from .beach import bed_height, flat_end
from .lattice import nint, single, tan_deg
from .segments import Boundary

CLEARANCE = 0.75
"""Fluid is kept ``0.75 dz`` away from the block."""


@dataclass(frozen=True)
class PlacedWedge:
    """The block's position on the slope."""

    spec: Wedge
    x_front: float
    x_back: float
    z_bottom: float
    z_top: float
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


def make_wedge(case: Case, g: BeachGeometry) -> PlacedWedge:
    """Place the wedge of a BEACH case."""
    w = g.wedge
    assert w is not None
    tanb = tan_deg(g.beta_deg)
    x_toe = (flat_end(g) + 1) * g.dx
    z_top = case.numerics.h_SWL + w.big_delta
    x_back = x_toe + z_top / tanb
    x_front = x_back - w.block_length
    z_bottom = float(bed_height(g, x_front))
    dxw = w.dx_w if w.dx_w > 0 else g.dx
    dzw = w.dz_w if w.dz_w > 0 else g.dz
    return PlacedWedge(w, x_front, x_back, z_bottom, z_top, tanb, dxw, dzw, g.dz, x_toe)


def wedge_particles(p: PlacedWedge, ibc: int, b: Boundary) -> tuple[int, int]:
    """Append the wedge BPs (front face, then top) to ``b``; return the 0-based range."""
    nf = max(nint((p.z_top - p.z_bottom) / p.dzw), 1)
    nt = max(nint((p.x_back - p.x_front) / p.dxw), 1)
    zf = p.z_bottom + np.arange(nf + 1) * (p.z_top - p.z_bottom) / nf
    xt = p.x_front + np.arange(nt + 1) * (p.x_back - p.x_front) / nt
    x = np.concatenate([np.full(nf + 1, p.x_front), xt])
    z = np.concatenate([zf, np.full(nt + 1, p.z_top)])
    return b.add((x, z), chain=ibc == 1)


def legacy_tsunami(p: PlacedWedge | None) -> legacy.TsunamiLandslide:
    """The ``Tsunami_Landslide.txt`` contents."""
    if p is None:
        return legacy.TsunamiLandslide(0)
    return legacy.TsunamiLandslide(1, float(single(p.tanb)))
