"""Particle generation for SPHysics cases: ``generate(case) -> (Indat, ParticleSet)``.

Reproduces SPHYSICSgen2D for the BOX geometry (``sphysics_reference.md`` §1.2,
§4.1, §4.2, §6.3): walls and floor, extra walls, fluid from fill rectangles in
SC or BCC lattices, hydrostatic initial densities and the INDAT values. Other
geometries and objects raise :class:`~pysph_driver.errors.UnsupportedOptionError`.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from ..casefile.model import BoxGeometry, Case, ExternalGeometry, Fill
from ..casefile.validate import validate_case
from ..errors import CaseFileError, UnsupportedOptionError
from ..legacy.indat import Indat
from ..particles import ParticleSet
from .fill import fill_points, fill_top
from .lattice import GAMMA, RHO0, hydrostatic, single, tait_b
from .walls import box_walls, extra_wall

EPS_XSPH = 0.5
"""XSPH epsilon, fixed in SPHysics."""


def _unsupported(case: Case, line: int, what: str) -> UnsupportedOptionError:
    return UnsupportedOptionError(case.path, line, f"{what} is not supported by the generator yet")


def _check_supported(case: Case) -> BoxGeometry:
    g = case.geometry
    if isinstance(g, ExternalGeometry):
        raise _unsupported(case, case.line_of("i_geometry"), "external geometry (i_geometry = 3)")
    if not isinstance(g, BoxGeometry):
        raise _unsupported(case, case.line_of("i_geometry"), "BEACH geometry (i_geometry = 2)")
    if case.numerics.i_EoS == 2:
        raise _unsupported(case, case.line_of("i_EoS"), "the ideal-gas equation of state")
    if any(g.periodic):
        raise _unsupported(case, case.line_of("geometry.iperX"), "periodic boundaries")
    for what, objects in (
        ("obstacles", g.obstacles),
        ("wavemakers", g.wavemakers),
        ("gates", g.gates),
        ("floating bodies", g.floating_bodies),
    ):
        if objects:
            raise _unsupported(case, objects[0].line, what)
    if g.initial == 1:
        raise _unsupported(case, case.line_of("geometry.initial"), "a set of particles (initial = 1)")
    if g.initial == 3:
        raise _unsupported(case, case.line_of("geometry.initial"), "a drop (initial = 3)")
    return g


def check_overlap(x: NDArray[np.float64], z: NDArray[np.float64], dx: float, dz: float) -> int | None:
    """Index (0-based) of a particle closer than 0.1 dx and 0.1 dz to an earlier one, else ``None``.

    The same test as SPHYSICSgen2D's ``position_check``.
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
                        if i < j and abs(x[i] - x[j]) < ex and abs(z[i] - z[j]) < ez:
                            return j
    return None


def _indat(case: Case, g: BoxGeometry, np_: int, nb: int, nbf: int) -> Indat:
    n, r = case.numerics, case.run
    b = tait_b(n.coef, n.h_SWL)
    return Indat(
        i_kernel=n.i_kernel,
        i_algorithm=n.i_algorithm,
        i_densityFilter=0 if r.iRiemannSolver > 0 else n.i_densityFilter,
        i_viscos=n.i_viscos,
        iBC=n.iBC,
        i_periodicOBs_x=g.periodic[0],
        i_periodicOBs_y=g.periodic[1],
        i_periodicOBs_z=g.periodic[2],
        lattice=n.lattice,
        i_EoS=n.i_EoS,
        h_SWL=n.h_SWL,
        B=b,
        gamma=GAMMA,
        coef=n.coef,
        eps=EPS_XSPH,
        rho0=RHO0,
        viscos_val=n.viscos_val,
        visc_wall=n.visc_wall if n.iBC == 1 else 0.0,
        vlx=g.vlx,
        vly=0.0,
        vlz=g.vlz,
        dx=g.dx,
        dy=0.0,
        dz=g.dz,
        h=case.h,
        np=np_,
        nb=nb,
        nbf=nbf,
        ivar_dt=r.ivar_dt,
        dt=r.dt,
        tmax=r.tmax,
        out=r.out,
        trec_ini=r.trec_ini,
        dtrec_det=r.dtrec_det,
        t_sta_det=r.t_sta_det,
        t_end_det=r.t_end_det,
        i_restartRun=n.i_restartRun,
        CFL_number=r.CFL_number,
        TE0=n.TE0,
        i_kernelcorrection=n.i_kernelcorrection,
        iRiemannSolver=r.iRiemannSolver,
        iTVD=r.iTVD,
        beta_lim=r.beta_lim,
        i_vort=n.i_vort,
        ndt_VerletPerform=n.ndt_VerletPerform,
        ndt_FilterPerform=n.ndt_FilterPerform,
        ndt_DBCPerform=max(n.ndt_DBCPerform, 1) if n.iBC != 1 else 0,
    )


def _in_box(x: NDArray[np.float64], z: NDArray[np.float64], f: Fill) -> NDArray[np.bool_]:
    return (x >= f.x_min) & (x <= f.x_max) & (z >= f.z_min) & (z <= f.z_max)


def generate(case: Case, *, legacy_precision: bool = True) -> tuple[Indat, ParticleSet]:
    """Generate the initial particles and INDAT values of a case, as SPHYSICSgen2D does.

    Parameters
    ----------
    case
        A parsed case (it is validated first).
    legacy_precision
        Compute densities, pressures and masses in float32 like the original, so a
        generated IPART matches a legacy one to the last written digit.

    Returns
    -------
    indat, particles
        The 47 INDAT values and the particles in SPHysics index order
        (boundaries first, then fluid).

    Raises
    ------
    UnsupportedOptionError
        For BEACH or external geometry, obstacles, wavemakers, gates, floating
        bodies, particle lists, drops, periodic boundaries or the ideal-gas EoS.
    CaseFileError
        For an invalid case, or a fill that puts particles on top of others.
    """
    validate_case(case)
    g = _check_supported(case)
    n = case.numerics
    ibc, dx, dz = n.iBC, g.dx, g.dz
    layers = box_walls(g, ibc)
    for wall in g.walls:
        layers.extend(extra_wall(wall, g, ibc))
    bx = np.concatenate([lay[0] for lay in layers])
    bz = np.concatenate([lay[1] for lay in layers])
    nb = nbf = len(bx)

    b = tait_b(n.coef, n.h_SWL)
    b_rho = np.full(nb, RHO0)
    b_p = np.zeros(nb)
    if g.i_correct_pb == 1 and g.fills:
        last = g.fills[-1]
        inside = _in_box(bx, bz, last)
        b_rho[inside], b_p[inside] = hydrostatic(bz[inside], fill_top(last, dz, n.h_SWL), b, legacy_precision)
    b_mass = single((1.0 if ibc == 1 else 0.5) * b_rho * dx * dz, legacy_precision)

    fx, fz, f_rho, f_p = [bx], [bz], [b_rho], [b_p]
    for f in g.fills:
        x, z = fill_points(f, dx, dz, n.h_SWL, g.beta_deg, n.lattice, ibc)
        rho, p = hydrostatic(z, fill_top(f, dz, n.h_SWL), b, legacy_precision)
        fx.append(x)
        fz.append(z)
        f_rho.append(rho)
        f_p.append(p)
    x = np.concatenate(fx)
    z = np.concatenate(fz)
    rho = np.concatenate(f_rho)
    p = np.concatenate(f_p)
    vnorm = 1.0 if n.lattice == 1 else 0.5
    mass = np.concatenate([b_mass, single(vnorm * rho[nb:] * dx * dz, legacy_precision)])

    clash = check_overlap(x, z, dx, dz)
    if clash is not None:
        line = g.line if clash < nb else _fill_line(g, len(x), nb, fx, clash)
        raise CaseFileError(
            case.path, line, "particles at least 0.1 dx and 0.1 dz apart",
            f"particle {clash + 1} at ({x[clash]:.6g}, {z[clash]:.6g}) on top of another",
        )  # fmt: skip
    if not math.isfinite(float(rho.sum())):
        raise CaseFileError(case.path, case.line_of("h_SWL"), "finite initial densities", "NaN")
    zeros = np.zeros_like(x)
    particles = ParticleSet(x, z, zeros, zeros.copy(), rho, p, mass, nb=nb, nbf=nbf)
    return _indat(case, g, len(x), nb, nbf), particles


def _fill_line(g: BoxGeometry, total: int, nb: int, chunks: list[NDArray[np.float64]], index: int) -> int:
    start = nb
    for f, chunk in zip(g.fills, chunks[1:], strict=True):
        if index < start + len(chunk):
            return f.line
        start += len(chunk)
    return g.line
