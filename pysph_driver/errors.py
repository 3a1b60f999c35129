"""Exception hierarchy of sphdrive.

Every error a user can provoke with bad input or an unstable run is one of
these; the CLI maps them to one-line messages and distinct exit codes.
"""

from __future__ import annotations

from pathlib import Path


class SphdriveError(Exception):
    """Base class of every error raised deliberately by sphdrive."""

    exit_code = 1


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
        super().__init__(f"{self.file}:{line}: expected {expected}, found '{found}'")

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

    def __init__(self, file: str | Path, row: int, message: str) -> None:
        self.file = str(file)
        self.row = row
        self.message = message
        super().__init__(f"{self.file}:{row}: {message}")

    def __reduce__(self) -> tuple[type, tuple[object, ...]]:
        return type(self), (self.file, self.row, self.message)


class RunDirectoryError(SphdriveError, FileExistsError):
    """The output directory exists and ``overwrite`` was not requested."""

    exit_code = 4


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
