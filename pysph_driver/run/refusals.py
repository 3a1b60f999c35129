"""The kernel's refusals of option combinations, named at the line that set the option.

The kernel is the one judge of which options combine: ``check_config`` (fortran/sph_ini.f90)
with the ``*_supported`` functions of ``sph_shift``, ``sph_budget`` and ``sph_ac_modern``, and
``decomp_attach`` (``sph_decomp``) under MPI, refuse a run at set-up with a message. This
module repeats none of their rules: it knows each combination message by its start
(`COMBINATIONS`; ``tests/test_refusal_lines.py`` checks every start against the Fortran
sources) and says where the options came from: the line of the case file (``run``) or of
INDAT (``solve``, ``--resume``) that set the case's side of the combination, and the
command-line option of the run's side (``--shifting``, ``--sps dynamic``, ``--numerics
modern``). A located refusal is an `UnsupportedOptionError` (``what (file:line)``, exit 2),
as the options that `pysph_driver.check.support` refuses before a run are.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import SolverError, UnsupportedOptionError
from ..legacy.indat import Indat

if TYPE_CHECKING:
    from ..casefile.model import Case

__all__ = ["COMBINATIONS", "Combination", "OptionSource", "locate_refusal", "refusals_located"]


@dataclass(frozen=True)
class Combination:
    """One of the kernel's set-up refusals of two options together."""

    start: str  #: the start of the kernel's message
    indat: str | None  #: the INDAT field of the case's side (None: no case-file option takes part)
    option: str | None = None  #: the `SolverConfig` field of the run option's side, if any


#: Every combination the kernel refuses at set-up, by the start of its message.
COMBINATIONS: tuple[Combination, ...] = (
    # sph_ini::check_config (Riemann SPH as SPHysics has it; docs/spec/riemann.md §riemann)
    Combination("a Riemann solver cannot be combined with artificial viscosity", "i_viscos"),
    Combination("a Riemann solver runs without a density filter", "i_densityFilter"),
    Combination("the Riemann solvers need repulsive boundaries", "iBC"),
    Combination("the conservative Riemann solver cannot be combined with SPS", "i_viscos"),
    Combination("the conservative Riemann solver needs the predictor-corrector", "i_algorithm"),
    Combination("the dynamic SPS model needs i_viscos = 3", "i_viscos", "i_sps"),
    # sph_shift::shift_supported
    Combination(
        "particle shifting is not available with the Riemann solvers", "iRiemannSolver", "i_shifting"
    ),
    # sph_budget::budget_supported
    Combination("the energy budget needs the predictor-corrector", "i_algorithm", "i_budget"),
    Combination("the energy budget is not available with the Riemann solvers", "iRiemannSolver", "i_budget"),
    Combination("the energy budget needs the Tait or Morris", "i_EoS", "i_budget"),
    # sph_ac_modern::modern_supported
    Combination(
        "density diffusion and the corrected pressure gradient do not combine with the Riemann",
        "iRiemannSolver",
        "i_density_diffusion",
    ),
    Combination(
        "the corrected pressure gradient (i_pressure_gradient = 1, 2) replaces KGC",
        "i_kernelcorrection",
        "i_pressure_gradient",
    ),
    Combination("density diffusion needs the Tait or Morris", "i_EoS", "i_density_diffusion"),
    # sph_decomp::decomp_attach (mpirun -np N; docs/mpi.md)
    Combination("MPI decomposition: X-periodic domains", "i_periodicOBs_x"),
    Combination("MPI decomposition: Riemann-solver SPH", "iRiemannSolver"),
    Combination("MPI decomposition: the energy budget", None, "i_budget"),
    Combination("MPI decomposition: particle shifting", None, "i_shifting"),
    Combination("MPI decomposition: the dynamic SPS model", None, "i_sps"),
    Combination("MPI decomposition: the modern scheme", None, "i_density_diffusion"),
)

#: Case-file keys (`Case.line_of`) of the INDAT fields whose key differs from the INDAT name.
CASE_KEYS: dict[str, str] = {"i_periodicOBs_x": "geometry.iperX"}

#: The command-line option that sets a run option (`SolverConfig` field) other than by the preset.
FLAGS: dict[str, str] = {"i_shifting": "--shifting", "i_sps": "--sps dynamic"}


@dataclass(frozen=True)
class OptionSource:
    """Where a run's options came from: a file and the line of each INDAT field in it."""

    file: Path
    lines: Mapping[str, int] = field(default_factory=dict)  #: INDAT field name -> line (1-based)

    @classmethod
    def of_case(cls, case: Case) -> OptionSource:
        """The lines of a case file (`pysph_driver.casefile`)."""
        names = [name for name, _ in _indat_names()]
        lines = {name: case.line_of(CASE_KEYS.get(name, name)) for name in names}
        return cls(Path(case.path or "<case>"), {k: v for k, v in lines.items() if v > 0})

    @classmethod
    def of_indat(cls, path: Path) -> OptionSource:
        """The lines of an INDAT file (one value per line, in `Indat` field order)."""
        return cls(Path(path), {name: k + 1 for k, (name, _) in enumerate(_indat_names())})


def _indat_names() -> list[tuple[str, object]]:
    return list(Indat.__dataclass_fields__.items())


def run_flag(option: str, overrides: Mapping[str, object]) -> str:
    """The command-line option that gave the run option ``option`` (a `SolverConfig` field)."""
    from ..solver.numerics import MODERN, preset_of

    if option in MODERN and preset_of(dict(overrides)) == "modern":
        return "--numerics modern"
    return FLAGS.get(option, f"{option} = {overrides.get(option)}")


def locate_refusal(exc: SolverError, source: OptionSource, overrides: Mapping[str, object]) -> Exception:
    """``exc`` with the line and the command-line option of the options it refuses, else ``exc``.

    ``overrides`` are the run's `SolverConfig` overrides (`RunSetup.config_overrides`), which
    say how its run options were given.
    """
    message = str(exc)
    if type(exc) is not SolverError:  # an instability or a capacity error is no refusal
        return exc
    combination = next((c for c in COMBINATIONS if message.startswith(c.start)), None)
    if combination is None:
        return exc
    if combination.option is not None:
        message = f"{run_flag(combination.option, overrides)}: {message}"
    line = source.lines.get(combination.indat, 0) if combination.indat is not None else 0
    if line > 0:
        return UnsupportedOptionError(source.file, line, message)
    return type(exc)(message, exc.code)


@contextmanager
def refusals_located(source: OptionSource, overrides: Mapping[str, object]) -> Iterator[None]:
    """Raise the kernel's combination refusals in the block located (`locate_refusal`)."""
    try:
        yield
    except SolverError as exc:
        located = locate_refusal(exc, source, overrides)
        if located is exc:
            raise
        raise located from None
