"""Floating-body outputs of the solver: ``Floating_Bodies.RESTART`` and ``MovingBodyHistory.out``
(docs/spec/formats.md §misc-outputs).

``Floating_Bodies.RESTART`` has the layout of ``Floating_Bodies.txt`` (docs/spec/formats.md §objects,
list-directed) with the current centre, velocity and spin; the original rewrites
it at every PART/DETPART/EPART output, also when there are no bodies (then two
lines ``0``). Its reals are written as the original's default REALs (``G16.9``
of the single-precision value), also the centre: kind_XZ is not recorded in
INDAT, so a double-precision case's 17-digit centre is not reproduced.

``MovingBodyHistory.out`` is opened and never written by the original (0 bytes,
docs/spec/formats.md §misc-outputs). sphdrive writes one line per body and output, ``format(e16.8, i8,
6e16.8)``: time, body number, X, Z, U, W, Omega (anticlockwise-positive) and the
angle turned since the start (anticlockwise, rad).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import LegacyFormatError
from ._common import atomic_write_text, read_lines
from .fortran_format import format_e, format_i, list_int, list_real, parse_fortran_float
from .objects import _FB_INTS, _FB_RECORDS, FloatingBodies

__all__ = ["BodyHistory", "read_body_history", "write_body_history", "write_floating_bodies_restart"]

PathLike = str | os.PathLike[str]
HISTORY_COLUMNS = ("time", "body", "X", "Z", "U", "W", "Omega", "theta")


def _single(x: float) -> str:
    return list_real(float(np.float32(x)))


def write_floating_bodies_restart(
    path: PathLike,
    fb: FloatingBodies | None,
    state: ArrayLike | None = None,
) -> Path:
    """Write ``Floating_Bodies.RESTART`` atomically.

    Parameters
    ----------
    fb
        The bodies as read from ``Floating_Bodies.txt``; ``None`` or no bodies: the two lines ``0``.
    state
        ``(n, >= 5)``: X, Z, U, W, Omega of each body now (Omega in the sign of the file).
    """
    if fb is None or fb.iopt_FloatingBodies != 1 or not fb.bodies:
        return atomic_write_text(path, list_int(0) + "\n" + list_int(0) + "\n")
    bodies = fb.bodies
    if state is not None:
        s = np.asarray(state, dtype=np.float64)
        bodies = tuple(
            replace(
                b,
                Box_XC=float(r[0]),
                Box_ZC=float(r[1]),
                bigU=float(r[2]),
                bigW=float(r[3]),
                bigOmega=float(r[4]),
            )
            for b, r in zip(bodies, s, strict=True)
        )
    rec = [list_int(fb.iopt_FloatingBodies), list_int(fb.nbfm)]
    for body in bodies:
        for names in _FB_RECORDS:
            conv = list_int if names[0] in _FB_INTS else _single
            rec.append("".join(conv(getattr(body, n)) for n in names))
    return atomic_write_text(path, "".join(r + "\n" for r in rec))


@dataclass
class BodyHistory:
    """Rows of ``MovingBodyHistory.out`` (see the module docstring); ``body`` is 1-based."""

    time: NDArray[np.float64]
    body: NDArray[np.int64]
    X: NDArray[np.float64]
    Z: NDArray[np.float64]
    U: NDArray[np.float64]
    W: NDArray[np.float64]
    Omega: NDArray[np.float64]
    theta: NDArray[np.float64]

    def of_body(self, k: int) -> NDArray[np.float64]:
        """``(rows, 7)`` time, X, Z, U, W, Omega, theta of body ``k`` (1-based)."""
        m = self.body == k
        return np.column_stack(
            [self.time[m], self.X[m], self.Z[m], self.U[m], self.W[m], self.Omega[m], self.theta[m]]
        )


def format_history_rows(time: float, state: ArrayLike) -> str:
    """The lines of one output: ``state`` is ``(n, >= 6)`` X, Z, U, W, Omega, theta per body."""
    s = np.asarray(state, dtype=np.float64)
    return "".join(
        format_e([time]) + format_i(k + 1, 8) + format_e(r[:6]).rstrip("\n") + "\n" for k, r in enumerate(s)
    )


def write_body_history(path: PathLike, text: str) -> Path:
    """Write the accumulated lines of ``MovingBodyHistory.out`` atomically."""
    return atomic_write_text(path, text)


def read_body_history(path: PathLike) -> BodyHistory:
    """Read ``MovingBodyHistory.out`` as sphdrive writes it (an empty file gives no rows)."""
    rows = []
    for i, line in enumerate(read_lines(path), start=1):
        if not line.strip():
            continue
        if len(line) != 16 + 8 + 6 * 16:
            raise LegacyFormatError(path, i, f"line has {len(line)} columns, expected 120 (e16.8,i8,6e16.8)")
        try:
            vals = [parse_fortran_float(line[0:16]), float(int(line[16:24]))]
            vals += [parse_fortran_float(line[24 + 16 * k : 40 + 16 * k]) for k in range(6)]
        except ValueError as exc:
            raise LegacyFormatError(path, i, f"bad field: {exc}") from None
        rows.append(vals)
    a = np.array(rows, dtype=np.float64).reshape(-1, 8)
    return BodyHistory(a[:, 0], a[:, 1].astype(np.int64), *(a[:, k] for k in range(2, 8)))
