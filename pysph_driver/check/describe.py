"""A readable summary of a case for ``sphdrive check`` (``describe_case``)."""

from __future__ import annotations

import math
from collections.abc import Sequence

from ..casefile.model import BeachGeometry, BoxGeometry, Case, Obstacle
from ..casefile.validate import validate_case
from ..constants import G
from ..errors import printable
from ..generator import Generated
from ..options import (
    BodyShape,
    BoundaryCondition,
    DensityFilter,
    EquationOfState,
    Integrator,
    Kernel,
    KernelCorrection,
    ObstacleKind,
    PaddleType,
    Riemann,
    StartMode,
    Viscosity,
    label,
)
from .estimate import CaseEstimate, format_bytes

__all__ = ["describe_case"]


def _g(v: float) -> str:
    return f"{v:.6g}"


def _options(case: Case) -> list[str]:
    n, r = case.numerics, case.run
    lines = [f"start: {label(StartMode, n.i_restartRun)}",
             f"kernel: {label(Kernel, n.i_kernel)}"]  # fmt: skip
    algo = label(Integrator, n.i_algorithm)
    if n.i_algorithm == Integrator.VERLET:
        algo += f" (Euler step every {n.ndt_VerletPerform} steps)"
    lines.append(f"time integrator: {algo}")
    filt = label(DensityFilter, n.i_densityFilter)
    if n.i_densityFilter > DensityFilter.NONE:
        filt += f" every {n.ndt_FilterPerform} steps"
        if r.iRiemannSolver > Riemann.NONE:
            filt += " (switched off by the Riemann solver)"
    lines.append(f"density filter: {filt}")
    lines.append(f"kernel correction: {label(KernelCorrection, n.i_kernelcorrection)}")
    if n.i_viscos == Viscosity.ARTIFICIAL:
        lines.append(f"viscosity: artificial, alpha = {_g(n.viscos_val)}")
    else:
        kind = "laminar" if n.i_viscos == Viscosity.LAMINAR else "laminar + SPS"
        lines.append(f"viscosity: {kind}, nu = {_g(n.viscos_val)} m2/s")
    if n.iBC == BoundaryCondition.REPULSIVE:
        lines.append(f"boundaries: repulsive force, wall viscosity {_g(n.visc_wall)}")
    else:
        lines.append(f"boundaries: dynamic, density correction every {max(n.ndt_DBCPerform, 1)} steps")
    if n.i_EoS == EquationOfState.IDEAL_GAS:
        lines.append(f"EoS: ideal gas, TE0 = {_g(n.TE0)}")
    else:
        c0 = n.coef * math.sqrt(G * n.h_SWL)
        lines.append(f"EoS: {label(EquationOfState, n.i_EoS)}, c0 = {c0:.3g} m/s "
                     f"(coefficient {_g(n.coef)} x sqrt(g h_SWL)), h_SWL = {_g(n.h_SWL)} m")  # fmt: skip
    riemann = label(Riemann, r.iRiemannSolver)
    if r.iRiemannSolver > Riemann.NONE:
        riemann += f", MUSCL {'on' if r.iTVD else 'off'}, beta_lim = {_g(r.beta_lim)}"
    lines.append(f"Riemann solver: {riemann}")
    lines.append(f"vorticity output: {'yes' if n.i_vort else 'no'}")
    dt = f"dt = {_g(r.dt)} s ({'variable' if r.ivar_dt else 'fixed'}), CFL = {_g(r.CFL_number)}"
    lines.append(dt)
    lines.append(f"tmax = {_g(r.tmax)} s, output every {_g(r.out)} s from {_g(r.trec_ini)} s")
    lines.append(f"h = {_g(case.h)} m ({_g(r.h_coefficient)} x sqrt(dx^2 + dz^2))")
    return lines


def _geometry(case: Case) -> list[str]:
    g = case.geometry
    lattice = {1: "SC", 2: "BCC"}.get(case.numerics.lattice, "-")
    if isinstance(g, BoxGeometry):
        out = [f"geometry: box {_g(g.vlx)} x {_g(g.vlz)} m, floor slope {_g(g.beta_deg)} deg"]
    elif isinstance(g, BeachGeometry):
        out = [f"geometry: beach {_g(g.vlx)} x {_g(g.vlz)} m, flat length {_g(g.vlx1)} m, "
               f"slope {_g(g.beta_deg)} deg (1:{1 / math.tan(math.radians(g.beta_deg)):.3g})"
               if g.beta_deg else f"geometry: beach {_g(g.vlx)} x {_g(g.vlz)} m, flat"]  # fmt: skip
    else:
        return ["geometry: external particle file INI_POS_VEL"]
    out.append(f"spacing: dx = {_g(g.dx)} m, dz = {_g(g.dz)} m, {lattice} lattice")
    if any(g.periodic):
        axes = ", ".join(a for a, f in zip("XYZ", g.periodic, strict=True) if f)
        out.append(f"periodic: {axes}")
    return out


def _objects(case: Case) -> list[str]:
    g = case.geometry
    if not isinstance(g, BoxGeometry | BeachGeometry):
        return []
    out = []
    for m in g.wavemakers:
        kind = label(PaddleType, m.paddle_type)
        text = f"wavemaker: {kind} at x = {_g(m.x_centre)} m, z {_g(m.z_min)}..{_g(m.z_max)} m"
        if m.paddle_type == PaddleType.TABLE:
            text += f", motion from {printable(m.filename)}"
        for c in m.components:
            if m.paddle_type == PaddleType.PISTON:
                text += f"; period {_g(c.period)} s, amplitude {_g(c.amplitude)} m"
            elif m.paddle_type == PaddleType.FLAP:
                text += f"; period {_g(c.period)} s, stroke {_g(c.amplitude)} m"
        out.append(text)
    for gate in g.gates:
        out.append(f"gate: x = {_g(gate.x_wall)} m, z {_g(gate.z_min)}..{_g(gate.z_max)} m, "
                   f"velocity ({_g(gate.vx)}, {_g(gate.vz)}) m/s from t = {_g(gate.tgate)} s")  # fmt: skip
    for ob in g.obstacles:
        if isinstance(ob, Obstacle):
            kind = "solid" if ob.kind == ObstacleKind.SOLID else "walls"
            out.append(f"obstacle: rectangle ({kind}) x {_g(ob.x_min)}..{_g(ob.x_max)} m, "
                       f"z {_g(ob.z_min)}..{_g(ob.z_max)} m, faces at {_g(ob.slope_deg)} deg")  # fmt: skip
        else:
            out.append(f"obstacle: trapezoid ({_g(ob.x1)}, {_g(ob.z1)}) -> ({_g(ob.x4)}, {_g(ob.z4)}), "
                       f"top z = {_g(ob.z2)}")  # fmt: skip
    if isinstance(g, BoxGeometry):
        for w in g.walls:
            out.append(f"wall: x = {_g(w.x_wall)} m up to z = {_g(w.z_wall)} m")
    if isinstance(g, BeachGeometry) and g.wedge is not None:
        wedge = g.wedge
        out.append(f"sliding wedge: {_g(wedge.block_length)} x {_g(wedge.block_height)} m, "
                   f"specific weight {_g(wedge.specific_weight)}, "
                   f"top {_g(wedge.big_delta)} m above the SWL")  # fmt: skip
    for body in g.floating_bodies:
        shape = "square" if body.body_type == BodyShape.SQUARE else "antifer"
        dims = " x ".join(_g(d) for d in body.dims)
        corner = f"({_g(body.x_bottom_left)}, {_g(body.z_bottom_left)})"
        out.append(f"floating body: {shape} {dims} m at {corner}, "
                   f"specific weight {_g(body.specific_weight)}")  # fmt: skip
    return out


def describe_case(
    case: Case,
    generated: Generated | None = None,
    *,
    estimate: CaseEstimate | None = None,
    warnings: Sequence[str] | None = None,
) -> str:
    """A multi-line, human-readable summary of ``case``.

    Parameters
    ----------
    case
        The parsed case.
    generated
        Its generated particles, for their counts.
    estimate
        Counts estimated from the geometry (:func:`~pysph_driver.check.estimate.estimate_case`),
        used when ``generated`` is not given; the memory estimate is shown too.
    warnings
        The warnings to list last; by default those of ``generated``, else of
        :func:`~pysph_driver.casefile.validate_case` (a case that fails validation is
        described with ``invalid: ...``, the error is not raised here).
    """
    lines = [f"case file: {case.path}", *_geometry(case)]
    if generated is not None:
        p = generated.particles
        nbfm = p.nbfm if p.nbfm is not None else p.nbf
        lines.append(f"particles: {p.np} ({p.n_fluid} fluid, {p.nb} boundary: {p.nbf} fixed, "
                     f"{nbfm - p.nbf} moving, {p.nb - nbfm} floating)")  # fmt: skip
    elif estimate is not None:
        how = "counted from the geometry" if estimate.exact else "estimated from the geometry"
        lines.append(f"particles: {estimate.describe()} ({how}, not generated)")
        gen, solve = format_bytes(estimate.generation_bytes), format_bytes(estimate.solve_bytes)
        lines.append(f"memory: about {format_bytes(estimate.memory_bytes)} (generation {gen}, solve {solve})")
    lines += _options(case)
    lines += _objects(case)
    if warnings is None:
        try:
            warnings = list(generated.warnings) if generated is not None else validate_case(case)
        except Exception as exc:  # noqa: BLE001 - describe even an invalid case
            warnings = [f"invalid: {exc}"]
    lines += [f"warning: {w}" for w in warnings]
    return "\n".join(lines) + "\n"
