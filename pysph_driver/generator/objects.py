"""Fixed obstacles: rectangles and trapezoids (docs/spec/casefile.md §grammar, docs/spec/formats.md §objects,
docs/spec/generator.md §beach).

Rectangle (``i_obstacleShape = 1``), spacing ``dxi = dx/ndens``, ``dzi = dz/ndens``;
the side faces lean inwards by ``slope_deg`` (90 = vertical), so the top runs from
``XXmin + H/tan(slope)`` to ``XXmax - H/tan(slope)`` with ``H = ZZmax - ZZmin``:

* ``iopt_kind = 2`` (solid walls): for iBC = 1, or leaning faces, the outline, faces
  1-4 = left (upwards), top (rightwards), right (downwards), bottom (leftwards), each
  sampled with ``nint(length / spacing)`` intervals; for iBC = 1 a closed clockwise
  chain (normals point out of the obstacle), for iBC = 2 a second layer half a
  spacing inside (neither checked against the original). For iBC = 2 and vertical faces
  (slope 90) the layout of the original's Case8 IPART (rows 267-1054): the lattice
  ``(XXmin + i dxi, ZZmin + k dzi)``, ``i = 0..int((XXmax - XXmin)/dxi)``,
  ``k = 0..int((ZZmax - ZZmin)/dzi)``, columns outer, keeping only its border
  (first or last column or row), each point followed by a partner at
  ``(x - dxi/2, z - dzi/2)``;
* ``iopt_kind = 1`` (solid, iBC = 2 only): the lattice ``(XXmin + i dxi, ZZmin + k dzi)``
  inside the faces.

Trapezoid (``i_obstacleShape = 2``): the segments start -> top start -> top end -> end,
on the x grid: segment ``j`` has the points ``x = i dx`` for ``i = nint(x_j/dx) ..
nint(x_(j+1)/dx)`` (the corners twice; the demo Case7 count), and its z follows the
segment's slope ``s_j = (z_(j+1) - z_j) / (x_(j+1) - x_j)`` from where the previous
segment ended: ``Z_1 = z_1 + s_1 (nint(x_1/dx) dx - x_1)``, then
``z = Z_j + s_j (x - nint(x_j/dx) dx)``, ``Z_(j+1)`` its last value; for iBC = 1 each
segment is its own forward chain whose ends point to themselves (Case7's NORMALS.init). So the whole
outline is shifted in z by the first corner's snap (Case7: 2.2 mm below the given
corners), as in the original's Case7 IPART (rows 664-717, all within 1e-7 m). Normals
upwards; for iBC = 2 a second row ``dz/2``
below at the mid-points (not checked against the original). Fluid is kept only above
``z_trap(x) + 0.75 dz`` over ``x1 <= x <= x4``, with the given corners.

The ``obstacle`` file lists only rectangles (docs/spec/formats.md §objects), slope in radians.
The Case7 trapezoid (iBC = 1) and the Case8 obstacle (iBC = 2) are checked against the original.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..casefile.model import Obstacle, Trapezoid
from ..legacy import objects as legacy
from ..options import BoundaryCondition, ObstacleKind
from .lattice import nint, single
from .segments import Boundary

TRAPEZOID_CLEARANCE = 0.75
"""Fluid is kept ``0.75 dz`` above a trapezoid."""


def _polyline(
    pts: Sequence[tuple[float, float]], sx: float, sz: float, closed: bool
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    xs, zs = [], []
    edges = len(pts) if closed else len(pts) - 1
    for k in range(edges):
        (x1, z1), (x2, z2) = pts[k], pts[(k + 1) % len(pts)]
        n = max(nint(math.hypot((x2 - x1) / sx, (z2 - z1) / sz)), 1)
        t = np.arange(n) / n
        xs.append(x1 + t * (x2 - x1))
        zs.append(z1 + t * (z2 - z1))
    if not closed:
        xs.append(np.array([pts[-1][0]]))
        zs.append(np.array([pts[-1][1]]))
    return np.concatenate(xs), np.concatenate(zs)


def _rect_corners(o: Obstacle, inset_x: float = 0.0, inset_z: float = 0.0) -> list[tuple[float, float]]:
    height = o.z_max - o.z_min
    lean = height / math.tan(math.radians(o.slope_deg)) if abs(o.slope_deg - 90.0) > 1e-12 else 0.0
    x0, x1 = o.x_min + inset_x, o.x_max - inset_x
    z0, z1 = o.z_min + inset_z, o.z_max - inset_z
    return [(x0, z0), (x0 + lean, z1), (x1 - lean, z1), (x1, z0)]


def obstacle_particles(ob: Obstacle | Trapezoid, ibc: int, dx: float, dz: float, b: Boundary) -> None:
    """Append the BPs of one obstacle or trapezoid to ``b``."""
    if isinstance(ob, Trapezoid):
        segments = trapezoid_outline(ob, dx)
        for seg in segments:
            b.add(seg, chain=ibc == BoundaryCondition.REPULSIVE)
        x = np.concatenate([seg[0] for seg in segments])
        z = np.concatenate([seg[1] for seg in segments])
        if ibc != BoundaryCondition.REPULSIVE:
            b.add((0.5 * (x[1:] + x[:-1]), 0.5 * (z[1:] + z[:-1]) - 0.5 * dz))
        return
    sx, sz = dx / ob.ndens, dz / ob.ndens
    if ob.kind == ObstacleKind.SOLID:
        ni, nk = solid_lattice(ob, dx, dz)
        i, k = np.meshgrid(np.arange(ni), np.arange(nk), indexing="ij")
        x, z = ob.x_min + i.ravel() * sx, ob.z_min + k.ravel() * sz
        keep = solid_keep(ob, x, z)
        b.add((x[keep], z[keep]))
        return
    if ibc != BoundaryCondition.REPULSIVE and abs(ob.slope_deg - 90.0) <= 1e-12:
        b.add(_lattice_border(ob, sx, sz))
        return
    b.add(
        _polyline(_rect_corners(ob), sx, sz, closed=True),
        chain=ibc == BoundaryCondition.REPULSIVE,
        closed=True,
    )
    if ibc != BoundaryCondition.REPULSIVE:
        b.add(_polyline(_rect_corners(ob, 0.5 * sx, 0.5 * sz), sx, sz, closed=True))


def _lattice_border(ob: Obstacle, sx: float, sz: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The border of a vertical-faced obstacle's lattice with its partners (iBC = 2; docstring)."""
    ni = int((ob.x_max - ob.x_min) / sx + 1e-9) + 1
    nk = int((ob.z_max - ob.z_min) / sz + 1e-9) + 1
    i, k = np.meshgrid(np.arange(ni), np.arange(nk), indexing="ij")
    border = (i == 0) | (i == ni - 1) | (k == 0) | (k == nk - 1)
    x, z = ob.x_min + i[border] * sx, ob.z_min + k[border] * sz
    return np.stack([x, x - 0.5 * sx], axis=1).ravel(), np.stack([z, z - 0.5 * sz], axis=1).ravel()


def trapezoid_outline(ob: Trapezoid, dx: float) -> list[tuple[NDArray[np.float64], NDArray[np.float64]]]:
    """The trapezoid's three segments of boundary points on the x grid, in order (module docstring)."""
    pts = [(ob.x1, ob.z1), (ob.x2, ob.z2), (ob.x3, ob.z3), (ob.x4, ob.z4)]
    segments = []
    z_start = math.nan
    for j, ((x1, z1), (x2, z2)) in enumerate(zip(pts[:-1], pts[1:], strict=True)):
        slope = (z2 - z1) / (x2 - x1) if x2 != x1 else 0.0
        i1, i2 = nint(x1 / dx), nint(x2 / dx)
        step = 1 if i2 >= i1 else -1
        x = np.arange(i1, i2 + step, step, dtype=np.float64) * dx
        if j == 0:
            z_start = z1 + slope * (i1 * dx - x1)
        z = z_start + slope * (x - i1 * dx)
        z_start = float(z[-1])
        segments.append((x, z))
    return segments


def solid_lattice(ob: Obstacle, dx: float, dz: float) -> tuple[int, int]:
    """Columns and rows of the lattice of a solid obstacle (``iopt_kind = 1``):
    ``(XXmin + i dxi, ZZmin + k dzi)`` for ``0 <= i < ni``, ``0 <= k < nk``."""
    sx, sz = dx / ob.ndens, dz / ob.ndens
    return nint((ob.x_max - ob.x_min) / sx) + 1, nint((ob.z_max - ob.z_min) / sz) + 1


def solid_keep(ob: Obstacle, x: NDArray[np.floating[Any]], z: NDArray[np.floating[Any]]) -> NDArray[np.bool_]:
    """Lattice points of a solid obstacle inside its (leaning) side faces."""
    lean = 1.0 / math.tan(math.radians(ob.slope_deg)) if abs(ob.slope_deg - 90.0) > 1e-12 else 0.0
    return (x >= ob.x_min + (z - ob.z_min) * lean - 1e-9) & (x <= ob.x_max - (z - ob.z_min) * lean + 1e-9)


def trapezoid_keep(ob: Obstacle | Trapezoid, dz: float):  # noqa: ANN201 - returns a KeepMask or None
    """Fluid mask of a trapezoid (``None`` for rectangles, which clear no fluid)."""
    if not isinstance(ob, Trapezoid):
        return None
    xp = np.array([ob.x1, ob.x2, ob.x3, ob.x4])
    zp = np.array([ob.z1, ob.z2, ob.z3, ob.z4])

    def keep(x: NDArray[np.float64], z: NDArray[np.float64]) -> NDArray[np.bool_]:
        over = (x >= xp[0]) & (x <= xp[-1])
        return ~over | (z > np.interp(x, xp, zp) + TRAPEZOID_CLEARANCE * dz)

    return keep


def legacy_obstacles(obstacles: Sequence[Obstacle | Trapezoid]) -> legacy.Obstacle:
    """The ``obstacle`` file: the flag, then one block per rectangle."""
    f = lambda v: float(single(v))  # noqa: E731
    rects = tuple(
        legacy.RectObstacle(o.x_min, o.x_max, 0.0, 0.0, f(o.z_min), o.z_max, f(math.radians(o.slope_deg)))
        for o in obstacles
        if isinstance(o, Obstacle)
    )
    return legacy.Obstacle(1 if obstacles else 0, rects)
