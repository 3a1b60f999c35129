"""Exception hierarchy of sphdrive.

Every error a user can provoke with bad input or an unstable run is one of
these; the CLI maps them to one-line messages and distinct exit codes
(`EXIT_CODES`, printed by ``sphdrive --help`` and listed in the README).
"internal error" (exit 70) is left for real bugs.
"""

from __future__ import annotations

import os
from pathlib import Path

EXIT_CODES: dict[int, str] = {
    0: "success",
    2: "bad input: case file, gauge file, command line, or an input path missing or of the wrong kind",
    3: "a legacy file (INDAT, IPART, PART_####, ...) is corrupt, truncated or inconsistent",
    4: "output refused: the run directory exists, holds other files, or cannot be written",
    5: "the solver refused its set-up",
    6: "numerical instability (blow-up); the outputs written so far are valid",
    7: "analysis or plot inputs that cannot be used as asked",
    8: "the case is larger than the particle or memory limit (see --max-particles)",
    9: "a sweep finished, but some of its runs failed (each recorded in sweep.json and the summary)",
    70: "internal error: a bug in sphdrive, please report it",
    130: "interrupted (SIGINT, Ctrl-C); a final consistent state was written",
    141: "broken pipe (the reader of the output went away)",
    143: "terminated (SIGTERM); a final consistent state was written",
}
"""Every exit status of ``sphdrive`` with its meaning."""


def printable(text: str, limit: int = 60) -> str:
    """``text`` with every non-printable or non-ASCII character escaped, cut to ``limit`` characters.

    Used for input echoed into error messages, so that a byte-order mark, a
    control character or binary junk is shown (``\\ufeff``, ``\\x00``) and
    never written raw to the terminal.
    """
    out = "".join(
        c if c.isascii() and c.isprintable() else c.encode("unicode_escape").decode("ascii") for c in text
    )
    return out if len(out) <= limit else out[: limit - 3] + "..."


class SphdriveWarning(UserWarning):
    """A setting that runs but is probably not what the user meant (the CLI prints it on one line)."""


class SphdriveError(Exception):
    """Base class of every error raised deliberately by sphdrive."""

    exit_code = 1


class InputPathError(SphdriveError, ValueError):
    """An input path that does not exist or is of the wrong kind (a file where a directory is needed, ...)."""

    exit_code = 2


class MissingDependencyError(SphdriveError, ImportError):
    """An optional package that an asked-for output needs is not installed (e.g. vtk for --vtk)."""

    exit_code = 2


class GaugeError(SphdriveError, ValueError):
    """Gauges that cannot be placed in the run (outside the flume, duplicate names)."""

    exit_code = 2


class CaseTooLargeError(SphdriveError, ValueError):
    """A case whose estimated particle count or memory exceeds the configured limit."""

    exit_code = 8


class CaseFileError(SphdriveError, ValueError):
    """A malformed or physically invalid SPHysics case file.

    Parameters
    ----------
    file
        The case file (or ``"<string>"``).
    line
        1-based line number in that file (0 when the file ended early and no
        line can be named; then ``found`` says ``end of file``).
    expected
        What the grammar expected, e.g. ``"i_kernel (kernel: 1, 2, 3 or 5)"``.
    found
        The offending text as it appears in the file.
    """

    exit_code = 2

    def __init__(self, file: str | Path, line: int, expected: str, found: str) -> None:
        self.file = str(file)
        self.line = line
        self.expected = expected
        self.found = found
        super().__init__(f"{self.file}:{line}: expected {expected}, found '{printable(found)}'")

    def __reduce__(self) -> tuple[type, tuple[object, ...]]:  # picklable (process pools)
        return type(self), (self.file, self.line, self.expected, self.found)


class UnsupportedOptionError(CaseFileError):
    """A valid SPHysics option that sphdrive's solver does not implement yet."""

    def __init__(self, file: str | Path, line: int, what: str) -> None:
        self.file = str(file)
        self.line = line
        self.expected = "a supported option"
        self.found = what
        ValueError.__init__(self, f"{what} ({Path(self.file).name}:{line})")

    def __reduce__(self) -> tuple[type, tuple[object, ...]]:
        return type(self), (self.file, self.line, self.found)


class LegacyFormatError(SphdriveError, ValueError):
    """A legacy SPHysics file (INDAT, IPART, PART_####, ...) is truncated or corrupt.

    Parameters
    ----------
    file
        The file being read.
    row
        1-based row (line) number of the problem, 0 if not row-specific.
    message
        What was wrong.
    """

    exit_code = 3

    def __init__(self, file: str | os.PathLike[str], row: int, message: str) -> None:
        self.file = os.fspath(file)
        self.row = row
        self.message = message
        super().__init__(f"{self.file}:{row}: {printable(message, 400)}")

    def __reduce__(self) -> tuple[type, tuple[object, ...]]:
        return type(self), (self.file, self.row, self.message)


class RunDirectoryError(SphdriveError, FileExistsError):
    """The output directory is refused: it exists (and ``overwrite`` was not requested or
    is not safe), it holds files sphdrive did not write, or it cannot be created or written."""

    exit_code = 4


class Interrupted(SphdriveError):
    """The run was stopped by a signal; a final consistent state was written.

    Attributes
    ----------
    signal_name : ``"SIGINT"`` or ``"SIGTERM"``
    time, step : simulated time [s] and step at the stop (``None`` before the solver started)
    """

    def __init__(self, signal_name: str, time: float | None = None, step: int | None = None) -> None:
        self.signal_name = signal_name
        self.time = time
        self.step = step
        self.exit_code = 143 if signal_name == "SIGTERM" else 130
        where = "" if time is None else f" at t = {time:.6g} s, step {step}"
        super().__init__(f"stopped by {signal_name}{where}")

    def __reduce__(self) -> tuple[type, tuple[object, ...]]:
        return type(self), (self.signal_name, self.time, self.step)


class SolverError(SphdriveError, RuntimeError):
    """The Fortran solver reported an error (bad set-up, capacity, ...)."""

    exit_code = 5

    def __init__(self, message: str, code: int = 1) -> None:
        self.code = code
        super().__init__(message)

    def __reduce__(self) -> tuple[type, tuple[object, ...]]:
        return type(self), (self.args[0], self.code)


class NumericalInstability(SolverError):
    """The run blew up: NaN, density out of range, or too many particles lost.

    Attributes
    ----------
    time, step, particle
        Simulated time [s], step number and 1-based particle index (0 if the
        failure is not tied to one particle) where it was detected.
    """

    exit_code = 6

    def __init__(self, message: str, time: float, step: int, particle: int, code: int = 2) -> None:
        self.time = time
        self.step = step
        self.particle = particle
        super().__init__(message, code)

    def __reduce__(self) -> tuple[type, tuple[object, ...]]:
        return type(self), (self.args[0], self.time, self.step, self.particle, self.code)


class CapacityError(SolverError):
    """An internal size limit of the solver was exceeded (``err_capacity``)."""

    def __init__(self, message: str, code: int = 3) -> None:
        super().__init__(message, code)


FORTRAN_ERRORS: dict[int, type[SolverError]] = {
    1: SolverError,
    2: NumericalInstability,
    3: CapacityError,
}
"""The exception class of each non-zero ``ierr`` of the Fortran kernel (``err_setup``,
``err_instability``, ``err_capacity`` in ``sph_kinds``; ``tests/test_options.py`` checks the
codes). A code not listed is a `SolverError` that keeps its code."""
