"""One run of a sweep, as a worker executes it: a picklable task in, a picklable record out.

`execute_run` never raises for a run that fails: the error is the record's, so that the
other runs go on (a process pool, a Dask worker). It is a module-level function of plain
dataclasses, so that every backend can ship it to another process.
"""

from __future__ import annotations

import os
import time
import warnings
from dataclasses import asdict, dataclass, field

__all__ = ["RunRecord", "RunTask", "execute_run", "worker_environment"]


@dataclass(frozen=True)
class RunTask:
    """What a worker needs to make one run (paths absolute, options as `RunOptions` fields)."""

    index: int
    name: str
    case_file: str
    run_dir: str
    threads: int
    overwrite: bool
    options: dict = field(default_factory=dict)
    gauges: str | None = None
    resume: bool = False
    """Continue the run from its checkpoint (an interrupted or killed run), bit-identically."""


@dataclass
class RunRecord:
    """How a run ended: ``status`` is ``completed``, ``failed`` or ``interrupted``.

    ``exit_code`` is the code `sphdrive run` would have exited with (0 for a completed
    run); ``error`` the one-line message; ``warnings`` the warnings the run issued.
    """

    index: int
    name: str
    status: str
    exit_code: int = 0
    error: str = ""
    wall_time_s: float = 0.0
    host: str = ""
    warnings: list[str] = field(default_factory=list)

    def as_dict(self) -> dict:
        """The record as JSON-ready data."""
        return asdict(self)


def worker_environment(threads: int) -> None:
    """Set a worker process's thread counts before the kernel is first loaded.

    ``OMP_NUM_THREADS`` is the OpenMP default of a run (`run_case` sets its threads
    explicitly as well); threaded BLAS stays at one thread, as in the CLI.
    """
    os.environ["OMP_NUM_THREADS"] = str(threads)
    os.environ["OPENBLAS_NUM_THREADS"] = "1"


def _run(task: RunTask) -> None:
    """The run of ``task``: continued from its checkpoint if asked and possible, else from the start."""
    from ..errors import InputPathError, RunDirectoryError
    from ..run.controls import DEFAULT_CHECKPOINT_INTERVAL, RunControls
    from ..run.runner import resume_run, run_case

    if task.resume:
        try:
            resume_run(task.run_dir, threads=task.threads, progress=False)
            return
        except (InputPathError, RunDirectoryError):  # no usable checkpoint: the run starts again
            pass
    o = task.options
    interval = o.get("checkpoint_interval")
    controls = RunControls(
        out=o.get("out"),
        part_files=o.get("part_files", True),
        gauge_interval=o.get("gauge_interval"),
        checkpoint_interval=DEFAULT_CHECKPOINT_INTERVAL if interval is None else interval,
        settle_time=o.get("settle", 0.0),
    )
    run_case(
        task.case_file,
        task.run_dir,
        threads=task.threads,
        overwrite=task.overwrite,
        gauges=task.gauges,
        still_water_level=o.get("still_water_level"),
        progress=False,
        max_particles=o.get("max_particles"),
        sphysics_compat=o.get("sphysics_compat", False),
        controls=controls,
    )


def execute_run(task: RunTask) -> RunRecord:
    """Run ``task`` with `pysph_driver.run.runner.run_case` (or `resume_run`); every failure
    becomes the record's."""
    import platform

    from ..errors import Interrupted, SphdriveError, printable

    record = RunRecord(task.index, task.name, "completed", host=platform.node())
    shown: list[str] = []
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("always")

        def show(message: Warning | str, *args: object, **kwargs: object) -> None:
            shown.append(printable(str(message), 300))

        warnings.showwarning = show
        try:
            _run(task)
        except Interrupted as exc:
            record.status, record.exit_code, record.error = "interrupted", exc.exit_code, str(exc)
        except SphdriveError as exc:
            record.status, record.exit_code = "failed", exc.exit_code
            record.error = printable(str(exc), 400)
        except OSError as exc:
            record.status, record.exit_code = "failed", 4
            record.error = printable(f"{exc.filename or ''}: {exc.strerror or exc}", 400)
        except Exception as exc:  # a bug: recorded as exit 70, the other runs go on
            record.status, record.exit_code = "failed", 70
            record.error = printable(f"internal error: {type(exc).__name__}: {exc}", 400)
    record.wall_time_s = time.perf_counter() - t0
    record.warnings = shown
    return record
