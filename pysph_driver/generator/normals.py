"""``NORMALS.init`` for the repulsive boundary (iBC = 1; docs/spec/formats.md §NORMALS).

For boundary particle ``i`` with neighbour pointers ``i_minus1``, ``i_plus1`` the
tangent is ``t = r(i_plus1) - r(i_minus1)`` and the unit normal, pointing into
the fluid, is ``n = (-t_z, t_x) / |t|``; an end point (a pointer to itself)
takes the normal of its neighbour, as in the Case3 file. SPHysicsgen2D does this in single
precision from single-precision positions, and writes those positions; the
emulation here reproduces the Case3 file to the printed digit.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..legacy.normals import Normals


def compute_normals(
    x: NDArray[np.float64],
    z: NDArray[np.float64],
    minus: NDArray[np.int64],
    plus: NDArray[np.int64],
    *,
    legacy_precision: bool = True,
) -> Normals:
    """Normals of the boundary particles ``x, z`` (0-based pointers ``minus``, ``plus``)."""
    dtype = np.float32 if legacy_precision else np.float64
    xs, zs = np.asarray(x).astype(dtype), np.asarray(z).astype(dtype)
    tx = xs[plus] - xs[minus]
    tz = zs[plus] - zs[minus]
    norm = np.sqrt(tx * tx + tz * tz)
    safe = np.where(norm > 0, norm, dtype(1.0))
    xnb = np.where(norm > 0, -tz / safe, dtype(0.0))
    znb = np.where(norm > 0, tx / safe, dtype(0.0))
    n = len(xs)
    idx = np.arange(n)
    end = (minus == idx) | (plus == idx)
    other = np.where(minus == idx, plus, minus)
    interior = end & ~((minus[other] == other) | (plus[other] == other))  # not a 2-point segment
    xnb = np.where(interior, xnb[other], xnb)
    znb = np.where(interior, znb[other], znb)
    return Normals(
        xnb.astype(np.float64),
        znb.astype(np.float64),
        np.arange(1, n + 1),
        np.zeros(n, dtype=np.int64),
        np.asarray(minus) + 1,
        np.asarray(plus) + 1,
        xs.astype(np.float64),
        zs.astype(np.float64),
    )
