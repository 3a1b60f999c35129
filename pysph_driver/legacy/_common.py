"""Shared helpers of the legacy readers and writers: atomic writes, list-directed and fixed-width input."""

from __future__ import annotations

import math
import os
import re
import secrets
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ..errors import LegacyFormatError
from .fortran_format import parse_fortran_float, parse_fortran_int

PathLike = str | os.PathLike[str]


def atomic_write_text(path: PathLike, text: str) -> Path:
    """Write ``text`` (ASCII, ``\\n`` line ends) to ``path`` atomically.

    The data go to a hidden temporary file in the same directory, which is
    then renamed over ``path`` with :func:`os.replace`; readers never see a
    half-written file and a failure leaves no temporary file behind. The new
    file gets the usual permissions (``0o666`` less the umask).
    """
    target = Path(path)
    tmp = target.with_name(f".{target.name}.{os.getpid()}.{secrets.token_hex(4)}.tmp")
    data = text.encode("ascii")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, target)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return target


def read_lines(path: PathLike) -> list[str]:
    """Return the lines of a text file, CR/LF and trailing blanks removed."""
    raw = Path(path).read_bytes().decode("latin-1")
    lines = raw.split("\n")
    if lines[-1] == "":
        lines.pop()  # the final newline does not start another line
    return [ln.rstrip() for ln in lines]


_SEP = re.compile(r"[\s,]+")


def tokens_of(line: str) -> list[str]:
    """List-directed tokens of one line (blank or comma separated)."""
    return [t for t in _SEP.split(line.strip()) if t]


def to_real(token: str, file: PathLike, row: int, what: str, *, finite: bool = True) -> float:
    """Parse one real or raise :class:`LegacyFormatError` naming ``what``."""
    if not token.strip():
        raise LegacyFormatError(file, row, f"{what}: blank field where a number is expected")
    try:
        v = parse_fortran_float(token)
    except ValueError:
        raise LegacyFormatError(file, row, f"{what}: cannot parse {token!r} as a number") from None
    if finite and not math.isfinite(v):
        raise LegacyFormatError(file, row, f"{what}: value is {token.strip()} (not a finite number)")
    return v


def to_int(token: str, file: PathLike, row: int, what: str) -> int:
    """Parse one integer (integral reals such as ``5123.`` accepted) or raise."""
    try:
        return parse_fortran_int(token)
    except ValueError:
        raise LegacyFormatError(file, row, f"{what}: expected an integer, found {token!r}") from None


class ListReader:
    """Fortran list-directed input, one ``read(unit,*)`` statement at a time.

    Each :meth:`read` starts at a new record (line), skips blank lines, takes
    as many lines as it needs for ``len(names)`` values and — stricter than
    Fortran, which ignores it — rejects anything left on its last line.
    """

    def __init__(self, path: PathLike) -> None:
        self.path = Path(path)
        self.lines = read_lines(path)
        self.pos = 0  # index of the next unread line

    def read(self, names: Sequence[str]) -> list[tuple[str, int]]:
        """Return ``(token, 1-based row)`` for each of ``names``."""
        out: list[tuple[str, int]] = []
        while len(out) < len(names):
            if self.pos >= len(self.lines):
                raise LegacyFormatError(
                    self.path, self.pos + 1, f"file ends early: missing value for {names[len(out)]}"
                )
            toks = tokens_of(self.lines[self.pos])
            self.pos += 1
            need = len(names) - len(out)
            if len(toks) > need:
                raise LegacyFormatError(
                    self.path,
                    self.pos,
                    f"expected {need} value(s) ({', '.join(names[len(out) :])}), found {len(toks)}: "
                    f"{self.lines[self.pos - 1].strip()!r}",
                )
            out.extend((t, self.pos) for t in toks)
        return out

    def reals(self, *names: str) -> list[float]:
        """Read one record of reals."""
        return [to_real(t, self.path, r, n) for (t, r), n in zip(self.read(names), names, strict=True)]

    def ints(self, *names: str) -> list[int]:
        """Read one record of integers."""
        return [to_int(t, self.path, r, n) for (t, r), n in zip(self.read(names), names, strict=True)]

    def real(self, name: str) -> float:
        """Read one real from its own record."""
        return self.reals(name)[0]

    def int(self, name: str) -> int:
        """Read one integer from its own record."""
        return self.ints(name)[0]

    def string(self, name: str) -> str:
        """Read one (unquoted or quoted) character item from its own record."""
        token = self.read([name])[0][0]
        if len(token) >= 2 and token[0] == token[-1] and token[0] in "'\"":
            token = token[1:-1]
        return token

    def at_end(self) -> bool:
        """True when only blank lines remain."""
        return all(not ln.strip() for ln in self.lines[self.pos :])

    def expect_end(self) -> None:
        """Raise unless only blank lines remain."""
        for i in range(self.pos, len(self.lines)):
            if self.lines[i].strip():
                raise LegacyFormatError(
                    self.path, i + 1, f"unexpected extra content {self.lines[i].strip()!r}"
                )


_ALLOWED = np.zeros(256, dtype=bool)
_ALLOWED[np.frombuffer(b"0123456789.+-EeDd ", dtype=np.uint8)] = True


def read_fixed_table(
    path: PathLike,
    nfields: int,
    width: int = 16,
    *,
    n_rows: int | None = None,
    columns: Sequence[str] | None = None,
    what: str = "rows",
) -> NDArray[np.float64]:
    """Read a file of ``nfields`` fixed ``width``-character real fields per line (e.g. ``7E16.8``).

    Trailing blanks and CRLF are tolerated, blank lines at the end ignored.
    Every other line must be exactly ``nfields * width`` columns long; each
    field must hold a finite number.

    Parameters
    ----------
    n_rows
        Expected number of rows (e.g. ``np`` from INDAT); ``None`` accepts any.
    columns
        Column names for error messages.
    what
        What ``n_rows`` counts, for error messages (e.g. ``"np (from INDAT)"``).

    Raises
    ------
    LegacyFormatError
        Naming the file, the 1-based row and what is wrong.
    """
    names = list(columns) if columns is not None else [f"field {j + 1}" for j in range(nfields)]
    raw = Path(path).read_bytes()
    lines = [ln.rstrip() for ln in raw.split(b"\n")]
    while lines and not lines[-1]:
        lines.pop()
    rec = nfields * width
    for i, ln in enumerate(lines):
        if len(ln) != rec:
            if not ln:
                msg = "blank line"
            elif len(ln) < rec:
                msg = f"line has {len(ln)} columns, expected {nfields} fields of {width} characters ({rec})"
            else:
                msg = f"line has {len(ln)} columns: text after column {rec} ({nfields} fields of {width})"
            raise LegacyFormatError(path, i + 1, msg)
    if n_rows is not None and len(lines) != n_rows:
        if len(lines) < n_rows:
            raise LegacyFormatError(
                path, len(lines) + 1, f"file ends after {len(lines)} rows; expected {n_rows} = {what}"
            )
        raise LegacyFormatError(path, n_rows + 1, f"more than {n_rows} rows; expected {n_rows} = {what}")
    n = len(lines)
    if n == 0:
        return np.empty((0, nfields), dtype=np.float64)
    cells = np.frombuffer(b"".join(lines), dtype=np.uint8).reshape(n, nfields, width)
    odd = ~_ALLOWED[cells].all(axis=2)  # letters etc.: let the strict scalar parser judge
    text = cells.view(f"S{width}").reshape(n, nfields)
    try:
        if odd.any():
            raise ValueError
        table = text.astype(np.float64)
    except ValueError:
        table = np.empty((n, nfields), dtype=np.float64)
        for i in range(n):
            for j in range(nfields):
                tok = text[i, j].decode("latin-1")
                table[i, j] = to_real(
                    tok, path, i + 1, f"{names[j]} (columns {j * width + 1}-{(j + 1) * width})", finite=False
                )
    bad = ~np.isfinite(table)
    if bad.any():
        i, j = (int(k) for k in np.argwhere(bad)[0])
        raise LegacyFormatError(
            path, i + 1, f"{names[j]} is {text[i, j].decode('latin-1').strip()} (not finite)"
        )
    return table
