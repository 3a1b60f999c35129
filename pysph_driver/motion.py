"""Prescribed boundary motion (paddles, gates) for the solver, from the SPHysics object files.

The solver takes the motion as plain parameters; this module translates the
``wavemaker`` and ``gate`` records (``sphysics_reference.md`` §4.4, §6.1-6.2)
into them and reads a type-3 paddle's motion table.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from .errors import LegacyFormatError
from .legacy.fortran_format import parse_fortran_float
from .legacy.objects import Gate, Wavemaker, read_wavemaker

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

    The rows are kept in file order, as SPHysics reads them (``sphysics_reference.md`` §4.5,
    §6.1): their times need not increase (Case7's ``FocusWavePaddle.dat`` restarts at 0.40 s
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


def paddle_from_wavemaker(wm: Wavemaker, case_dir: Path | None = None) -> PaddleMotion | None:
    """The paddle of a ``wavemaker`` record, or ``None`` when there is none."""
    if wm.iopt_wavemaker != 1:
        return None
    comps = wm.components
    common = dict(
        paddle_type=wm.i_paddleType, first=wm.nwavemaker_ini, last=wm.nwavemaker_end,
        amplitude=tuple(c.A_wavemaker for c in comps), period=tuple(c.Period for c in comps),
        twinitial=tuple(c.twinitial for c in comps), paddle_swl=wm.paddle_SWL,
        flap_length=wm.flap_length, stroke=wm.stroke,
    )
    if wm.i_paddleType == TABLE:
        base = case_dir if case_dir is not None else Path(".")
        return PaddleMotion(**common, table=read_paddle_table(base / wm.paddle_fileName))
    return PaddleMotion(**common)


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
