"""Parser of SPHysics 2-D case files: the exact read order of SPHYSICSgen2D (docs/spec/casefile.md §grammar).

Main items 1-12, then the BOX / BEACH block (nothing for external geometry),
then main items 13-21. Anything after the precision line is ignored, as the
original ignores it. See :mod:`.tokens` for the record rules.
"""

from __future__ import annotations

import os
from functools import partial
from pathlib import Path
from types import MappingProxyType

from ..errors import CaseFileError
from ..options import BoundaryCondition, DensityFilter, EquationOfState, GeometryType, Riemann
from .model import BeachGeometry, BoxGeometry, Case, ExternalGeometry, Fill, Geometry, Numerics, RunControl
from .objects import (
    read_drop,
    read_fill,
    read_floating_body,
    read_gate,
    read_loop,
    read_obstacle,
    read_particle_list,
    read_solitary_wave,
    read_wall,
    read_wavemaker,
    read_wedge,
)
from .tokens import Item, RecordReader

G = "geometry."


def _read_numerics(r: RecordReader) -> Numerics:
    """Main items 1-12 with their conditional lines (every option checked where it is read)."""
    restart, _ = r.option(
        "", "i_restartRun", "start: 0 new, 1 restart, 2 new+checkpoint or 3 restart+checkpoint", range(4)
    )
    kernel, _ = r.option(
        "", "i_kernel", "kernel: 1 Gaussian, 2 quadratic, 3 cubic or 5 Wendland", (1, 2, 3, 5)
    )
    algorithm, _ = r.option(
        "", "i_algorithm", "time stepping: 1 PC, 2 Verlet, 3 symplectic or 4 Beeman", (1, 2, 3, 4)
    )
    ndt_verlet = 0
    if algorithm == 2:
        ndt_verlet, _ = r.count("", "ndt_VerletPerform", "Verlet mixing period in steps", 1)
    density_filter, _ = r.option(
        "", "i_densityFilter", "density filter: 0 none, 1 Shepard or 2 MLS", (0, 1, 2)
    )
    ndt_filter = 0
    if density_filter > DensityFilter.NONE:
        ndt_filter, _ = r.count("", "ndt_FilterPerform", "density filter period in steps", 1)
    kernel_corr, _ = r.option("", "i_kernelcorrection", "kernel correction: 0 none, 1 KC or 2 KGC", (0, 1, 2))
    viscos, _ = r.option("", "i_viscos", "viscosity: 1 artificial, 2 laminar or 3 laminar+SPS", (1, 2, 3))
    viscos_val, _ = r.real("", "viscos_val", "alpha or kinematic viscosity [m2/s]")
    vort, _ = r.flag("", "i_vort", "vorticity output: 0 no or 1 yes")
    eos, _ = r.option("", "i_EoS", "equation of state: 1 Tait, 2 ideal gas or 3 Morris", (1, 2, 3))
    h_swl, _ = r.real("", "h_SWL", "maximum water depth for B [m]")
    coef = te0 = 0.0
    if eos == EquationOfState.IDEAL_GAS:
        te0, _ = r.real("", "TE0", "initial thermal energy")
    else:
        coef, _ = r.real("", "coef", "speed-of-sound coefficient")
    ibc, _ = r.option("", "iBC", "boundary conditions: 1 repulsive or 2 dynamic", (1, 2))
    visc_wall, ndt_dbc = 0.0, 0
    if ibc == BoundaryCondition.REPULSIVE:
        visc_wall, _ = r.real("", "visc_wall", "wall viscosity of the repulsive boundary")
    else:
        ndt_dbc, _ = r.count("", "ndt_DBCPerform", "dynamic boundary correction period in steps", 0)
    geometry, _ = r.option("", "i_geometry", "geometry: 1 BOX, 2 BEACH or 3 external", (1, 2, 3))
    lattice = 0
    if geometry != 3:
        lattice, _ = r.option("", "lattice", "fluid lattice: 1 SC or 2 BCC", (1, 2))
    return Numerics(
        restart, kernel, algorithm, ndt_verlet, density_filter, ndt_filter, kernel_corr, viscos, viscos_val,
        vort, eos, h_swl, coef, te0, ibc, visc_wall, ndt_dbc, geometry, lattice,
    )  # fmt: skip


def _read_domain(r: RecordReader) -> tuple[float, float, float, float, int]:
    (vlx, vlz), line = r.reals(G, ("vlx", "box length [m]"), ("vlz", "box height [m]"))
    (dx, dz), _ = r.reals(G, ("dx", "particle spacing in x [m]"), ("dz", "particle spacing in z [m]"))
    return vlx, vlz, dx, dz, line


def _read_periodic(r: RecordReader) -> tuple[int, int, int]:
    values, line = r.read(G, [Item(f"iper{a}", f"periodic in {a}: 0 no or 1 yes", "int") for a in "XYZ"])
    for axis, value in zip("XYZ", values, strict=True):
        if value not in (0, 1):
            raise r.error(
                line, Item(f"iper{axis}", f"periodic in {axis}: 0 no or 1 yes", "int").expected, str(value)
            )
    return int(values[0]), int(values[1]), int(values[2])


def _read_obstacles(r: RecordReader) -> tuple:
    return read_loop(
        r, G + "obstacles", "iopt_obst", "add an obstacle: 0 no or 1 yes", partial(read_obstacle, r)
    )


def _read_gates(r: RecordReader) -> tuple:
    return read_loop(r, G + "gates", "iopt_gate", "add a gate: 0 no or 1 yes", partial(read_gate, r))


def _read_bodies(r: RecordReader) -> tuple:
    return read_loop(
        r,
        G + "floating_bodies",
        "iopt_FloatingBodies",
        "add a floating body: 0 no or 1 yes",
        partial(read_floating_body, r),
    )


def _read_box(r: RecordReader) -> BoxGeometry:
    """The BOX block (subroutine ``box``)."""
    vlx, vlz, dx, dz, line = _read_domain(r)
    beta, _ = r.real(G, "beta_deg", "floor inclination in x [deg]")
    periodic = _read_periodic(r)
    walls = read_loop(r, G + "walls", "iopt_addwall", "add a wall: 0 no or 1 yes", partial(read_wall, r))
    obstacles = _read_obstacles(r)
    wavemakers = read_loop(
        r, G + "wavemakers", "iopt_wavemaker", "add a wavemaker: 0 no or 1 yes", partial(read_wavemaker, r)
    )
    gates = _read_gates(r)
    bodies = _read_bodies(r)
    initial, _ = r.option(
        G, "initial", "initial condition: 1 set of particles, 2 fill rectangles or 3 drop", (1, 2, 3)
    )
    correct_pb, plist, drop = 0, None, None
    fills: tuple[Fill, ...] = ()
    if initial == 1:
        plist = read_particle_list(r, G + "particle_list.")
    elif initial == 2:
        correct_pb, _ = r.flag(G, "i_correct_pb", "hydrostatic boundary densities: 0 no or 1 yes")
        fills = read_loop(
            r,
            G + "fills",
            "iopt_fill_part",
            "fill a new region: 0 no or 1 yes",
            partial(read_fill, r),
            first_body=True,
        )
    elif initial == 3:
        drop = read_drop(r, G + "drop.")
    return BoxGeometry(
        vlx, vlz, dx, dz, beta, periodic, walls, obstacles, wavemakers, gates, bodies,
        initial, correct_pb, fills, plist, drop, line=line,
    )  # fmt: skip


def _read_beach(r: RecordReader, ibc: int) -> BeachGeometry:
    """The BEACH block (subroutine ``beach``)."""
    vlx, vlz, dx, dz, line = _read_domain(r)
    vlx1, _ = r.real(G, "vlx1", "length of the flat bed [m]")
    beta, _ = r.real(G, "beta_deg", "beach slope [deg]")
    periodic = _read_periodic(r)
    iopt_wm, wm_line = r.flag(G, "iopt_wavemaker", "a wavemaker replaces the left wall: 0 no or 1 yes")
    obstacles = _read_obstacles(r)
    wavemakers: tuple = ()
    if iopt_wm == 1:
        first = read_wavemaker(r, G + "wavemakers[0].", wm_line)
        wavemakers = read_loop(
            r,
            G + "wavemakers",
            "iopt_wavemaker",
            "add another wavemaker: 0 no or 1 yes",
            partial(read_wavemaker, r),
            first=first,
        )
    gates = _read_gates(r)
    iopt_wedge, wedge_line = r.flag(G, "iopt_RaichlenWedge", "add the sliding Raichlen wedge: 0 no or 1 yes")
    wedge = read_wedge(r, G + "wedge.", wedge_line, ibc) if iopt_wedge == 1 else None
    bodies = _read_bodies(r)
    fills = []
    for key, what in (("i_water", "flat"), ("i_water2", "inclined")):
        flag, flag_line = r.flag(G, key, f"add water in the {what} region: 0 no or 1 yes")
        fills.append(read_fill(r, f"{G}fill_{what}.", flag_line) if flag == 1 else None)
    i_wave, wave_line = r.flag(G, "i_wave", "add a solitary wave: 0 no or 1 yes")
    wave = read_solitary_wave(r, G + "solitary_wave.", wave_line) if i_wave == 1 else None
    return BeachGeometry(
        vlx, vlz, dx, dz, vlx1, beta, periodic, obstacles, wavemakers, gates, wedge, bodies,
        fills[0], fills[1], wave, line=line,
    )  # fmt: skip


def _read_run(r: RecordReader) -> RunControl:
    """Main items 13-21."""
    (tmax, out), _ = r.reals("", ("tmax", "run length [s]"), ("out", "output interval [s]"))
    trec_ini, _ = r.real("", "trec_ini", "time of the first output [s]")
    (dtrec, t_sta, t_end), _ = r.reals(
        "",
        ("dtrec_det", "detailed output interval [s]"),
        ("t_sta_det", "detailed output start [s]"),
        ("t_end_det", "detailed output end [s]"),
    )
    dt_items = [
        Item("dt", "initial time step [s]"),
        Item("ivar_dt", "variable time step: 0 no or 1 yes", "int"),
    ]
    values, dt_line = r.read("", dt_items)
    dt, ivar_dt = float(values[0]), int(values[1])
    if ivar_dt not in (0, 1):
        raise r.error(dt_line, dt_items[1].expected, str(ivar_dt))
    cfl, _ = r.real("", "CFL_number", "CFL number")
    coefficient, _ = r.real("", "h_coefficient", "h = coefficient*sqrt(dx^2+dz^2)")
    riemann, _ = r.option(
        "", "iRiemannSolver", "Riemann solver: 0 none, 1 conservative or 2 non-conservative", (0, 1, 2)
    )
    itvd, beta_lim = 0, 0.0
    if riemann > Riemann.NONE:
        tvd_items = [Item("iTVD", "MUSCL/TVD: 0 no or 1 yes", "int"), Item("beta_lim", "slope limiter beta")]
        values, tvd_line = r.read("", tvd_items)
        itvd, beta_lim = int(values[0]), float(values[1])
        if itvd not in (0, 1):
            raise r.error(tvd_line, tvd_items[0].expected, str(itvd))
    compiler, _ = r.option(
        "", "i_compile_opt", "compiler: 1 gfortran, 2 ifort, 3 win ifort or 4 FTN95", (1, 2, 3, 4)
    )
    precision, _ = r.option("", "i_Precision", "precision of x, z: 1 single or 2 double", (1, 2))
    return RunControl(
        tmax, out, trec_ini, dtrec, t_sta, t_end, dt, ivar_dt, cfl, coefficient, riemann, itvd, beta_lim,
        compiler, precision,
    )  # fmt: skip


def parse_case_text(text: str, filename: str | Path = "<string>") -> Case:
    """Parse the text of an SPHysics 2-D case file.

    Parameters
    ----------
    text
        The case file contents (LF, CRLF or CR line ends; blank lines are skipped; a
        leading byte-order mark is ignored).
    filename
        Used in error messages and stored as :attr:`Case.path`.

    Returns
    -------
    Case
        The typed model, with the line number of every item in :attr:`Case.lines`.

    Raises
    ------
    CaseFileError
        ``"file:line: expected <item> (<meaning>), found '<text>'"`` for a missing,
        garbled or out-of-grammar value, or ``found 'end of file'``.
    """
    r = RecordReader(text.removeprefix("\ufeff"), filename)
    numerics = _read_numerics(r)
    geometry: Geometry
    if numerics.i_geometry == GeometryType.BOX:
        geometry = _read_box(r)
    elif numerics.i_geometry == GeometryType.BEACH:
        geometry = _read_beach(r, numerics.iBC)
    else:
        geometry = ExternalGeometry(line=r.line_of["i_geometry"])
    run = _read_run(r)
    return Case(numerics, geometry, run, path=str(filename), lines=MappingProxyType(dict(r.line_of)))


def parse_case_file(path: str | os.PathLike[str]) -> Case:
    """Read and parse a case file; see :func:`parse_case_text`.

    The file is decoded as UTF-8 (a leading byte-order mark is dropped, as editors on
    Windows write one), else as Latin-1, so that comments in any 8-bit encoding pass.

    Raises
    ------
    CaseFileError
        Also when the file cannot be read or is not text (a NUL byte, as in any binary
        file, names its line and shows the line escaped).
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise _io_error(path, exc.strerror or str(exc)) from exc
    return parse_case_text(decode_case_bytes(data, path), path)


def decode_case_bytes(data: bytes, path: str | Path = "<string>") -> str:
    """The text of a case file's bytes (see :func:`parse_case_file`).

    Raises
    ------
    CaseFileError
        For data with a NUL byte (binary, or UTF-16 text), at the line of the first one.
    """
    if data.startswith(b"\xef\xbb\xbf"):
        data = data[3:]
    nul = data.find(b"\x00")
    if nul >= 0:
        start = data.rfind(b"\n", 0, nul) + 1
        end = data.find(b"\n", nul)
        line_no = data.count(b"\n", 0, nul) + 1
        text = data[start : end if end >= 0 else len(data)].decode("latin-1")
        expected = "a text case file (this line holds a NUL byte: binary data or UTF-16?)"
        raise CaseFileError(path, line_no, expected, text)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return data.decode("latin-1")


def _io_error(path: Path, why: str) -> Exception:
    return CaseFileError(path, 0, "a readable case file", why)
