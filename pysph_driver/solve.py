"""The output loop of a run: the solver advances in Fortran, Python writes the files.

The output timing follows SPHysics (``sphysics_reference.md`` §1.3, §5.1):
there is no PART file at t = 0 (IPART plays that role); PART_k is written at
the end of the first step that *starts* at or after ``trec_ini + k*out``; DT
gets one line per PART file and one for EPART; RESTART is rewritten after
every PART; VORT_k follows PART_k when ``i_vort = 1``. ENERGY gets a row at
t = 0 and then, as in SPHysics, at the end of the first step that starts more
than ``out`` after the previous row (a clock of its own, not aligned with PART).
DETPART_k (§5.6, `DetailClock`) follows the step that *ends* in [t_sta_det,
t_end_det] at least dtrec_det after the previous one (or the start), after
that step's PART, filter and ENERGY; it adds a DT row but leaves RESTART alone.
The density filter of a step runs after that step's outputs. Every file is
written atomically, so an interrupted or failed run leaves valid outputs;
gauge NetCDF files are appended and synced per record. The files of an output
are written by one background thread from copies taken at the output step,
while the kernel (which releases the GIL) computes the next interval; a run
ends, normally or not, only after every submitted file is written.

The time loop runs in a kernel thread of its own, so that the main thread
stays free for signals: SIGINT and SIGTERM ask the kernel to stop before its
next step (`Solver.request_stop`), the state at the stop time is written as
at the end of a run (EPART and its DT row; RESTART names the last PART file, as in
SPHysics; the exact stop state is in the checkpoint), the NetCDF files are closed,
``run.json`` says ``"status": "interrupted"`` with the reason, and
`Interrupted` is raised (exit 130 or 143 in the CLI). A second signal leaves
at once. ``run.json`` is written when the run starts and after every output
(``"status": "running"``), so that even after SIGKILL it says how far the run
got; every other file is written atomically or synced per record.
"""

from __future__ import annotations

import json
import signal
import threading
import time as _time
from collections.abc import Callable, Iterator
from concurrent.futures import Future, ThreadPoolExecutor
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING, TypeVar

import numpy as np

from . import __version__
from .checkpoint import CHECKPOINT, Checkpoint, LoopState, write_checkpoint
from .detail import DetailClock
from .errors import Interrupted, RunDirectoryError
from .legacy._common import atomic_write_text
from .legacy.bodies_out import format_history_rows, write_body_history, write_floating_bodies_restart
from .legacy.indat import Indat
from .legacy.normals import Normals
from .legacy.particles_io import write_particle_file
from .legacy.text_outputs import DtLog, EnergyLog, Restart, write_dt, write_energy, write_restart, write_vort
from .legacy_restart import LegacyRestart
from .library import Solver, SolverConfig, get_num_threads, set_num_threads
from .motion import GateMotion, PaddleMotion, WedgeMotion
from .particles import ParticleSet
from .progress import Progress
from .rundir import Manifest

if TYPE_CHECKING:
    from .netcdf_out import GaugeRecorder

_T = TypeVar("_T")

BODIES_RESTART = "Floating_Bodies.RESTART"
BODY_HISTORY = "MovingBodyHistory.out"


@dataclass
class RunSummary:
    """What a run did; also written to ``run.json`` in the run directory."""

    run_dir: str
    np: int
    nb: int
    n_fluid: int
    threads: int
    tmax: float
    sim_time: float = 0.0
    steps: int = 0
    n_part_files: int = 0
    particles_lost: int = 0
    wall_time_s: float = 0.0
    particle_steps_per_s: float = 0.0
    wall_s_per_sim_s: float = 0.0
    kernel_time_s: float = 0.0
    python_share: float = 0.0
    version: str = __version__
    resumed_from: float | None = None  # the checkpoint time [s] of a resumed run
    status: str = "running"  # running | completed | interrupted | failed
    completed: bool = False
    error: str = ""
    last_output: str = ""
    last_output_time: float = 0.0
    files: list[str] = field(default_factory=list)

    def write(self, path: Path) -> None:
        """Write the summary as JSON, atomically."""
        write_summary(path, asdict(self))

    def describe(self) -> str:
        """A few human-readable lines."""
        return (
            f"run directory : {self.run_dir}\n"
            f"particles     : {self.np} ({self.nb} boundary, {self.n_fluid} fluid), "
            f"{self.threads} thread(s)\n"
            f"simulated     : {self.sim_time:.4f} s in {self.steps} steps, {self.n_part_files} PART files\n"
            f"wall time     : {self.wall_time_s:.2f} s "
            f"({self.particle_steps_per_s / 1e6:.3f} M particle-steps/s, "
            f"{self.wall_s_per_sim_s:.1f} s per simulated s; "
            f"{100 * self.python_share:.1f} % outside the kernel)\n"
            f"particles lost: {self.particles_lost}"
        )


def write_summary(path: Path, data: dict) -> None:
    """Write a `RunSummary` (as a dict) to ``path`` as JSON, atomically."""
    atomic_write_text(path, json.dumps(data, indent=2) + "\n")


class KernelThread:
    """The one thread in which a run's time loop executes.

    OpenMP's thread count is a per-thread setting, so it is set in this thread
    before the first call. The main thread waits for each call in a way that
    lets Python's signal handlers run meanwhile.
    """

    def __init__(self, threads: int) -> None:
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="sphdrive-kernel")
        self.call(set_num_threads, threads)

    def call(self, func: Callable[..., _T], *args: object) -> _T:
        """``func(*args)`` in the kernel thread; its result or its exception."""
        return self._pool.submit(func, *args).result()

    def close(self) -> None:
        """Stop the thread (after the call in progress, if any)."""
        self._pool.shutdown(wait=True)


class StopSignals:
    """SIGINT and SIGTERM, while installed, ask the solver to stop before its next step.

    ``signal_name`` is set by the first signal; a second one raises
    `KeyboardInterrupt` at once. Outside the main thread nothing is installed
    (Python delivers signals to the main thread only).
    """

    def __init__(self, request_stop: Callable[[], None]) -> None:
        self.signal_name: str | None = None
        self._request_stop = request_stop

    def _handle(self, signum: int, frame: object) -> None:
        if self.signal_name is not None:
            raise KeyboardInterrupt
        self.signal_name = signal.Signals(signum).name
        self._request_stop()

    @contextmanager
    def installed(self) -> Iterator[StopSignals]:
        """Install the handlers for the duration of the ``with`` block, then restore the old ones."""
        if threading.current_thread() is not threading.main_thread():
            yield self
            return
        old = {sig: signal.signal(sig, self._handle) for sig in (signal.SIGINT, signal.SIGTERM)}
        try:
            yield self
        finally:
            for sig, handler in old.items():
                signal.signal(sig, handler)

class OutputWriter:
    """One background thread that writes the output files in submission order.

    The kernel releases the GIL while it advances, so the files of one output
    are written while the next interval is computed. At most one task waits: a
    submit first waits for the previous task, and re-raises its error here.
    """

    def __init__(self) -> None:
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="sphdrive-output")
        self._pending: Future[object] | None = None

    def submit(self, task: Callable[[], object]) -> None:
        """Write ``task``'s files after those submitted before."""
        self.wait()
        self._pending = self._pool.submit(task)

    def wait(self) -> None:
        """Block until everything submitted is written; re-raise a writing error."""
        pending, self._pending = self._pending, None
        if pending is not None:
            pending.result()

    def close(self) -> None:
        """Finish the submitted writes and stop the thread."""
        try:
            self.wait()
        finally:
            self._pool.shutdown(wait=True)


@dataclass
class RunSetup:
    """Everything the solver needs besides INDAT and IPART (all optional)."""

    normals: Normals | None = None
    paddle: PaddleMotion | None = None
    gate: GateMotion | None = None
    gauge_recorder: GaugeRecorder | None = None
    config_overrides: dict = field(default_factory=dict)
    gauge_file: str | None = None  # name of the gauge CSV in the run directory (for --resume)
    still_water_level: float | None = None
    bodies: object | None = None  # FloatingBodies (Floating_Bodies.txt); RESTART/history files if set
    wedge: WedgeMotion | None = None


def solve(
    indat: Indat,
    particles: ParticleSet,
    run_dir: Path,
    setup: RunSetup | None = None,
    *,
    tmax: float | None = None,
    threads: int | None = None,
    progress: bool | None = None,
    resume: Checkpoint | None = None,
    legacy: LegacyRestart | None = None,
) -> RunSummary:
    """Run the solver and write PART/EPART/DT/ENERGY/RESTART (and VORT) into ``run_dir``.

    Parameters
    ----------
    indat
        Solver parameters in INDAT form.
    particles
        Initial particles (IPART).
    run_dir
        Existing directory for the outputs.
    setup
        Normals, prescribed motion, in-situ gauges, config overrides.
    tmax
        Simulated end time [s]; defaults to ``indat.tmax``.
    threads
        OpenMP threads; default: the OpenMP default (``OMP_NUM_THREADS``).
    progress
        Progress bar on a terminal, plain lines otherwise; ``False`` for silence.
    resume
        Continue from this checkpoint of an earlier run of the same inputs (written to
        ``sphdrive-checkpoint.npz`` after every PART file and at the end or stop): the
        run goes on bit-identically to the uninterrupted one, appending to its files.
    legacy
        An SPHysics restart (``i_restartRun`` 1 or 3, `pysph_driver.legacy_restart`):
        ``particles`` are then the restart particles, the clock comes from RESTART.

    Returns
    -------
    RunSummary
        Also written to ``run.json``, including when the run fails (``error``); ``run.json``
        is also written at the start and after every output, with ``"status": "running"``.

    Raises
    ------
    Interrupted
        SIGINT or SIGTERM stopped the run; the state at the stop time was written
        (EPART and its DT row, and the checkpoint that ``--resume`` continues from) and
        ``run.json`` says ``"status": "interrupted"``.
    NumericalInstability
        The run blew up; the outputs written so far are valid.
    """
    setup = setup or RunSetup()
    run_dir = Path(run_dir)
    if threads is not None:
        set_num_threads(threads)
    tmax = indat.tmax if tmax is None else float(tmax)
    config = SolverConfig.from_indat(indat, **setup.config_overrides)
    solver = Solver(config, particles, normals=setup.normals, paddle=setup.paddle, gate=setup.gate,
                    bodies=setup.bodies, wedge=setup.wedge)  # type: ignore[arg-type]
    loop = LoopState()
    if resume is not None:
        if resume.config != asdict(config):
            changed = sorted(k for k in resume.config if resume.config.get(k) != asdict(config).get(k))
            raise RunDirectoryError(f"{run_dir}: the inputs differ from those of the checkpoint "
                                    f"({', '.join(changed) or 'fields'}); it cannot be resumed")
        solver.restore(resume.real, resume.integer)
        loop = resume.loop
    elif legacy is not None:
        rec = legacy.record
        solver.set_restart_clock(rec.time, rec.itime, rec.dt)
        if setup.paddle is not None or setup.gate is not None or setup.wedge is not None:
            solver.place_boundaries_at(rec.time)
        loop = LoopState(ngrab=rec.ngrab, t_energy=rec.time, dt_rows=legacy.dt_rows)
    history = [loop.body_history]  # MovingBodyHistory.out so far
    summary = RunSummary(
        run_dir=str(run_dir), np=particles.np, nb=particles.nb, n_fluid=particles.n_fluid,
        threads=get_num_threads(), tmax=tmax, resumed_from=resume.time if resume is not None else None,
    )
    summary.files = list(loop.files)
    summary.n_part_files = loop.ngrab
    manifest = Manifest(run_dir)
    manifest.add(["run.json", "ENERGY", CHECKPOINT])
    summary.write(run_dir / "run.json")
    dt_rows: list[tuple[float, ...]] = [tuple(row) for row in loop.dt_rows]
    energy_rows: list[np.ndarray] = [np.asarray(row) for row in loop.energy_rows] or [solver.energy()]
    write_energy(run_dir / "ENERGY", EnergyLog(*np.array(energy_rows).T))
    if dt_rows:  # a resumed run: DT as at the checkpoint (a stop's EPART row is dropped)
        write_dt(run_dir / "DT", DtLog(*np.array(dt_rows).T))
    recorder = setup.gauge_recorder
    bar = Progress(tmax, enabled=progress)
    writer = OutputWriter()
    kernel_thread = KernelThread(summary.threads)
    stop = StopSignals(solver.request_stop)
    wall0 = _time.perf_counter()
    kernel = [0.0]  # wall time inside the Fortran time loop

    def timed_advance(t_end: float, max_steps: int = 2**31 - 1) -> int:
        t0 = _time.perf_counter()
        try:
            return kernel_thread.call(solver.advance, t_end, max_steps)
        finally:
            kernel[0] += _time.perf_counter() - t0

    def record(name: str, ngrab: int) -> None:
        # Copies of everything the files need are taken now (the kernel goes on
        # meanwhile); the files are written by the writer thread, in order.
        frame = solver.particles()
        time_now, itime, dt_next = solver.time, solver.itime, solver.dt
        state = solver.checkpoint()
        energy_now = [list(map(float, row)) for row in energy_rows]
        dt_before = [list(map(float, row)) for row in dt_rows]
        dt_rows.append((time_now, *solver.dt_record))
        dt_log = DtLog(*np.array(dt_rows).T)
        bodies = solver.body_state() if setup.bodies is not None else None
        history_before = history[0]
        if bodies is not None:
            history[0] += format_history_rows(time_now, bodies[:, :6])
        history_text = history[0]
        vort = None
        if indat.i_vort == 1 and name.startswith("PART_"):
            vort = solver.compute_vorticity()
        summary.files.append(name)
        summary.sim_time, summary.steps, summary.particles_lost = time_now, itime, solver.nlost
        summary.last_output, summary.last_output_time = name, time_now
        progress_record = asdict(summary)
        part = name.startswith("PART_")
        n_records = (recorder.n_records + 1 if part else recorder.n_records) if recorder is not None else 0
        # The loop state after this output (an EPART row is not carried into a resumed run).
        final = name == "EPART"  # its DT row and history rows are not carried into a resumed run
        after = LoopState(ngrab=ngrab, t_energy=t_energy, dt_rows=dt_before if final else
                          [list(map(float, r)) for r in dt_rows], energy_rows=energy_now,
                          files=[f for f in summary.files if f.startswith("PART_")], gauge_records=n_records,
                          body_history=history_before if final else history_text,
                          detail=[detail.t_last, detail.count, detail.last_step])
        checkpoint = Checkpoint(real=state[0], integer=state[1], loop=after, config=asdict(config),
                                time=time_now, itime=itime, tmax=tmax, gauge_file=setup.gauge_file,
                                still_water_level=setup.still_water_level)

        def write() -> None:
            vort_name = [f"VORT_{ngrab:04d}"] if vort is not None else []
            manifest.add([name, "DT"] + (["RESTART"] if part else []) + vort_name)
            write_particle_file(run_dir / name, frame)
            write_dt(run_dir / "DT", dt_log)
            if part:  # as in SPHysics, RESTART names the last PART file (never EPART)
                write_restart(run_dir / "RESTART", Restart(itime, time_now, ngrab, dt_next))
            if vort is not None:
                write_vort(run_dir / f"VORT_{ngrab:04d}", vort)
            if bodies is not None:  # §5.4: rewritten at every output, like the original
                manifest.add([BODIES_RESTART, BODY_HISTORY])
                write_floating_bodies_restart(run_dir / BODIES_RESTART, setup.bodies, bodies)  # type: ignore
                write_body_history(run_dir / BODY_HISTORY, history_text)
            if recorder is not None and part:
                recorder.record(time_now, frame)
            write_checkpoint(run_dir / CHECKPOINT, checkpoint)
            write_summary(run_dir / "run.json", progress_record)

        writer.submit(write)

    ngrab = loop.ngrab
    t_energy = loop.t_energy  # time of the last ENERGY row
    detail = DetailClock(indat.dtrec_det, indat.t_sta_det, indat.t_end_det, t_last=solver.time)
    if loop.detail:  # a resumed run: the detailed-recording clock as at the checkpoint
        detail.t_last, detail.count, detail.last_step = (loop.detail[0], int(loop.detail[1]),
                                                         int(loop.detail[2]))

    def record_detail() -> None:
        # DETPART comes after the step's PART, filter and ENERGY (§1.3 items 4-7).
        if detail.due(solver.time, solver.itime):
            solver.apply_pending_filter()
            record(detail.mark(solver.time, solver.itime), ngrab)

    try:
        with stop.installed():
            try:
                while solver.time < tmax:
                    t_part = indat.trec_ini + (ngrab + 1) * indat.out
                    t_energy_next = t_energy + indat.out
                    t_stop = min(t_part, np.nextafter(t_energy_next, np.inf), tmax)
                    t_detail = detail.target(solver.time)
                    if t_detail >= t_stop or solver.time >= t_stop:
                        timed_advance(t_stop)
                    elif t_detail > solver.time:
                        timed_advance(t_detail)  # to the step that ends at or after t_detail
                    else:
                        timed_advance(np.inf, 1)  # DETPART every step (dtrec_det below dt)
                    bar.update(solver.time, solver.itime)
                    record_detail()
                    if solver.time >= tmax or stop.signal_name:
                        break  # the last step started before the next output time: no output
                    # The step that starts at or after an output time is that output's step.
                    part_due = solver.time >= t_part
                    energy_due = solver.time > t_energy_next
                    if not (part_due or energy_due):
                        continue  # stopped for a DETPART only
                    if timed_advance(np.inf, 1) == 0:
                        break  # stopped before that step: the stop state is written below
                    if energy_due:  # first, so that a PART's checkpoint of this step holds the row
                        t_energy = solver.time
                        energy_rows.append(solver.energy())
                    if part_due:
                        ngrab += 1
                        record(f"PART_{ngrab:04d}", ngrab)
                        summary.n_part_files = ngrab
                    if energy_due:
                        energy_log = EnergyLog(*np.array(energy_rows).T)
                        writer.submit(partial(write_energy, run_dir / "ENERGY", energy_log))
                    record_detail()
                    bar.update(solver.time, solver.itime)
                record("EPART", ngrab)  # the end state, or the state at a stop
                writer.wait()
            finally:
                kernel_thread.close()
        if stop.signal_name:
            raise Interrupted(stop.signal_name, solver.time, solver.itime)
        summary.status, summary.completed = "completed", True
    except BaseException as exc:
        summary.error = str(exc) or type(exc).__name__
        summary.status = "interrupted" if isinstance(exc, Interrupted | KeyboardInterrupt) else "failed"
        raise
    finally:
        bar.close()
        try:
            writer.close()  # every file submitted so far is written, even after an error
        finally:
            if recorder is not None:
                recorder.close()
            summary.sim_time = solver.time
            summary.steps = solver.itime
            summary.particles_lost = solver.nlost
            summary.wall_time_s = _time.perf_counter() - wall0
            summary.kernel_time_s = kernel[0]
            steps0, time0 = (resume.itime, resume.time) if resume is not None else (0, 0.0)
            if summary.wall_time_s > 0:  # the rates of this session (after the checkpoint, if resumed)
                summary.particle_steps_per_s = solver.np * (solver.itime - steps0) / summary.wall_time_s
                summary.python_share = max(summary.wall_time_s - kernel[0], 0.0) / summary.wall_time_s
            if solver.time > time0:
                summary.wall_s_per_sim_s = summary.wall_time_s / (solver.time - time0)
            summary.write(run_dir / "run.json")
    return summary
