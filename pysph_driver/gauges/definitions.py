"""Gauge definitions: a small CSV file of ``name,x`` rows.

Format
------
::

    # wave gauges of the Case3 flume (x in metres from the left wall)
    name,x
    WG1, 1.00
    WG2, 1.75

* UTF-8 (a leading byte-order mark is ignored) or Latin-1 text; non-printable text is
  shown escaped in error messages.
* Lines starting with ``#`` (after optional blanks) and blank lines are ignored.
* An optional header row ``name,x`` may precede the data. The header
  ``name,x_from_paddle`` instead says that x is measured from the mean position
  of the wavemaker paddle (as in the tables of wave-flume papers); the reader
  then needs that position (``paddle_x``) and returns positions along the flume.
* Each data row has exactly two comma-separated fields: a gauge name (printable ASCII,
  unique, may be quoted) and its position ``x`` [m] along the flume.
"""

from __future__ import annotations

import csv
import io
import math
import os
from dataclasses import dataclass
from pathlib import Path

from ..errors import CaseFileError, printable

__all__ = ["Gauge", "GaugeFileError", "read_gauges", "write_gauges"]


class GaugeFileError(CaseFileError):
    """A malformed gauge CSV file (reported as ``file:line: expected ..., found '...'``)."""


@dataclass(frozen=True)
class Gauge:
    """A vertical wave/velocity gauge at position ``x`` [m] along the flume."""

    name: str
    x: float

    def __post_init__(self) -> None:
        name = self.name
        if not name or not name.isascii() or not name.isprintable() or name != name.strip():
            raise ValueError(f"gauge name '{printable(name)}' must be non-empty printable ASCII without edge "
                             "blanks")  # fmt: skip
        if not math.isfinite(self.x):
            raise ValueError(f"gauge '{printable(self.name)}': x = {self.x} is not finite")


def read_gauges(path: str | os.PathLike[str], paddle_x: float | None = None) -> list[Gauge]:
    """Read a gauge CSV file (see the module docstring for the format).

    Parameters
    ----------
    path
        The CSV file.
    paddle_x
        Mean x of the wavemaker paddle [m], for files with a ``name,x_from_paddle`` header.

    Raises
    ------
    GaugeFileError
        With the file and 1-based line: wrong number of fields, an empty or
        non-ASCII name, a duplicate name, an unparsable or non-finite ``x``, or a
        file without any gauge (line 0).
    """
    path = Path(path)
    gauges: list[Gauge] = []
    seen: dict[str, int] = {}
    first_data = True
    origin = 0.0
    text = _read_text(path)
    for lineno, raw in enumerate(text.splitlines(), start=1):
        stripped = raw.strip()
        if not stripped or stripped.startswith("#"):
            continue
        fields = [f.strip() for f in next(csv.reader([stripped], skipinitialspace=True))]
        if first_data and [f.lower() for f in fields] == ["name", "x"]:
            first_data = False
            continue
        if first_data and [f.lower() for f in fields] == ["name", "x_from_paddle"]:
            if paddle_x is None:
                raise GaugeFileError(
                    path,
                    lineno,
                    "gauge positions along the flume: 'name,x' (this run "
                    "has no wavemaker to measure x_from_paddle from)",
                    stripped,
                )
            origin = float(paddle_x)
            first_data = False
            continue
        first_data = False
        if len(fields) != 2:
            raise GaugeFileError(path, lineno, "two fields 'name,x'", stripped)
        name, xtext = fields
        if not name or not name.isascii() or not name.isprintable():
            raise GaugeFileError(path, lineno, "a non-empty printable ASCII gauge name", name)
        if name in seen:
            raise GaugeFileError(path, lineno, f"a unique gauge name (already on line {seen[name]})", name)
        try:
            x = float(xtext)
        except ValueError:
            raise GaugeFileError(path, lineno, "a number x [m]", xtext) from None
        if not math.isfinite(x):
            raise GaugeFileError(path, lineno, "a finite number x [m]", xtext)
        seen[name] = lineno
        gauges.append(Gauge(name, x + origin))
    if not gauges:
        raise GaugeFileError(path, 0, "at least one 'name,x' row", "end of file")
    return gauges


def _read_text(path: Path) -> str:
    """The file's text: UTF-8 (a leading byte-order mark dropped), else Latin-1; binary data refused."""
    data = path.read_bytes()
    if data.startswith(b"\xef\xbb\xbf"):
        data = data[3:]
    nul = data.find(b"\x00")
    if nul >= 0:
        line = data.count(b"\n", 0, nul) + 1
        start = data.rfind(b"\n", 0, nul) + 1
        end = data.find(b"\n", nul)
        raise GaugeFileError(path, line, "a text gauge file 'name,x' (this line holds a NUL byte)",
                             data[start : end if end >= 0 else len(data)].decode("latin-1"))  # fmt: skip
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return data.decode("latin-1")


def write_gauges(gauges: list[Gauge], path: str | os.PathLike[str]) -> Path:
    """Write ``gauges`` in the format :func:`read_gauges` reads (with a header row)."""
    path = Path(path)
    buf = io.StringIO()
    buf.write("# sphdrive gauge definitions: name, x [m]\nname,x\n")
    writer = csv.writer(buf, lineterminator="\n")
    for g in gauges:
        writer.writerow([g.name, repr(float(g.x))])
    path.write_text(buf.getvalue(), encoding="utf-8")
    return path
