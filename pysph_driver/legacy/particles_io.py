"""IPART, PART_####, EPART and DETPART_####: one particle per line, ``format(7e16.8)``.

Columns ``x z u w rho p mass`` (docs/spec/formats.md §IPART, docs/spec/formats.md §PART); rows in SPHysics
index order
(boundary particles first). Reading is strict on the fixed 16-character
fields, as SPHysics' formatted read is; trailing blanks and CRLF are allowed.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import LegacyFormatError
from ..particles import COLUMNS, ParticleSet
from ._common import atomic_write_text, read_fixed_table
from .fortran_format import format_e

__all__ = [
    "check_particle_rows",
    "count_rows",
    "format_particle_table",
    "read_particle_file",
    "read_particle_table",
    "write_particle_file",
]

_CHUNK = 1 << 20


def count_rows(path: str | os.PathLike[str]) -> int:
    """Number of rows of a particle file as :func:`read_particle_table` counts them, without parsing.

    Blank lines at the end do not count (blank lines inside do, and the reader rejects
    them). The file is read in 1 MiB chunks, so counting a large file costs no memory.
    """
    newlines = 0
    rows = 0
    with open(path, "rb") as fh:
        while chunk := fh.read(_CHUNK):
            content = chunk.rstrip()
            if content:
                rows = newlines + content.count(b"\n") + 1
            newlines += chunk.count(b"\n")
    return rows


def _counts_text(n_particles: int, nb: int | None, nbf: int | None) -> str:
    if nb is None:
        return f"np = {n_particles}"
    fixed = f": {nbf} fixed" if nbf is not None and nbf != nb else ""
    return f"np = {n_particles} ({nb} boundary{fixed} + {n_particles - nb} fluid)"


def check_particle_rows(
    path: str | os.PathLike[str], n_particles: int, nb: int | None = None, nbf: int | None = None
) -> int:
    """Check that a particle file (IPART, PART_####, EPART) has exactly the ``np`` rows of INDAT.

    Cheap (see :func:`count_rows`): meant to run before any work is done on a case directory.

    Parameters
    ----------
    path
        The file.
    n_particles, nb, nbf
        ``np``, ``nb`` and ``nbf`` from INDAT (the boundary counts only for the message).

    Returns
    -------
    int
        The number of rows (``n_particles``).

    Raises
    ------
    LegacyFormatError
        ``"<file>:<row>: <n> rows, but INDAT says np = ... (nb boundary + fluid): the file is
        truncated"`` (row = the first missing row) or ``"...: <k> rows too many"`` (row =
        the first extra row).
    """
    rows = count_rows(path)
    name = Path(path).name
    expected = _counts_text(n_particles, nb, nbf)
    if rows < n_particles:
        raise LegacyFormatError(path, rows + 1, f"{name} has {rows} rows, but INDAT says {expected}: "
                                f"the file is truncated ({n_particles - rows} missing)")  # fmt: skip
    if rows > n_particles:
        raise LegacyFormatError(path, n_particles + 1, f"{name} has {rows} rows, but INDAT says {expected}: "
                                f"{rows - n_particles} rows too many")  # fmt: skip
    return rows


def read_particle_table(path: str | os.PathLike[str], n_particles: int | None = None) -> NDArray[np.float64]:
    """Read an IPART-style file into an ``(np, 7)`` float64 array.

    Parameters
    ----------
    path
        The file.
    n_particles
        ``np`` from INDAT: the exact number of rows expected (``None``: any).

    Raises
    ------
    LegacyFormatError
        Naming the file and 1-based row: a line that is not 7 fields of 16
        characters, an unparsable or blank field, NaN/Infinity, or fewer/more
        rows than ``n_particles``.
    """
    return read_fixed_table(path, 7, 16, n_rows=n_particles, columns=COLUMNS, what="np (from INDAT)")


@overload
def read_particle_file(
    path: str | os.PathLike[str],
    nb: None = None,
    nbf: None = None,
    *,
    n_particles: int | None = None,
    nbfm: int | None = None,
) -> NDArray[np.float64]: ...
@overload
def read_particle_file(
    path: str | os.PathLike[str],
    nb: int,
    nbf: int,
    *,
    n_particles: int | None = None,
    nbfm: int | None = None,
) -> ParticleSet: ...
def read_particle_file(
    path: str | os.PathLike[str],
    nb: int | None = None,
    nbf: int | None = None,
    *,
    n_particles: int | None = None,
    nbfm: int | None = None,
) -> ParticleSet | NDArray[np.float64]:
    """Read IPART, PART_####, EPART or DETPART_####.

    Parameters
    ----------
    path
        The file.
    nb, nbf
        Boundary and fixed-boundary particle counts (INDAT lines 27, 28). With
        both, a :class:`ParticleSet` is returned; with neither, the raw
        ``(np, 7)`` table in column order ``x z u w rho p mass``.
    n_particles
        ``np`` from INDAT; when given, the file must have exactly that many rows
        (checked first, by :func:`check_particle_rows`).
    nbfm
        Last forced-moving boundary index (defaults to ``nbf``; see
        :class:`ParticleSet`).

    Raises
    ------
    LegacyFormatError
        See :func:`read_particle_table`; also when ``nb``/``nbf`` do not fit
        the file (e.g. ``nb`` larger than the number of rows).
    TypeError
        If only one of ``nb``, ``nbf`` is given.
    """
    if (nb is None) != (nbf is None):
        raise TypeError("give both nb and nbf (for a ParticleSet) or neither (for the raw table)")
    if n_particles is not None:
        check_particle_rows(path, n_particles, nb, nbf)
    table = read_particle_table(path, n_particles)
    if nb is None or nbf is None:
        return table
    try:
        return ParticleSet.from_table(table, nb=nb, nbf=nbf, nbfm=nbfm)
    except ValueError as exc:
        raise LegacyFormatError(path, 0, f"particle counts do not fit the file: {exc}") from None


def format_particle_table(particles: ParticleSet | ArrayLike) -> str:
    """Render particles (a :class:`ParticleSet` or an ``(n, 7)`` array) as ``7E16.8`` lines."""
    table = particles.as_table() if isinstance(particles, ParticleSet) else np.asarray(particles, np.float64)
    if table.ndim != 2 or table.shape[1] != 7:
        raise ValueError(f"expected an (n, 7) particle table, got shape {table.shape}")
    return format_e(table, 16, 8)


def write_particle_file(path: str | os.PathLike[str], particles: ParticleSet | ArrayLike) -> Path:
    """Write IPART / PART_#### / EPART / DETPART_#### atomically in ``format(7e16.8)``.

    Byte-identical to gfortran for the same values (float32 inputs are
    written from their exact binary value, as gfortran writes REAL*4).
    """
    return atomic_write_text(path, format_particle_table(particles))
