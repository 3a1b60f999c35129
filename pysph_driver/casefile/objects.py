"""Readers of the sub-blocks of the case-file grammar (docs/spec/casefile.md §grammar).

FILL, WALL, OBSTACLE, TRAPEZOID, WAVEMAKER, GATE, WEDGE, FLOATING_BODY, WAVE and
the BOX ``initial = 1`` / ``initial = 3`` particle sets. Each reader takes the
:class:`~.tokens.RecordReader`, the line-map prefix of the object and the line
that introduced it.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TypeVar

from ..options import BodyShape, BoundaryCondition, PaddleType
from .model import (
    Drop,
    Fill,
    FloatingBody,
    Gate,
    Obstacle,
    ParticleList,
    SolitaryWave,
    Trapezoid,
    Wall,
    WaveComponent,
    Wavemaker,
    Wedge,
)
from .tokens import Item, RecordReader

T = TypeVar("T")


def read_loop(
    r: RecordReader,
    prefix: str,
    flag: str,
    meaning: str,
    body: Callable[[str, int], T],
    *,
    first: T | None = None,
    first_body: bool = False,
) -> tuple[T, ...]:
    """Read ``LOOP flag: body`` (flag first) or ``body; LOOP-continue flag: body``.

    ``prefix`` is the line-map prefix of the objects and of the flag, e.g.
    ``"geometry."`` and ``"obstacles"``: objects go to ``geometry.obstacles[n].``,
    flags to ``geometry.obstacles_flag[n]`` where ``n`` is the number of objects
    read before that flag. With ``first_body`` one object is read before the first
    flag; ``first`` is an object already read (BEACH wavemaker).

    ``body(prefix_of_item, line)`` reads one object; ``line`` is the flag line (0 for the
    unconditional first object). The loop goes on while the
    flag is 1. SPHYSICSgen2D ends the loop on any other value; here a flag must be 0 or
    1, so that a missing or extra line is reported where it happens.
    """
    head, name = prefix.rsplit(".", 1) if "." in prefix else ("", prefix)
    head = f"{head}." if head else ""
    items: list[T] = [] if first is None else [first]
    if first_body:
        items.append(body(f"{prefix}[0].", 0))
    while True:
        value, line = r.flag(head, flag, meaning, key=f"{head}{name}_flag[{len(items)}]")
        if value != 1:
            return tuple(items)
        items.append(body(f"{prefix}[{len(items)}].", line))


def read_fill(r: RecordReader, p: str, line: int) -> Fill:
    """FILL: ``XXmin, XXmax / ZZmin, ZZmax``."""
    (x0, x1), first = r.reals(p, ("XXmin", "fill region x min [m]"), ("XXmax", "fill region x max [m]"))
    (z0, z1), _ = r.reals(p, ("ZZmin", "fill region z min [m]"), ("ZZmax", "fill region z max [m]"))
    return Fill(x0, x1, z0, z1, line=line or first)


def read_wall(r: RecordReader, p: str, line: int) -> Wall:
    """WALL: ``Xwall / Zwall``."""
    x, _ = r.real(p, "Xwall", "x position of the wall [m]")
    z, _ = r.real(p, "Zwall", "height of the wall [m]")
    return Wall(x, z, line=line)


def read_obstacle(r: RecordReader, p: str, line: int) -> Obstacle | Trapezoid:
    """``i_obstacleShape`` then OBSTACLE (1) or TRAPEZOID (2)."""
    shape, _ = r.option(p, "i_obstacleShape", "obstacle shape: 1 rectangle or 2 trapezoid", (1, 2))
    if shape == 2:
        pts: list[float] = []
        for k, what in enumerate(("start", "top start", "top end", "end"), start=1):
            xz, _ = r.reals(p, (f"x{k}", f"trapezoid {what} x [m]"), (f"z{k}", f"trapezoid {what} z [m]"))
            pts.extend(xz)
        x1, z1, x2, z2, x3, z3, x4, z4 = pts
        return Trapezoid(x1, z1, x2, z2, x3, z3, x4, z4, line=line)
    kind, _ = r.option(p, "iopt_kind", "obstacle kind: 1 solid or 2 solid walls", (1, 2))
    ndens, _ = r.count(p, "ndens", "obstacle point density (spacing = dx/ndens)", 1)
    (x0, x1), _ = r.reals(p, ("XXmin", "obstacle x min [m]"), ("XXmax", "obstacle x max [m]"))
    (z0, z1), _ = r.reals(p, ("ZZmin", "obstacle z min [m]"), ("ZZmax", "obstacle z max [m]"))
    slope, _ = r.real(p, "slope_deg", "obstacle face inclination [deg]")
    return Obstacle(kind, ndens, x0, x1, z0, z1, slope, line=line)


def read_wavemaker(r: RecordReader, p: str, line: int) -> Wavemaker:
    """WAVEMAKER with its ``Nfreq`` frequency blocks (docs/spec/casefile.md §grammar,
    docs/spec/motion.md §paddles)."""
    ptype, _ = r.option(p, "i_paddleType", "paddle type: 1 piston, 2 piston-flap or 3 prescribed", (1, 2, 3))
    x_centre, _ = r.real(p, "X_PaddleCentre", "paddle centre x [m]")
    swl = flap = 0.0
    filename = ""
    if ptype == PaddleType.FLAP:
        swl, _ = r.real(p, "paddle_SWL", "still water level at the paddle [m]")
        flap, _ = r.real(p, "flap_length", "depth of the flap pivot below the bed [m]")
    elif ptype == PaddleType.TABLE:
        name, _ = r.one(p, Item("paddle_fileName", "file of the prescribed paddle motion", "str"))
        filename = str(name)
        swl, _ = r.real(p, "paddle_SWL", "still water level at the paddle [m]")
    (z0, z1), _ = r.reals(p, ("ZZmin", "wavemaker z min [m]"), ("ZZmax", "wavemaker z max [m]"))
    twave, _ = r.real(p, "twavemaker", "start time of the wavemaker [s]")
    nfreq, _ = r.count(p, "Nfreq", "number of frequencies", 1)
    what = {1: "amplitude A [m]", 2: "stroke at the SWL [m]", 3: "stroke (enter 0) [m]"}[ptype]
    comps = []
    for n in range(nfreq):
        q = f"{p}components[{n}]."
        amp, _ = r.real(q, "A_wavemaker", f"frequency {n + 1}: {what}")
        period, _ = r.real(q, "Period", f"frequency {n + 1}: period [s]")
        phase, _ = r.real(q, "Phase", f"frequency {n + 1}: phase")
        tw, _ = r.real(q, "twinitial", f"frequency {n + 1}: start time [s]")
        comps.append(WaveComponent(amp, period, phase, tw))
    return Wavemaker(ptype, x_centre, swl, flap, filename, z0, z1, twave, tuple(comps), line=line)


def read_gate(r: RecordReader, p: str, line: int) -> Gate:
    """GATE: ``Xwall / ZZmin, ZZmax / VXgate, VZgate / tgate``."""
    x, _ = r.real(p, "Xwall", "gate x position [m]")
    (z0, z1), _ = r.reals(p, ("ZZmin", "gate z min [m]"), ("ZZmax", "gate z max [m]"))
    (vx, vz), _ = r.reals(p, ("VXgate", "gate x velocity [m/s]"), ("VZgate", "gate z velocity [m/s]"))
    t, _ = r.real(p, "tgate", "gate start time [s]")
    return Gate(x, z0, z1, vx, vz, t, line=line)


def read_wedge(r: RecordReader, p: str, line: int, ibc: int) -> Wedge:
    """WEDGE; the ``dxW, dzW`` line only with iBC = 1."""
    delta, _ = r.real(p, "bigDelta", "block top elevation above the SWL [m]")
    sw, _ = r.real(p, "specificWeight", "specific weight of the block")
    (bl, bh, bw), _ = r.reals(
        p,
        ("block_length", "block length [m]"),
        ("block_height", "block height [m]"),
        ("block_width", "block width [m]"),
    )
    dxw = dzw = 0.0
    if ibc == BoundaryCondition.REPULSIVE:
        (dxw, dzw), _ = r.reals(
            p, ("dxW", "block particle spacing x [m]"), ("dzW", "block particle spacing z [m]")
        )
    return Wedge(delta, sw, bl, bh, bw, dxw, dzw, line=line)


def read_floating_body(r: RecordReader, p: str, line: int) -> FloatingBody:
    """FLOATING_BODY: type line then 7 lines (docs/spec/casefile.md §grammar)."""
    btype, _ = r.option(p, "i_FB_type", "floating body type: 1 square or 2 antifer", (1, 2))
    if btype == BodyShape.SQUARE:
        dims, _ = r.reals(p, ("Xdim", "body x size [m]"), ("Zdim", "body z size [m]"))
    else:
        dims, _ = r.reals(
            p,
            ("bottom", "antifer bottom width [m]"),
            ("top", "antifer top width [m]"),
            ("height", "antifer height [m]"),
        )
    sw, _ = r.real(p, "FB_SpecificWeight", "specific weight of the body")
    (xb, zb), _ = r.reals(
        p, ("x_BottomLeft", "bottom-left corner x [m]"), ("z_BottomLeft", "bottom-left corner z [m]")
    )
    (xs, zs), _ = r.reals(
        p, ("xshift_CoG", "centre-of-gravity shift x [m]"), ("zshift_CoG", "CoG shift z [m]")
    )
    (u, w), _ = r.reals(p, ("bigU", "initial x velocity [m/s]"), ("bigW", "initial z velocity [m/s]"))
    (angle, omega), _ = r.reals(
        p, ("angle_deg", "initial angle [deg]"), ("bigOmega", "rotation rate [rad/s]")
    )
    friction, _ = r.real(p, "friction_coeff", "friction coefficient")
    return FloatingBody(btype, dims, sw, xb, zb, xs, zs, u, w, angle, omega, friction, line=line)


def read_solitary_wave(r: RecordReader, p: str, line: int) -> SolitaryWave:
    """WAVE: ``XXmin, XXmax / YYmin, YYmax / ZZmin / D / A / x0``."""
    (x0, x1), _ = r.reals(p, ("XXmin", "wave region x min [m]"), ("XXmax", "wave region x max [m]"))
    (y0, y1), _ = r.reals(p, ("YYmin", "wave region y min [m]"), ("YYmax", "wave region y max [m]"))
    z0, _ = r.real(p, "ZZmin", "wave region z min [m]")
    depth, _ = r.real(p, "D", "water depth [m]")
    amp, _ = r.real(p, "A", "wave amplitude [m]")
    xc, _ = r.real(p, "x0", "wave crest position [m]")
    return SolitaryWave(x0, x1, y0, y1, z0, depth, amp, xc, line=line)


def read_particle_list(r: RecordReader, p: str) -> ParticleList:
    """``initial = 1``: ``number`` then per particle ``x, z`` and ``u, w`` lines."""
    number, line = r.count(p, "number", "number of particles", 1)
    parts = []
    for n in range(number):
        q = f"{p}particles[{n}]."
        (x, z), _ = r.reals(q, ("x", f"particle {n + 1} x [m]"), ("z", f"particle {n + 1} z [m]"))
        (u, w), _ = r.reals(q, ("u", f"particle {n + 1} u [m/s]"), ("w", f"particle {n + 1} w [m/s]"))
        parts.append((x, z, u, w))
    return ParticleList(tuple(parts), line=line)


def read_drop(r: RecordReader, p: str) -> Drop:
    """``initial = 3``: ``Xcen, Zcen / Radius / u, w``."""
    (xc, zc), line = r.reals(p, ("Xcen", "drop centre x [m]"), ("Zcen", "drop centre z [m]"))
    radius, _ = r.real(p, "Radius", "drop radius [m]")
    (u, w), _ = r.reals(p, ("u", "drop x velocity [m/s]"), ("w", "drop z velocity [m/s]"))
    return Drop(xc, zc, radius, u, w, line=line)
