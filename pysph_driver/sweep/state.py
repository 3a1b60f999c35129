"""The sweep directory: its inputs, its runs and ``sweep.json``, the state that resume reads.

Layout (every folder with its own `rundir.Manifest`; sphdrive deletes only what a
manifest lists, and only through `rundir.prepare_output_dir` of one run directory)::

    SWEEPDIR/sweep.json       the runs, their parameters and how each ended (atomic)
    SWEEPDIR/sweep.toml       a copy of the sweep file
    SWEEPDIR/sweep.log        one stamped line per run started and ended
    SWEEPDIR/summary.csv, summary.nc
    SWEEPDIR/inputs/NAME/     the run's case file (rendered), gauge file, paddle table
    SWEEPDIR/NAME/            the run directory of `run_case`, with its run.json
"""

from __future__ import annotations

import json
import shutil
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path

from ..errors import InputPathError, RunDirectoryError
from ..legacy._common import atomic_write_text
from ..run.rundir import Manifest, prepare_output_dir
from .params import SweepRun
from .spec import SweepSpec

__all__ = ["INPUTS", "SWEEP_JSON", "RunState", "SweepState", "create_sweep", "read_sweep"]

SWEEP_JSON = "sweep.json"
INPUTS = "inputs"
_FORMAT = 1


@dataclass
class RunState:
    """One run in ``sweep.json``: ``status`` pending, running, completed, failed or interrupted."""

    index: int
    name: str
    case: str
    input: str
    gauges: str | None
    parameters: dict
    status: str = "pending"
    exit_code: int | None = None
    error: str = ""
    wall_time_s: float = 0.0
    host: str = ""
    attempts: int = 0
    warnings: list[str] = field(default_factory=list)


@dataclass
class SweepState:
    """``sweep.json``: the sweep's settings and its runs."""

    directory: Path
    spec: str
    options: dict
    t_start: float
    runs: list[RunState]
    cluster: dict = field(default_factory=dict)
    cluster_line: int = 0

    def write(self) -> None:
        """Rewrite ``sweep.json`` atomically (the parent process is its only writer)."""
        data = {
            "written_by": "sphdrive",
            "format": _FORMAT,
            "spec": self.spec,
            "options": self.options,
            "t_start": self.t_start,
            "cluster": self.cluster,
            "cluster_line": self.cluster_line,
            "runs": [asdict(r) for r in self.runs],
        }
        Manifest(self.directory).add([SWEEP_JSON])
        atomic_write_text(self.directory / SWEEP_JSON, json.dumps(data, indent=1) + "\n")

    def run_dir(self, run: RunState) -> Path:
        """The run directory of ``run``."""
        return self.directory / run.name

    def run_json(self, run: RunState) -> dict:
        """The run's ``run.json`` (empty if it has none or it cannot be read)."""
        try:
            data = json.loads((self.run_dir(run) / "run.json").read_text())
            return data if isinstance(data, dict) else {}
        except (OSError, ValueError):
            return {}


def read_sweep(directory: Path | str) -> SweepState:
    """The state of an existing sweep directory.

    Raises
    ------
    InputPathError
        ``directory`` is not a sweep directory, or its ``sweep.json`` is not sphdrive's.
    """
    directory = Path(directory)
    path = directory / SWEEP_JSON
    if not path.is_file():
        raise InputPathError(f"{directory} holds no {SWEEP_JSON}; expected a directory of `sphdrive sweep`")
    try:
        data = json.loads(path.read_text())
        if data.get("written_by") != "sphdrive" or data.get("format") != _FORMAT:
            raise ValueError("not a sweep.json of this sphdrive")
        names = {f.name for f in fields(RunState)}
        runs = [RunState(**{k: v for k, v in r.items() if k in names}) for r in data["runs"]]
        return SweepState(
            directory,
            str(data["spec"]),
            dict(data["options"]),
            float(data["t_start"]),
            runs,
            dict(data.get("cluster", {})),
            int(data.get("cluster_line", 0)),
        )
    except (ValueError, KeyError, TypeError, AttributeError) as exc:
        raise InputPathError(f"{path}: unreadable sweep state ({exc})") from None


def _copy(source: Path, target: Path, manifest: Manifest) -> None:
    tmp = target.with_name(f".{target.name}.copy.tmp")
    shutil.copyfile(source, tmp)
    tmp.replace(target)
    manifest.add([target.name])


def _companions(run: SweepRun) -> list[Path]:
    """Files the case reads beside itself: type-3 paddle tables, INI_POS_VEL."""
    base = run.case_file.parent
    names = [w.filename for w in getattr(run.case.geometry, "wavemakers", ()) if w.filename]
    names += [getattr(run.case.geometry, "filename", "")]
    return [base / n for n in names if n and not Path(n).is_absolute() and (base / n).is_file()]


def _write_inputs(directory: Path, run: SweepRun, gauges: Path | None) -> RunState:
    folder = directory / INPUTS / run.name
    folder.mkdir(parents=True, exist_ok=True)
    manifest = Manifest(folder)
    case_path = folder / f"{run.case_file.stem}.txt"
    manifest.add([case_path.name])
    atomic_write_text(case_path, run.text)
    for extra in _companions(run):
        _copy(extra, folder / extra.name, manifest)
    if gauges is None:
        candidate = run.case_file.with_name(run.case_file.stem + ".gauges.csv")
        gauges = candidate if candidate.is_file() else None
    copied = None
    if gauges is not None:
        target = folder / f"{run.case_file.stem}.gauges.csv"
        _copy(gauges, target, manifest)
        copied = str(target.relative_to(directory))
    return RunState(
        run.index, run.name, str(run.case_file), str(case_path.relative_to(directory)), copied, run.parameters
    )


def create_sweep(directory: Path | str, spec: SweepSpec, runs: list[SweepRun]) -> SweepState:
    """A new sweep directory with every run's inputs and ``sweep.json`` (all runs pending).

    Raises
    ------
    RunDirectoryError
        ``directory`` exists and is not empty (a sweep there: continue it with
        ``--resume``), or it cannot be written. Nothing is deleted.
    """
    directory = Path(directory)
    if (directory / SWEEP_JSON).is_file():
        raise RunDirectoryError(
            f"{directory} holds a sweep; continue it with `sphdrive sweep --resume {directory}` "
            "or choose a new directory"
        )
    protect = [*spec.cases, *([spec.gauges] if spec.gauges else [])]
    if spec.path != "<sweep>":
        protect.append(Path(spec.path))
    prepare_output_dir(directory, overwrite=False, protect=protect)
    manifest = Manifest(directory)
    if spec.path != "<sweep>" and Path(spec.path).is_file():
        _copy(Path(spec.path), directory / "sweep.toml", manifest)
    (directory / INPUTS).mkdir()
    states = [_write_inputs(directory, run, spec.gauges) for run in runs]
    options = {f.name: getattr(spec.options, f.name) for f in fields(spec.options)}
    source = spec.path if spec.path == "<sweep>" else str(Path(spec.path).resolve())
    state = SweepState(
        directory, source, options, spec.t_start, states, dict(spec.cluster), spec.line_of("cluster")
    )
    state.write()
    return state
