"""``sphdrive check``: parse, validate and estimate a case file without generating its particles.

``check_case_file(path) -> CheckResult`` gives the readable summary of
:func:`~pysph_driver.check.describe.describe_case` with the counts of
:func:`~pysph_driver.check.estimate.estimate_case`, and the warnings of
:func:`~pysph_driver.casefile.validate_case` followed by those of :func:`case_warnings`.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field

from ..casefile import parse_case_file, validate_case
from ..casefile.model import BeachGeometry, BoxGeometry, Case, Fill
from ..constants import G
from ..generator import check_generator_supported
from ..generator.lattice import nint
from ..options import EquationOfState, PaddleType
from .describe import describe_case
from .estimate import DEFAULT_MAX_MEMORY_BYTES, DEFAULT_MAX_PARTICLES, CaseEstimate, check_size

__all__ = ["CheckResult", "case_warnings", "cfl_time_step", "check_case_file"]


@dataclass(frozen=True)
class CheckResult:
    """What ``sphdrive check`` reports.

    Attributes
    ----------
    case : the parsed case
    estimate : its particle counts and memory (not generated)
    warnings : ``"file:line: text"`` strings, validation first, then :func:`case_warnings`
    text : the readable summary, the warnings last (``warning: ...`` lines)
    """

    case: Case
    estimate: CaseEstimate
    warnings: list[str] = field(default_factory=list)
    text: str = ""


def check_case_file(
    path: str | os.PathLike[str],
    *,
    max_particles: int | None = DEFAULT_MAX_PARTICLES,
    max_memory_bytes: int | None = DEFAULT_MAX_MEMORY_BYTES,
) -> CheckResult:
    """Parse, validate and estimate a case file; never generates the particles.

    Parameters
    ----------
    path
        The SPHysics case file.
    max_particles, max_memory_bytes
        Limits of :func:`~pysph_driver.check.estimate.check_size` (``None``: no limit).

    Raises
    ------
    CaseFileError
        For a malformed or invalid case (or a missing paddle motion file).
    LegacyFormatError
        For a malformed paddle motion table (type-3 paddle).
    UnsupportedOptionError
        For options the generator cannot build (as ``generate_all`` would refuse them).
    CaseTooLargeError
        Above the limits, with the estimated numbers.
    """
    case = parse_case_file(path)
    warnings = validate_case(case)
    check_generator_supported(case)
    check_paddle_table(case)
    estimate = check_size(case, max_particles, max_memory_bytes)
    warnings += case_warnings(case, estimate)
    return CheckResult(case, estimate, warnings, describe_case(case, estimate=estimate, warnings=warnings))


def check_paddle_table(case: Case) -> None:
    """Read the motion table of a type-3 paddle as the solver will (so that ``check`` finds
    what ``run`` would refuse): only the first wavemaker moves, as in SPHysics.

    Raises
    ------
    CaseFileError
        When the paddle motion file is missing.
    LegacyFormatError
        For a malformed table (see :func:`~pysph_driver.solver.motion.read_paddle_table`).
    """
    from ..generator.wavemaker import paddle_file
    from ..solver.motion import TABLE, read_paddle_table

    wavemakers = getattr(case.geometry, "wavemakers", ())
    if wavemakers and wavemakers[0].paddle_type == TABLE:
        read_paddle_table(paddle_file(case, wavemakers[0]))


def sound_speed(case: Case) -> float | None:
    """Reference speed of sound c0 [m/s]: ``coef sqrt(g h_SWL)`` (Tait, Morris), ``sqrt(1.4 x 0.4 TE0)``
    (ideal gas, ``cs = sqrt(gamma p / rho)``); ``None`` when it is not positive."""
    n = case.numerics
    if n.i_EoS == EquationOfState.IDEAL_GAS:
        c0 = math.sqrt(1.4 * 0.4 * n.TE0) if n.TE0 > 0 else 0.0
    else:
        c0 = n.coef * math.sqrt(G * max(n.h_SWL, 0.0))
    return c0 if c0 > 0 else None


def cfl_time_step(case: Case) -> float | None:
    """The solver's time-step limit at rest: ``CFL min(sqrt(h/g), h/c0)`` [s].

    The variable time step of the solver (``sph_timestep``, docs/spec/numerics.md §timestep)
    is ``CFL min(sqrt(h/|a|), h/(cs_max + h visc_dt))``; at the start |a| is about g and
    cs_max = c0, and both terms only shrink as the flow develops, so a fixed dt above
    this value is above the limit from the first step on.
    """
    c0 = sound_speed(case)
    h = case.h
    if c0 is None or not h > 0:
        return None
    return case.run.CFL_number * min(math.sqrt(h / G), h / c0)


def _fills(g: BoxGeometry | BeachGeometry) -> list[Fill]:
    if isinstance(g, BoxGeometry):
        return list(g.fills) if g.initial == 2 else []
    return [f for f in (g.fill_flat, g.fill_inclined) if f is not None]


def case_warnings(case: Case, estimate: CaseEstimate | None = None) -> list[str]:
    """Settings that are valid one by one but inconsistent together, as ``"file:line: text"``.

    * a fixed dt (``ivar_dt = 0``) above :func:`cfl_time_step`; a variable dt whose
      initial value is more than twice it (the first step uses it);
    * the still-water level ``h_SWL`` more than ``max(dx, dz)`` above the highest filled
      water (``nint(ZZmax/dz) dz`` of the fill regions): B, the repulsive wall force and the
      gauges' default still-water level then use a level the water does not have (a fill
      above h_SWL is cut there, which :func:`validate_case` already reports);
    * a paddle's ``paddle_SWL`` (types 2, 3) differing from the filled water level by
      more than ``max(dx, dz)``, and a paddle whose top is below the water;
    * no fluid particle at all (with ``estimate``);
    * a wavemaker or gate that starts at or after tmax, a first output at or after tmax.
    """
    path, r, g = case.path, case.run, case.geometry
    out: list[str] = []

    def warn(key: str | int, text: str) -> None:
        out.append(f"{path}:{key if isinstance(key, int) else case.line_of(key)}: {text}")

    limit = cfl_time_step(case)
    if limit is not None and r.dt > limit * (1 if r.ivar_dt == 0 else 2):
        kind = "fixed time step" if r.ivar_dt == 0 else "initial time step (used by the first step)"
        warn("dt", f"{kind} dt = {r.dt:g} s is {r.dt / limit:.3g} x the CFL estimate {limit:.3g} s "
                   f"(CFL min(sqrt(h/g), h/c0), h = {case.h:.4g} m, c0 = {sound_speed(case):.3g} m/s): "
                   "the run is likely to blow up")  # fmt: skip
    if r.trec_ini >= r.tmax:
        warn("trec_ini", f"the first output at trec_ini = {r.trec_ini:g} s is not before tmax = "
                         f"{r.tmax:g} s: no PART file is written")  # fmt: skip
    if not isinstance(g, BoxGeometry | BeachGeometry):
        return out
    fills = _fills(g)
    tol = max(g.dx, g.dz)
    water = max((nint(f.z_max / g.dz) * g.dz for f in fills), default=None)
    if water is not None:
        top = max(fills, key=lambda f: f.z_max)
        if case.numerics.h_SWL > water + tol:
            warn("h_SWL", f"h_SWL = {case.numerics.h_SWL:g} m is above the filled water level {water:.4g} m "
                          f"(fill region of line {top.line}) by more than max(dx, dz): B, the repulsive wall "
                          "force and the gauges' still-water level use h_SWL")  # fmt: skip
    for k, m in enumerate(g.wavemakers):
        key = f"geometry.wavemakers[{k}]."
        if (
            water is not None
            and m.paddle_type in (PaddleType.FLAP, PaddleType.TABLE)
            and abs(m.paddle_swl - water) > tol
        ):
            warn(key + "paddle_SWL", f"paddle_SWL = {m.paddle_swl:g} m differs from the filled water level "
                                     f"{water:.4g} m by more than max(dx, dz)")  # fmt: skip
        if water is not None and m.z_max < water:
            warn(key + "ZZmin", f"the paddle top z = {m.z_max:g} m is below the water level {water:.4g} m: "
                                "water flows over it")  # fmt: skip
        if m.twavemaker >= r.tmax:
            warn(key + "twavemaker", f"the wavemaker starts at t = {m.twavemaker:g} s, not before tmax = "
                                     f"{r.tmax:g} s: it never moves")  # fmt: skip
    for k, gate in enumerate(g.gates):
        if gate.tgate >= r.tmax:
            warn(f"geometry.gates[{k}].tgate", f"the gate starts at t = {gate.tgate:g} s, not before tmax = "
                                               f"{r.tmax:g} s: it never moves")  # fmt: skip
    if estimate is not None and estimate.exact and estimate.n_fluid == 0:
        line = fills[0].line if fills else g.line
        warn(line, "no fluid particle: every fill region is empty (above h_SWL, below the bed or inside "
                   "an object)")  # fmt: skip
    return out
