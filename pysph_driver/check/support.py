"""What the solver supports: checks that refuse unsupported options by name and line.

Options the generator cannot build are refused there; this module refuses the
options the generator builds but the solver does not simulate yet, so that
nothing is silently ignored. The README's option table mirrors these rules.
"""

from __future__ import annotations

from pathlib import Path

from ..casefile.model import Case
from ..errors import UnsupportedOptionError
from ..legacy.indat import Indat
from ..legacy.particles_io import check_particle_rows
from ..options import BoundaryCondition, Integrator, Riemann, Viscosity


def case_refusals(case: Case) -> list[UnsupportedOptionError]:
    """Every option of ``case`` that the generator builds but the solver cannot run."""
    run = case.run
    path = case.path or "<case>"
    found: list[UnsupportedOptionError] = []

    def refuse(key: str, what: str, line: int | None = None) -> None:
        found.append(UnsupportedOptionError(path, line if line is not None else case.line_of(key), what))

    if run.iRiemannSolver != Riemann.NONE and case.numerics.iBC != BoundaryCondition.REPULSIVE:
        refuse(
            "iRiemannSolver",
            f"a Riemann solver (iRiemannSolver = {run.iRiemannSolver}) needs repulsive "
            "boundaries (iBC = 1): SPHysics has no Riemann pair terms for dynamic ones",
        )
    return found


def check_case_supported(case: Case) -> None:
    """Raise `UnsupportedOptionError` for the first option the solver cannot run."""
    refusals = case_refusals(case)
    if refusals:
        raise refusals[0]


def unsupported_options(case: Case) -> list[UnsupportedOptionError]:
    """Every option of ``case`` that sphdrive refuses (generator, then solver), sorted by line."""
    from ..generator import generator_refusals

    return sorted(generator_refusals(case) + case_refusals(case), key=lambda e: e.line)


def check_indat_supported(indat: Indat, source: Path | str) -> None:
    """The same checks for a legacy case directory (INDAT line numbers)."""
    lines = {name: i + 1 for i, name in enumerate(Indat.__dataclass_fields__)}

    def refuse(name: str, what: str) -> None:
        raise UnsupportedOptionError(source, lines[name], what)

    riemann = indat.iRiemannSolver
    if riemann not in (Riemann.NONE, Riemann.CONSERVATIVE, Riemann.NON_CONSERVATIVE):
        refuse("iRiemannSolver", f"unknown Riemann solver iRiemannSolver = {riemann} (expected 0, 1 or 2)")
    if riemann != Riemann.NONE:
        # what SPHysics' generator refuses (docs/spec/riemann.md §riemann), and dynamic boundaries
        if indat.iBC != BoundaryCondition.REPULSIVE:
            refuse(
                "iBC",
                "a Riemann solver needs repulsive boundaries (iBC = 1): SPHysics has no Riemann "
                "pair terms for dynamic ones",
            )
        if indat.i_viscos == Viscosity.ARTIFICIAL:
            refuse("i_viscos", "a Riemann solver cannot use artificial viscosity (i_viscos = 1)")
        if riemann == Riemann.CONSERVATIVE and indat.i_viscos == Viscosity.LAMINAR_SPS:
            refuse("i_viscos", "the conservative Riemann solver cannot use SPS (i_viscos = 3)")
        if riemann == Riemann.CONSERVATIVE and indat.i_algorithm not in (
            Integrator.PREDICTOR_CORRECTOR,
            Integrator.SYMPLECTIC,
        ):
            refuse(
                "i_algorithm",
                "the conservative Riemann solver needs the predictor-corrector or "
                "symplectic integrator (i_algorithm = 1 or 3)",
            )
        if indat.iTVD not in (0, 1):
            refuse("iTVD", f"iTVD must be 0 or 1, got {indat.iTVD}")


def check_directory_supported(case_dir: Path, indat: Indat) -> None:
    """Check a legacy directory before any work: IPART against INDAT, then the options.

    Raises
    ------
    LegacyFormatError
        When IPART does not have the ``np`` rows of INDAT (a truncated or overlong file;
        see :func:`~pysph_driver.legacy.particles_io.check_particle_rows`).
    UnsupportedOptionError
        For options, floating bodies or the wedge that the solver cannot run.
    """
    ipart = Path(case_dir) / "IPART"
    if ipart.is_file():
        check_particle_rows(ipart, indat.np, indat.nb, indat.nbf)
    check_indat_supported(indat, case_dir / "INDAT")
    from ..legacy.objects import read_floating_bodies

    fb_path = case_dir / "Floating_Bodies.txt"
    if fb_path.exists():
        read_floating_bodies(fb_path)  # a malformed file is refused before the run (LegacyFormatError)
