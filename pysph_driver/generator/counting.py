"""Particle counts of a case without generating the particles (used by :mod:`pysph_driver.check.estimate`).

Boundary particles lie on lines, so their count is taken by running the generator's
own boundary routines on a :class:`CountingBoundary`, which keeps only the count
(the short 1-D coordinate arrays of one segment are built and dropped). The one
2-D boundary lattice, a solid obstacle, is counted column by column.

Fluid particles are counted column by column of each fill lattice
(:class:`~.fill.FillLattice`): in a column the tests of the generator keep a
contiguous run of rows, found by bisection with the generator's own test
expressions, so the count is exact and costs ``O(columns x log(rows))``.
Objects that clear fluid are of two kinds:

* *monotone* in a column (a paddle, a trapezoid): the rows they keep are a prefix or
  a suffix of the column, found by bisection as well (exact);
* *local* (a floating body, the wedge): the points inside the object's bounding box
  are tested one by one with the generator's mask (exact), unless the box holds more
  than :data:`LOCAL_POINTS` candidates; then every ``s``-th column and row is tested
  and the result scaled by ``s^2`` (statistical, relative error about ``s`` times the
  box perimeter over its area).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import partial

import numpy as np
from numpy.typing import NDArray

from ..casefile.model import Obstacle, Trapezoid
from ..options import ObstacleKind
from .fill import FillLattice
from .objects import obstacle_particles, solid_keep, solid_lattice
from .segments import Boundary, PointsLike

Mask = Callable[[NDArray[np.float64], NDArray[np.float64]], NDArray[np.bool_]]

LOCAL_POINTS = 2_000_000
"""Largest number of candidate points tested one by one in the box of a local object."""


class CountingBoundary(Boundary):
    """A :class:`Boundary` that only counts its particles (no arrays are kept)."""

    def add(
        self, pts: PointsLike, *, chain: bool = False, reverse: bool = False, closed: bool = False
    ) -> tuple[int, int]:
        """Count a segment; return its ``(first, last + 1)`` 0-based index range."""
        start = self.count
        self.count += int(np.size(pts[0]))
        return start, self.count


@dataclass(frozen=True)
class LocalMask:
    """An object that clears fluid inside a bounded region: its mask and bounding box."""

    keep: Mask
    x_min: float
    x_max: float
    z_min: float
    z_max: float


def count_obstacle(ob: Obstacle | Trapezoid, ibc: int, dx: float, dz: float, b: CountingBoundary) -> None:
    """Add the boundary particles of one obstacle to ``b`` (a solid one counted by columns)."""
    if not (isinstance(ob, Obstacle) and ob.kind == ObstacleKind.SOLID):
        obstacle_particles(ob, ibc, dx, dz, b)
        return
    ni, nk = solid_lattice(ob, dx, dz)
    sx, sz = dx / ob.ndens, dz / ob.ndens
    x = ob.x_min + np.arange(ni, dtype=np.float64) * sx
    lo, hi = true_rows(lambda xs, k: solid_keep(ob, xs, ob.z_min + k * sz), x, nk)
    b.count += int(np.maximum(hi - lo, 0).sum())


def _top_test(lat: FillLattice, s: int, xs: NDArray[np.float64], k: NDArray[np.int64]) -> NDArray[np.bool_]:
    return lat.top_ok(lat.z(k.astype(np.float64), s))


def _bed_test(lat: FillLattice, s: int, xs: NDArray[np.float64], k: NDArray[np.int64]) -> NDArray[np.bool_]:
    return lat.bed_ok(xs, lat.z(k.astype(np.float64), s))


def _mask_test(
    lat: FillLattice, s: int, m: Mask, shift: float, xs: NDArray[np.float64], k: NDArray[np.int64]
) -> NDArray[np.bool_]:
    """``m`` at the lattice points, moved back by ``shift`` of a cell (0.5: the partner points)."""
    return m(xs - shift * lat.dx * s, lat.z(k.astype(np.float64), s) - shift * lat.dz * s)


def true_rows(
    test: Callable[[NDArray[np.float64], NDArray[np.int64]], NDArray[np.bool_]],
    x: NDArray[np.float64],
    nk: int,
) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Rows ``[lo, hi)`` of each column where ``test`` holds, for a test monotone in the row.

    ``test(x, k)`` evaluates the test at column positions ``x`` and integer rows ``k``
    (arrays of the same length); for every column it must be true on a prefix or on a
    suffix of the rows ``0..nk-1`` (or on all or none). Found by bisection, with the
    test itself, so rounding is that of the generator.
    """
    n = len(x)
    if nk <= 0 or n == 0:
        return np.zeros(n, np.int64), np.zeros(n, np.int64)
    first = test(x, np.zeros(n, np.int64))
    last = test(x, np.full(n, nk - 1, np.int64))
    lo_k, hi_k = np.zeros(n, np.int64), np.full(n, nk - 1, np.int64)
    changes = first != last
    while True:
        active = changes & (hi_k - lo_k > 1)
        if not active.any():
            break
        idx = np.nonzero(active)[0]
        mid = (lo_k[idx] + hi_k[idx]) // 2
        same = test(x[idx], mid) == first[idx]
        lo_k[idx] = np.where(same, mid, lo_k[idx])
        hi_k[idx] = np.where(same, hi_k[idx], mid)
    # hi_k: the first row where the test differs from row 0 (for the columns that change)
    lo = np.where(first, 0, np.where(changes, hi_k, 0))
    hi = np.where(first, np.where(changes, hi_k, nk), np.where(changes, nk, 0))
    return lo.astype(np.int64), hi.astype(np.int64)


def count_fill(
    lat: FillLattice,
    monotone: Sequence[Mask],
    local: Sequence[LocalMask],
    partner: Sequence[Mask] = (),
) -> tuple[int, bool]:
    """Fluid particles of one fill region outside every object; returns ``(count, exact)``.

    ``monotone`` and ``local`` are the ``keep(x, z)`` masks of the objects (see the module
    docstring); ``partner`` are monotone masks that test a BCC point at its SC partner
    (a paddle; :func:`.fill.partner_points`). The result equals ``len(fluid_region(...)[0])``
    when ``exact``.
    """
    total, exact = 0, True
    cols = np.arange(lat.ni, dtype=np.int64)
    for sub in lat.sublattices:
        x = lat.x(cols.astype(np.float64), sub)
        tests: list[Callable[[NDArray[np.float64], NDArray[np.int64]], NDArray[np.bool_]]] = [
            partial(_top_test, lat, sub)
        ]
        if lat.has_bed_test(sub):
            tests.append(partial(_bed_test, lat, sub))
        tests += [partial(_mask_test, lat, sub, m, 0.0) for m in monotone]
        tests += [partial(_mask_test, lat, sub, m, 0.5) for m in partner]
        lo = np.zeros(lat.ni, np.int64)
        hi = np.where(lat.column_ok(x, sub), lat.nk, 0).astype(np.int64)
        for test in tests:
            t_lo, t_hi = true_rows(test, x, lat.nk)
            lo, hi = np.maximum(lo, t_lo), np.minimum(hi, t_hi)
        total += int(np.maximum(hi - lo, 0).sum())
        for j, obj in enumerate(local):
            removed, ok = _removed_by(lat, sub, x, lo, hi, obj, local[:j])
            total -= removed
            exact &= ok
    return total, exact


def _removed_by(
    lat: FillLattice,
    sub: int,
    x: NDArray[np.float64],
    lo: NDArray[np.int64],
    hi: NDArray[np.int64],
    obj: LocalMask,
    earlier: Sequence[LocalMask],
) -> tuple[int, bool]:
    """Points kept by the lattice tests that ``obj`` clears and no earlier local object does."""
    c0 = int(np.searchsorted(x, obj.x_min, side="left"))
    c1 = int(np.searchsorted(x, obj.x_max, side="right"))
    if c1 <= c0 or lat.nk == 0:
        return 0, True
    shift = 0.5 * lat.dz if sub else 0.0
    k0 = max(math.floor((obj.z_min - shift) / lat.dz) - 1, 0)
    k1 = min(math.ceil((obj.z_max - shift) / lat.dz) + 2, lat.nk)
    if k1 <= k0:
        return 0, True
    size = (c1 - c0) * (k1 - k0)
    step = max(math.ceil(math.sqrt(size / LOCAL_POINTS)), 1)
    cols = np.arange(c0, c1, step)
    rows = np.arange(k0, k1, step)
    xs = np.repeat(x[cols], len(rows))
    ks = np.tile(rows, len(cols))
    zs = lat.z(ks.astype(np.float64), sub)
    inside_run = (ks >= np.repeat(lo[cols], len(rows))) & (ks < np.repeat(hi[cols], len(rows)))
    cleared = inside_run & ~obj.keep(xs, zs)
    for other in earlier:
        cleared &= other.keep(xs, zs)
    return int(cleared.sum()) * step * step, step == 1
