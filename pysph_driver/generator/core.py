"""Particle generation for SPHysics cases: the SPHYSICSgen2D stage.

``generate_all(case) -> Generated`` builds every file the solver reads
(docs/spec/generator.md §layout, docs/spec/formats.md §inputs, docs/spec/generator.md §generator);
``generate(case)`` returns only
``(Indat, ParticleSet)``. Index order (docs/spec/generator.md §layout): fixed BPs (walls / bed,
obstacles, trapezoids) ``1..nbf``; forced-moving BPs (wavemaker, gate, wedge)
``nbf+1..nbfm``; floating bodies ``nbfm+1..nb``; fluid ``nb+1..np``.
"""

from __future__ import annotations

import math
from dataclasses import replace
from functools import partial

import numpy as np
from numpy.typing import NDArray

from ..casefile.model import BeachGeometry, BoxGeometry, Case, ExternalGeometry, Fill
from ..casefile.validate import validate_case
from ..errors import CaseFileError, UnsupportedOptionError
from ..legacy import objects as legacy
from ..legacy.indat import Indat
from ..options import BoundaryCondition, EquationOfState, Lattice, PaddleType
from ..particles import ParticleSet
from .beach import beach_boundary, right_wall
from .floating import body_particles, legacy_body, make_body
from .fluid import KeepMask, boundary_state, fluid_region, masses
from .gate import gate_particles, legacy_gate
from .indat_values import build_indat
from .initial import drop_particles, particle_set
from .lattice import tait_b
from .normals import compute_normals
from .objects import legacy_obstacles, obstacle_particles, trapezoid_keep
from .result import Generated
from .segments import Boundary
from .solitary import wave_particles
from .walls import box_walls, extra_wall
from .wavemaker import legacy_wavemaker, make_paddle, paddle_file, paddle_particles
from .wedge import initial_positions_text, legacy_tsunami, make_wedge, wedge_particles, wedge_table_beside


def _unsupported(case: Case, line: int, what: str) -> UnsupportedOptionError:
    return UnsupportedOptionError(case.path, line, f"{what} is not supported by the generator yet")


def generator_refusals(case: Case) -> list[UnsupportedOptionError]:
    """Every option of ``case`` that the generator cannot build, in case-file order of the checks."""
    g = case.geometry
    if isinstance(g, ExternalGeometry):
        return []
    found: list[UnsupportedOptionError] = []
    if case.numerics.i_EoS == EquationOfState.IDEAL_GAS:
        found.append(_unsupported(case, case.line_of("i_EoS"), "the ideal-gas equation of state"))
    if g.periodic[2]:
        found.append(_unsupported(case, case.line_of("geometry.iperZ"), "Z-periodic boundaries"))
    if len(g.wavemakers) > 1:
        found.append(UnsupportedOptionError(
            case.path, g.wavemakers[1].line,
            "a second wavemaker (SPHysics v2.2 generates its particles but never moves them)",
        ))  # fmt: skip
    if len(g.gates) > 1:
        found.append(UnsupportedOptionError(
            case.path, g.gates[1].line,
            "a second gate (the SPHysics v2.2 solver reads only the first gate; the others never move)",
        ))  # fmt: skip
    return found


def _check_supported(case: Case) -> BoxGeometry | BeachGeometry:
    refusals = generator_refusals(case)
    if refusals:
        raise refusals[0]
    return case.geometry  # type: ignore[return-value]


def check_generator_supported(case: Case) -> None:
    """Raise the generator's `UnsupportedOptionError` for a case it cannot build (see `generate_all`)."""
    if not isinstance(case.geometry, ExternalGeometry):
        _check_supported(case)


def check_overlap(
    x: NDArray[np.float64], z: NDArray[np.float64], dx: float, dz: float, nb: int = 0
) -> int | None:
    """Index (0-based) of a particle closer than 0.1 dx and 0.1 dz to an earlier one, else ``None``.

    The test of SPHYSICSgen2D's ``position_check``. Like the solver's pair loops it
    skips pairs of two boundary particles (the first ``nb``): the demo Case4 and
    Case7 have coinciding boundary particles (slope end / right wall, trapezoid
    end / bed) and the original generates them.
    """
    if len(x) < 2:
        return None
    ex, ez = 0.1 * dx, 0.1 * dz
    cx = np.floor(x / ex).astype(np.int64)
    cz = np.floor(z / ez).astype(np.int64)
    cells: dict[tuple[int, int], list[int]] = {}
    for idx, key in enumerate(zip(cx.tolist(), cz.tolist(), strict=True)):
        cells.setdefault(key, []).append(idx)
    for (a, b), members in cells.items():
        for da in (-1, 0, 1):
            for db in (-1, 0, 1):
                for j in cells.get((a + da, b + db), ()):
                    for i in members:
                        if i < j and j >= nb and abs(x[i] - x[j]) < ex and abs(z[i] - z[j]) < ez:
                            return j
    return None


def _fills(g: BoxGeometry | BeachGeometry) -> list[tuple[Fill, float]]:
    """Fill regions with the slope their bed test uses."""
    if isinstance(g, BoxGeometry):
        return [(f, g.beta_deg) for f in g.fills]
    pairs = [(g.fill_flat, 0.0), (g.fill_inclined, g.beta_deg)]
    return [(f, beta) for f, beta in pairs if f is not None]


def generate_all(case: Case, *, legacy_precision: bool = True, sphysics_compat: bool = False) -> Generated:
    """Generate the particles, INDAT and every object file of a case, as SPHYSICSgen2D does.

    Parameters
    ----------
    case
        A parsed case (it is validated first).
    legacy_precision
        Compute densities, pressures, masses and normals in float32 like the
        original, so generated files match legacy ones to the last written digit.

    Raises
    ------
    UnsupportedOptionError
        External geometry, the ideal-gas EoS, Z-periodicity,
        and the options SPHysics v2.2 mishandles (a second wavemaker or gate).
    CaseFileError
        For an invalid case, a missing paddle file, or particles on top of others.
    """
    warnings = tuple(validate_case(case))
    if isinstance(case.geometry, ExternalGeometry):
        from .external import generate_external

        return replace(generate_external(case, legacy_precision), warnings=warnings)
    g = _check_supported(case)
    n = case.numerics
    ibc, dx, dz = n.iBC, g.dx, g.dz
    bnd = Boundary()
    owners: list[tuple[int, int]] = []  # (end index, line) of each object, for error messages
    if isinstance(g, BoxGeometry):
        box_walls(g, ibc, bnd)
        for wall in g.walls:
            extra_wall(wall, g, ibc, bnd)
    else:
        beach_boundary(g, ibc, bnd)
    owners.append((bnd.count, g.line))
    keeps: list[KeepMask] = []
    partner_keeps: list[KeepMask] = []  # tested at a BCC point's SC partner (fill.partner_points)
    for ob in g.obstacles:
        obstacle_particles(ob, ibc, dx, dz, bnd)
        owners.append((bnd.count, ob.line))
        keep = trapezoid_keep(ob, dz)
        if keep is not None:
            keeps.append(keep)
    nbf = bnd.count

    paddle = make_paddle(case, g.wavemakers[0]) if g.wavemakers else None
    wm_range = (0, 0)
    if paddle is not None:
        wm_range = paddle_particles(paddle, ibc, dx, dz, bnd)
        owners.append((bnd.count, paddle.spec.line))
        partner_keeps.append(partial(paddle.keep_fluid, dx=dx))
    gate_range = (0, 0)
    if g.gates:
        gate_range = gate_particles(g.gates[0], dx, dz, bnd)
        owners.append((bnd.count, g.gates[0].line))
    wedge = None
    if isinstance(g, BeachGeometry) and g.wedge is not None:
        wedge = make_wedge(case, g)
        wedge_particles(wedge, ibc, bnd)
        owners.append((bnd.count, g.wedge.line))
        keeps.append(wedge.keep_fluid)
    nbfm = bnd.count

    bodies, fb_blocks = [], []
    fb_u, fb_w = [], []
    for k, spec in enumerate(g.floating_bodies, start=1):
        body = make_body(spec, dx, dz, sphysics_compat=sphysics_compat)
        start, end, u, w = body_particles(body, ibc, dx, dz, bnd)
        owners.append((bnd.count, spec.line))
        fb_u.append(u)
        fb_w.append(w)
        bodies.append(body)
        fb_blocks.append(legacy_body(body, k, end))
        keeps.append(partial(body.keep_fluid, dx=dx))
    nb = bnd.count

    b = tait_b(n.coef, n.h_SWL)
    fills = _fills(g)
    bx, bz, minus, plus = bnd.arrays()
    correct = isinstance(g, BeachGeometry) or g.i_correct_pb == 1
    b_rho, b_p = boundary_state(
        bx, bz, last_fill=fills[-1][0] if fills else None, correct=correct, dx=dx, dz=dz, h_swl=n.h_SWL, b=b,
        legacy_precision=legacy_precision,
    )  # fmt: skip
    factor = np.full(nb, 1.0 if ibc == BoundaryCondition.REPULSIVE else 0.5)
    factor[nbfm:] = 1.0
    b_mass = masses(b_rho, factor, dx, dz, legacy_precision)

    xs, zs, rhos, ps = [bx], [bz], [b_rho], [b_p]
    for f, beta in fills:
        x, z, rho, p = fluid_region(
            f, dx=dx, dz=dz, h_swl=n.h_SWL, beta_deg=beta, lattice=n.lattice, ibc=ibc, b=b, keeps=keeps,
            legacy_precision=legacy_precision, partner_keeps=partner_keeps, x_wall=right_wall(g),
        )  # fmt: skip
        xs.append(x)
        zs.append(z)
        rhos.append(rho)
        ps.append(p)
        owners.append((sum(len(a) for a in xs), f.line))
    us, ws = [np.zeros(len(a)) for a in xs], [np.zeros(len(a)) for a in xs]
    extra = _box_initial(g, n.lattice, b, legacy_precision)
    if extra is not None:
        for lst, a in zip((xs, zs, us, ws, rhos, ps), extra, strict=True):
            lst.append(a)
        owners.append((sum(len(a) for a in xs), case.line_of("geometry.initial")))
    if isinstance(g, BeachGeometry) and g.solitary_wave is not None:
        wave = wave_particles(
            g.solitary_wave, g, lattice=n.lattice, b=b, zz_max=fills[-1][0].z_max if fills else n.h_SWL,
            legacy_precision=legacy_precision, sphysics_compat=sphysics_compat,
        )  # fmt: skip
        for lst, a in zip((xs, zs, us, ws, rhos, ps), wave, strict=True):
            lst.append(a)
        owners.append((sum(len(a) for a in xs), g.solitary_wave.line))
    x, z, u, w, rho, p = (np.concatenate(a) for a in (xs, zs, us, ws, rhos, ps))
    vnorm = 1.0 if n.lattice == Lattice.SC else 0.5
    mass = np.concatenate([b_mass, masses(rho[nb:], vnorm, dx, dz, legacy_precision)])
    if bodies:
        u[nbfm:nb] = np.concatenate(fb_u)
        w[nbfm:nb] = np.concatenate(fb_w)

    _check_particles(case, x, z, rho, dx, dz, nb, owners)
    particles = ParticleSet(x, z, u, w, rho, p, mass, nb=nb, nbf=nbf, nbfm=nbfm)
    indat = build_indat(case, g, len(x), nb, nbf)
    normals = (
        compute_normals(bx, bz, minus, plus, legacy_precision=legacy_precision)
        if ibc == BoundaryCondition.REPULSIVE
        else None
    )
    f32 = lambda v: float(np.float32(v))  # noqa: E731
    return Generated(
        indat=indat,
        particles=particles,
        normals=normals,
        wavemaker=legacy_wavemaker(paddle, wm_range[0] + 1, wm_range[1]),
        gate=legacy_gate(g.gates[0] if g.gates else None, gate_range[0] + 1, gate_range[1]),
        obstacle=legacy_obstacles(g.obstacles),
        floating_bodies=legacy.FloatingBodies(1 if bodies else 0, nbfm, tuple(fb_blocks)),
        tsunami=legacy_tsunami(wedge),
        matlabin=legacy.Matlabin(len(x), f32(g.vlx), 0.0, f32(g.vlz), f32(case.run.out), nb, nbf),
        paddle_file=paddle_file(case, paddle.spec)
        if paddle is not None and paddle.spec.paddle_type == PaddleType.TABLE
        else None,
        warnings=warnings,
        wedge_file=wedge_table_beside(case) if wedge is not None else None,
        wedge_positions=initial_positions_text(bx[nbf:nbfm], bz[nbf:nbfm]) if wedge is not None else "",
    )  # fmt: skip


def _box_initial(
    g: BoxGeometry | BeachGeometry, lattice: int, b: float, legacy_precision: bool
) -> tuple[NDArray[np.float64], ...] | None:
    """``x, z, u, w, rho, p`` of a BOX particle set or drop (:mod:`.initial`), else ``None``."""
    if not isinstance(g, BoxGeometry):
        return None
    if g.initial == 1 and g.particle_list is not None:
        return particle_set(g.particle_list)
    if g.initial == 3 and g.drop is not None:
        return drop_particles(g.drop, g.dx, g.dz, lattice, b, legacy_precision)
    return None


def _check_particles(
    case: Case,
    x: NDArray[np.float64],
    z: NDArray[np.float64],
    rho: NDArray[np.float64],
    dx: float,
    dz: float,
    nb: int,
    owners: list[tuple[int, int]],
) -> None:
    clash = check_overlap(x, z, dx, dz, nb)
    if clash is not None:
        line = next((ln for end, ln in owners if clash < end), case.geometry.line)
        raise CaseFileError(
            case.path, line, "particles at least 0.1 dx and 0.1 dz apart",
            f"particle {clash + 1} at ({x[clash]:.6g}, {z[clash]:.6g}) on top of another",
        )  # fmt: skip
    if not math.isfinite(float(rho.sum())):
        raise CaseFileError(case.path, case.line_of("h_SWL"), "finite initial densities", "NaN")


def generate(case: Case, *, legacy_precision: bool = True) -> tuple[Indat, ParticleSet]:
    """Generate the initial particles and INDAT values of a case (see :func:`generate_all`).

    Returns
    -------
    indat, particles
        The 47 INDAT values and the particles in SPHysics index order
        (boundaries first, then fluid).
    """
    gen = generate_all(case, legacy_precision=legacy_precision)
    return gen.indat, gen.particles


__all__ = [
    "Generated",
    "check_generator_supported",
    "check_overlap",
    "generate",
    "generate_all",
    "generator_refusals",
]
