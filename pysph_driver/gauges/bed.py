"""Bed elevation under a gauge from the fixed boundary particles."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..particles import ParticleSet

__all__ = ["bed_elevation", "bed_profile"]


def bed_elevation(particles: ParticleSet, x: NDArray[np.float64], dx: float, h: float) -> NDArray[np.float64]:
    """Bed elevation z_b [m] at each gauge position ``x``.

    Method: take the fixed boundary particles (rows ``0 .. nbf-1``; moving
    paddles and floating bodies are ignored) within ``2h`` (at least ``2 dx``)
    of the gauge and, when fluid lies above the gauge (fluid particles within
    ``h`` in x), only those below the lowest of these fluid particles ("under
    the fluid column"), which excludes the upper part of side walls. On each
    side of the gauge, the nearest boundary column (particles within 0.6 dx of
    the nearest x) gives its highest particle; z_b interpolates linearly
    between the two (or takes the one side that exists). For a dry gauge no
    fluid filter is applied. NaN where no boundary particle is near.

    Parameters
    ----------
    particles
        A frame in SPHysics order (normally the initial one; fixed boundaries do not move).
    x
        Gauge positions [m].
    dx, h
        Particle spacing and smoothing length [m].
    """
    xb = particles.x[: particles.nbf]
    zb = particles.z[: particles.nbf]
    xf = particles.x[particles.nb :]
    zf = particles.z[particles.nb :]
    window = max(2.0 * h, 2.0 * dx)
    out = np.full(np.shape(x), np.nan)
    for g, xg in enumerate(np.asarray(x, dtype=np.float64)):  # loop over gauges only
        above = np.abs(xf - xg) <= h
        z_limit = zf[above].min() if above.any() else np.inf
        cand = (np.abs(xb - xg) <= window) & (zb < z_limit)
        sides = []
        for side in (xb <= xg, xb >= xg):
            sel = cand & side
            if not sel.any():
                continue
            x_near = xb[sel][np.argmin(np.abs(xb[sel] - xg))]
            column = sel & (np.abs(xb - x_near) <= 0.6 * dx)
            k = np.flatnonzero(column)[np.argmax(zb[column])]
            sides.append((xb[k], zb[k]))
        if len(sides) == 2 and sides[1][0] > sides[0][0]:
            (x0, z0), (x1, z1) = sides
            out[g] = z0 + (xg - x0) / (x1 - x0) * (z1 - z0)
        elif sides:
            out[g] = max(s[1] for s in sides)
    return out


def bed_profile(
    particles: ParticleSet, dx: float, h: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The bathymetry along the whole flume: :func:`bed_elevation` every ``dx`` over the fixed boundary.

    The same method as the gauges' bed, so a gauge's ``bed_elevation`` lies on this line
    (to the linear interpolation between profile points). Side walls show as steps up to
    their top where no fluid lies above them.

    Returns
    -------
    (x, z_b)
        Increasing x [m] from the first to the last fixed boundary column, and the bed
        elevation there [m]; points with no boundary particle near are left out.
    """
    xb = particles.x[: particles.nbf]
    if xb.size == 0:
        return np.empty(0), np.empty(0)
    x = np.arange(float(xb.min()), float(xb.max()) + 0.5 * dx, dx)
    z = bed_elevation(particles, x, dx, h)
    ok = np.isfinite(z)
    return x[ok], z[ok]
