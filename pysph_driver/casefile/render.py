"""Render a :class:`~.model.Case` as SPHysics 2-D case-file text.

One line per read statement, in the order of docs/spec/casefile.md §grammar: the values (comma
separated), a TAB, then a comment label like those of the demo files. Reals are
written with Python's shortest round-trip ``repr`` so ``parse(render(case)) ==
case`` exactly. Line ends are ``\\n``.
"""

from __future__ import annotations

from ..options import (
    BodyShape,
    BoundaryCondition,
    DensityFilter,
    EquationOfState,
    GeometryType,
    Integrator,
    PaddleType,
    Riemann,
)
from .model import (
    BeachGeometry,
    BoxGeometry,
    Case,
    Fill,
    FloatingBody,
    Gate,
    Obstacle,
    RunControl,
    SolitaryWave,
    Trapezoid,
    Wavemaker,
    Wedge,
)


def _fmt(value: int | float | str) -> str:
    if isinstance(value, bool):
        return str(int(value))
    if isinstance(value, int | str):
        return str(value)
    return repr(float(value))


class _Writer:
    def __init__(self) -> None:
        self.lines: list[str] = []

    def __call__(self, comment: str, *values: int | float | str) -> None:
        # A blank before the TAB: FTN95 needs a space after each number (docs/spec/casefile.md §records).
        self.lines.append(",".join(_fmt(v) for v in values) + " \t\t" + comment)


def _numerics(w: _Writer, case: Case) -> None:
    n = case.numerics
    w("Choose Starting options: 0=new, 1=restart, 2=new with CheckPointing, 3=restart with CheckPointing",
      n.i_restartRun)  # fmt: skip
    w("Kernel: 1=gaussian, 2=quadratic; 3=cubic; 5=Wendland", n.i_kernel)
    w("Time-stepping algorithm: 1=predictor-corrector, 2=verlet, 3=symplectic, 4=Beeman", n.i_algorithm)
    if n.i_algorithm == Integrator.VERLET:
        w("ndt_VerletPerform ?", n.ndt_VerletPerform)
    w("Density Filter: 0=none, 1=Shepard filter, 2=MLS", n.i_densityFilter)
    if n.i_densityFilter > DensityFilter.NONE:
        w("ndt_FilterPerform ?", n.ndt_FilterPerform)
    w("Kernel correction 0=None, 1=Kernel correction, 2=Gradient kernel Correction", n.i_kernelcorrection)
    w("Viscosity treatment: 1=artificial; 2=laminar; 3=laminar + SPS", n.i_viscos)
    w("Viscosity value (if visc.treatment=1 it's alpha, if not kinem. visc approx 1.e-6)", n.viscos_val)
    w("Vorticity printing ? (1=yes)", n.i_vort)
    w("Equation of State: 1=Tait's equation, 2=Ideal Gas, 3=Morris", n.i_EoS)
    w("Maximum Depth (h_SWL) to calculate B", n.h_SWL)
    if n.i_EoS == EquationOfState.IDEAL_GAS:
        w("Initial thermal energy TE0", n.TE0)
    else:
        w("Coefficient of speed of sound (recommended 10 - 40)", n.coef)
    w("Boundary Conditions: 1=Repulsive Force; 2=Dalrymple", n.iBC)
    if n.iBC == BoundaryCondition.REPULSIVE:
        w("Wall viscosity value for Repulsive Force BC", n.visc_wall)
    else:
        w("ndt_DBCPerform ? (1 means no correction)", n.ndt_DBCPerform)
    w("Geometry of the zone: 1=BOX, 2=BEACH, 3=COMPLEX GEOMETRY", n.i_geometry)
    if n.i_geometry != GeometryType.EXTERNAL:
        w("Initial Fluid Particle Structure: 1=SC, 2=BCC", n.lattice)


def _fill(w: _Writer, f: Fill) -> None:
    w("Cube containing particles: XMin, XMax", f.x_min, f.x_max)
    w("Cube containing particles: ZMin, ZMax", f.z_min, f.z_max)


def _obstacle(w: _Writer, o: Obstacle | Trapezoid) -> None:
    if isinstance(o, Trapezoid):
        w("Choose obstacle: 1=rectangular, 2=trapezoid", 2)
        w("Enter (x,z)-start of trapezoid", o.x1, o.z1)
        w("Enter (x,z)-start of trapezoid top", o.x2, o.z2)
        w("Enter (x,z)-finish of trapezoid top", o.x3, o.z3)
        w("Enter (x,z)-finish of trapezoid", o.x4, o.z4)
        return
    w("Choose obstacle: 1=rectangular, 2=trapezoid", 1)
    w("Which kind of obstacle: (1) Solid, (2) With Solid Walls", o.kind)
    w("Density of points (ndens): dxi_new=dxi_old/ndens", o.ndens)
    w("Obstacle: XMin, XMax", o.x_min, o.x_max)
    w("Obstacle: ZMin, ZMax", o.z_min, o.z_max)
    w("Inclination (beta)", o.slope_deg)


def _wavemaker(w: _Writer, m: Wavemaker) -> None:
    w("Enter Paddle-Type: 1=Piston, 2=Piston-flap, 3=Piston with prescribed motion", m.paddle_type)
    w("X_PaddleCentre", m.x_centre)
    if m.paddle_type == PaddleType.FLAP:
        w("paddle_SWL", m.paddle_swl)
        w("flap_length = distance of pivot point under bed", m.flap_length)
    elif m.paddle_type == PaddleType.TABLE:
        w("Enter filename of prescribed motion", m.filename)
        w("paddle_SWL", m.paddle_swl)
    w("ZZMin, ZZmax of the wavemaker", m.z_min, m.z_max)
    w("Initial time of wavemaker = twavemaker", m.twavemaker)
    w("Number of frequencies", len(m.components))
    label = "Wavemaker amplitude A" if m.paddle_type == PaddleType.PISTON else "Wavemaker Stroke"
    for c in m.components:
        w(label, c.amplitude)
        w("Period", c.period)
        w("Phase", c.phase)
        w("twinitial", c.twinitial)


def _gate(w: _Writer, g: Gate) -> None:
    w("Gate position in X coordinates", g.x_wall)
    w("Gate height: ZMin, ZMax", g.z_min, g.z_max)
    w("Gate Velocity: VX, VZ", g.vx, g.vz)
    w("t gate", g.tgate)


def _body(w: _Writer, b: FloatingBody) -> None:
    w("Type of Floating Object: (1) Square, (2) Antifer", b.body_type)
    w(
        "Enter body dimensions" if b.body_type == BodyShape.SQUARE else "Enter antifer bottom, top, height",
        *b.dims,
    )
    w("Enter specific Weight", b.specific_weight)
    w("Enter x,z of Bottom Left Corner", b.x_bottom_left, b.z_bottom_left)
    w("Enter (x,z) shift of Centre of Gravity", b.x_shift_cog, b.z_shift_cog)
    w("Enter initial U,W velocity of Object", b.u, b.w)
    w("Enter initial Body Angle and Rotation Rate (Omega)", b.angle_deg, b.omega)
    w("Enter coefficient of Friction", b.friction_coeff)


def _loop(w: _Writer, label: str, items: tuple, emit, first_label: str | None = None) -> None:
    for k, item in enumerate(items):
        w(first_label if (k == 0 and first_label) else label, 1)
        emit(w, item)
    w(first_label if (not items and first_label) else label, 0)


def _box(w: _Writer, g: BoxGeometry) -> None:
    w("Box dimension LX, LZ", g.vlx, g.vlz)
    w("Spacing dx, dz", g.dx, g.dz)
    w("Inclination of floor in X (beta)", g.beta_deg)
    w("Periodic Lateral boundaries in X, Y, & Z-Directions ? (1=yes)", *g.periodic)
    _loop(w, "Add wall (1=yes)", g.walls, lambda w_, x: (w_("Xwall", x.x_wall), w_("Zwall", x.z_wall)))
    _loop(w, "Add obstacle (1=yes)", g.obstacles, _obstacle)
    _loop(w, "Add wavemaker (1=yes)", g.wavemakers, _wavemaker)
    _loop(w, "Add gate (1=yes)", g.gates, _gate)
    _loop(w, "Add Floating Body (1=yes)", g.floating_bodies, _body)
    w("Initial conditions: 1=set of particles, 2=fill rectangles, 3=drop", g.initial)
    if g.initial == 1 and g.particle_list is not None:
        w("Number of particles", len(g.particle_list.particles))
        for x, z, u, v in g.particle_list.particles:
            w("Particle x, z", x, z)
            w("Particle u, w", u, v)
    elif g.initial == 1:
        w("Number of particles", 0)
    elif g.initial == 2:
        w("Correct pressure at boundaries (1=yes)", g.i_correct_pb)
        for k, fill in enumerate(g.fills):
            if k:
                w("Fill a new region (1=yes)", 1)
            _fill(w, fill)
        w("Fill a new region (1=yes)", 0)
    elif g.initial == 3 and g.drop is not None:
        d = g.drop
        w("Drop centre Xcen, Zcen", d.x_centre, d.z_centre)
        w("Drop radius", d.radius)
        w("Drop velocity u, w", d.u, d.w)


def _wedge(w: _Writer, e: Wedge, ibc: int) -> None:
    w("Enter block-top elevation above SWL", e.big_delta)
    w("Enter specific Weight", e.specific_weight)
    w("Enter block_length, block_height, block_width", e.block_length, e.block_height, e.block_width)
    if ibc == BoundaryCondition.REPULSIVE:
        w("Enter block dxW, dzW", e.dx_w, e.dz_w)


def _wave(w: _Writer, s: SolitaryWave) -> None:
    w("Solitary wave: XXmin, XXmax", s.x_min, s.x_max)
    w("Solitary wave: YYmin, YYmax", s.y_min, s.y_max)
    w("Solitary wave: ZZmin", s.z_min)
    w("Solitary wave: depth D", s.depth)
    w("Solitary wave: amplitude A", s.amplitude)
    w("Solitary wave: crest position x0", s.x0)


def _beach(w: _Writer, g: BeachGeometry, ibc: int) -> None:
    w("Box dimension LX, LZ", g.vlx, g.vlz)
    w("Spacing dx, dz", g.dx, g.dz)
    w("Length of Flat Domain", g.vlx1)
    w("Slope (deg) of the inclined plane (beta)", g.beta_deg)
    w("Periodic Lateral boundaries in X, Y, & Z-Directions ? (1=yes)", *g.periodic)
    w("If wavemaker will be added, left panel is not needed (1=yes)", int(bool(g.wavemakers)))
    _loop(w, "Add obstacle (1=yes)", g.obstacles, _obstacle)
    if g.wavemakers:
        _wavemaker(w, g.wavemakers[0])
        _loop(w, "Add another wavemaker (1=yes)", g.wavemakers[1:], _wavemaker)
    _loop(w, "Add gate (1=yes)", g.gates, _gate)
    w("Add Sliding Raichlen Wedge (1=yes)", int(g.wedge is not None))
    if g.wedge is not None:
        _wedge(w, g.wedge, ibc)
    _loop(w, "Add Floating Body (1=yes)", g.floating_bodies, _body)
    for fill, what in ((g.fill_flat, "flat"), (g.fill_inclined, "inclined")):
        w(f"Add water in the {what} region (1=yes)", int(fill is not None))
        if fill is not None:
            _fill(w, fill)
    w("Add a solitary wave (1=yes)", int(g.solitary_wave is not None))
    if g.solitary_wave is not None:
        _wave(w, g.solitary_wave)


def _run(w: _Writer, r: RunControl) -> None:
    w("Input the tmax and out", r.tmax, r.out)
    w("Initial time of outputting general data", r.trec_ini)
    w("For detailed recording during RUN: out_detail, start, end", r.dtrec_det, r.t_sta_det, r.t_end_det)
    w("Input dt, i_var_dt", r.dt, r.ivar_dt)
    w("CFL number (0.1-0.5)", r.CFL_number)
    w("h=coefficient*sqrt(dx*dx+dz*dz): coefficient", r.h_coefficient)
    w("Use of Riemann Solver: 0=None, 1=Conservative (Vila), 2=NonConservative (Parshikov)", r.iRiemannSolver)
    if r.iRiemannSolver > Riemann.NONE:
        w("Use TVD, slope limiter (beta_lim)", r.iTVD, r.beta_lim)
    w("Which compiler is desired: 1=gfortran, 2=ifort, 3=win_ifort, 4=Silverfrost FTN95", r.i_compile_opt)
    w("Precision of XYZ Variables: 1=Single, 2=Double", r.i_Precision)


def render_case(case: Case) -> str:
    """Render ``case`` as SPHysics case-file text (see module docstring).

    Parameters
    ----------
    case
        The model to write.

    Returns
    -------
    str
        The case file, ``\\n``-terminated lines.
    """
    w = _Writer()
    _numerics(w, case)
    g = case.geometry
    if isinstance(g, BoxGeometry):
        _box(w, g)
    elif isinstance(g, BeachGeometry):
        _beach(w, g, case.numerics.iBC)
    _run(w, case.run)
    return "\n".join(w.lines) + "\n"
