"""Moving gates (docs/spec/motion.md §gate, docs/spec/formats.md §objects).

Two columns whatever the iBC: ``(Xwall, k dz)`` for ``k = nint(ZZmin/dz)..nint(ZZmax/dz)``
and ``(Xwall + dx/2, (k + 1/2) dz)`` for the same ``k`` with ``(k + 1/2) dz <= ZZmax``
(65 particles for the demo Case2 gate, as the original count requires). The rows
alternate, bottom to top: each ``(Xwall, k dz)`` is followed by its staggered
partner, as in the original's Case2 IPART (rows 932-996).
"""

from __future__ import annotations

import numpy as np

from ..casefile.model import Gate
from ..legacy import objects as legacy
from .lattice import nint, single
from .segments import Boundary


def gate_particles(gate: Gate, dx: float, dz: float, b: Boundary) -> tuple[int, int]:
    """Append the gate BPs to ``b``; return the 0-based index range."""
    k = np.arange(nint(gate.z_min / dz), nint(gate.z_max / dz) + 1)
    x = np.stack([np.full(len(k), gate.x_wall), np.full(len(k), gate.x_wall + 0.5 * dx)], axis=1).ravel()
    z = np.stack([k * dz, (k + 0.5) * dz], axis=1).ravel()
    keep = np.ones(len(x), dtype=bool)
    keep[1::2] = (k + 0.5) * dz <= gate.z_max + 1e-9 * dz
    start, _ = b.add((x[keep], z[keep]))
    return start, b.count


def legacy_gate(gate: Gate | None, first: int, last: int) -> legacy.Gate:
    """The ``gate`` file contents (1-based particle range ``first..last``)."""
    if gate is None:
        return legacy.Gate(0)
    f = lambda v: float(single(v))  # noqa: E731
    return legacy.Gate(1, first, last, f(gate.vx), f(gate.vz), f(gate.tgate))
