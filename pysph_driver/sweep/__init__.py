"""Sweeps: many runs of one case (parameter ranges) or of several case files.

Public API
----------
load_sweep(path) -> SweepSpec            the sweep file (TOML, `spec`)
expand_runs(spec) -> list[SweepRun]      every run, validated against its case (`params`)
run_sweep(spec, directory, backend=...) -> SweepResult
resume_sweep(directory, retry_failed=False) -> SweepResult
Backend(kind="local" | "dask" | "slurm" | "pbs", workers=..., scheduler=...)   (`backends`)

A sweep directory holds ``sweep.json`` (its state), ``inputs/NAME/`` and one run
directory ``NAME/`` per run, and ``summary.csv`` / ``summary.nc`` (`summary`).
"""

from __future__ import annotations

from .backends import Backend
from .driver import SweepResult, resume_sweep, run_sweep
from .params import SweepRun, expand_runs
from .spec import RunOptions, SweepSpec, SweepSpecError, load_sweep, parse_sweep_text
from .summary import gauge_statistics

__all__ = [
    "Backend",
    "RunOptions",
    "SweepResult",
    "SweepRun",
    "SweepSpec",
    "SweepSpecError",
    "expand_runs",
    "gauge_statistics",
    "load_sweep",
    "parse_sweep_text",
    "resume_sweep",
    "run_sweep",
]
