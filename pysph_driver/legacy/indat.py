"""The INDAT file: 47 solver parameters, one free-format value per line.

The order is the contract of docs/spec/formats.md §INDAT. Reading and writing
are implemented below; the field order is defined once, by the dataclass.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, fields
from pathlib import Path

from ..errors import LegacyFormatError
from ._common import ListReader, atomic_write_text
from .fortran_format import format_es, list_int, list_real_exact

# (name, python type) in file order; 47 entries (docs/spec/formats.md §INDAT).
INDAT_FIELDS: tuple[tuple[str, type], ...] = (
    ("i_kernel", int),
    ("i_algorithm", int),
    ("i_densityFilter", int),
    ("i_viscos", int),
    ("iBC", int),
    ("i_periodicOBs_x", int),
    ("i_periodicOBs_y", int),
    ("i_periodicOBs_z", int),
    ("lattice", int),
    ("i_EoS", int),
    ("h_SWL", float),
    ("B", float),
    ("gamma", float),
    ("coef", float),
    ("eps", float),
    ("rho0", float),
    ("viscos_val", float),
    ("visc_wall", float),
    ("vlx", float),
    ("vly", float),
    ("vlz", float),
    ("dx", float),
    ("dy", float),
    ("dz", float),
    ("h", float),
    ("np", int),
    ("nb", int),
    ("nbf", int),
    ("ivar_dt", int),
    ("dt", float),
    ("tmax", float),
    ("out", float),
    ("trec_ini", float),
    ("dtrec_det", float),
    ("t_sta_det", float),
    ("t_end_det", float),
    ("i_restartRun", int),
    ("CFL_number", float),
    ("TE0", float),
    ("i_kernelcorrection", int),
    ("iRiemannSolver", int),
    ("iTVD", int),
    ("beta_lim", float),
    ("i_vort", int),
    ("ndt_VerletPerform", int),
    ("ndt_FilterPerform", int),
    ("ndt_DBCPerform", int),
)


@dataclass(frozen=True)
class Indat:
    """The 47 INDAT values, named as in SPHysics (docs/spec/formats.md §INDAT)."""

    i_kernel: int
    i_algorithm: int
    i_densityFilter: int
    i_viscos: int
    iBC: int
    i_periodicOBs_x: int
    i_periodicOBs_y: int
    i_periodicOBs_z: int
    lattice: int
    i_EoS: int
    h_SWL: float
    B: float
    gamma: float
    coef: float
    eps: float
    rho0: float
    viscos_val: float
    visc_wall: float
    vlx: float
    vly: float
    vlz: float
    dx: float
    dy: float
    dz: float
    h: float
    np: int
    nb: int
    nbf: int
    ivar_dt: int
    dt: float
    tmax: float
    out: float
    trec_ini: float
    dtrec_det: float
    t_sta_det: float
    t_end_det: float
    i_restartRun: int
    CFL_number: float
    TE0: float
    i_kernelcorrection: int
    iRiemannSolver: int
    iTVD: int
    beta_lim: float
    i_vort: int
    ndt_VerletPerform: int
    ndt_FilterPerform: int
    ndt_DBCPerform: int


assert tuple(f.name for f in fields(Indat)) == tuple(n for n, _ in INDAT_FIELDS)


# --------------------------------------------------------------------------- reading and writing

_ES_FIELDS = frozenset({"dx", "dy", "dz"})  # written as ES13.7 by SPHysicsgen (docs/spec/formats.md §INDAT)


def read_indat(path: str | os.PathLike[str]) -> Indat:
    """Read an INDAT file: 47 free-format values, one per line, in the order of docs/spec/formats.md §INDAT.

    Integer fields accept integral real text (``5123.``, ``1.0E+03``); blank
    lines are skipped as Fortran's list-directed read does.

    Raises
    ------
    LegacyFormatError
        Naming the file, the 1-based line and the field: a missing value (file
        too short), more than one value on a line, unparsable or non-integral
        text for an integer, NaN/Infinity, or extra non-blank lines; particle counts that
        cannot hold (``np < 1``, ``nb > np``, ``nbf > nb`` or a negative count).
    """
    reader = ListReader(path)
    values: dict[str, int | float] = {}
    rows: dict[str, int] = {}
    for i, (name, kind) in enumerate(INDAT_FIELDS, start=1):
        label = f"INDAT value {i} ({name})"
        values[name] = reader.int(label) if kind is int else reader.real(label)
        rows[name] = reader.pos
        if kind is int and not -(2**31) < int(values[name]) < 2**31:  # the solver's integers are 32-bit
            raise LegacyFormatError(path, reader.pos, f"{label} = {values[name]:.6g}: out of range")
    reader.expect_end()
    _check_counts(path, values, rows)
    _check_scales(path, values, rows)
    return Indat(**values)  # type: ignore[arg-type]


_POSITIVE = ("dx", "dz", "h", "rho0", "dt", "out")
MAX_CELLS_PER_SIDE = 10_000_000
"""Domain length / spacing above this is implausible (a 2-D grid of 1e14 cells)."""


def _check_scales(path: str | os.PathLike[str], v: dict[str, int | float], rows: dict[str, int]) -> None:
    """Lengths, density, time step and output interval positive, and of plausible relative size.

    Every sampler, grid and clock built from INDAT divides by these; a zero or a
    sign error in a hand-edited INDAT must be reported here, with its line.
    """
    for name in _POSITIVE:
        if not float(v[name]) > 0.0:
            raise LegacyFormatError(path, rows[name], f"{name} = {v[name]:g}: expected a positive value")
    for name in ("tmax", "vlx", "vlz"):  # vlx = vlz = 0: an external geometry of the original
        if not float(v[name]) >= 0.0:
            raise LegacyFormatError(path, rows[name], f"{name} = {v[name]:g}: expected {name} >= 0")
    for length, spacing in (("vlx", "dx"), ("vlz", "dz")):
        cells = float(v[length]) / float(v[spacing])
        if cells > MAX_CELLS_PER_SIDE:
            raise LegacyFormatError(
                path,
                rows[length],
                f"{length} / {spacing} = {cells:.3g} spacings: "
                f"implausible (more than {MAX_CELLS_PER_SIDE:,}); is {length} or "
                f"{spacing} wrong?",
            )
    ratio = float(v["h"]) / max(float(v["dx"]), float(v["dz"]))
    if not 0.1 <= ratio <= 100.0:
        raise LegacyFormatError(
            path,
            rows["h"],
            f"h = {v['h']:g} is {ratio:.3g} particle spacings: expected "
            "0.1 to 100 (h = coefficient * sqrt(dx^2 + dz^2), coefficient about 1)",
        )


def _check_counts(path: str | os.PathLike[str], v: dict[str, int | float], rows: dict[str, int]) -> None:
    """``np >= 1`` and ``0 <= nbf <= nb <= np``: the particle counts every other file is checked against."""
    n, nb, nbf = int(v["np"]), int(v["nb"]), int(v["nbf"])
    if n < 1:
        raise LegacyFormatError(path, rows["np"], f"np = {n}: a case needs at least one particle")
    if not 0 <= nb <= n:
        raise LegacyFormatError(path, rows["nb"], f"nb = {nb} boundary particles: expected 0 <= nb <= "
                                f"np = {n}")  # fmt: skip
    if not 0 <= nbf <= nb:
        raise LegacyFormatError(path, rows["nbf"], f"nbf = {nbf} fixed boundary particles: expected "
                                f"0 <= nbf <= nb = {nb}")  # fmt: skip


def format_indat(indat: Indat) -> str:
    """Render an :class:`Indat` as INDAT text (see :func:`write_indat`)."""
    lines = []
    for name, kind in INDAT_FIELDS:
        value = getattr(indat, name)
        if kind is int:
            lines.append(list_int(value))
        elif name in _ES_FIELDS:
            if not value >= 0.0:
                raise ValueError(f"INDAT {name} = {value} cannot be written as ES13.7 (must be >= 0)")
            lines.append(format_es(float(value), 13, 7))
        else:
            lines.append(list_real_exact(float(value)))
    return "\n".join(lines) + "\n"


def write_indat(indat: Indat, path: str | os.PathLike[str]) -> Path:
    """Write INDAT atomically, as SPHysicsgen's list-directed writes do.

    Integers as ``I12``; reals as gfortran's default-REAL list-directed item
    (``"   2.00000000    "``) when 9 significant digits reproduce the value,
    else as a DOUBLE PRECISION item (17 digits), so reading back is exact;
    ``dx``, ``dy``, ``dz`` as ``ES13.7`` (``1.0000000E-02``; 8 significant
    digits, as the format requires).
    """
    return atomic_write_text(path, format_indat(indat))
