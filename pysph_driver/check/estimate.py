"""Particle count and memory of a case, estimated from its geometry before anything is allocated.

``estimate_case(case) -> CaseEstimate`` counts the particles the generator would make
without making them (:mod:`pysph_driver.generator.counting`: boundary lines by the
generator's own routines on a counting boundary, fluid column by column of each fill
lattice with the generator's own tests); ``check_size(case, ...)`` refuses a case above
a particle or memory limit with :class:`~pysph_driver.errors.CaseTooLargeError`.

Memory model (bytes per particle, all measured on this project's code)
----------------------------------------------------------------------
* :data:`GENERATOR_BYTES_PER_PARTICLE` = 410: the tracemalloc peak of ``generate_all``
  on ``inputs/dambreak.txt`` with the column widened to 0.5 m and dx = dz = 0.002, 0.001
  and 0.0007 m (26 k, 102 k and 207 k particles): 396, 402 and 403 B per particle
  (the overlap test's cell dictionary dominates), rounded up.
* :data:`PARTICLES_BYTES_PER_PARTICLE` = 56: the particle set kept while the run goes
  on (7 float64 columns; tracemalloc after ``generate_all``: 56 B).
* :data:`OUTPUT_BYTES_PER_PARTICLE` = 930: the peak of formatting one IPART / PART
  table (``format_particle_table``; 924 B per particle measured, its 113-byte text included).
* :data:`KERNEL_BYTES_PER_PARTICLE` = 431: the Fortran solver's peak RSS growth per
  particle (``docs/benchmarks.md``, dam break 5 k - 1 M, linear fit).

Generation peaks at ``410 n``; the solve holds the particle set, the kernel, one
output frame (56) and its text being formatted, ``56 + 431 + 56 + 930 = 1473 n``.
:attr:`CaseEstimate.memory_bytes` is the larger of the two, so about 1.5 kB per particle.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from ..casefile.model import BeachGeometry, BoxGeometry, Case, ExternalGeometry, Fill
from ..casefile.validate import validate_case
from ..errors import CaseTooLargeError
from ..generator.beach import right_wall
from ..generator.counting import CountingBoundary, LocalMask, Mask, count_fill, count_obstacle
from ..generator.fill import FillLattice, fill_top
from ..generator.floating import CLEARANCE as BODY_CLEARANCE
from ..generator.floating import Body, body_particles, make_body
from ..generator.gate import gate_particles
from ..generator.objects import trapezoid_keep
from ..generator.walls import box_walls, extra_wall
from ..generator.wavemaker import make_paddle, paddle_particles
from ..generator.wedge import CLEARANCE as WEDGE_CLEARANCE
from ..generator.wedge import PlacedWedge, make_wedge, wedge_particles
from ..options import BoundaryCondition, Lattice

__all__ = [
    "DEFAULT_MAX_MEMORY_BYTES",
    "DEFAULT_MAX_PARTICLES",
    "CaseEstimate",
    "check_size",
    "estimate_case",
    "format_bytes",
]

GENERATOR_BYTES_PER_PARTICLE = 410
PARTICLES_BYTES_PER_PARTICLE = 56
OUTPUT_BYTES_PER_PARTICLE = 930
KERNEL_BYTES_PER_PARTICLE = 431
SOLVE_BYTES_PER_PARTICLE = (
    PARTICLES_BYTES_PER_PARTICLE + KERNEL_BYTES_PER_PARTICLE + PARTICLES_BYTES_PER_PARTICLE
    + OUTPUT_BYTES_PER_PARTICLE
)  # fmt: skip

MAX_LINE_POINTS = 20_000_000
"""Above this many lattice points along one side the count is not taken (it would be
over 10^14 particles): a rough estimate from the areas is returned instead."""

DEFAULT_MAX_PARTICLES = 5_000_000
"""Default particle limit: 5 x the largest benchmarked case (1 M, ``docs/benchmarks.md``).

At the measured 2.5-4 M particle-steps per second a 5 M-particle case takes one to two
seconds per time step, i.e. days for a second of simulated time at its (small) time step,
and about 7.4 GB of memory (1473 B per particle). A larger case is almost always a dx
typed wrong (0.0002 for 0.002); ``--max-particles N`` raises the limit on purpose."""


def machine_memory_bytes() -> int | None:
    """Physical memory of this machine (``os.sysconf``), or ``None`` where it cannot be read."""
    try:
        pages, size = os.sysconf("SC_PHYS_PAGES"), os.sysconf("SC_PAGE_SIZE")
    except (AttributeError, OSError, ValueError):
        return None
    return int(pages) * int(size) if pages > 0 and size > 0 else None


def _half_memory() -> int | None:
    total = machine_memory_bytes()
    return total // 2 if total else None


DEFAULT_MAX_MEMORY_BYTES: int | None = _half_memory()
"""Default memory limit: half of the machine's RAM, so that a run never pushes the machine
into swap or the OOM killer and leaves room for the page cache, the outputs and other work
(``None`` where the RAM size cannot be read)."""


def format_bytes(n: float) -> str:
    """``1536`` -> ``'1.5 kB'`` (decimal units)."""
    for unit in ("B", "kB", "MB", "GB", "TB", "PB"):
        if abs(n) < 1000 or unit == "PB":
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.3g} {unit}"
        n /= 1000
    return f"{n:.3g} PB"  # pragma: no cover


@dataclass(frozen=True)
class CaseEstimate:
    """Particle counts and memory of a case, from its geometry.

    Attributes
    ----------
    n_fixed, n_moving, n_floating
        Boundary particles: fixed (walls, bed, obstacles), forced-moving (paddle, gate,
        wedge) and floating bodies, as ``nbf``, ``nbfm - nbf`` and ``nb - nbfm``.
    n_fluid
        Fluid particles.
    exact
        True when the counts are those the generator makes (every count but a drop, an
        external geometry, a case too large to count and a local object box too large to
        test point by point).
    note
        Why the count is not exact ("" when it is).
    """

    n_fixed: int
    n_moving: int
    n_floating: int
    n_fluid: int
    exact: bool = True
    note: str = ""

    @property
    def n_boundary(self) -> int:
        """Boundary particles (``nb``)."""
        return self.n_fixed + self.n_moving + self.n_floating

    @property
    def n_total(self) -> int:
        """All particles (``np``)."""
        return self.n_boundary + self.n_fluid

    @property
    def generation_bytes(self) -> int:
        """Peak memory of generating the particles (:data:`GENERATOR_BYTES_PER_PARTICLE` each)."""
        return self.n_total * GENERATOR_BYTES_PER_PARTICLE

    @property
    def solve_bytes(self) -> int:
        """Peak memory of the solve (:data:`SOLVE_BYTES_PER_PARTICLE` each; module docstring)."""
        return self.n_total * SOLVE_BYTES_PER_PARTICLE

    @property
    def memory_bytes(self) -> int:
        """Peak memory of generation and solve: the larger of the two."""
        return max(self.generation_bytes, self.solve_bytes)

    def describe(self) -> str:
        """``'5123 (4322 fluid, 801 boundary: 801 fixed, 0 moving, 0 floating)'``, with ``about``
        and the reason when the count is not exact."""
        about = "" if self.exact else "about "
        text = (f"{about}{self.n_total} ({self.n_fluid} fluid, {self.n_boundary} boundary: {self.n_fixed} "
                f"fixed, {self.n_moving} moving, {self.n_floating} floating)")  # fmt: skip
        return f"{text}; {self.note}" if self.note else text


def estimate_case(case: Case) -> CaseEstimate:
    """Count the particles of ``case`` without generating them.

    The case is validated first (:func:`~pysph_driver.casefile.validate_case`). Boundary
    particles are counted by the generator's own boundary routines on a counting
    boundary that keeps no arrays (cost proportional to the boundary length); fluid
    particles column by column of each fill lattice, by bisection with the generator's
    own tests (cost ``columns x log(rows)``; paddles and trapezoids the same way); points
    cleared by a floating body or the wedge are tested one by one inside the object's
    bounding box (:mod:`pysph_driver.generator.counting`). The result equals the
    generator's counts (``tests/test_estimate.py`` checks every demo case and input).
    Not exact: an external geometry
    (0: its particles are in INI_POS_VEL), a case with more than 2 x 10^7 lattice points
    along a side (areas / cell area), and the body or wedge boxes over
    :data:`~pysph_driver.generator.counting.LOCAL_POINTS` points (sampled).
    A dx of 0.0002 m in a 4 m box (10^8 particles) is counted in a few tens of milliseconds.

    Raises
    ------
    CaseFileError
        For an invalid case, or a type-3 paddle whose motion file is missing (as the
        generator would).
    """
    validate_case(case)
    g = case.geometry
    if isinstance(g, ExternalGeometry):  # the counts are INI_POS_VEL's header (its rows are not read)
        from ..generator.external import read_ini_pos_vel_header

        base = Path(case.path).parent if case.path else Path(".")
        n, nb, nbf = read_ini_pos_vel_header(base / g.filename)
        return CaseEstimate(nbf, nb - nbf, 0, n - nb)
    if _longest_line(case, g) > MAX_LINE_POINTS:
        return _rough(case, g)
    b = CountingBoundary()
    ibc, dx, dz = case.numerics.iBC, g.dx, g.dz
    if isinstance(g, BoxGeometry):
        box_walls(g, ibc, b)
        for wall in g.walls:
            extra_wall(wall, g, ibc, b)
    else:
        from ..generator.beach import beach_boundary

        beach_boundary(g, ibc, b)
    monotone, local, partner = [], [], []
    for ob in g.obstacles:
        count_obstacle(ob, ibc, dx, dz, b)
        keep = trapezoid_keep(ob, dz)
        if keep is not None:
            monotone.append(keep)
    nbf = b.count
    if g.wavemakers:
        paddle = make_paddle(case, g.wavemakers[0])
        paddle_particles(paddle, ibc, dx, dz, b)
        partner.append(lambda x, z, p=paddle: p.keep_fluid(x, z, dx))
    if g.gates:
        gate_particles(g.gates[0], dx, dz, b)
    if isinstance(g, BeachGeometry) and g.wedge is not None:
        wedge = make_wedge(case, g)
        wedge_particles(wedge, ibc, b)
        local.append(_wedge_box(wedge))
    nbfm = b.count
    for spec in g.floating_bodies:
        body = make_body(spec, dx, dz)
        body_particles(body, ibc, dx, dz, b)
        local.append(_body_box(body, dx))
    nb = b.count
    n_fluid, exact, note = _fluid(case, g, monotone, local, partner)
    return CaseEstimate(nbf, nbfm - nbf, nb - nbfm, n_fluid, exact, note)


def _fills(g: BoxGeometry | BeachGeometry) -> list[tuple[Fill, float]]:
    """Fill regions with the slope their bed test uses (as the generator's ``_fills``)."""
    if isinstance(g, BoxGeometry):
        return [(f, g.beta_deg) for f in g.fills] if g.initial == 2 else []
    return [(f, beta) for f, beta in ((g.fill_flat, 0.0), (g.fill_inclined, g.beta_deg)) if f is not None]


def _fluid(
    case: Case,
    g: BoxGeometry | BeachGeometry,
    monotone: list[Mask],
    local: list[LocalMask],
    partner: Sequence[Mask] = (),
) -> tuple[int, bool, str]:
    n = case.numerics
    if isinstance(g, BoxGeometry) and g.initial == 1 and g.particle_list is not None:
        return len(g.particle_list.particles), True, ""
    if isinstance(g, BoxGeometry) and g.initial == 3 and g.drop is not None:
        from ..generator.initial import drop_points

        return len(drop_points(g.drop, g.dx, g.dz, n.lattice)[0]), True, ""
    total, exact = 0, True
    for f, beta in _fills(g):
        lat = FillLattice.of(f, g.dx, g.dz, n.h_SWL, beta, n.lattice, n.iBC, right_wall(g))
        count, ok = count_fill(lat, monotone, local, partner)
        total += count
        exact &= ok
    if isinstance(g, BeachGeometry) and g.solitary_wave is not None:
        from ..generator.solitary import count_wave

        fills = _fills(g)
        total += count_wave(g.solitary_wave, g, n.lattice, fills[-1][0].z_max if fills else n.h_SWL)
    return total, exact, "" if exact else "the fluid cleared by a large body or wedge sampled"


def _wedge_box(w: PlacedWedge) -> LocalMask:
    m = WEDGE_CLEARANCE * w.dz
    x0 = w.x_front - m - w.dxw
    x1 = w.x_toe + (w.z_top + 2 * m) / w.tanb + w.dxw if w.tanb > 1e-12 else math.inf
    z0 = min((x0 - w.x_toe) * w.tanb, 0.0) - m - w.dz
    return LocalMask(w.keep_fluid, x0, x1, z0, w.z_top + m + w.dz)


def _body_box(body: Body, dx: float) -> LocalMask:
    corners = body.corners
    xr, zr = body.rotate(corners[:, 0].copy(), corners[:, 1].copy())
    # a convex outline grown by the margin moves a corner of interior angle a by margin / sin(a/2)
    k = len(corners)
    smallest = math.pi
    for j in range(k):
        a, p, c = corners[j - 1], corners[j], corners[(j + 1) % k]
        u, v = a - p, c - p
        if math.hypot(*u) == 0.0 or math.hypot(*v) == 0.0:
            continue  # coincident corners: no angle there
        cos = float(u @ v) / (math.hypot(*u) * math.hypot(*v))
        smallest = min(smallest, math.acos(max(-1.0, min(1.0, cos))))
    grow = BODY_CLEARANCE * dx / math.sin(max(smallest, 1e-3) / 2) + dx
    return LocalMask(lambda x, z: body.keep_fluid(x, z, dx),
                     float(xr.min()) - grow, float(xr.max()) + grow, float(zr.min()) - grow,
                     float(zr.max()) + grow)  # fmt: skip


def _longest_line(case: Case, g: BoxGeometry | BeachGeometry) -> float:
    """Most lattice points along one side of the domain, a fill or an obstacle."""
    sizes = [g.vlx / g.dx, g.vlz / g.dz]
    sizes += [max(f.x_max - f.x_min, 0) / g.dx + max(f.z_max, 0) / g.dz for f, _ in _fills(g)]
    for ob in g.obstacles:
        nd = getattr(ob, "ndens", 1)
        sizes.append(nd * (abs(getattr(ob, "x_max", 0) - getattr(ob, "x_min", 0)) / g.dx
                           + abs(getattr(ob, "z_max", 0) - getattr(ob, "z_min", 0)) / g.dz))  # fmt: skip
    return max(sizes)


def _rough(case: Case, g: BoxGeometry | BeachGeometry) -> CaseEstimate:
    """Areas over cell areas, for cases too large to count (over 10^14 particles)."""
    n = case.numerics
    layers = 1 if n.iBC == BoundaryCondition.REPULSIVE else 2
    boundary = round(layers * (2 * g.vlz / g.dz + g.vlx / g.dx))
    cell = g.dx * g.dz / (2 if n.lattice == Lattice.BCC else 1)
    fluid = sum(max(f.x_max - f.x_min, 0.0) * max(fill_top(f, g.dz, n.h_SWL) - max(f.z_min, 0.0), 0.0)
                for f, _ in _fills(g)) / cell  # fmt: skip
    return CaseEstimate(
        boundary,
        0,
        0,
        round(fluid),
        exact=False,
        note="too many to count: fill areas and wall lengths over the particle spacing",
    )


def check_size(
    case: Case,
    max_particles: int | None = DEFAULT_MAX_PARTICLES,
    max_memory_bytes: int | None = DEFAULT_MAX_MEMORY_BYTES,
    *,
    estimate: CaseEstimate | None = None,
) -> CaseEstimate:
    """Estimate a case (:func:`estimate_case`) and refuse it above the limits, before any allocation.

    Parameters
    ----------
    case
        The parsed case.
    max_particles
        Particle limit (``None``: none); default :data:`DEFAULT_MAX_PARTICLES`.
    max_memory_bytes
        Memory limit for :attr:`CaseEstimate.memory_bytes` (``None``: none); default
        :data:`DEFAULT_MAX_MEMORY_BYTES`, half of the machine's RAM. A user who passes
        ``--max-particles N`` has chosen the size: the CLI then passes ``None`` here.
    estimate
        An estimate already made, to avoid counting twice.

    Returns
    -------
    CaseEstimate

    Raises
    ------
    CaseTooLargeError
        With the estimated particles and memory, the limit exceeded and
        ``pass --max-particles N to raise the limit``.
    """
    est = estimate if estimate is not None else estimate_case(case)
    what = (f"{case.path}: the case is too large: about {est.n_total:,} particles ({est.n_fluid:,} fluid, "
            f"{est.n_boundary:,} boundary) needing about {format_bytes(est.memory_bytes)} "
            "of memory")  # fmt: skip
    if max_particles is not None and est.n_total > max_particles:
        raise CaseTooLargeError(f"{what}; the limit is {max_particles:,} particles "
                                "(pass --max-particles N to raise the limit)")  # fmt: skip
    if max_memory_bytes is not None and est.memory_bytes > max_memory_bytes:
        raise CaseTooLargeError(f"{what}; the limit is {format_bytes(max_memory_bytes)} (half of this "
                                "machine's memory; pass --max-particles N to raise the limit)")  # fmt: skip
    return est
