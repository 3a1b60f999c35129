"""Vectorised neighbour search: particles binned into square cells of side 2h.

Particles are sorted by cell key with :func:`numpy.argsort`; the particles of
the 3 x 3 cells around each query point are found with
:func:`numpy.searchsorted` and expanded into flat (point, particle) pair arrays
without Python loops over particles or points. Cost: O(N log N) to build,
O((M + pairs) log N) per query of M points.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["MAX_PAIRS", "CellGrid", "Pairs"]

MAX_PAIRS = 50_000_000
"""Most (point, particle) candidate pairs one query expands (about 2 GB of pair arrays); a
query beyond it means a smoothing length far larger than the particle spacing."""

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]


class Pairs:
    """Flat pair arrays from :meth:`CellGrid.pairs`.

    Attributes
    ----------
    point : index of the query point of each pair
    particle : index (into the grid's particle arrays) of the neighbour
    rx, rz : ``x_point - x_particle``, ``z_point - z_particle`` [m]
    """

    __slots__ = ("particle", "point", "rx", "rz")

    def __init__(self, point: IntArray, particle: IntArray, rx: FloatArray, rz: FloatArray) -> None:
        self.point = point
        self.particle = particle
        self.rx = rx
        self.rz = rz


class CellGrid:
    """Particles at (x, z) sorted into cells of side ``cell`` (normally the kernel support 2h).

    Parameters
    ----------
    x, z
        Particle positions [m]; they must be finite.
    cell
        Cell side [m]; pairs are searched within this radius.
    """

    def __init__(self, x: FloatArray, z: FloatArray, cell: float) -> None:
        self.x = np.asarray(x, dtype=np.float64)
        self.z = np.asarray(z, dtype=np.float64)
        self.cell = float(cell)
        if self.x.size:
            self.x0 = float(self.x.min()) - self.cell
            self.z0 = float(self.z.min()) - self.cell
        else:
            self.x0 = self.z0 = 0.0
        ix, iz = self._cells(self.x, self.z)
        self.nx = int(ix.max()) + 2 if ix.size else 1
        self.nz = int(iz.max()) + 2 if iz.size else 1
        keys = ix * self.nz + iz
        self.order: IntArray = np.argsort(keys, kind="stable")
        self.keys = keys[self.order]

    def _cells(self, x: FloatArray, z: FloatArray) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        ix = np.floor((x - self.x0) / self.cell).astype(np.int64)
        iz = np.floor((z - self.z0) / self.cell).astype(np.int64)
        return ix, iz

    def pairs(self, px: FloatArray, pz: FloatArray) -> Pairs:
        """All (point, particle) pairs closer than ``cell``, for query points (px, pz)."""
        px = np.asarray(px, dtype=np.float64).ravel()
        pz = np.asarray(pz, dtype=np.float64).ravel()
        qix, qiz = self._cells(px, pz)
        owners, starts, ends = [], [], []
        index = np.arange(px.size)
        for ox in (-1, 0, 1):
            for oz in (-1, 0, 1):
                cx, cz = qix + ox, qiz + oz
                ok = (cx >= 0) & (cx < self.nx) & (cz >= 0) & (cz < self.nz)
                key = cx[ok] * self.nz + cz[ok]
                owners.append(index[ok])
                starts.append(np.searchsorted(self.keys, key, side="left"))
                ends.append(np.searchsorted(self.keys, key, side="right"))
        owner = np.concatenate(owners)
        start = np.concatenate(starts)
        count = np.concatenate(ends) - start
        total = int(count.sum())
        if total > MAX_PAIRS:
            from ..errors import GaugeError

            raise GaugeError(
                f"gauge sampling needs {total:,} particle pairs within {self.cell:g} m (the kernel "
                f"support 2h) for {px.size:,} points, more than {MAX_PAIRS:,}: is h in INDAT right?"
            )
        first = np.cumsum(count) - count
        offset = np.arange(total) - np.repeat(first, count)
        point = np.repeat(owner, count)
        particle = self.order[np.repeat(start, count) + offset]
        rx = px[point] - self.x[particle]
        rz = pz[point] - self.z[particle]
        keep = rx * rx + rz * rz < self.cell * self.cell
        return Pairs(point[keep], particle[keep], rx[keep], rz[keep])
