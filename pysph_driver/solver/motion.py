"""Prescribed boundary motion (paddles, gates) for the solver, from the SPHysics object files.

The solver takes the motion as plain parameters; this module translates the
``wavemaker`` and ``gate`` records (docs/spec/formats.md §objects, docs/spec/motion.md §paddles,
docs/spec/motion.md §gate)
into them and reads a type-3 paddle's motion table.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ..errors import LegacyFormatError
from ..legacy.fortran_format import parse_fortran_float
from ..legacy.objects import Gate, TsunamiLandslide, Wavemaker, read_wavemaker

PISTON, FLAP, TABLE = 1, 2, 3


@dataclass(frozen=True)
class PaddleMotion:
    """A wavemaker paddle: particles ``first..last`` (1-based) and their motion law.

    Attributes
    ----------
    paddle_type : 1 piston, 2 piston-flap, 3 piston following a (t, x, u) table
    amplitude, period, twinitial : per frequency (piston); the flap uses ``stroke`` and ``period[0]``
    paddle_swl, flap_length, stroke : flap geometry [m]
    table : (n, 3) array of time [s], position [m], velocity [m/s] (type 3)
    """

    paddle_type: int
    first: int
    last: int
    amplitude: tuple[float, ...] = ()
    period: tuple[float, ...] = ()
    twinitial: tuple[float, ...] = ()
    paddle_swl: float = 0.0
    flap_length: float = 0.0
    stroke: float = 0.0
    table: NDArray[np.float64] | None = field(default=None, compare=False)


@dataclass(frozen=True)
class GateMotion:
    """A gate: particles ``first..last`` move at (vx, vz) from ``t0``, rising no higher than ``zmax``."""

    first: int
    last: int
    vx: float
    vz: float
    t0: float
    zmax: float


def read_paddle_table(path: Path) -> NDArray[np.float64]:
    """Read a type-3 paddle file: one ``time x u`` row per line, until the end of the file.

    The rows are kept in file order, as SPHysics reads them (docs/spec/formats.md §external,
    docs/spec/motion.md §paddles): their times need not increase (Case7's ``FocusWavePaddle.dat`` restarts at
    0.40 s
    after row 401); the solver looks a time up in every interval of consecutive rows and
    uses the last that holds it (``sph_moving::table_motion``).

    Raises
    ------
    LegacyFormatError
        For a row with fewer than three values, a value that is not a finite number, or a
        table of fewer than two rows.
    """
    rows = []
    for number, line in enumerate(Path(path).read_text().splitlines(), 1):
        tokens = line.replace(",", " ").split()
        if not tokens:
            continue
        if len(tokens) < 3:
            raise LegacyFormatError(path, number, f"expected 3 values (time x u), found {len(tokens)}")
        try:
            row = [parse_fortran_float(t) for t in tokens[:3]]
        except ValueError as exc:
            raise LegacyFormatError(path, number, f"bad number: {exc}") from None
        if not all(np.isfinite(row)):
            raise LegacyFormatError(path, number, "a paddle motion row holds a value that is not finite")
        rows.append(row)
    if len(rows) < 2:
        raise LegacyFormatError(path, len(rows), "a paddle motion table needs at least two rows")
    return np.array(rows)


def paddle_from_wavemaker(
    wm: Wavemaker, case_dir: Path | None = None, *, table_file: Path | None = None
) -> PaddleMotion | None:
    """The paddle of a ``wavemaker`` record, or ``None`` when there is none.

    A type-3 paddle's motion table is read from ``table_file`` if given, else from
    ``paddle_fileName`` in ``case_dir`` (default: the current directory).
    """
    if wm.iopt_wavemaker != 1:
        return None
    comps = wm.components
    table = None
    if wm.i_paddleType == TABLE:
        base = case_dir if case_dir is not None else Path(".")
        table = read_paddle_table(table_file if table_file is not None else base / wm.paddle_fileName)
    return PaddleMotion(
        paddle_type=wm.i_paddleType,
        first=wm.nwavemaker_ini,
        last=wm.nwavemaker_end,
        amplitude=tuple(c.A_wavemaker for c in comps),
        period=tuple(c.Period for c in comps),
        twinitial=tuple(c.twinitial for c in comps),
        paddle_swl=wm.paddle_SWL,
        flap_length=wm.flap_length,
        stroke=wm.stroke,
        table=table,
    )


def gate_from_record(gate: Gate, zmax: float) -> GateMotion | None:
    """The (first) gate of a ``gate`` record, or ``None``; SPHysics moves only the first gate."""
    if gate.iopt_gate != 1:
        return None
    return GateMotion(gate.ngate_ini, gate.ngate_end, gate.VXgate, gate.VZgate, gate.tgate, zmax)


def paddle_mean_x(case_dir: Path) -> float | None:
    """X_PaddleCentre of the ``wavemaker`` file in ``case_dir``, if it declares a paddle."""
    path = Path(case_dir) / "wavemaker"
    if not path.exists():
        return None
    wm = read_wavemaker(path)
    return wm.X_PaddleCentre if wm.iopt_wavemaker == 1 else None


WEDGE_TABLE = "Benchmark_4_run30.txt"
"""The wedge motion table's name, hard-coded in SPHysics (docs/spec/formats.md §external)."""


@dataclass(frozen=True)
class WedgeMotion:
    """The Raichlen wedge: particles ``first..last`` (1-based) slide down a slope ``tan(beta)``.

    ``table`` is ``(n, 2)``: time [s] and displacement X along -x [m] (docs/spec/motion.md §wedge).
    """

    first: int
    last: int
    slope: float
    table: NDArray[np.float64] = field(compare=False)


def read_wedge_table(path: Path) -> NDArray[np.float64]:
    """Read ``Benchmark_4_run30.txt``: a row count, then ``time X[cm]`` rows; X is returned in m.

    Raises
    ------
    LegacyFormatError
        Missing or bad values, fewer rows than the count says, or times that do not increase.
    """
    path = Path(path)
    rows: list[list[float]] = []
    count = None
    for number, line in enumerate(path.read_text().splitlines(), 1):
        tokens = line.replace(",", " ").split()
        if not tokens:
            continue
        try:
            if count is None:
                count = int(tokens[0])
                continue
            if len(tokens) < 2:
                raise LegacyFormatError(path, number, f"expected 2 values (time X), found {len(tokens)}")
            rows.append([parse_fortran_float(tokens[0]), 0.01 * parse_fortran_float(tokens[1])])
        except ValueError as exc:
            raise LegacyFormatError(path, number, f"bad number: {exc}") from None
        if len(rows) == count:
            break
    if count is None or len(rows) < max(count, 2):
        raise LegacyFormatError(path, len(rows), f"the wedge table needs {count} rows (at least 2), "
                                f"found {len(rows)}")  # fmt: skip
    table = np.array(rows)
    if np.any(np.diff(table[:, 0]) <= 0):
        raise LegacyFormatError(path, 0, "the times of the wedge motion table must increase")
    return table


def wedge_from_directory(case_dir: Path, nbf: int, nbfm: int) -> WedgeMotion | None:
    """The wedge of a case directory (``Tsunami_Landslide.txt`` and its table), or ``None``.

    As in SPHysics, the forced-moving particles ``nbf+1..nbfm`` are the wedge (docs/spec/motion.md §wedge).
    """
    from ..legacy.objects import read_tsunami_landslide

    path = Path(case_dir) / "Tsunami_Landslide.txt"
    if not path.exists():
        return None
    return wedge_from_record(read_tsunami_landslide(path), Path(case_dir) / WEDGE_TABLE, nbf, nbfm)


def wedge_from_record(
    record: TsunamiLandslide, table: Path | None, nbf: int, nbfm: int
) -> WedgeMotion | None:
    """The wedge of a ``Tsunami_Landslide.txt`` record with its motion table ``table``, or ``None``."""
    if record.iopt_RaichlenWedge != 1:
        return None
    if table is None or not table.is_file():
        where = table if table is not None else Path(WEDGE_TABLE)
        raise LegacyFormatError(where, 0, f"the sliding wedge needs its motion table {WEDGE_TABLE}")
    return WedgeMotion(nbf + 1, nbfm, record.bslope, read_wedge_table(table))
