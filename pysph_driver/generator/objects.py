"""Fixed obstacles: rectangles and trapezoids (``sphysics_reference.md`` §3.2, §4.4, §6.3).

Rectangle (``i_obstacleShape = 1``), spacing ``dxi = dx/ndens``, ``dzi = dz/ndens``;
the side faces lean inwards by ``slope_deg`` (90 = vertical), so the top runs from
``XXmin + H/tan(slope)`` to ``XXmax - H/tan(slope)`` with ``H = ZZmax - ZZmin``:

* ``iopt_kind = 2`` (solid walls): the outline, faces 1-4 = left (upwards), top
  (rightwards), right (downwards), bottom (leftwards), each sampled with
  ``nint(length / spacing)`` intervals; for iBC = 1 a closed clockwise chain (normals
  point out of the obstacle), for iBC = 2 a second layer half a spacing inside;
* ``iopt_kind = 1`` (solid, iBC = 2 only): the lattice ``(XXmin + i dxi, ZZmin + k dzi)``
  inside the faces.

Trapezoid (``i_obstacleShape = 2``): the segments start -> top start -> top end -> end,
each with ``n = nint(|x2 - x1| / dx)`` intervals and ``n + 1`` points (the corners
twice; this reproduces the demo Case7 count), a forward chain for iBC = 1 (normal
upwards), plus for iBC = 2 a second row ``dz/2`` below at the mid-points. Fluid is
kept only above ``z_trap(x) + 0.75 dz`` over ``x1 <= x <= x4``.

The ``obstacle`` file lists only rectangles (§4.4), slope in radians.
None of these layouts is checked against a reference file.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from ..casefile.model import Obstacle, Trapezoid
from ..legacy import objects as legacy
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
        pts = [(ob.x1, ob.z1), (ob.x2, ob.z2), (ob.x3, ob.z3), (ob.x4, ob.z4)]
        xs, zs = [], []
        for (x1, z1), (x2, z2) in zip(pts[:-1], pts[1:], strict=True):
            t = np.arange(max(nint(abs(x2 - x1) / dx), 1) + 1) / max(nint(abs(x2 - x1) / dx), 1)
            xs.append(x1 + t * (x2 - x1))
            zs.append(z1 + t * (z2 - z1))
        x, z = np.concatenate(xs), np.concatenate(zs)
        b.add((x, z), chain=ibc == 1)
        if ibc != 1:
            b.add((0.5 * (x[1:] + x[:-1]), 0.5 * (z[1:] + z[:-1]) - 0.5 * dz))
        return
    sx, sz = dx / ob.ndens, dz / ob.ndens
    if ob.kind == 1:
        ni, nk = solid_lattice(ob, dx, dz)
        i, k = np.meshgrid(np.arange(ni), np.arange(nk), indexing="ij")
        x, z = ob.x_min + i.ravel() * sx, ob.z_min + k.ravel() * sz
        keep = solid_keep(ob, x, z)
        b.add((x[keep], z[keep]))
        return
    b.add(_polyline(_rect_corners(ob), sx, sz, closed=True), chain=ibc == 1, closed=True)
    if ibc != 1:
        b.add(_polyline(_rect_corners(ob, 0.5 * sx, 0.5 * sz), sx, sz, closed=True))


def solid_lattice(ob: Obstacle, dx: float, dz: float) -> tuple[int, int]:
    """Columns and rows of the lattice of a solid obstacle (``iopt_kind = 1``):
    ``(XXmin + i dxi, ZZmin + k dzi)`` for ``0 <= i < ni``, ``0 <= k < nk``."""
    sx, sz = dx / ob.ndens, dz / ob.ndens
    return nint((ob.x_max - ob.x_min) / sx) + 1, nint((ob.z_max - ob.z_min) / sz) + 1


def solid_keep(ob: Obstacle, x: NDArray[np.float64], z: NDArray[np.float64]) -> NDArray[np.bool_]:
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
