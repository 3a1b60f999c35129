"""A set of particles in SPHysics index order (boundaries first, then fluid)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
"""A float64 array (spelt once here: inside ParticleSet, ``np`` is the particle count)."""

COLUMNS: tuple[str, ...] = ("x", "z", "u", "w", "rho", "p", "mass")
"""Column order of IPART / PART_#### rows (docs/spec/formats.md §IPART, docs/spec/formats.md §PART)."""


@dataclass
class ParticleSet:
    """Particle arrays in SPHysics order.

    Rows ``0 .. nbf-1`` are fixed boundary particles, ``nbf .. nbfm-1`` forced
    moving boundary particles (paddle, gate, wedge), ``nbfm .. nb-1`` floating
    bodies and ``nb .. np-1`` fluid (0-based; SPHysics counts from 1).

    Attributes
    ----------
    x, z : positions [m]
    u, w : velocities [m/s]
    rho : density [kg/m^3]
    p : gauge pressure [Pa]
    mass : mass per unit width [kg/m]
    nb : number of boundary particles
    nbf : number of fixed boundary particles
    nbfm : last index (1-based) of forced-moving boundary particles; defaults to ``nbf``
    """

    x: NDArray[np.float64]
    z: NDArray[np.float64]
    u: NDArray[np.float64]
    w: NDArray[np.float64]
    rho: NDArray[np.float64]
    p: NDArray[np.float64]
    mass: NDArray[np.float64]
    nb: int
    nbf: int
    nbfm: int | None = None

    def __post_init__(self) -> None:
        n = len(self.x)
        for name in COLUMNS:
            arr = np.ascontiguousarray(getattr(self, name), dtype=np.float64)
            if arr.shape != (n,):
                raise ValueError(f"column {name} has shape {arr.shape}, expected ({n},)")
            setattr(self, name, arr)
        if self.nbfm is None:
            self.nbfm = self.nbf
        if not 0 <= self.nbf <= self.nbfm <= self.nb <= n:
            raise ValueError(
                f"inconsistent counts: need 0 <= nbf({self.nbf}) <= nbfm({self.nbfm}) "
                f"<= nb({self.nb}) <= np({n})"
            )

    @property
    def np(self) -> int:
        """Total number of particles."""
        return len(self.x)

    @property
    def n_fluid(self) -> int:
        """Number of fluid particles."""
        return self.np - self.nb

    def as_table(self) -> FloatArray:
        """Return an ``(np, 7)`` array in IPART column order."""
        return np.column_stack([getattr(self, c) for c in COLUMNS])

    @classmethod
    def from_table(cls, table: FloatArray, nb: int, nbf: int, nbfm: int | None = None) -> ParticleSet:
        """Build from an ``(np, 7)`` array in IPART column order."""
        t = np.asarray(table, dtype=np.float64)
        x, z, u, w, rho, p, mass = (t[:, i].copy() for i in range(7))
        return cls(x, z, u, w, rho, p, mass, nb=nb, nbf=nbf, nbfm=nbfm)
