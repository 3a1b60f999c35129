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
fluid clearance, use the input sizes. An antifer is placed by the lattice rules of
docs/spec/generator.md §body-particles (the reference's §6.4): with ``r = (1 - top/bottom)/2``
from the input sizes, the index ranges ``N_sb = nint(x_BL/dx)``, ``N_fb = nint((x_BL + b)/dx)``,
``N_st = nint((x_BL + r b)/dx)``, ``N_ft = nint((x_BL + b - r b)/dx)``, ``L_s = nint(z_BL/dz)``,
``L_f = nint((z_BL + H)/dz)`` replace ``b, a, H`` and the corner ``(x_m, z_m) = (N_sb dx, L_s dz)``
by lattice values; the faces are the left edge rising one ``dz`` per point while x grows by
``r b / (L_f - L_s)``, the top in steps of ``dx``, the right edge down in the same way and the
bottom back towards ``x_m`` (points with ``x <= x_m`` skipped), so three corners are doubled; it
is rotated about ``(x_m, z_m)``. Its particles move rigidly: ``u = U - Omega (z - Zc)``,
``w = W + Omega (x - Xc)``.

* square (type 1): the rectangle ``Xdim x Zdim`` with bottom-left corner
  ``(x_BottomLeft, z_BottomLeft)``; mass ``rho0 sw Xdim Zdim`` and
  ``I = m (Xdim^2 + Zdim^2) / 12 + m |shift|^2`` (parallel-axis theorem);
* antifer (type 2): the symmetric trapezoid ``bottom``, ``top``, ``height`` on the lattice;
  mass ``rho0 sw (b + a) H / 2``, centroid height ``H (2a + b) / (3 (a + b))``, ``I`` the exact
  polar moment of the trapezoid about its centroid plus ``m |shift|^2``; under
  ``sphysics_compat`` the original's dimensionally inconsistent expression instead
  (docs/spec/compat.md §defects); ``Xdim, Zdim`` in the file are the input ``bottom, height``.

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
    """Second moment of area about the centroid per unit area (under compat, an antifer's
    inertia over its mass: the original's expression, module docstring)."""
    pivot: tuple[float, float]
    """The point the body is rotated about: its centre of gravity (square) or the lattice
    bottom-left corner (antifer)."""
    sides: tuple[tuple[NDArray[np.float64], NDArray[np.float64]], ...] = ()
    """An antifer's faces on the lattice, unrotated (empty for a square: see `_sides`)."""

    def rotate(self, x: NDArray[np.float64], z: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
        """Rotate points by the body angle about its pivot."""
        a = math.radians(self.spec.angle_deg)
        if a == 0.0:
            return x, z
        xc, zc = self.pivot
        c, s = math.cos(a), math.sin(a)
        return xc + c * (x - xc) - s * (z - zc), zc + s * (x - xc) + c * (z - zc)

    def keep_fluid(self, x: NDArray[np.float64], z: NDArray[np.float64], dx: float) -> NDArray[np.bool_]:
        """Mask of points outside the body grown by ``0.99 dx``."""
        a = math.radians(self.spec.angle_deg)
        xc, zc = self.pivot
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


def make_body(spec: FloatingBody, dx: float, dz: float, *, sphysics_compat: bool = False) -> Body:
    """Shape, centre and inertia of a floating body (module docstring)."""
    x0, z0 = spec.x_bottom_left, spec.z_bottom_left
    if spec.body_type != BodyShape.SQUARE:
        return _antifer(spec, dx, dz, sphysics_compat)
    w, h = spec.dims
    corners = np.array([[x0, z0], [x0, z0 + h], [x0 + w, z0 + h], [x0 + w, z0]])
    area, cx, cz = w * h, x0 + w / 2, z0 + h / 2
    inertia = (w * w + h * h) / 12.0
    centre = (cx + spec.x_shift_cog, cz + spec.z_shift_cog)
    return Body(spec, corners, centre, (cx, cz), area, inertia, centre)


def antifer_lattice(spec: FloatingBody, dx: float, dz: float) -> tuple[float, int, int, int, int, int, int]:
    """``r, N_sb, N_fb, N_st, N_ft, L_s, L_f`` of an antifer (module docstring)."""
    bot, top, h = spec.dims
    xb, zb = spec.x_bottom_left, spec.z_bottom_left
    r = 0.5 * (1.0 - top / bot)
    return (
        r, nint(xb / dx), nint((xb + bot) / dx), nint((xb + r * bot) / dx), nint((xb + bot - r * bot) / dx),
        nint(zb / dz), nint((zb + h) / dz),
    )  # fmt: skip


def antifer_inertia(bot: float, top: float, h: float, sphysics_compat: bool = False) -> float:
    """Polar moment of a symmetric trapezoid about its centroid over its density [m^4].

    Exact: ``H [16 H^2 ab + 4 H^2 (a^2 + b^2) + 3a^4 + 6a^3 b + 6a^2 b^2 + 6ab^3 + 3b^4] / (144 (a + b))``
    (the sum of ``I_x = H^3 (a^2 + 4ab + b^2) / (36 (a + b))`` and ``I_z = H (a + b)(a^2 + b^2) / 48``).
    Compat: the original's expression, without the factor H and with ``6a^2 b + 6ab^2`` for the
    cubic terms (docs/spec/compat.md §defects).
    """
    a, b = top, bot
    if sphysics_compat:
        quartic = 3 * a**4 + 6 * a * a * b * b + 6 * a * a * b + 6 * a * b * b + 3 * b**4
        return (16 * h * h * a * b + 4 * h * h * (a * a + b * b) + quartic) / (144 * (a + b))
    quartic = 3 * a**4 + 6 * a**3 * b + 6 * a * a * b * b + 6 * a * b**3 + 3 * b**4
    return h * (16 * h * h * a * b + 4 * h * h * (a * a + b * b) + quartic) / (144 * (a + b))


def _antifer(spec: FloatingBody, dx: float, dz: float, sphysics_compat: bool) -> Body:
    r, nsb, nfb, nst, nft, ls, lf = antifer_lattice(spec, dx, dz)
    xm, zm = nsb * dx, ls * dz
    bot, top, h = (nfb - nsb) * dx, (nft - nst) * dx, (lf - ls) * dz
    rise = lf - ls
    k = np.arange(rise + 1)
    step = r * bot / rise
    left = (xm + k * step, zm + k * dz)
    x_tl, z_top = float(left[0][-1]), float(left[1][-1])
    top_face = (x_tl + np.arange(nft - nst + 1) * dx, np.full(nft - nst + 1, z_top))
    x_tr = float(top_face[0][-1])
    right = (x_tr + k * step, z_top - k * dz)
    x_br = float(right[0][-1])
    n_bottom = int(math.floor((x_br - xm) / dx + 0.5))
    xs = x_br - np.arange(n_bottom + 1) * dx
    xs = xs[xs > xm + 1e-6 * dx]
    bottom = (xs, np.full(len(xs), zm))
    corners = np.array([[xm, zm], [x_tl, z_top], [x_tr, z_top], [x_br, zm]])
    area = 0.5 * (bot + top) * h
    zbar = h * (2 * top + bot) / (3 * (top + bot))
    a = math.radians(spec.angle_deg)
    c, s = math.cos(a), math.sin(a)
    cx, cz = xm + c * bot / 2 - s * zbar, zm + s * bot / 2 + c * zbar
    inertia = antifer_inertia(bot, top, h, sphysics_compat) / area
    centre = (cx + spec.x_shift_cog, cz + spec.z_shift_cog)
    sides = tuple(
        (np.asarray(fx, np.float64), np.asarray(fz, np.float64)) for fx, fz in (left, top_face, right, bottom)
    )
    return Body(spec, corners, centre, (xm + bot / 2, zm + zbar), area, inertia, (xm, zm), sides)


def square_corners(spec: FloatingBody, dx: float, dz: float) -> NDArray[np.float64]:
    """A square body's outline corners on the lattice (module docstring), clockwise from bottom left."""
    (w, h), xb, zb = spec.dims[:2], spec.x_bottom_left, spec.z_bottom_left
    x0, x1 = nint(xb / dx) * dx, nint((xb + w) / dx) * dx
    z0 = max(nint(zb / dz) * dz, zb)
    z1 = z0 + (nint((zb + h) / dz) - nint(zb / dz)) * dz
    return np.array([[x0, z0], [x0, z1], [x1, z1], [x1, z0]])


def _sides(body: Body, dx: float, dz: float) -> list[tuple[NDArray[np.float64], NDArray[np.float64]]]:
    if body.sides:
        return list(body.sides)
    sides = []
    pts = square_corners(body.spec, dx, dz)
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
