"""The sweep file (TOML): a case file, or several, and the parameters that vary between runs.

Format (every key but ``case``/``cases`` optional; paths relative to the sweep file)::

    case = "SF2005.txt"            # or: cases = ["a.txt", "b.txt"] (each crossed with the rest)
    gauges = "SF2005.gauges.csv"   # default: <case>.gauges.csv beside each case file, if present

    [set]                          # the same value in every run
    tmax = 25.0
    [zip]                          # lists of one length, varied together
    "wavemaker.period" = [1.5, 2.0]
    "wavemaker.amplitude" = [0.05, 0.1]
    [grid]                         # the cartesian product (after [zip], in the order written)
    dx = [0.02, 0.01]
    [run]                          # what `sphdrive run` takes as options (`RunOptions`)
    threads = 1
    [summary]
    t_start = 5.0                  # gauge statistics from this time on [s]
    [cluster]                      # dask-jobqueue, for `sphdrive sweep --cluster`
    kind = "slurm"

Parameter names are resolved against each case by `pysph_driver.sweep.params`. Errors are
`SweepSpecError` (``file:line: expected ..., found '...'``); the line is found by
`key_lines`, as ``tomllib`` keeps none.
"""

from __future__ import annotations

import re
import sys
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

from ..errors import CaseFileError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10 (pyproject: tomli there)
    import tomli as tomllib  # type: ignore[import-not-found]  # installed only on Python 3.10

__all__ = ["RunOptions", "SweepSpec", "SweepSpecError", "key_lines", "load_sweep", "parse_sweep_text"]

Value = int | float

_TABLES = ("set", "zip", "grid", "run", "summary", "cluster")
_TOP = ("case", "cases", "gauges", *_TABLES)


class SweepSpecError(CaseFileError):
    """A malformed sweep file, or a parameter that does not fit its case (exit 2)."""


@dataclass(frozen=True)
class RunOptions:
    """The options of `pysph_driver.run.runner.run_case` that a sweep passes to every run.

    ``threads`` is the OpenMP threads of each run (default: the cores divided by the
    workers); ``out``, ``gauge_interval``, ``part_files``, ``settle`` and
    ``checkpoint_interval`` are those of `pysph_driver.run.controls.RunControls`.
    """

    threads: int | None = None
    out: float | None = None
    gauge_interval: float | None = None
    part_files: bool = True
    settle: float = 0.0
    checkpoint_interval: float | None = None
    max_particles: int | None = None
    sphysics_compat: bool = False
    still_water_level: float | None = None


@dataclass(frozen=True)
class SweepSpec:
    """A set of runs: case files crossed with the ``zip`` rows and the ``grid`` product.

    Attributes
    ----------
    cases
        The case files (resolved paths).
    fixed, zipped, grid
        Parameter name -> value (``fixed``) or values, in the order written.
    gauges
        A gauge CSV for every run, or ``None`` (each case's ``<case>.gauges.csv``).
    options
        `RunOptions` of every run.
    t_start
        Gauge statistics of the summary from this simulated time on [s].
    cluster
        The ``[cluster]`` table (dask-jobqueue keywords; see `pysph_driver.sweep.backends`).
    path, lines
        The sweep file and ``"table.name"`` -> line (``"<sweep>"``, empty, when built in Python).
    """

    cases: tuple[Path, ...]
    fixed: Mapping[str, Value] = field(default_factory=dict)
    zipped: Mapping[str, tuple[Value, ...]] = field(default_factory=dict)
    grid: Mapping[str, tuple[Value, ...]] = field(default_factory=dict)
    gauges: Path | None = None
    options: RunOptions = field(default_factory=RunOptions)
    t_start: float = 0.0
    cluster: Mapping[str, Any] = field(default_factory=dict)
    path: str = "<sweep>"
    lines: Mapping[str, int] = field(default_factory=dict, compare=False, repr=False)

    def line_of(self, table: str, name: str = "") -> int:
        """The line of ``name`` in ``[table]`` (or of the table, or 0)."""
        return self.lines.get(f"{table}.{name}", self.lines.get(table, 0))

    def error(self, table: str, name: str, expected: str, found: object) -> SweepSpecError:
        """A `SweepSpecError` at the line of ``name`` in ``[table]``."""
        return SweepSpecError(self.path, self.line_of(table, name), expected, str(found))


_HEADER = re.compile(r"\s*\[\s*([^\]\[]+?)\s*\]\s*(#.*)?$")
_KEY = re.compile(r"""\s*("(?:[^"\\]|\\.)*"|'[^']*'|[A-Za-z0-9_\-]+(?:\s*\.\s*[A-Za-z0-9_\-]+)*)\s*=""")


def _unquote(key: str) -> str:
    key = key.strip()
    if key[:1] in "\"'":
        return key[1:-1]
    return ".".join(part.strip() for part in key.split("."))


def key_lines(text: str) -> dict[str, int]:
    """``"table.key"`` (top-level keys: ``".key"``) and ``"table"`` -> 1-based line.

    A dotted bare key (``wavemaker.period = ...``) and a sub-table header
    (``[grid.wavemaker]``) give the dotted name ``grid.wavemaker.period``.
    Lines inside a multi-line array are not keys (the scan skips until the brackets close).
    """
    lines: dict[str, int] = {}
    table = ""
    depth = 0
    for number, line in enumerate(text.splitlines(), 1):
        code = line.split("#", 1)[0] if '"' not in line and "'" not in line else line
        if depth > 0:
            depth += code.count("[") - code.count("]")
            continue
        header = _HEADER.match(line)
        if header:
            table = _unquote(header.group(1))
            lines.setdefault(table, number)
            continue
        key = _KEY.match(line)
        if key:
            lines.setdefault(f"{table}.{_unquote(key.group(1))}", number)
            rest = code[key.end() :]
            depth = max(rest.count("[") - rest.count("]"), 0)
    return lines


def _flatten(table: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in table.items():
        if isinstance(value, dict):
            out.update(_flatten(value, f"{prefix}{key}."))
        else:
            out[f"{prefix}{key}"] = value
    return out


def _number(spec: SweepSpec, table: str, name: str, value: object) -> Value:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise spec.error(table, name, f"a number for {name}", _shown(value))
    return value


def _shown(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    return repr(value)


def _values(spec: SweepSpec, table: str, name: str, value: object) -> tuple[Value, ...]:
    if not isinstance(value, list) or not value:
        raise spec.error(table, name, f"a non-empty list of numbers for {name}", _shown(value))
    values = tuple(_number(spec, table, name, v) for v in value)
    if len(set(values)) != len(values):
        raise spec.error(table, name, f"distinct values for {name}", _shown(value))
    return values


def _options(spec: SweepSpec, table: Mapping[str, Any]) -> RunOptions:
    kinds = {f.name: f.type for f in fields(RunOptions)}
    given: dict[str, Any] = {}
    for name, value in table.items():
        if name not in kinds:
            raise spec.error("run", name, f"a run option ({', '.join(kinds)})", name)
        kind = str(kinds[name])
        if "bool" in kind:
            ok = isinstance(value, bool)
        elif kind.startswith("int"):
            ok = isinstance(value, int) and not isinstance(value, bool) and value >= 1
        else:
            ok = isinstance(value, int | float) and not isinstance(value, bool) and value >= 0
            value = float(value) if ok else value
        if not ok:
            what = "true or false" if "bool" in kind else "a whole number >= 1" if "int" in kind else ">= 0"
            raise spec.error("run", name, f"{name} ({what})", _shown(value))
        given[name] = value
    return RunOptions(**given)


def _path(spec: SweepSpec, base: Path, key: str, value: object) -> Path:
    if not isinstance(value, str) or not value:
        raise spec.error("", key, f"{key}: a file name in quotes", _shown(value))
    path = Path(value).expanduser()
    path = path if path.is_absolute() else base / path
    if not path.is_file():
        raise spec.error("", key, f"{key}: an existing file", value)
    return path.resolve()


def parse_sweep_text(text: str, filename: str | Path = "<sweep>") -> SweepSpec:
    """Parse the text of a sweep file; relative paths are taken from the file's folder.

    Raises
    ------
    SweepSpecError
        A TOML syntax error, an unknown table or key, a value of the wrong kind, a missing
        case file, ``[zip]`` lists of different lengths (parameter names are checked
        against the cases by `pysph_driver.sweep.params.expand_runs`).
    """
    filename = str(filename)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        where = re.search(r"\(at line (\d+)", str(exc))
        why = str(exc).split(" (at ")[0]
        raise SweepSpecError(filename, int(where.group(1)) if where else 0, "TOML", why) from None
    spec = SweepSpec(cases=(), path=filename, lines=key_lines(text))
    base = Path(filename).parent
    for key, value in data.items():
        if key not in _TOP:
            raise spec.error("", key, f"a sweep key ({', '.join(_TOP)})", key)
        if key in _TABLES and not isinstance(value, dict):
            raise spec.error("", key, f"[{key}] as a table", _shown(value))
    if ("case" in data) == ("cases" in data):
        raise SweepSpecError(filename, 1, 'exactly one of case = "FILE" or cases = [...]', "neither or both")
    names = [data["case"]] if "case" in data else data["cases"]
    key = "case" if "case" in data else "cases"
    if not isinstance(names, list) or not names:
        raise spec.error("", key, "cases = a non-empty list of file names", _shown(names))
    cases = tuple(_path(spec, base, key, n) for n in names)
    gauges = _path(spec, base, "gauges", data["gauges"]) if "gauges" in data else None
    fixed = {k: _number(spec, "set", k, v) for k, v in _flatten(data.get("set", {})).items()}
    zipped = {k: _values(spec, "zip", k, v) for k, v in _flatten(data.get("zip", {})).items()}
    grid = {k: _values(spec, "grid", k, v) for k, v in _flatten(data.get("grid", {})).items()}
    lengths = {len(v) for v in zipped.values()}
    if len(lengths) > 1:
        first = next(iter(zipped))
        bad = next(k for k, v in zipped.items() if len(v) != len(zipped[first]))
        raise spec.error("zip", bad, f"{len(zipped[first])} values, as for {first}", len(zipped[bad]))
    seen: dict[str, str] = {}
    for table, params in (("set", fixed), ("zip", zipped), ("grid", grid)):
        for name in params:
            if name in seen:
                raise spec.error(table, name, f"{name} in one table only (it is in [{seen[name]}])", name)
            seen[name] = table
    summary = _flatten(data.get("summary", {}))
    for name in summary:
        if name != "t_start":
            raise spec.error("summary", name, "a summary key (t_start)", name)
    t_start = _number(spec, "summary", "t_start", summary.get("t_start", 0.0))
    return SweepSpec(
        cases=cases,
        fixed=fixed,
        zipped=zipped,
        grid=grid,
        gauges=gauges,
        options=_options(spec, data.get("run", {})),
        t_start=float(t_start),
        cluster=dict(data.get("cluster", {})),
        path=filename,
        lines=spec.lines,
    )


def load_sweep(path: str | Path) -> SweepSpec:
    """Read and parse a sweep file (see the module docstring); `SweepSpecError` if it is bad."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise SweepSpecError(path, 0, "a readable sweep file", exc.strerror or str(exc)) from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise SweepSpecError(path, 0, "a UTF-8 text sweep file (TOML)", "binary data") from None
    return parse_sweep_text(text, path)
