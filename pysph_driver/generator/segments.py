"""Boundary particles as ordered segments with neighbour pointers (docs/spec/generator.md §layout,
docs/spec/formats.md §NORMALS).

Each generator routine appends *segments* (a run of boundary particles) to a
:class:`Boundary`. For the repulsive boundary (iBC = 1) a segment can be a
*chain*: every particle points to its neighbours ``i - 1`` and ``i + 1`` (the
end points point to themselves), and the fluid lies to the left of the
direction ``i_minus1 -> i_plus1``. A chain built with ``reverse=True`` swaps the
two pointers (the Case3 paddle: ``i_minus1 = i + 1``), which turns the normal
round. Segments that are not chains (dynamic boundaries, gates) point to
themselves.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

Points = tuple[NDArray[np.float64], NDArray[np.float64]]
PointsLike = tuple[ArrayLike, ArrayLike]
"""What :meth:`Boundary.add` takes: x and z, any arrays of reals (converted to float64)."""


@dataclass
class Boundary:
    """Boundary particles in index order, with their pointers (0-based, global)."""

    x: list[NDArray[np.float64]] = field(default_factory=list)
    z: list[NDArray[np.float64]] = field(default_factory=list)
    minus: list[NDArray[np.int64]] = field(default_factory=list)
    plus: list[NDArray[np.int64]] = field(default_factory=list)
    count: int = 0

    def add(
        self, pts: PointsLike, *, chain: bool = False, reverse: bool = False, closed: bool = False
    ) -> tuple[int, int]:
        """Append a segment; return its ``(first, last + 1)`` 0-based index range.

        ``closed`` makes a chain a loop (the ends point to each other).
        """
        x = np.asarray(pts[0], dtype=np.float64).ravel()
        z = np.broadcast_to(np.asarray(pts[1], dtype=np.float64), x.shape).ravel().copy()
        n = len(x)
        idx = np.arange(self.count, self.count + n, dtype=np.int64)
        if chain and n:
            lo = np.concatenate([idx[-1:] if closed else idx[:1], idx[:-1]])
            hi = np.concatenate([idx[1:], idx[:1] if closed else idx[-1:]])
            lo, hi = (hi, lo) if reverse else (lo, hi)
        else:
            lo = hi = idx
        self.x.append(x)
        self.z.append(z)
        self.minus.append(lo)
        self.plus.append(hi)
        start = self.count
        self.count += n
        return start, self.count

    def add_all(self, segments: list[PointsLike], *, chain: bool = False) -> tuple[int, int]:
        """Append several plain (or forward-chained) segments; return the overall range."""
        start = self.count
        for seg in segments:
            self.add(seg, chain=chain)
        return start, self.count

    def arrays(self) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.int64], NDArray[np.int64]]:
        """``x, z, i_minus1, i_plus1`` (0-based pointers) of all segments so far."""

        def cat(parts: list, dtype: type) -> NDArray:
            return np.concatenate(parts) if parts else np.zeros(0, dtype=dtype)

        return (
            cat(self.x, np.float64),
            cat(self.z, np.float64),
            cat(self.minus, np.int64),
            cat(self.plus, np.int64),
        )
