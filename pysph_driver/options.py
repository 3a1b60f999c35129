"""The SPHysics options as enumerations: one `IntEnum` per option, with its display name.

The codes are those of the SPHysics case file and INDAT (docs/spec/formats.md) and of the
Fortran kernel's ``integer, parameter`` tables (``kernel_*`` in ``sph_kernel``, ``algo_*`` in
``sph_step``, ...; ``tests/test_options.py`` checks that both sides agree). An `IntEnum`
member compares equal to its integer code, so ``n.i_kernel == Kernel.WENDLAND`` holds for a
plain ``int`` read from a file. Each member's ``label`` is the name ``sphdrive check`` shows.
"""

from __future__ import annotations

from enum import IntEnum

__all__ = [
    "BoundaryCondition",
    "BodyShape",
    "DensityDiffusion",
    "DensityFilter",
    "EquationOfState",
    "GeometryType",
    "Integrator",
    "Kernel",
    "KernelCorrection",
    "Lattice",
    "ObstacleKind",
    "Option",
    "PaddleType",
    "PressureGradient",
    "ParticleKind",
    "StartMode",
    "Riemann",
    "Shifting",
    "SpsModel",
    "Viscosity",
    "label",
    "sps_code",
]


class Option(IntEnum):
    """Base of the option enumerations: a member is ``(code, label)``."""

    label: str

    def __new__(cls, code: int, label: str) -> Option:  # noqa: PYI034 - IntEnum member constructor
        member = int.__new__(cls, code)
        member._value_ = code
        member.label = label
        return member


def label(option: type[Option], code: int) -> str:
    """The display name of ``code`` in ``option``, or the code itself if it is not one of them."""
    for member in option:
        if member == code:
            return member.label
    return str(code)


class Kernel(Option):
    """``i_kernel``: the smoothing kernel W(r) (docs/spec/numerics.md)."""

    GAUSSIAN = 1, "Gaussian"
    QUADRATIC = 2, "quadratic"
    CUBIC = 3, "cubic spline"
    WENDLAND = 5, "Wendland quintic"


class Integrator(Option):
    """``i_algorithm``: the time integrator."""

    PREDICTOR_CORRECTOR = 1, "predictor-corrector"
    VERLET = 2, "Verlet"
    SYMPLECTIC = 3, "symplectic"
    BEEMAN = 4, "Beeman"


class DensityFilter(Option):
    """``i_densityFilter``: the periodic density re-initialisation."""

    NONE = 0, "none"
    SHEPARD = 1, "Shepard"
    MLS = 2, "MLS"


class KernelCorrection(Option):
    """``i_kernelcorrection``: the kernel (Shepard) or kernel-gradient correction."""

    NONE = 0, "none"
    KERNEL = 1, "kernel correction"
    GRADIENT = 2, "kernel-gradient correction"


class Viscosity(Option):
    """``i_viscos``: the viscosity model."""

    ARTIFICIAL = 1, "artificial"
    LAMINAR = 2, "laminar"
    LAMINAR_SPS = 3, "laminar + SPS"


class SpsModel(Option):
    """``i_sps`` (sphdrive, not SPHysics): the SPS model of ``i_viscos = 3`` (``sps_*`` in
    ``sph_sps_dynamic``; ``--sps`` of ``run``/``solve``)."""

    STATIC = 0, "static Smagorinsky (C_s = 0.12)"
    DYNAMIC = 1, "dynamic Smagorinsky (Germano-Lilly)"


def sps_code(name: str) -> int:
    """The ``i_sps`` code of an SPS model by name (``"static"`` or ``"dynamic"``, ``--sps``).

    Raises
    ------
    SolverError
        For any other name.
    """
    try:
        return int(SpsModel[name.upper()])
    except KeyError:
        from .errors import SolverError

        known = ", ".join(m.name.lower() for m in SpsModel)
        raise SolverError(f"unknown SPS model {name!r}; known: {known}") from None


class EquationOfState(Option):
    """``i_EoS``: the equation of state."""

    TAIT = 1, "Tait"
    IDEAL_GAS = 2, "ideal gas"
    MORRIS = 3, "Morris (linear)"


class BoundaryCondition(Option):
    """``iBC``: the boundary condition."""

    REPULSIVE = 1, "repulsive force"
    DYNAMIC = 2, "dynamic"


class Riemann(Option):
    """``iRiemannSolver``: the Riemann solver of the pair interaction."""

    NONE = 0, "none"
    CONSERVATIVE = 1, "conservative (Vila)"
    NON_CONSERVATIVE = 2, "non-conservative (Parshikov)"


class Shifting(Option):
    """``i_shifting`` (sphdrive's own, not SPHysics'): particle shifting (``fortran/sph_shift.f90``)."""

    OFF = 0, "off"
    ALE = 1, "Fickian shifting with ALE corrections"
    PLAIN = 2, "Fickian shifting, positions only"


class DensityDiffusion(Option):
    """``i_density_diffusion``: a diffusive term in the continuity equation (not in SPHysics)."""

    NONE = 0, "none"
    FOURTAKAS = 1, "delta-SPH with hydrostatic correction (Fourtakas 2019)"


class PressureGradient(Option):
    """``i_pressure_gradient``: the discrete pressure gradient (1 is not in SPHysics)."""

    STANDARD = 0, "symmetric (SPHysics)"
    CORRECTED = 1, "symmetric corrected, free-surface fallback"
    DIFFERENCE = 2, "corrected difference form (NCPress), free-surface fallback"


class StartMode(Option):
    """``i_restartRun``: a new run or a restart, with or without checkpointing."""

    NEW = 0, "new run"
    RESTART = 1, "restart"
    NEW_CHECKPOINTING = 2, "new run with checkpointing"
    RESTART_CHECKPOINTING = 3, "restart with checkpointing"


class PaddleType(Option):
    """``paddle_type`` / ``i_paddleType``: the wavemaker's motion."""

    NONE = 0, "none"
    PISTON = 1, "piston"
    FLAP = 2, "piston-flap"
    TABLE = 3, "piston with prescribed motion"


class GeometryType(Option):
    """``i_geometry``: how the tank is built."""

    BOX = 1, "box"
    BEACH = 2, "beach"
    EXTERNAL = 3, "external (INI_POS_VEL)"


class Lattice(Option):
    """``lattice``: the fluid particle lattice."""

    SC = 1, "SC"
    BCC = 2, "BCC"


class BodyShape(Option):
    """``body_type`` of a floating body."""

    SQUARE = 1, "rectangle"
    ANTIFER = 2, "antifer block"


class ObstacleKind(Option):
    """``iopt_kind`` of an obstacle."""

    SOLID = 1, "solid"
    WALLS = 2, "solid walls"


class ParticleKind(Option):
    """``kind`` of a particle in the kernel (``kind_*`` in ``sph_types``)."""

    FIXED = 1, "fixed boundary"
    MOVING = 2, "moving boundary"
    FLOATING = 3, "floating body"
    FLUID = 4, "fluid"
