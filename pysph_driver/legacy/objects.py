"""Object files written by SPHysicsgen (docs/spec/formats.md §objects); ``NORMALS.init``
(docs/spec/formats.md §NORMALS) is re-exported from ``normals``.

``wavemaker``, ``gate``, ``obstacle``, ``Floating_Bodies.txt`` (also
``Floating_Bodies.RESTART``), ``Tsunami_Landslide.txt`` and ``matlabin`` are
list-directed, one item per line except the pairs/triples noted below. The
writers produce gfortran's list-directed layout; a reader accepts any free
format (each record's values may also be split over lines).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, fields
from pathlib import Path

from ..errors import LegacyFormatError
from ._common import ListReader, atomic_write_text
from .fortran_format import list_int, list_real, list_real_exact, list_str
from .normals import Normals, read_normals, write_normals

__all__ = [
    "NO_PADDLE_FILE",
    "FloatingBodies",
    "FloatingBody",
    "Gate",
    "Matlabin",
    "Normals",
    "Obstacle",
    "RectObstacle",
    "TsunamiLandslide",
    "WaveComponent",
    "Wavemaker",
    "read_floating_bodies",
    "read_gate",
    "read_matlabin",
    "read_normals",
    "read_obstacle",
    "read_tsunami_landslide",
    "read_wavemaker",
    "write_floating_bodies",
    "write_gate",
    "write_matlabin",
    "write_normals",
    "write_obstacle",
    "write_tsunami_landslide",
    "write_wavemaker",
]

PathLike = str | os.PathLike[str]
NO_PADDLE_FILE = "noPaddleFileName"


def _r(x: float) -> str:
    return list_real_exact(float(x))


def _write(path: PathLike, records: list[str]) -> Path:
    return atomic_write_text(path, "".join(r + "\n" for r in records))


# ---------------------------------------------------------------------------------------- wavemaker


@dataclass(frozen=True)
class WaveComponent:
    """One frequency of the paddle signal: amplitude [m], period [s], phase [rad], start time [s]."""

    A_wavemaker: float
    Period: float
    phase: float
    twinitial: float


@dataclass(frozen=True)
class Wavemaker:
    """The ``wavemaker`` file. With ``iopt_wavemaker = 0`` only that flag is in the file."""

    iopt_wavemaker: int
    i_paddleType: int = 0
    nwavemaker_ini: int = 0
    nwavemaker_end: int = 0
    X_PaddleCentre: float = 0.0
    X_PaddleStart: float = 0.0
    paddle_SWL: float = 0.0
    flap_length: float = 0.0
    stroke: float = 0.0
    twavemaker: float = 0.0
    paddle_fileName: str = NO_PADDLE_FILE
    components: tuple[WaveComponent, ...] = ()

    @property
    def Nfreq(self) -> int:
        """Number of frequencies."""
        return len(self.components)


def read_wavemaker(path: PathLike) -> Wavemaker:
    """Read ``wavemaker`` (docs/spec/formats.md §objects); ``LegacyFormatError`` on a missing, bad or extra
    value."""
    rd = ListReader(path)
    iopt = rd.int("iopt_wavemaker")
    if iopt != 1:
        rd.expect_end()
        return Wavemaker(iopt)
    ptype, first, last = (rd.int(n) for n in ("i_paddleType", "nwavemaker_ini", "nwavemaker_end"))
    xc, xs, swl, flap, stroke, tw = (
        rd.real(n)
        for n in ("X_PaddleCentre", "X_PaddleStart", "paddle_SWL", "flap_length", "stroke", "twavemaker")
    )
    name = rd.string("paddle_fileName")
    nfreq = rd.int("Nfreq")
    if nfreq < 0:
        raise LegacyFormatError(path, rd.pos, f"Nfreq = {nfreq} is negative")
    comps = tuple(
        WaveComponent(*(rd.real(f"{f.name}({k})") for f in fields(WaveComponent)))
        for k in range(1, nfreq + 1)
    )
    rd.expect_end()
    return Wavemaker(iopt, ptype, first, last, xc, xs, swl, flap, stroke, tw, name, comps)


def write_wavemaker(path: PathLike, wm: Wavemaker) -> Path:
    """Write ``wavemaker`` atomically, one item per line."""
    rec = [list_int(wm.iopt_wavemaker)]
    if wm.iopt_wavemaker == 1:
        if not wm.paddle_fileName or any(c.isspace() for c in wm.paddle_fileName):
            raise ValueError(f"paddle_fileName {wm.paddle_fileName!r} must be one word")
        rec += [list_int(wm.i_paddleType), list_int(wm.nwavemaker_ini), list_int(wm.nwavemaker_end)]
        rec += [
            _r(getattr(wm, n))
            for n in ("X_PaddleCentre", "X_PaddleStart", "paddle_SWL", "flap_length", "stroke", "twavemaker")
        ]
        rec += [list_str(wm.paddle_fileName), list_int(wm.Nfreq)]
        for c in wm.components:
            rec += [_r(c.A_wavemaker), _r(c.Period), _r(c.phase), _r(c.twinitial)]
    return _write(path, rec)


# --------------------------------------------------------------------------------------------- gate


@dataclass(frozen=True)
class Gate:
    """The ``gate`` file: particle range, velocity (``VXgate VZgate`` on one line), start time.

    ``extra_lines`` keeps further gates' blocks verbatim; the solver ignores them
    (docs/spec/formats.md §objects).
    """

    iopt_gate: int
    ngate_ini: int = 0
    ngate_end: int = 0
    VXgate: float = 0.0
    VZgate: float = 0.0
    tgate: float = 0.0
    extra_lines: tuple[str, ...] = ()


def read_gate(path: PathLike) -> Gate:
    """Read ``gate`` (docs/spec/formats.md §objects); only the first gate is interpreted."""
    rd = ListReader(path)
    iopt = rd.int("iopt_gate")
    if iopt != 1:
        rd.expect_end()
        return Gate(iopt)
    ini, end = rd.int("ngate_ini"), rd.int("ngate_end")
    vx, vz = rd.reals("VXgate", "VZgate")
    tgate = rd.real("tgate")
    extra = tuple(rd.lines[rd.pos :]) if not rd.at_end() else ()
    return Gate(iopt, ini, end, vx, vz, tgate, extra)


def write_gate(path: PathLike, gate: Gate) -> Path:
    """Write ``gate`` atomically."""
    rec = [list_int(gate.iopt_gate)]
    if gate.iopt_gate == 1:
        rec += [
            list_int(gate.ngate_ini),
            list_int(gate.ngate_end),
            _r(gate.VXgate) + _r(gate.VZgate),
            _r(gate.tgate),
            *gate.extra_lines,
        ]
    return _write(path, rec)


# ----------------------------------------------------------------------------------------- obstacle


@dataclass(frozen=True)
class RectObstacle:
    """One rectangular obstacle block of ``obstacle`` (8 items, the first being 1)."""

    XXmin: float
    XXmax: float
    YYmin: float
    YYmax: float
    ZZinf: float
    ZZmax: float
    slope: float
    iopt_obst: int = 1


@dataclass(frozen=True)
class Obstacle:
    """The ``obstacle`` file (read by MATLAB only): flag, then one block per rectangular obstacle."""

    iopt_obst: int
    obstacles: tuple[RectObstacle, ...] = ()


_OBST_REALS = ("XXmin", "XXmax", "YYmin", "YYmax", "ZZinf", "ZZmax", "slope")
_OBST_DOUBLE = frozenset({"XXmin", "XXmax", "ZZmax"})  # double precision in the generator


def read_obstacle(path: PathLike) -> Obstacle:
    """Read ``obstacle`` (docs/spec/formats.md §objects): ``iopt_obst`` then blocks until end of file."""
    rd = ListReader(path)
    iopt = rd.int("iopt_obst")
    blocks: list[RectObstacle] = []
    while not rd.at_end():
        k = len(blocks) + 1
        flag = rd.int(f"iopt_obst of obstacle {k}")
        x0, x1, y0, y1, z0, z1, slope = (rd.real(f"{n} of obstacle {k}") for n in _OBST_REALS)
        blocks.append(RectObstacle(x0, x1, y0, y1, z0, z1, slope, iopt_obst=flag))
    return Obstacle(iopt, tuple(blocks))


def write_obstacle(path: PathLike, obstacle: Obstacle) -> Path:
    """Write ``obstacle`` atomically (XXmin, XXmax, ZZmax as DOUBLE PRECISION items)."""
    rec = [list_int(obstacle.iopt_obst)]
    for ob in obstacle.obstacles:
        rec.append(list_int(ob.iopt_obst))
        rec += [
            list_real(getattr(ob, n), double=True) if n in _OBST_DOUBLE else _r(getattr(ob, n))
            for n in _OBST_REALS
        ]
    return _write(path, rec)


# ---------------------------------------------------------------------------------- floating bodies


@dataclass(frozen=True)
class FloatingBody:
    """One body block of ``Floating_Bodies.txt``; ``nb_FB`` is its last boundary-particle index."""

    i_num_FB: int
    bigMass: float
    bigInertiaYY: float
    Xdim: float
    Zdim: float
    cylinderDensity: float
    FB_SpecificWeight: float
    friction_coeff: float
    Box_XC: float
    Box_ZC: float
    bigU: float
    bigW: float
    bigOmega: float
    nb_FB: int


@dataclass(frozen=True)
class FloatingBodies:
    """``Floating_Bodies.txt`` / ``Floating_Bodies.RESTART``: flag, ``nbfm``, then body blocks."""

    iopt_FloatingBodies: int
    nbfm: int
    bodies: tuple[FloatingBody, ...] = ()


# records of one body block, as written (pairs and the triple share a line)
_FB_RECORDS: tuple[tuple[str, ...], ...] = (
    ("i_num_FB",),
    ("bigMass",),
    ("bigInertiaYY",),
    ("Xdim", "Zdim"),
    ("cylinderDensity",),
    ("FB_SpecificWeight",),
    ("friction_coeff",),
    ("Box_XC", "Box_ZC"),
    ("bigU", "bigW", "bigOmega"),
    ("nb_FB",),
)
_FB_INTS = frozenset({"i_num_FB", "nb_FB"})


def read_floating_bodies(path: PathLike) -> FloatingBodies:
    """Read ``Floating_Bodies.txt`` (docs/spec/formats.md §objects): flag, nbfm, then body blocks until end of
    file."""
    rd = ListReader(path)
    iopt, nbfm = rd.int("iopt_FloatingBodies"), rd.int("nbfm")
    bodies: list[FloatingBody] = []
    while not rd.at_end():
        k = len(bodies) + 1
        vals: dict[str, int | float] = {}
        for names in _FB_RECORDS:
            labels = [f"{n} of body {k}" for n in names]
            got = rd.ints(*labels) if names[0] in _FB_INTS else rd.reals(*labels)
            vals.update(zip(names, got, strict=True))
        bodies.append(FloatingBody(**vals))  # type: ignore[arg-type]
    return FloatingBodies(iopt, nbfm, tuple(bodies))


def write_floating_bodies(path: PathLike, fb: FloatingBodies) -> Path:
    """Write ``Floating_Bodies.txt`` atomically."""
    rec = [list_int(fb.iopt_FloatingBodies), list_int(fb.nbfm)]
    for body in fb.bodies:
        for names in _FB_RECORDS:
            conv = list_int if names[0] in _FB_INTS else _r
            rec.append("".join(conv(getattr(body, n)) for n in names))
    return _write(path, rec)


# -------------------------------------------------------------------------------- tsunami landslide


@dataclass(frozen=True)
class TsunamiLandslide:
    """``Tsunami_Landslide.txt``: the Raichlen wedge flag and, if 1, ``bslope`` = tan(beta)."""

    iopt_RaichlenWedge: int
    bslope: float = 0.0


def read_tsunami_landslide(path: PathLike) -> TsunamiLandslide:
    """Read ``Tsunami_Landslide.txt`` (docs/spec/formats.md §objects)."""
    rd = ListReader(path)
    iopt = rd.int("iopt_RaichlenWedge")
    result = TsunamiLandslide(iopt, rd.real("bslope")) if iopt == 1 else TsunamiLandslide(iopt)
    rd.expect_end()
    return result


def write_tsunami_landslide(path: PathLike, tl: TsunamiLandslide) -> Path:
    """Write ``Tsunami_Landslide.txt`` atomically."""
    rec = [list_int(tl.iopt_RaichlenWedge)] + ([_r(tl.bslope)] if tl.iopt_RaichlenWedge == 1 else [])
    return _write(path, rec)


# ----------------------------------------------------------------------------------------- matlabin


@dataclass(frozen=True)
class Matlabin:
    """``matlabin``: np, vlx, vly (0 in 2-D), vlz, out, nb, nbf — for the MATLAB post-processing."""

    np: int
    vlx: float
    vly: float
    vlz: float
    out: float
    nb: int
    nbf: int


def read_matlabin(path: PathLike) -> Matlabin:
    """Read ``matlabin`` (docs/spec/formats.md §objects)."""
    rd = ListReader(path)
    vals = {f.name: rd.int(f.name) if f.type in (int, "int") else rd.real(f.name) for f in fields(Matlabin)}
    rd.expect_end()
    return Matlabin(**vals)  # type: ignore[arg-type]


def write_matlabin(path: PathLike, m: Matlabin) -> Path:
    """Write ``matlabin`` atomically."""
    return _write(
        path,
        [
            list_int(getattr(m, f.name)) if f.type in (int, "int") else _r(getattr(m, f.name))
            for f in fields(Matlabin)
        ],
    )
