"""``NORMALS.init`` (iBC = 1 only, docs/spec/formats.md §NORMALS): boundary normals and neighbour pointers.

Written as ``(2(e16.8,' '),4(i6,' '),4(e16.8,' '))`` with 8 items per line
(2 reals, 4 integers, 2 reals; a trailing blank); read free-format.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ..errors import LegacyFormatError
from ._common import atomic_write_text, read_lines, to_int, to_real, tokens_of
from .fortran_format import format_e, format_i

__all__ = ["Normals", "read_normals", "write_normals"]

PathLike = str | os.PathLike[str]


@dataclass
class Normals:
    """``NORMALS.init`` (iBC = 1): per boundary particle the inward unit normal, indices, position.

    Attributes
    ----------
    xnb, znb : unit normal pointing into the fluid
    iabs : absolute (1-based) particle index
    irank : MPI rank placeholder (0)
    i_minus1, i_plus1 : 1-based indices of the neighbouring boundary particles
        (an end point points to itself)
    x, z : boundary-particle position [m]
    """

    xnb: NDArray[np.float64]
    znb: NDArray[np.float64]
    iabs: NDArray[np.int64]
    irank: NDArray[np.int64]
    i_minus1: NDArray[np.int64]
    i_plus1: NDArray[np.int64]
    x: NDArray[np.float64]
    z: NDArray[np.float64]

    def __post_init__(self) -> None:
        n = None
        for f in fields(self):
            dtype = np.int64 if f.name in _NORMAL_INTS else np.float64
            arr = np.ascontiguousarray(getattr(self, f.name), dtype=dtype).reshape(-1)
            if n is not None and arr.size != n:
                raise ValueError(f"column {f.name} has {arr.size} values, expected {n}")
            n = arr.size
            setattr(self, f.name, arr)

    def __len__(self) -> int:
        return len(self.xnb)


_NORMAL_INTS = frozenset({"iabs", "irank", "i_minus1", "i_plus1"})


def read_normals(path: PathLike, nb: int | None = None) -> Normals:
    """Read ``NORMALS.init``: 8 free-format values per line, ``nb`` lines (docs/spec/formats.md §NORMALS).

    Raises
    ------
    LegacyFormatError
        For a line without 8 values, a bad number/integer, or a row count
        different from ``nb`` (when given).
    """
    names = [f.name for f in fields(Normals)]
    cols: list[list[float | int]] = [[] for _ in names]
    lines = read_lines(path)
    for i, line in enumerate(lines, start=1):
        toks = tokens_of(line)
        if not toks:
            if any(ln.strip() for ln in lines[i:]):
                raise LegacyFormatError(path, i, "blank line")
            break
        if len(toks) != 8:
            raise LegacyFormatError(path, i, f"expected 8 values ({' '.join(names)}), found {len(toks)}")
        for col, tok, name in zip(cols, toks, names, strict=True):
            col.append(to_int(tok, path, i, name) if name in _NORMAL_INTS else to_real(tok, path, i, name))
    if nb is not None and len(cols[0]) != nb:
        found = len(cols[0])
        row = found + 1 if found < nb else nb + 1
        raise LegacyFormatError(path, row, f"found {found} rows, expected nb = {nb} (from INDAT)")
    return Normals(*cols)  # type: ignore[arg-type]


def write_normals(path: PathLike, normals: Normals) -> Path:
    """Write ``NORMALS.init`` atomically, ``(2(e16.8,' '),4(i6,' '),4(e16.8,' '))`` with 8 items."""
    reals = format_e(np.column_stack([normals.xnb, normals.znb, normals.x, normals.z]), 16, 8).split("\n")
    lines = []
    for k in range(len(normals)):
        r = reals[k]
        ints = "".join(
            format_i(getattr(normals, n)[k], 6) + " " for n in ("iabs", "irank", "i_minus1", "i_plus1")
        )
        lines.append(f"{r[0:16]} {r[16:32]} {ints}{r[32:48]} {r[48:64]} ")
    return atomic_write_text(path, "".join(ln + "\n" for ln in lines))
