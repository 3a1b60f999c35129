"""Solver text outputs: ``DT``, ``ENERGY``, ``RESTART`` and ``VORT_####`` (docs/spec/formats.md §DT,
docs/spec/formats.md §ENERGY, docs/spec/formats.md §misc-outputs)."""

from __future__ import annotations

import os
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import LegacyFormatError
from ._common import atomic_write_text, read_fixed_table, read_lines, to_int, to_real, tokens_of
from .fortran_format import format_e, format_i, list_real_exact, parse_fortran_float

__all__ = [
    "DT_HEADER",
    "DtLog",
    "EnergyLog",
    "Restart",
    "read_dt",
    "read_energy",
    "read_restart",
    "read_vort",
    "write_dt",
    "write_energy",
    "write_restart",
    "write_vort",
]

PathLike = str | os.PathLike[str]
DT_HEADER = " time dt1 dt2 dt_new"
"""First line of DT as SPHysics writes it (list-directed string: leading blank)."""


def _as_columns(obj: object) -> None:
    """Coerce every dataclass field of ``obj`` to a 1-D float64 array of one common length."""
    n = None
    for f in fields(obj):  # type: ignore[arg-type]
        arr = np.ascontiguousarray(getattr(obj, f.name), dtype=np.float64).reshape(-1)
        if n is not None and arr.shape != (n,):
            raise ValueError(f"column {f.name} has {arr.size} values, expected {n}")
        n = arr.size
        object.__setattr__(obj, f.name, arr)


@dataclass
class DtLog:
    """The DT file: one row per ``poute`` call (PART, DETPART and EPART alike, in call order).

    Attributes
    ----------
    time : simulated time of the output [s]
    dt1 : force-based time step [s]
    dt2 : Courant + viscous time step [s]
    dt_new : CFL * min(dt1, dt2) [s]
    """

    time: NDArray[np.float64]
    dt1: NDArray[np.float64]
    dt2: NDArray[np.float64]
    dt_new: NDArray[np.float64]

    def __post_init__(self) -> None:
        _as_columns(self)

    def __len__(self) -> int:
        return len(self.time)


@dataclass
class EnergyLog:
    """The ENERGY file: fluid (``_p``) and boundary (``_b``) kinetic, potential and total energies.

    One row per energy call, starting at t = 0 (not aligned with PART files).
    """

    time: NDArray[np.float64]
    Eki_p: NDArray[np.float64]
    Epo_p: NDArray[np.float64]
    TE_p: NDArray[np.float64]
    Eki_b: NDArray[np.float64]
    Epo_b: NDArray[np.float64]
    TE_b: NDArray[np.float64]

    def __post_init__(self) -> None:
        _as_columns(self)

    def __len__(self) -> int:
        return len(self.time)

    def as_table(self) -> NDArray[np.float64]:
        """Return the ``(n, 7)`` table in file column order."""
        return np.column_stack([getattr(self, f.name) for f in fields(self)])


@dataclass(frozen=True)
class Restart:
    """The RESTART file, ``format(i8,e16.8,i8,e16.8)``: step, time, PART counter, dt."""

    itime: int
    time: float
    ngrab: int
    dt: float


# ----------------------------------------------------------------------------------------------- DT


def read_dt(path: PathLike) -> DtLog:
    """Read DT: a header line, then free-format lines of ``time dt1 dt2 dt_new``.

    Raises
    ------
    LegacyFormatError
        For a missing header, a line without exactly 4 values, an unparsable
        number or NaN/Infinity (file, 1-based line and column named).
    """
    lines = read_lines(path)
    first = next((i for i, ln in enumerate(lines) if ln.strip()), None)
    if first is None:
        raise LegacyFormatError(path, 1, f"empty file; expected the header {DT_HEADER.strip()!r}")
    try:
        [parse_fortran_float(t) for t in tokens_of(lines[first])]
    except ValueError:
        pass
    else:
        raise LegacyFormatError(path, first + 1, f"missing header line {DT_HEADER.strip()!r}")
    names = [f.name for f in fields(DtLog)]
    rows: list[list[float]] = []
    for i in range(first + 1, len(lines)):
        toks = tokens_of(lines[i])
        if not toks:
            continue
        if len(toks) != 4:
            raise LegacyFormatError(path, i + 1, f"expected 4 values ({' '.join(names)}), found {len(toks)}")
        rows.append([to_real(t, path, i + 1, n) for t, n in zip(toks, names, strict=True)])
    table = np.array(rows, dtype=np.float64).reshape(-1, 4)
    return DtLog(*(table[:, j] for j in range(4)))


def write_dt(path: PathLike, log: DtLog) -> Path:
    """Write DT atomically: the header, then one list-directed line per row (gfortran style)."""
    cols = [log.time, log.dt1, log.dt2, log.dt_new]
    body = "".join("".join(list_real_exact(float(v)) for v in row) + "\n" for row in zip(*cols, strict=True))
    return atomic_write_text(path, DT_HEADER + "\n" + body)


# ------------------------------------------------------------------------------------------- ENERGY


def read_energy(path: PathLike) -> EnergyLog:
    """Read ENERGY (``7E16.8`` rows: time, Eki_p, Epo_p, TE_p, Eki_b, Epo_b, TE_b).

    Raises
    ------
    LegacyFormatError
        As for particle files: wrong line width, bad or non-finite field.
    """
    names = [f.name for f in fields(EnergyLog)]
    table = read_fixed_table(path, 7, 16, columns=names)
    return EnergyLog(*(table[:, j] for j in range(7)))


def write_energy(path: PathLike, energy: EnergyLog) -> Path:
    """Write ENERGY atomically in ``format(7e16.8)``."""
    return atomic_write_text(path, format_e(energy.as_table(), 16, 8))


# ------------------------------------------------------------------------------------------ RESTART

_RESTART_FIELDS = (("itime", 0, 8), ("time", 8, 24), ("ngrab", 24, 32), ("dt", 32, 48))


def read_restart(path: PathLike) -> Restart:
    """Read RESTART: one line ``format(i8,e16.8,i8,e16.8)`` = itime, time, ngrab, dt.

    Raises
    ------
    LegacyFormatError
        If the file has not exactly one 48-column record or a field is bad.
    """
    lines = [(i, ln) for i, ln in enumerate(read_lines(path), start=1) if ln.strip()]
    if not lines:
        raise LegacyFormatError(
            path, 1, "empty file; expected one line itime time ngrab dt (i8,e16.8,i8,e16.8)"
        )
    if len(lines) > 1:
        raise LegacyFormatError(path, lines[1][0], "unexpected extra line; RESTART has one record")
    row, line = lines[0]
    if len(line) != 48:
        raise LegacyFormatError(path, row, f"line has {len(line)} columns, expected 48 (i8,e16.8,i8,e16.8)")
    vals: dict[str, int | float] = {}
    for name, a, b in _RESTART_FIELDS:
        what = f"{name} (columns {a + 1}-{b})"
        vals[name] = (
            to_int(line[a:b], path, row, what)
            if name in ("itime", "ngrab")
            else to_real(line[a:b], path, row, what)
        )
    return Restart(**vals)  # type: ignore[arg-type]


def write_restart(path: PathLike, restart: Restart) -> Path:
    """Write RESTART atomically in ``format(i8,e16.8,i8,e16.8)``."""
    text = (
        format_i(restart.itime, 8)
        + format_e(restart.time)
        + format_i(restart.ngrab, 8)
        + format_e(restart.dt)
    )
    return atomic_write_text(path, text + "\n")


# --------------------------------------------------------------------------------------------- VORT


def read_vort(path: PathLike, n_particles: int | None = None) -> NDArray[np.float64]:
    """Read VORT_####: ``format(1e16.8)``, one vorticity ω_y [1/s] per particle.

    Parameters
    ----------
    n_particles
        ``np`` from INDAT; when given, the file must have exactly that many rows.
    """
    return read_fixed_table(path, 1, 16, n_rows=n_particles, columns=["vorticity"], what="np (from INDAT)")[
        :, 0
    ]


def write_vort(path: PathLike, vorticity: ArrayLike) -> Path:
    """Write VORT_#### atomically in ``format(1e16.8)``."""
    return atomic_write_text(path, format_e(np.asarray(vorticity, np.float64).reshape(-1, 1), 16, 8))
