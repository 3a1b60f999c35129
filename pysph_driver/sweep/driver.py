"""Running a sweep: expand and validate, write the inputs, submit the runs, record, summarise.

The parent process is the only writer of ``sweep.json``, ``sweep.log`` and the summary;
each run writes only its own run directory. A run's ``run.json`` saying
``completed: true`` is what makes it done (also for a run that finished after its
parent died), so a resumed sweep skips exactly those; failed runs are retried only when
asked (``retry_failed``, from the start), pending ones always, and interrupted or killed
ones always, from their checkpoint where they have one (`runner.resume_run`: bit-identical).
"""

from __future__ import annotations

import sys
from concurrent.futures import Future, as_completed
from dataclasses import dataclass, replace
from pathlib import Path

from ..errors import Interrupted
from ..run.checkpoint import CHECKPOINT
from ..run.rundir import Manifest
from ..run.runlog import RunLog
from .backends import Backend, available_cores, open_executor
from .execute import RunRecord, RunTask, execute_run
from .local import LocalPool, WorkerDied
from .params import expand_runs
from .spec import SweepSpec, load_sweep
from .state import RunState, SweepState, create_sweep, read_sweep
from .summary import write_summary

__all__ = ["SweepResult", "resume_sweep", "run_sweep"]

SWEEP_LOG = "sweep.log"


@dataclass
class SweepResult:
    """What a sweep did: its directory, the state of every run, the summary files."""

    directory: Path
    runs: list[RunState]
    summary_csv: Path
    summary_nc: Path
    ran: int
    """Runs executed by this call (the others were done before, or failed and not retried)."""

    @property
    def failed(self) -> list[RunState]:
        """The runs that did not complete."""
        return [r for r in self.runs if r.status != "completed"]

    def describe(self) -> str:
        """A few human-readable lines."""
        done = len(self.runs) - len(self.failed)
        lines = [
            f"sweep directory: {self.directory}",
            f"runs           : {len(self.runs)}, {done} completed, {len(self.failed)} not "
            f"({self.ran} run now)",
            f"summary        : {self.summary_csv}, {self.summary_nc}",
        ]
        lines += [f"  {r.name}: {r.status} (exit {r.exit_code}): {r.error}" for r in self.failed]
        return "\n".join(lines)


class _Progress:
    """A tqdm bar over runs on a terminal, else one line per finished run (``enabled=None``)."""

    def __init__(self, total: int, enabled: bool | None) -> None:
        self.enabled = enabled is not False
        self._bar = None
        if self.enabled and sys.stderr.isatty():
            from tqdm import tqdm

            self._bar = tqdm(total=total, unit="run", file=sys.stderr)
        self.total, self.done, self.failed = total, 0, 0

    def update(self, record: RunRecord) -> None:
        self.done += 1
        self.failed += record.status != "completed"
        if self._bar is not None:
            self._bar.set_postfix_str(f"{self.failed} failed", refresh=False)
            self._bar.update(1)
        elif self.enabled:
            print(
                f"sweep: {self.done}/{self.total} runs ({self.failed} failed): {_line(record)}",
                file=sys.stderr,
            )

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()


def _line(record: RunRecord) -> str:
    what = f"{record.status} in {record.wall_time_s:.1f} s"
    return f"{record.name} {what}" + (f": {record.error}" if record.error else "")


def _threads(state: SweepState, backend: Backend, runs: int) -> int:
    given = state.options.get("threads")
    if given:
        return int(given)
    if backend.kind != "local":
        return 1
    workers = backend.workers or min(runs, available_cores())
    return max(1, available_cores() // max(workers, 1))


def _task(state: SweepState, run: RunState, threads: int) -> RunTask:
    directory = state.directory.resolve()
    return RunTask(
        index=run.index,
        name=run.name,
        case_file=str(directory / run.input),
        run_dir=str(directory / run.name),
        threads=threads,
        overwrite=(directory / run.name).exists(),
        resume=run.status in ("interrupted", "running") and (directory / run.name / CHECKPOINT).is_file(),
        options={k: v for k, v in state.options.items() if k != "threads"},
        gauges=str(directory / run.gauges) if run.gauges else None,
    )


def _record(run: RunState, record: RunRecord) -> None:
    run.status, run.exit_code, run.error = record.status, record.exit_code, record.error
    run.wall_time_s, run.host, run.warnings = record.wall_time_s, record.host, record.warnings


def _lost(run: RunState, exc: BaseException) -> RunRecord:
    """The record of a run whose process died (killed, out of memory, a crash) or was lost."""
    if isinstance(exc, WorkerDied):
        return RunRecord(run.index, run.name, "failed", exit_code=exc.exit_code, error=str(exc)[:400])
    why = f"the worker ended ({type(exc).__name__}: {exc})"  # e.g. Dask's KilledWorker
    return RunRecord(run.index, run.name, "failed", exit_code=143, error=why[:400])


def _execute(state: SweepState, todo: list[RunState], backend: Backend, progress: bool | None) -> None:
    threads = _threads(state, backend, len(todo))
    Manifest(state.directory).add([SWEEP_LOG])
    with RunLog(state.directory / SWEEP_LOG) as log:
        log.line(
            f"sweep: {len(todo)} of {len(state.runs)} runs, {threads} thread(s) each, backend {backend.kind}"
        )
        bar = _Progress(len(todo), progress)
        interrupted: str | None = None  # the signal that stopped the sweep
        futures: dict[Future[RunRecord], RunState] = {}
        try:
            with open_executor(backend, len(todo), threads) as executor:
                for run in todo:
                    task = _task(state, run, threads)  # from the status before this attempt
                    run.status, run.attempts = "running", run.attempts + 1
                    futures[executor.submit(execute_run, task)] = run
                state.write()
                try:
                    for future in as_completed(futures):
                        _collect(state, futures[future], future, log, bar)
                except (KeyboardInterrupt, Interrupted) as exc:
                    interrupted = exc.signal_name if isinstance(exc, Interrupted) else "SIGINT"
                    for future, run in futures.items():
                        if future.cancel():  # not started: as before
                            run.status, run.attempts = "pending", run.attempts - 1
                    if isinstance(executor, LocalPool):
                        executor.interrupt()  # each run stops after its step, with its final state
                    log.line("sweep: interrupted; the runs not finished are rerun by --resume")
            for future, run in futures.items():  # the runs that stopped at the interruption
                if interrupted and run.status == "running" and future.done() and not future.cancelled():
                    _collect(state, run, future, log, bar, interrupted=True)
        finally:
            bar.close()
            for run in todo:
                if run.status == "running":  # not finished when the executor went away
                    run.status = "interrupted"
            state.write()
        if interrupted:
            raise Interrupted(interrupted)


def _collect(
    state: SweepState,
    run: RunState,
    future: Future[RunRecord],
    log: RunLog,
    bar: _Progress,
    interrupted: bool = False,
) -> None:
    try:
        record = future.result()
    except Exception as exc:  # a run's process that died (killed, out of memory, a crash)
        record = _lost(run, exc)
        if interrupted:  # e.g. stopped while it was starting: rerun by --resume
            record.status = "interrupted"
    _record(run, record)
    state.write()
    log.line(_line(record))
    bar.update(record)


def _select(state: SweepState, retry_failed: bool) -> list[RunState]:
    todo = []
    for run in state.runs:
        if state.run_json(run).get("completed") is True:
            if run.status != "completed":
                run.status, run.exit_code, run.error = "completed", 0, ""
            continue
        if run.status == "failed" and not retry_failed:
            continue
        todo.append(run)
    return todo


def _execute_summarised(
    state: SweepState, todo: list[RunState], backend: Backend, progress: bool | None
) -> None:
    """`_execute`, and the summary of what was done also when it is interrupted."""
    try:
        _execute(state, todo, backend, progress)
    except Interrupted:
        write_summary(state)
        raise


def _finish(state: SweepState, ran: int) -> SweepResult:
    csv_path, nc_path = write_summary(state)
    return SweepResult(state.directory, state.runs, csv_path, nc_path, ran)


def _with_cluster(backend: Backend, state: SweepState) -> Backend:
    """``backend`` with the ``[cluster]`` table of the sweep (for ``slurm`` and ``pbs``)."""
    if backend.kind not in ("slurm", "pbs") or backend.cluster:
        return backend
    return replace(backend, cluster=state.cluster, spec_path=state.spec, cluster_line=state.cluster_line)


def run_sweep(
    spec: SweepSpec | str | Path,
    directory: str | Path,
    *,
    backend: Backend | None = None,
    progress: bool | None = None,
) -> SweepResult:
    """Run every run of a sweep into a new directory, then write its summary.

    Parameters
    ----------
    spec
        A `SweepSpec` or the path of a sweep file (TOML, `pysph_driver.sweep.spec`).
    directory
        The sweep directory: missing or empty (see `pysph_driver.sweep.state`).
    backend
        Where the runs execute (`Backend`; default a local process pool over the cores).
    progress
        ``None``: a bar over runs on a terminal, else a line per run; ``False``: nothing.

    Returns
    -------
    SweepResult
        Failed runs are recorded in it (and in ``sweep.json`` and the summary), not raised.

    Raises
    ------
    SweepSpecError, CaseFileError
        Before anything is written: a parameter or a value that does not fit a case.
    RunDirectoryError
        ``directory`` is refused.
    Interrupted
        Ctrl-C or SIGTERM: the runs in progress stop cleanly and are marked
        ``interrupted`` (`resume_sweep` reruns them).
    """
    spec = spec if isinstance(spec, SweepSpec) else load_sweep(spec)
    runs = expand_runs(spec)
    state = create_sweep(directory, spec, runs)
    backend = backend or Backend()
    _execute_summarised(state, list(state.runs), _with_cluster(backend, state), progress)
    return _finish(state, len(state.runs))


def resume_sweep(
    directory: str | Path,
    *,
    backend: Backend | None = None,
    retry_failed: bool = False,
    progress: bool | None = None,
    threads: int | None = None,
) -> SweepResult:
    """Continue a half-finished sweep: the runs not completed (failed ones with ``retry_failed``).

    A run is rerun from its inputs in ``inputs/NAME`` into its own directory, whose
    earlier files are replaced as by ``run --overwrite`` (only files sphdrive wrote).
    ``threads`` overrides the OpenMP threads per run of the sweep file.
    """
    state = read_sweep(directory)
    if threads is not None:
        state.options["threads"] = threads
    todo = _select(state, retry_failed)
    if todo:
        _execute_summarised(state, todo, _with_cluster(backend or Backend(), state), progress)
    else:
        state.write()
    return _finish(state, len(todo))
