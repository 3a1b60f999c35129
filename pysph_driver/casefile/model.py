"""Typed model of an SPHysics 2-D case file (docs/spec/casefile.md §grammar).

Frozen dataclasses, one per block of the grammar. Names follow SPHysics where
the solver or INDAT uses them (``i_kernel``, ``ndt_FilterPerform``, ``tmax``...).

Items that the grammar reads only under a condition hold the value INDAT would
hold when the line is absent (``0`` / ``0.0``), so the model is always complete.
Loop flags (``Add obstacle (1=yes)``) are not stored: they are implied by the
length of the tuples.

Every object carries ``line``: the case-file line that introduced it (the
``1 = yes`` flag where there is one, else its first record). Line numbers and
the file path are excluded from ``==``, so two models compare equal when their
contents do.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType


def _line() -> int:
    return field(default=0, compare=False, repr=False)


@dataclass(frozen=True)
class Numerics:
    """Main-program options, items 1-12 (numerics, EoS, boundary type, geometry kind)."""

    i_restartRun: int
    i_kernel: int
    i_algorithm: int
    ndt_VerletPerform: int
    i_densityFilter: int
    ndt_FilterPerform: int
    i_kernelcorrection: int
    i_viscos: int
    viscos_val: float
    i_vort: int
    i_EoS: int
    h_SWL: float
    coef: float
    """Speed-of-sound coefficient (EoS 1 or 3; else 0)."""
    TE0: float
    """Initial thermal energy (EoS 2 only; else 0)."""
    iBC: int
    visc_wall: float
    """Wall viscosity (iBC = 1 only; else 0)."""
    ndt_DBCPerform: int
    """As read (iBC != 1 only; else 0). The generator turns 0 into 1."""
    i_geometry: int
    lattice: int
    """1 SC, 2 BCC; 0 for external geometry (not read)."""


@dataclass(frozen=True)
class Fill:
    """A rectangle to fill with fluid (``XXmin, XXmax / ZZmin, ZZmax``)."""

    x_min: float
    x_max: float
    z_min: float
    z_max: float
    line: int = _line()


@dataclass(frozen=True)
class Wall:
    """An extra wall of the BOX (``Xwall / Zwall``)."""

    x_wall: float
    z_wall: float
    line: int = _line()


@dataclass(frozen=True)
class Obstacle:
    """A rectangular obstacle (``i_obstacleShape = 1``)."""

    kind: int
    """1 solid, 2 with solid walls."""
    ndens: int
    """Point density: spacing = dx / ndens."""
    x_min: float
    x_max: float
    z_min: float
    z_max: float
    slope_deg: float
    line: int = _line()


@dataclass(frozen=True)
class Trapezoid:
    """A trapezoidal obstacle (``i_obstacleShape = 2``): 4 corner points."""

    x1: float
    z1: float
    x2: float
    z2: float
    x3: float
    z3: float
    x4: float
    z4: float
    line: int = _line()


@dataclass(frozen=True)
class WaveComponent:
    """One frequency of a wavemaker.

    ``amplitude`` is the amplitude A for a piston (type 1) and the full stroke
    for a piston-flap (type 2); 0 for a prescribed motion (type 3).
    """

    amplitude: float
    period: float
    phase: float
    twinitial: float


@dataclass(frozen=True)
class Wavemaker:
    """A wavemaker paddle (docs/spec/motion.md §paddles)."""

    paddle_type: int
    """1 piston, 2 piston-flap, 3 piston with prescribed motion."""
    x_centre: float
    paddle_swl: float
    """Types 2 and 3; else 0."""
    flap_length: float
    """Type 2 (pivot depth below the bed); else 0."""
    filename: str
    """Type 3 (motion table); else ``""``."""
    z_min: float
    z_max: float
    twavemaker: float
    components: tuple[WaveComponent, ...]
    line: int = _line()


@dataclass(frozen=True)
class Gate:
    """A moving gate (docs/spec/motion.md §gate)."""

    x_wall: float
    z_min: float
    z_max: float
    vx: float
    vz: float
    tgate: float
    line: int = _line()


@dataclass(frozen=True)
class Wedge:
    """The Raichlen sliding wedge (BEACH only)."""

    big_delta: float
    specific_weight: float
    block_length: float
    block_height: float
    block_width: float
    dx_w: float
    """iBC = 1 only; else 0."""
    dz_w: float
    """iBC = 1 only; else 0."""
    line: int = _line()


@dataclass(frozen=True)
class FloatingBody:
    """A floating body: 1 square (``dims = (Xdim, Zdim)``) or 2 antifer (``(bottom, top, height)``)."""

    body_type: int
    dims: tuple[float, ...]
    specific_weight: float
    x_bottom_left: float
    z_bottom_left: float
    x_shift_cog: float
    z_shift_cog: float
    u: float
    w: float
    angle_deg: float
    omega: float
    friction_coeff: float
    line: int = _line()


@dataclass(frozen=True)
class ParticleList:
    """``initial = 1``: individual particles, each ``(x, z, u, w)``."""

    particles: tuple[tuple[float, float, float, float], ...]
    line: int = _line()


@dataclass(frozen=True)
class Drop:
    """``initial = 3``: a circular drop."""

    x_centre: float
    z_centre: float
    radius: float
    u: float
    w: float
    line: int = _line()


@dataclass(frozen=True)
class SolitaryWave:
    """A solitary wave (BEACH only)."""

    x_min: float
    x_max: float
    y_min: float
    y_max: float
    z_min: float
    depth: float
    amplitude: float
    x0: float
    line: int = _line()


@dataclass(frozen=True)
class BoxGeometry:
    """``i_geometry = 1``: a rectangular tank with an optionally inclined floor."""

    vlx: float
    vlz: float
    dx: float
    dz: float
    beta_deg: float
    periodic: tuple[int, int, int]
    walls: tuple[Wall, ...]
    obstacles: tuple[Obstacle | Trapezoid, ...]
    wavemakers: tuple[Wavemaker, ...]
    gates: tuple[Gate, ...]
    floating_bodies: tuple[FloatingBody, ...]
    initial: int
    """1 set of particles, 2 fill rectangles, 3 drop."""
    i_correct_pb: int
    """``initial = 2`` only: 1 = hydrostatic boundary densities."""
    fills: tuple[Fill, ...]
    particle_list: ParticleList | None
    drop: Drop | None
    line: int = _line()


@dataclass(frozen=True)
class BeachGeometry:
    """``i_geometry = 2``: a flat bed of length ``vlx1`` followed by a slope."""

    vlx: float
    vlz: float
    dx: float
    dz: float
    vlx1: float
    beta_deg: float
    periodic: tuple[int, int, int]
    obstacles: tuple[Obstacle | Trapezoid, ...]
    wavemakers: tuple[Wavemaker, ...]
    """Non-empty means ``iopt_wavemaker = 1``: no left wall is built."""
    gates: tuple[Gate, ...]
    wedge: Wedge | None
    floating_bodies: tuple[FloatingBody, ...]
    fill_flat: Fill | None
    fill_inclined: Fill | None
    solitary_wave: SolitaryWave | None
    line: int = _line()


@dataclass(frozen=True)
class ExternalGeometry:
    """``i_geometry = 3``: particles read from ``INI_POS_VEL`` (no case-file lines)."""

    filename: str = "INI_POS_VEL"
    line: int = _line()


Geometry = BoxGeometry | BeachGeometry | ExternalGeometry


@dataclass(frozen=True)
class RunControl:
    """Main-program items 13-21: times, time step, smoothing length, Riemann solver, build lines."""

    tmax: float
    out: float
    trec_ini: float
    dtrec_det: float
    t_sta_det: float
    t_end_det: float
    dt: float
    ivar_dt: int
    CFL_number: float
    h_coefficient: float
    """h = h_coefficient * sqrt(dx^2 + dz^2)."""
    iRiemannSolver: int
    iTVD: int
    """iRiemannSolver > 0 only; else 0."""
    beta_lim: float
    """iRiemannSolver > 0 only; else 0."""
    i_compile_opt: int
    i_Precision: int


@dataclass(frozen=True)
class Case:
    """A whole SPHysics 2-D case.

    Attributes
    ----------
    numerics
        Items 1-12 of the main program.
    geometry
        The BOX, BEACH or external-geometry block.
    run
        Items 13-21 (times, dt, CFL, h coefficient, Riemann solver, compiler, precision).
    path
        The file it was parsed from (``"<string>"`` for text); not compared.
    lines
        Item name -> 1-based line number (e.g. ``"i_kernel"``,
        ``"geometry.fills[1].z_range"``); not compared.
    """

    numerics: Numerics
    geometry: Geometry
    run: RunControl
    path: str = field(default="<string>", compare=False)
    lines: Mapping[str, int] = field(default_factory=lambda: MappingProxyType({}), compare=False, repr=False)

    def line_of(self, key: str) -> int:
        """Line number of item ``key`` (0 if unknown)."""
        return self.lines.get(key, 0)

    @property
    def dx(self) -> float:
        """Particle spacing in x (0 for external geometry)."""
        return getattr(self.geometry, "dx", 0.0)

    @property
    def dz(self) -> float:
        """Particle spacing in z (0 for external geometry)."""
        return getattr(self.geometry, "dz", 0.0)

    @property
    def h(self) -> float:
        """Smoothing length ``h_coefficient * sqrt(dx^2 + dz^2)``."""
        return self.run.h_coefficient * (self.dx**2 + self.dz**2) ** 0.5
