"""Sweep parameters on the case model: names, values, and the runs they expand into.

A parameter name is a number-valued item of the typed case model
(`pysph_driver.casefile.model`), written as its path from `Case`, or a short form:

- ``numerics.<field>``, ``run.<field>``, ``geometry.<field>``, with ``[k]`` into a tuple:
  ``geometry.wavemakers[0].components[0].period``, ``geometry.fills[0].z_max``,
  ``geometry.fill_flat.z_max``;
- a bare field of `Numerics`, `RunControl` or the case's geometry: ``tmax``, ``out``,
  ``coef``, ``CFL_number``, ``h_SWL``, ``vlx``, ``beta_deg``, ...;
- ``dx``: the particle spacing, dx and dz together (dz keeps its ratio to dx);
  ``geometry.dx`` alone changes dx only;
- ``wavemaker.<field>``: the case's only wavemaker (``wavemaker.x_centre``) or its only
  frequency (``wavemaker.period``, ``wavemaker.amplitude``: the piston amplitude A, or the
  stroke of a flap, as in the case file; ``wavemaker.phase``); ``gate.<field>`` likewise.

An integer item takes an integer; a real one a number. Every run's case is rendered
(`casefile.render_case`), parsed back and validated (`validate_case`, the solver's
refusals, the size estimate) before any run starts, so a bad value is reported at the
sweep file's line of the parameter that made it bad.
"""

from __future__ import annotations

import itertools
import re
from dataclasses import dataclass, fields, is_dataclass, replace
from pathlib import Path

from ..casefile import Case, parse_case_file, parse_case_text, render_case, validate_case
from ..errors import CaseFileError, CaseTooLargeError
from .spec import SweepSpec, Value

__all__ = ["SweepRun", "apply_parameter", "expand_runs", "targets"]

Step = str | int
_PATH = re.compile(r"[A-Za-z_]\w*(\[\d+\])*(\.[A-Za-z_]\w*(\[\d+\])*)*")
_SECTIONS = ("numerics", "run", "geometry")
_SINGLE = {"wavemaker": "wavemakers", "gate": "gates"}


@dataclass(frozen=True)
class SweepRun:
    """One run of a sweep.

    Attributes
    ----------
    index, name
        Position in the sweep (from 0) and directory name (``0003-period2.42-dx0.01``).
    case_file
        The case file the run is made from.
    parameters
        Every parameter applied (``[set]``, ``[zip]`` and ``[grid]``), name -> value.
    case, text
        The case with the parameters applied, and its case-file text.
    """

    index: int
    name: str
    case_file: Path
    parameters: dict[str, Value]
    case: Case
    text: str


def _split(name: str) -> list[Step]:
    steps: list[Step] = []
    for part in name.split("."):
        head, *indices = part.split("[")
        steps.append(head)
        steps.extend(int(i.rstrip("]")) for i in indices)
    return steps


def _names(obj: object) -> list[str]:
    return [f.name for f in fields(obj) if f.name not in ("line", "path", "lines")]  # type: ignore[arg-type]


def _numeric(obj: object, name: str) -> bool:
    value = getattr(obj, name, None)
    return isinstance(value, int | float) and not isinstance(value, bool)


def _numeric_field(item: object, name: str) -> bool:
    components: tuple = getattr(item, "components", ())
    return _numeric(item, name) or bool(components) and _numeric(components[0], name)


def _short(case: Case, name: str) -> list[list[Step]]:
    """The full paths of a short name, or ``[]`` when it is not one."""
    if name == "dx":
        return [["geometry", "dx"], ["geometry", "dz"]] if _numeric(case.geometry, "dx") else []
    if "." not in name and "[" not in name:
        for section in _SECTIONS:
            if name in _names(getattr(case, section)):
                return [[section, name]]
        return []
    head, _, rest = name.partition(".")
    if head not in _SINGLE or "." in rest or "[" in rest:
        return []
    items: tuple = getattr(case.geometry, _SINGLE[head], ())
    if len(items) != 1:
        raise LookupError(
            f"a case with one {head} for {name} (this one has {len(items)}; give its full path)"
        )
    if rest in _names(items[0]):
        return [["geometry", _SINGLE[head], 0, rest]]
    components: tuple = getattr(items[0], "components", ())
    if components and rest in _names(components[0]):
        if len(components) != 1:
            raise LookupError(
                f"one wave frequency for {name} ({len(components)} here: "
                f"geometry.wavemakers[0].components[k].{rest})"
            )
        return [["geometry", _SINGLE[head], 0, "components", 0, rest]]
    known = _names(items[0]) + (_names(components[0]) if components else [])
    raise LookupError(f"a field of the {head} ({', '.join(n for n in known if _numeric_field(items[0], n))})")


def _walk(case: Case, steps: list[Step]) -> object:
    """The item at ``steps``; `LookupError` saying what exists where the path goes wrong."""
    obj: object = case
    for k, step in enumerate(steps):
        where = ".".join(str(s) for s in steps[:k]) or "the case"
        if isinstance(step, int):
            if not isinstance(obj, tuple) or step >= len(obj):
                size = len(obj) if isinstance(obj, tuple) else 0
                raise LookupError(f"an index below {size} after {where}")
            obj = obj[step]
        else:
            if not is_dataclass(obj) or step not in _names(obj):
                inside = ", ".join(_names(obj)) if is_dataclass(obj) else "nothing"
                raise LookupError(f"an item of {where} ({inside})")
            obj = getattr(obj, step)
    return obj


def targets(case: Case, name: str) -> list[list[Step]]:
    """The model paths that parameter ``name`` sets in ``case``.

    Raises
    ------
    LookupError
        With what was expected instead: the name is not a path of the model, not a
        number-valued item, or a short name that is ambiguous in this case.
    """
    if not _PATH.fullmatch(name):
        raise LookupError("a parameter name (section.field, field[k].field, ...)")
    paths = _short(case, name)
    if not paths:
        steps = _split(name)
        if steps[0] not in _SECTIONS:
            raise LookupError(
                "a case item: numerics.*, run.*, geometry.*, a field of these, dx, wavemaker.* or gate.*"
            )
        paths = [steps]
    for steps in paths:
        value = _walk(case, steps)
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise LookupError(f"a number-valued case item ({name} is {type(value).__name__})")
    return paths


def _set(obj: object, steps: list[Step], value: Value) -> object:
    if not steps:
        return value
    head, rest = steps[0], steps[1:]
    if isinstance(head, int):
        items = list(obj)  # type: ignore[call-overload]
        items[head] = _set(items[head], rest, value)
        return tuple(items)
    return replace(obj, **{head: _set(getattr(obj, head), rest, value)})  # type: ignore[type-var]


def apply_parameter(case: Case, name: str, value: Value) -> Case:
    """``case`` with parameter ``name`` set to ``value`` (see the module docstring).

    Raises
    ------
    LookupError
        See `targets`; also an integer item given a real value.
    """
    paths = targets(case, name)
    ratio = None
    if name == "dx":
        ratio = case.dz / case.dx if case.dx else 1.0
    for steps in paths:
        old = _walk(case, steps)
        if isinstance(old, int) and not isinstance(value, int):
            raise LookupError(f"a whole number for {name}", _fmt(value))
        new: Value = float(value) if isinstance(old, float) else value
        if ratio is not None and steps[-1] == "dz" and ratio != 1.0:
            new = float(value) * ratio
        case = _set(case, steps, new)  # type: ignore[assignment]
    return case


def _fmt(value: Value) -> str:
    return str(value) if isinstance(value, int) else repr(float(value))


def _label(name: str) -> str:
    leaf = re.sub(r"\[\d+\]", "", name).rsplit(".", 1)[-1]
    return re.sub(r"[^A-Za-z0-9_]", "", leaf)


def _run_name(index: int, case_file: Path, several: bool, swept: dict[str, Value]) -> str:
    parts = [f"{index:04d}"] + ([case_file.stem] if several else [])
    parts += [f"{_label(n)}{_fmt(v)}" for n, v in swept.items()]
    name = re.sub(r"[^A-Za-z0-9_.+-]", "_", "-".join(parts))
    return name[:100]


def _check(spec: SweepSpec, run_name: str, case: Case) -> None:
    """Render, parse back and validate ``case``; a `CaseFileError` from the first problem."""
    from ..check.estimate import check_size
    from ..check.support import check_case_supported

    checked = parse_case_text(render_case(case), case.path)
    validate_case(checked)
    check_case_supported(checked)
    max_p = spec.options.max_particles
    check_size(checked) if max_p is None else check_size(checked, max_p, None)


def _build(spec: SweepSpec, run_name: str, base: Case, applied: list[tuple[str, str, Value]]) -> Case:
    case = base
    for table, name, value in applied:
        try:
            case = apply_parameter(case, name, value)
        except LookupError as exc:
            raise spec.error(table, name, exc.args[0], exc.args[-1] if len(exc.args) > 1 else name) from None
    try:
        _check(spec, run_name, case)
    except (CaseFileError, CaseTooLargeError) as exc:
        table, name = _blame(spec, run_name, base, applied)
        where = f"run {run_name} of {Path(base.path).name}"
        if isinstance(exc, CaseFileError):
            raise spec.error(table, name, f"{exc.expected} ({where})", exc.found) from None
        raise CaseTooLargeError(f"{spec.path}:{spec.line_of(table, name)}: {where}: {exc}") from None
    return case


def _blame(
    spec: SweepSpec, run_name: str, base: Case, applied: list[tuple[str, str, Value]]
) -> tuple[str, str]:
    """The parameter after which the case first fails (the last one if none alone does)."""
    case = base
    for table, name, value in applied:
        case = apply_parameter(case, name, value)
        try:
            _check(spec, run_name, case)
        except (CaseFileError, CaseTooLargeError):
            return table, name
    return applied[-1][:2] if applied else ("", "case")


def _overlaps(spec: SweepSpec, case: Case, names: list[tuple[str, str]]) -> None:
    seen: dict[tuple[Step, ...], str] = {}
    for table, name in names:
        try:
            paths = targets(case, name)
        except LookupError as exc:
            raise spec.error(table, name, exc.args[0], name) from None
        for steps in paths:
            if tuple(steps) in seen:
                raise spec.error(table, name, f"an item not set by {seen[tuple(steps)]} too", name)
            seen[tuple(steps)] = name


def expand_runs(spec: SweepSpec) -> list[SweepRun]:
    """Every run of ``spec``: cases x ``[zip]`` rows x ``[grid]`` product, each validated.

    Raises
    ------
    SweepSpecError
        At the line of the parameter that does not fit (unknown name, wrong type, a value
        the case file or the solver refuses), naming the run.
    CaseFileError
        A case file itself is bad (its own ``file:line``).
    """
    tables = [("set", n) for n in spec.fixed] + [("zip", n) for n in spec.zipped]
    tables += [("grid", n) for n in spec.grid]
    rows = list(zip(*spec.zipped.values(), strict=True)) if spec.zipped else [()]
    runs: list[SweepRun] = []
    for case_file in spec.cases:
        base = parse_case_file(case_file)
        validate_case(base)
        _overlaps(spec, base, tables)
        for row in rows:
            for combo in itertools.product(*spec.grid.values()):
                swept = dict(zip(spec.zipped, row, strict=True)) | dict(zip(spec.grid, combo, strict=True))
                applied = [("set", n, v) for n, v in spec.fixed.items()]
                applied += [("zip" if n in spec.zipped else "grid", n, v) for n, v in swept.items()]
                name = _run_name(len(runs), case_file, len(spec.cases) > 1, swept)
                case = _build(spec, name, base, applied)
                parameters = {n: v for _, n, v in applied}
                runs.append(SweepRun(len(runs), name, case_file, parameters, case, render_case(case)))
    return runs
