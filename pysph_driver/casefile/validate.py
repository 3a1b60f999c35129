"""Physical and option validation of a parsed :class:`~.model.Case`.

Hard errors raise :class:`~pysph_driver.errors.CaseFileError` naming the line
of the offending item; softer problems are returned as warning strings.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

from ..constants import G
from ..errors import CaseFileError
from ..options import (
    BoundaryCondition,
    DensityFilter,
    EquationOfState,
    GeometryType,
    Integrator,
    ObstacleKind,
    PaddleType,
    Riemann,
    Viscosity,
)
from .model import BeachGeometry, BoxGeometry, Case, Fill, Obstacle, SolitaryWave, Trapezoid, Wavemaker
from .render import _fmt

MIN_SOUND_COEF = 10.0
"""Below this the fluid is too compressible (c0 = coef * sqrt(g h) should exceed ~10 u_max)."""


class _Checker:
    def __init__(self, case: Case) -> None:
        self.case = case
        self.warnings: list[str] = []

    def fail(self, key: str | int, expected: str, value: object) -> CaseFileError:
        line = key if isinstance(key, int) else self.case.line_of(key)
        return CaseFileError(
            self.case.path, line, expected, _fmt(value) if isinstance(value, int | float) else str(value)
        )

    def choice(self, key: str, value: int, allowed: Iterable[int], what: str) -> None:
        allowed = tuple(allowed)
        if value not in allowed:
            raise self.fail(
                key, f"{key.rsplit('.', 1)[-1]} ({what}: one of {', '.join(map(str, allowed))})", value
            )

    def positive(self, key: str, value: float, what: str) -> None:
        if not value > 0:
            raise self.fail(key, f"{key.rsplit('.', 1)[-1]} ({what}) > 0", value)

    def nonneg(self, key: str, value: float, what: str) -> None:
        if not value >= 0:
            raise self.fail(key, f"{key.rsplit('.', 1)[-1]} ({what}) >= 0", value)

    def warn(self, key: str | int, text: str) -> None:
        line = key if isinstance(key, int) else self.case.line_of(key)
        self.warnings.append(f"{self.case.path}:{line}: {text}")


def _numerics(c: _Checker) -> None:
    n = c.case.numerics
    c.choice("i_restartRun", n.i_restartRun, range(4), "start option")
    c.choice("i_kernel", n.i_kernel, (1, 2, 3, 5), "kernel")
    c.choice("i_algorithm", n.i_algorithm, (1, 2, 3, 4), "time-stepping algorithm")
    if n.i_algorithm == Integrator.VERLET:
        c.positive("ndt_VerletPerform", n.ndt_VerletPerform, "Verlet mixing period")
    c.choice("i_densityFilter", n.i_densityFilter, (0, 1, 2), "density filter")
    if n.i_densityFilter > DensityFilter.NONE:
        c.positive("ndt_FilterPerform", n.ndt_FilterPerform, "density filter period")
    c.choice("i_kernelcorrection", n.i_kernelcorrection, (0, 1, 2), "kernel correction")
    c.choice("i_viscos", n.i_viscos, (1, 2, 3), "viscosity treatment")
    c.nonneg("viscos_val", n.viscos_val, "viscosity value")
    c.choice("i_vort", n.i_vort, (0, 1), "vorticity output")
    c.positive("h_SWL", n.h_SWL, "maximum water depth")
    if n.i_EoS != EquationOfState.IDEAL_GAS:
        c.positive("coef", n.coef, "speed-of-sound coefficient")
    c.choice("iBC", n.iBC, (1, 2), "boundary conditions")
    if n.iBC == BoundaryCondition.REPULSIVE:
        c.nonneg("visc_wall", n.visc_wall, "wall viscosity")
    else:
        c.nonneg("ndt_DBCPerform", n.ndt_DBCPerform, "dynamic boundary correction period")
        if n.ndt_DBCPerform == 0:
            c.warn("ndt_DBCPerform", "ndt_DBCPerform = 0 is treated as 1")
        if n.i_algorithm == Integrator.VERLET and max(n.ndt_DBCPerform, 1) != 1:
            raise c.fail(
                "ndt_DBCPerform", "ndt_DBCPerform (must be 1 with the Verlet algorithm)", n.ndt_DBCPerform
            )
    if n.i_geometry != GeometryType.EXTERNAL:
        c.choice("lattice", n.lattice, (1, 2), "fluid lattice")


def _run(c: _Checker) -> None:
    r, n = c.case.run, c.case.numerics
    c.positive("tmax", r.tmax, "run length")
    c.positive("out", r.out, "output interval")
    c.nonneg("trec_ini", r.trec_ini, "time of the first output")
    c.positive("dt", r.dt, "time step")
    c.choice("ivar_dt", r.ivar_dt, (0, 1), "variable time step")
    if not 0 < r.CFL_number <= 1:
        raise c.fail("CFL_number", "CFL_number (CFL number) in (0, 1]", r.CFL_number)
    if not 0.1 <= r.CFL_number <= 0.5:
        c.warn("CFL_number", f"CFL number {r.CFL_number} is outside the recommended 0.1-0.5")
    c.positive("h_coefficient", r.h_coefficient, "smoothing length coefficient")
    c.choice("iRiemannSolver", r.iRiemannSolver, (0, 1, 2), "Riemann solver")
    if r.iRiemannSolver > Riemann.NONE:
        c.choice("iTVD", r.iTVD, (0, 1), "TVD/MUSCL")
        if n.i_viscos == Viscosity.ARTIFICIAL:
            raise c.fail("i_viscos", "i_viscos (2 or 3: a Riemann solver cannot use artificial viscosity)", 1)
        if r.iRiemannSolver == Riemann.CONSERVATIVE and n.i_viscos == Viscosity.LAMINAR_SPS:
            raise c.fail("i_viscos", "i_viscos (2: the conservative Riemann solver cannot use SPS)", 3)
        if r.iRiemannSolver == Riemann.CONSERVATIVE and n.i_algorithm not in (
            Integrator.PREDICTOR_CORRECTOR,
            Integrator.SYMPLECTIC,
        ):
            raise c.fail(
                "i_algorithm", "i_algorithm (1 or 3 with the conservative Riemann solver)", n.i_algorithm
            )
        if n.i_densityFilter > DensityFilter.NONE:
            c.warn("i_densityFilter", "the density filter is switched off when a Riemann solver is used")
    c.choice("i_compile_opt", r.i_compile_opt, (1, 2, 3, 4), "compiler")
    c.choice("i_Precision", r.i_Precision, (1, 2), "precision of x, z")
    if r.out < r.dt:
        c.warn("out", f"output interval {r.out} is shorter than the time step {r.dt}")
    if r.out > r.tmax:
        c.warn("out", f"output interval {r.out} is longer than tmax {r.tmax}: no PART file is written")


def _inside(c: _Checker, key: str, what: str, lo: float, hi: float, vmin: float, vmax: float) -> None:
    tol = 1e-9 * max(abs(vmax), 1.0)
    if not lo < hi:
        raise c.fail(key, f"{what}: min < max", f"{_fmt(lo)}, {_fmt(hi)}")
    if lo < vmin - tol or hi > vmax + tol:
        raise c.fail(key, f"{what} inside [{_fmt(vmin)}, {_fmt(vmax)}]", f"{_fmt(lo)}, {_fmt(hi)}")


def _fill(c: _Checker, key: str, f: Fill, vlx: float, vlz: float) -> None:
    _inside(c, key + "XXmin", "fill region XXmin, XXmax", f.x_min, f.x_max, 0.0, vlx)
    _inside(c, key + "ZZmin", "fill region ZZmin, ZZmax", f.z_min, f.z_max, 0.0, vlz)


def _wavemaker(c: _Checker, key: str, m: Wavemaker, vlx: float, vlz: float) -> None:
    if not 0 <= m.x_centre <= vlx:
        raise c.fail(key + "X_PaddleCentre", f"X_PaddleCentre (paddle inside the domain [0, {_fmt(vlx)}])",
                     m.x_centre)  # fmt: skip
    _inside(c, key + "ZZmin", "wavemaker ZZmin, ZZmax", m.z_min, m.z_max, -math.inf, math.inf)
    if not m.components:
        raise c.fail(key + "Nfreq", "Nfreq (number of frequencies) >= 1", 0)
    for k, comp in enumerate(m.components):
        if m.paddle_type != PaddleType.TABLE and not comp.period > 0:
            raise c.fail(f"{key}components[{k}].Period", "Period (wave period [s]) > 0", comp.period)
    if (
        m.paddle_type == PaddleType.PISTON
        and len(m.components) == 1
        and m.x_centre < abs(m.components[0].amplitude)
    ):
        c.warn(key + "X_PaddleCentre", "the piston moves left of x = 0 (X_PaddleCentre < amplitude)")


def _common(c: _Checker, g: BoxGeometry | BeachGeometry) -> None:
    c.positive("geometry.vlx", g.vlx, "box length")
    c.positive("geometry.vlz", g.vlz, "box height")
    c.positive("geometry.dx", g.dx, "particle spacing in x")
    c.positive("geometry.dz", g.dz, "particle spacing in z")
    if not -90 < g.beta_deg < 90:
        raise c.fail("geometry.beta_deg", "beta_deg (floor inclination in (-90, 90) degrees)", g.beta_deg)
    for axis, flag in zip("XYZ", g.periodic, strict=True):
        c.choice(f"geometry.iper{axis}", flag, (0, 1), f"periodic flag {axis}")
    for k, o in enumerate(g.obstacles):
        key = f"geometry.obstacles[{k}]."
        if isinstance(o, Trapezoid):  # its corners inside the domain (the generator lines them with BPs)
            tol = 1e-9 * max(g.vlx, g.vlz, 1.0)
            for n in range(1, 5):
                x, z = getattr(o, f"x{n}"), getattr(o, f"z{n}")
                if not (-tol <= x <= g.vlx + tol and -tol <= z <= g.vlz + tol):
                    raise c.fail(
                        key + f"x{n}",
                        f"trapezoid corner x{n}, z{n} inside [0, {_fmt(g.vlx)}] x [0, {_fmt(g.vlz)}]",
                        f"{_fmt(x)}, {_fmt(z)}",
                    )
        if isinstance(o, Obstacle):
            c.choice(key + "iopt_kind", o.kind, (1, 2), "obstacle kind")
            if o.kind == ObstacleKind.SOLID and c.case.numerics.iBC == BoundaryCondition.REPULSIVE:
                raise c.fail(key + "iopt_kind", "iopt_kind (2: solid obstacles need iBC = 2)", 1)
            c.positive(key + "ndens", o.ndens, "obstacle point density")
            _inside(c, key + "XXmin", "obstacle XXmin, XXmax", o.x_min, o.x_max, 0.0, g.vlx)
            _inside(c, key + "ZZmin", "obstacle ZZmin, ZZmax", o.z_min, o.z_max, 0.0, g.vlz)
    for k, m in enumerate(g.wavemakers):
        _wavemaker(c, f"geometry.wavemakers[{k}].", m, g.vlx, g.vlz)
    for k, gate in enumerate(g.gates):
        key = f"geometry.gates[{k}]."
        if not 0 <= gate.x_wall <= g.vlx:
            raise c.fail(key + "Xwall", f"Xwall (gate inside [0, {_fmt(g.vlx)}])", gate.x_wall)
        _inside(c, key + "ZZmin", "gate ZZmin, ZZmax", gate.z_min, gate.z_max, -math.inf, math.inf)
    for k, body in enumerate(g.floating_bodies):
        key = f"geometry.floating_bodies[{k}]."
        for d in body.dims:
            if not d > 0:
                raise c.fail(body.line, "floating body dimensions > 0", d)
        if body.body_type == 2 and _lattice_rows(body.z_bottom_left, body.dims[2], g.dz) < 1:
            # the antifer's edges rise one dz per particle (docs/spec/generator.md §body-particles)
            raise c.fail(body.line, f"antifer height of at least one dz = {_fmt(g.dz)} on the lattice",
                         body.dims[2])  # fmt: skip
        c.positive(key + "FB_SpecificWeight", body.specific_weight, "specific weight")
        if not body.specific_weight <= 100.0:  # relative to water: osmium is 22.6
            raise c.fail(
                key + "FB_SpecificWeight",
                "FB_SpecificWeight (relative to water, at most 100)",
                body.specific_weight,
            )


def _lattice_rows(z0: float, height: float, dz: float) -> int:
    """``nint((z0 + height)/dz) - nint(z0/dz)``: the lattice rows an antifer's edge rises."""

    def nint(v: float) -> int:
        return int(math.floor(abs(v) + 0.5)) * (1 if v >= 0 else -1)

    return nint((z0 + height) / dz) - nint(z0 / dz)


def _fills(c: _Checker, g: BoxGeometry | BeachGeometry) -> list[Fill]:
    fills: list[Fill] = []
    if isinstance(g, BoxGeometry):
        c.choice("geometry.initial", g.initial, (1, 2, 3), "initial condition")
        if g.initial == 2:
            c.choice("geometry.i_correct_pb", g.i_correct_pb, (0, 1), "hydrostatic boundary densities")
        for k, f in enumerate(g.fills):
            _fill(c, f"geometry.fills[{k}].", f, g.vlx, g.vlz)
        fills = list(g.fills)
        if g.initial == 1 and g.particle_list is not None and not g.particle_list.particles:
            raise c.fail("geometry.particle_list.number", "number (number of particles) >= 1", 0)
        if g.initial == 3 and g.drop is not None:
            c.positive("geometry.drop.Radius", g.drop.radius, "drop radius")
    else:
        for name in ("flat", "inclined"):
            f = getattr(g, f"fill_{name}")
            if f is not None:
                _fill(c, f"geometry.fill_{name}.", f, g.vlx, g.vlz)
                fills.append(f)
        if g.solitary_wave is not None:
            _solitary_wave(c, g.solitary_wave, g.vlx, fills)
    return fills


MCCOWAN_LIMIT = 0.78
"""Largest amplitude over depth of a solitary wave (McCowan 1894; Dean & Dalrymple 1991, §4.9)."""


def _solitary_wave(c: _Checker, s: SolitaryWave, vlx: float, fills: list[Fill]) -> None:
    key = "geometry.solitary_wave."
    _inside(c, key + "XXmin", "solitary wave XXmin, XXmax", s.x_min, s.x_max, 0.0, vlx)
    c.positive(key + "D", s.depth, "water depth under the solitary wave")
    c.positive(key + "A", s.amplitude, "solitary wave amplitude")
    if s.amplitude > MCCOWAN_LIMIT * s.depth:
        raise c.fail(key + "A", f"A (amplitude) at most {MCCOWAN_LIMIT} D = {_fmt(MCCOWAN_LIMIT * s.depth)}",
                     s.amplitude)  # fmt: skip
    if s.amplitude > 0.3 * s.depth:
        c.warn(key + "A", f"solitary wave A/D = {s.amplitude / s.depth:.2g}: the first-order profile "
                          "is inaccurate above about 0.3")  # fmt: skip
    if fills:
        level = max(f.z_max for f in fills)
        if abs(level - s.depth) > 1e-6 * max(level, 1.0):
            c.warn(key + "D", f"solitary wave depth D = {_fmt(s.depth)} m differs from the fills' top "
                              f"{_fmt(level)} m (the still-water level the wave rides on)")  # fmt: skip


def _sound_speed(c: _Checker, fills: list[Fill]) -> None:
    n = c.case.numerics
    if n.i_EoS == EquationOfState.IDEAL_GAS or not fills:
        return
    deepest = max(fills, key=lambda f: f.z_max)
    depth = max(deepest.z_max, n.h_SWL)
    effective = n.coef * math.sqrt(n.h_SWL / depth)
    if effective < MIN_SOUND_COEF:
        c0 = n.coef * math.sqrt(G * n.h_SWL)
        c.warn(
            "coef",
            f"speed-of-sound coefficient {effective:.3g} relative to the deepest fill ({depth:g} m) is below "
            f"{MIN_SOUND_COEF:g}: c0 = {c0:.3g} m/s may be too low",
        )
    if deepest.z_max > n.h_SWL * 1.001:
        c.warn(deepest.line, f"fill region top {deepest.z_max:g} m is above h_SWL = {n.h_SWL:g} m: "
                             "the fill is cut at h_SWL")  # fmt: skip


def validate_case(case: Case) -> list[str]:
    """Check a parsed case for invalid options and unphysical values.

    Parameters
    ----------
    case
        A model from :func:`~.grammar.parse_case_text` (line numbers are used in messages).

    Returns
    -------
    list of str
        Warnings, each ``"file:line: text"``.

    Raises
    ------
    CaseFileError
        For the first hard error, naming the line of the offending item.
    """
    c = _Checker(case)
    _numerics(c)
    _run(c)
    g = case.geometry
    if isinstance(g, BoxGeometry | BeachGeometry):
        _common(c, g)
        if isinstance(g, BeachGeometry):
            if g.periodic[0] or g.periodic[2]:
                raise c.fail("geometry.iperX", "iperX, iperZ (0: BEACH cannot be periodic)", "1")
            if not 0 <= g.vlx1 <= g.vlx:
                raise c.fail("geometry.vlx1", f"vlx1 (flat bed length in [0, {_fmt(g.vlx)}])", g.vlx1)
            if g.wedge is not None and g.wavemakers:
                raise c.fail(g.wedge.line, "no wedge together with a wavemaker", "1")
            if g.wedge is not None and not g.beta_deg > 0:
                raise c.fail(
                    "geometry.beta_deg", "beta_deg > 0 (the wedge slides down the inclined bed)", g.beta_deg
                )
        _sound_speed(c, _fills(c, g))
    if case.run.i_compile_opt != 1:
        c.warn("i_compile_opt", "the compiler line only chose a build recipe in SPHysics; it is ignored")
    return c.warnings
