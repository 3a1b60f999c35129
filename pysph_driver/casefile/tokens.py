"""Record reader for SPHysics case files (docs/spec/casefile.md §records).

Every prompt of SPHYSICSgen2D is one Fortran list-directed ``read(*,*)``: it
consumes one record (line), takes the first *k* values (separated by blanks,
tabs or commas) and ignores the rest of the line, which is where the demo files
keep their comments.

Differences from Fortran list-directed input, chosen on purpose:

* Blank lines are skipped, as Fortran does, but a line with fewer values than
  the read needs is an error (Fortran would carry on into the next line).
* Repeat counts (``2*0.5``), null values (``,,``) and the ``/`` terminator are
  not accepted; none of the demo files uses them.
* Integer items reject anything that is not an integer literal (``1.`` is
  rejected), real items accept ``1``, ``1.``, ``.5``, ``1.0e-6`` and
  ``1.0d-6``. Non-finite values and integers outside 32 bits are rejected.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from ..errors import CaseFileError

Kind = Literal["int", "real", "str"]

_INT_RE = re.compile(r"[+-]?\d+")
_REAL_RE = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eEdD][+-]?\d+)?")
_SEP_RE = re.compile(r"\s*,\s*|\s+")
_INT32 = 2**31 - 1
STRING_LENGTH = 40
"""Length of Fortran ``character*40`` values (the paddle file name)."""


@dataclass(frozen=True)
class Item:
    """One value of a read statement.

    Attributes
    ----------
    name
        Variable name as in SPHysics (``"i_kernel"``).
    meaning
        Short description used in error messages.
    kind
        ``"int"``, ``"real"`` or ``"str"``.
    """

    name: str
    meaning: str
    kind: Kind = "real"

    @property
    def expected(self) -> str:
        """The ``expected`` text of a :class:`CaseFileError` for this item."""
        kind = {"int": "integer", "real": "real", "str": "name"}[self.kind]
        return f"{self.name} ({kind}: {self.meaning})"


def split_values(text: str) -> list[str]:
    """Split a record into list-directed tokens (blank, tab or comma separated).

    An empty string in the result marks a null value (``,,`` or a leading comma).
    """
    stripped = text.strip()
    if not stripped:
        return []
    return _SEP_RE.split(stripped)


def convert(token: str, kind: Kind) -> int | float | str | None:
    """Convert one token; return ``None`` if it is not a valid value of ``kind``."""
    if kind == "int":
        if not _INT_RE.fullmatch(token):
            return None
        value = int(token)
        return value if -_INT32 - 1 <= value <= _INT32 else None
    if kind == "real":
        if not _REAL_RE.fullmatch(token):
            return None
        number = float(token.replace("d", "e").replace("D", "e"))
        return number if math.isfinite(number) else None
    if not token or token == "/":
        return None
    if len(token) >= 2 and token[0] == token[-1] and token[0] in "'\"":
        token = token[1:-1]
    return token[:STRING_LENGTH] if token else None


class RecordReader:
    """Reads case-file records one line at a time and remembers their line numbers.

    Parameters
    ----------
    text
        The whole case file. ``\\r\\n``, ``\\r`` and ``\\n`` line ends are accepted.
    filename
        Name used in error messages.
    """

    def __init__(self, text: str, filename: str | Path = "<string>") -> None:
        self.filename = str(filename)
        self._lines = re.split(r"\r\n|\r|\n", text)
        if self._lines and self._lines[-1] == "":
            self._lines.pop()
        self._pos = 0
        self.last_line = 0
        self.line_of: dict[str, int] = {}

    def _next_record(self, first: Item) -> tuple[int, str]:
        """Return ``(line number, text)`` of the next non-blank line."""
        while self._pos < len(self._lines):
            text = self._lines[self._pos]
            self._pos += 1
            if text.strip():
                self.last_line = self._pos
                return self._pos, text
        raise CaseFileError(self.filename, len(self._lines), first.expected, "end of file")

    def read(
        self, prefix: str, items: Sequence[Item], key: str | None = None
    ) -> tuple[list[int | float | str], int]:
        """Read one record holding ``items``.

        Parameters
        ----------
        prefix
            The line number is recorded in :attr:`line_of` under ``prefix + name``
            for each item (e.g. ``"geometry.fills[0]." + "XXmin"``).
        key
            If given, the line is recorded under this key instead.
        items
            The values of the read statement, in order.

        Returns
        -------
        values, line
            The converted values and the 1-based line number they came from.

        Raises
        ------
        CaseFileError
            If the file ends, or a value is missing or not of the right kind.
        """
        line, text = self._next_record(items[0])
        tokens = split_values(text)
        values: list[int | float | str] = []
        for index, item in enumerate(items):
            if index >= len(tokens):
                raise CaseFileError(self.filename, line, item.expected, "end of line")
            value = convert(tokens[index], item.kind)
            if value is None:
                raise CaseFileError(self.filename, line, item.expected, tokens[index])
            values.append(value)
        if key is not None:
            self.line_of[key] = line
        else:
            for item in items:
                self.line_of[prefix + item.name] = line
        return values, line

    def one(self, prefix: str, item: Item) -> tuple[int | float | str, int]:
        """Read a record holding a single value; see :meth:`read`."""
        values, line = self.read(prefix, [item])
        return values[0], line

    def integer(self, prefix: str, name: str, meaning: str, key: str | None = None) -> tuple[int, int]:
        """Read a one-integer record; returns ``(value, line)``."""
        values, line = self.read(prefix, [Item(name, meaning, "int")], key)
        value = values[0]
        assert isinstance(value, int)
        return value, line

    def option(
        self, prefix: str, name: str, meaning: str, allowed: Sequence[int], key: str | None = None
    ) -> tuple[int, int]:
        """Read a one-integer record that must be one of ``allowed``; returns ``(value, line)``.

        The value is checked where it is read, so that a missing or extra line is
        reported at the first line whose value cannot belong to the grammar, not at a
        later line that the wrong branch happens to trip over.

        Raises
        ------
        CaseFileError
            ``expected <name> (integer: <meaning>), found '<text>'`` naming this line.
        """
        value, line = self.integer(prefix, name, meaning, key)
        if value not in allowed:
            raise self.error(line, Item(name, meaning, "int").expected, self._token(line))
        return value, line

    def count(
        self, prefix: str, name: str, meaning: str, minimum: int, key: str | None = None
    ) -> tuple[int, int]:
        """Read a one-integer record that must be at least ``minimum`` (a period or a count)."""
        value, line = self.integer(prefix, name, meaning, key)
        if value < minimum:
            raise self.error(line, f"{Item(name, meaning, 'int').expected} >= {minimum}", self._token(line))
        return value, line

    def flag(self, prefix: str, name: str, meaning: str, key: str | None = None) -> tuple[int, int]:
        """Read a yes/no flag: ``0`` or ``1``."""
        return self.option(prefix, name, meaning, (0, 1), key)

    def _token(self, line: int) -> str:
        """The first value of ``line`` as written in the file."""
        tokens = split_values(self._lines[line - 1])
        return tokens[0] if tokens else ""

    def real(self, prefix: str, name: str, meaning: str) -> tuple[float, int]:
        """Read a one-real record; returns ``(value, line)``."""
        value, line = self.one(prefix, Item(name, meaning, "real"))
        return float(value), line

    def reals(self, prefix: str, *items: tuple[str, str]) -> tuple[tuple[float, ...], int]:
        """Read a record of several reals given as ``(name, meaning)`` pairs."""
        values, line = self.read(prefix, [Item(n, m, "real") for n, m in items])
        return tuple(float(v) for v in values), line

    def error(self, line: int, expected: str, found: str) -> CaseFileError:
        """Build a :class:`CaseFileError` for this file."""
        return CaseFileError(self.filename, line, expected, found)
