"""Floating bodies: squares and antifer blocks (docs/spec/generator.md §layout, docs/spec/formats.md §IPART,
docs/spec/formats.md §objects).

A body is the closed outline of its cross-section, side by side, each side
sampled with ``n = nint(side / dx)`` intervals and ``n + 1`` points (so every
corner appears twice: this reproduces the demo Case6 count), rotated
by ``angle_deg`` about its centre of gravity. For iBC = 1 each side is its own forward
chain whose end points point to themselves (docs/spec/generator.md §body-particles; the original's Case6
NORMALS.init).
A square's outline lies on the lattice
(docs/spec/generator.md §body-particles): corners ``x0 = nint(x_BL/dx) dx``, ``x1 = nint((x_BL + X)/dx) dx``,
``z0 = max(nint(z_BL/dz) dz, z_BL)``, ``z1 = z0 + (nint((z_BL + Z)/dz) - nint(z_BL/dz)) dz``
(the original's Case8 IPART rows 1055-1128); its mass, centre and inertia, and the
fluid clearance, use the input sizes. The antifer's lattice rules of docs/spec/generator.md §body-particles
are not
implemented: its outline runs through the input corners. For iBC = 1 the outline is a
closed chain run clockwise, so the normals point out of the body into the
fluid. Its particles move rigidly: ``u = U - Omega (z - Zc)``, ``w = W + Omega (x - Xc)``.

* square (type 1): the rectangle ``Xdim x Zdim`` with bottom-left corner
  ``(x_BottomLeft, z_BottomLeft)``; mass ``rho0 sw Xdim Zdim`` and
  ``I = m (Xdim^2 + Zdim^2) / 12 + m |shift|^2`` (parallel-axis theorem);
* antifer (type 2): the symmetric trapezoid ``bottom``, ``top``, ``height``
  (bottom-left corner given); mass ``rho0 sw (bottom + top) height / 2``, ``I``
  of the trapezoid about its centroid plus ``m |shift|^2``; ``Xdim, Zdim`` in the
  file are ``bottom, height``.

The centre of gravity is the centroid of the shape plus ``(xshift_CoG, zshift_CoG)``.
Fluid is kept only outside the body's outline grown by 0.99 dx.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..casefile.model import FloatingBody
from ..legacy import objects as legacy
from ..options import BodyShape, BoundaryCondition
from .lattice import RHO0, nint, single
from .segments import Boundary

CLEARANCE = 0.99
"""Fluid is kept farther than ``CLEARANCE * dx`` from a body's outline."""


@dataclass(frozen=True)
class Body:
    """A placed floating body: its polygon (before rotation) and rigid-body data."""

    spec: FloatingBody
    corners: NDArray[np.float64]
    """``(k, 2)`` corner coordinates, clockwise, unrotated."""
    centre: tuple[float, float]
    centroid: tuple[float, float]
    area: float
    inertia_c: float
    """Second moment of area about the centroid per unit area."""

    def rotate(self, x: NDArray[np.float64], z: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
        """Rotate points by the body angle about its centre of gravity."""
        a = math.radians(self.spec.angle_deg)
        if a == 0.0:
            return x, z
        xc, zc = self.centre
        c, s = math.cos(a), math.sin(a)
        return xc + c * (x - xc) - s * (z - zc), zc + s * (x - xc) + c * (z - zc)

    def keep_fluid(self, x: NDArray[np.float64], z: NDArray[np.float64], dx: float) -> NDArray[np.bool_]:
        """Mask of points outside the body grown by ``0.99 dx``."""
        a = math.radians(self.spec.angle_deg)
        xc, zc = self.centre
        c, s = math.cos(-a), math.sin(-a)
        xr, zr = xc + c * (x - xc) - s * (z - zc), zc + s * (x - xc) + c * (z - zc)
        inside = np.ones(np.shape(x), dtype=bool)
        pts = self.corners
        margin = CLEARANCE * dx
        for k in range(len(pts)):
            (x1, z1), (x2, z2) = pts[k], pts[(k + 1) % len(pts)]
            ex, ez = x2 - x1, z2 - z1
            length = math.hypot(ex, ez)
            # clockwise polygon: the interior is on the right of each edge
            side = ((xr - x1) * ez - (zr - z1) * ex) / length
            inside &= side > -margin
        return ~inside


def make_body(spec: FloatingBody) -> Body:
    """Shape, centre and inertia of a floating body."""
    x0, z0 = spec.x_bottom_left, spec.z_bottom_left
    if spec.body_type == BodyShape.SQUARE:
        w, h = spec.dims
        corners = np.array([[x0, z0], [x0, z0 + h], [x0 + w, z0 + h], [x0 + w, z0]])
        area, cx, cz = w * h, x0 + w / 2, z0 + h / 2
        inertia = (w * w + h * h) / 12.0
    else:
        bot, top, h = spec.dims
        off = 0.5 * (bot - top)
        corners = np.array([[x0, z0], [x0 + off, z0 + h], [x0 + off + top, z0 + h], [x0 + bot, z0]])
        area = 0.5 * (bot + top) * h
        cx = x0 + bot / 2
        zbar = h * (bot + 2 * top) / (3 * (bot + top))
        cz = z0 + zbar
        # second moments of a symmetric trapezoid about its centroid, per unit area
        iz = h**3 * (bot * bot + 4 * bot * top + top * top) / (36 * (bot + top))
        ix = h * (bot + top) * (bot * bot + top * top) / 48
        inertia = (ix + iz) / area
    centre = (cx + spec.x_shift_cog, cz + spec.z_shift_cog)
    return Body(spec, corners, centre, (cx, cz), area, inertia)


def square_corners(spec: FloatingBody, dx: float, dz: float) -> NDArray[np.float64]:
    """A square body's outline corners on the lattice (module docstring), clockwise from bottom left."""
    (w, h), xb, zb = spec.dims[:2], spec.x_bottom_left, spec.z_bottom_left
    x0, x1 = nint(xb / dx) * dx, nint((xb + w) / dx) * dx
    z0 = max(nint(zb / dz) * dz, zb)
    z1 = z0 + (nint((zb + h) / dz) - nint(zb / dz)) * dz
    return np.array([[x0, z0], [x0, z1], [x1, z1], [x1, z0]])


def _sides(body: Body, dx: float, dz: float) -> list[tuple[NDArray[np.float64], NDArray[np.float64]]]:
    sides = []
    pts = square_corners(body.spec, dx, dz) if body.spec.body_type == BodyShape.SQUARE else body.corners
    for k in range(len(pts)):
        (x1, z1), (x2, z2) = pts[k], pts[(k + 1) % len(pts)]
        n = max(nint(math.hypot((x2 - x1) / dx, (z2 - z1) / dz)), 1)
        t = np.arange(n + 1) / n
        sides.append((x1 + t * (x2 - x1), z1 + t * (z2 - z1)))
    return sides


def body_particles(
    body: Body, ibc: int, dx: float, dz: float, b: Boundary
) -> tuple[int, int, NDArray[np.float64], NDArray[np.float64]]:
    """Append a body's BPs to ``b``; return its 0-based range and the particle velocities."""
    start = b.count
    xs, zs = [], []
    for side in _sides(body, dx, dz):
        x, z = body.rotate(*side)
        b.add((x, z), chain=ibc == BoundaryCondition.REPULSIVE)
        xs.append(x)
        zs.append(z)
    end = b.count
    x, z = np.concatenate(xs), np.concatenate(zs)
    s = body.spec
    xc, zc = body.centre
    return start, end, s.u - s.omega * (z - zc), s.w + s.omega * (x - xc)


def legacy_body(body: Body, number: int, last: int) -> legacy.FloatingBody:
    """The ``Floating_Bodies.txt`` block of a body (``last``: its last 1-based BP index)."""
    s = body.spec
    f = lambda v: float(single(v))  # noqa: E731
    density = RHO0 * s.specific_weight
    mass = density * body.area
    shift2 = s.x_shift_cog**2 + s.z_shift_cog**2
    dims = (s.dims[0], s.dims[1]) if s.body_type == BodyShape.SQUARE else (s.dims[0], s.dims[2])
    return legacy.FloatingBody(
        number, f(mass), f(mass * body.inertia_c + mass * shift2), f(dims[0]), f(dims[1]), f(density),
        f(s.specific_weight), f(s.friction_coeff), f(body.centre[0]), f(body.centre[1]), f(s.u), f(s.w),
        f(s.omega), last,
    )  # fmt: skip
