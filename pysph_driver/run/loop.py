"""The output loop of a run: the solver advances in Fortran, Python writes the files.

The output timing follows SPHysics (docs/spec/clocks.md §loop, docs/spec/formats.md §PART):
there is no PART file at t = 0 (IPART plays that role); PART_k is written at
the end of the first step that *starts* at or after ``trec_ini + k*out``; DT
gets one line per PART file and one for EPART; RESTART is rewritten after
every PART; VORT_k follows PART_k when ``i_vort = 1``. ``out`` may be
overridden, PART files left out (gauges only: no PART_####, VORT_#### or
RESTART, DT holds the EPART row only) and the gauges recorded on a clock of
their own (`pysph_driver.run.controls.RunControls`). ENERGY gets a row at
t = 0 and then, as in SPHysics, at the end of the first step that starts more
than ``out`` after the previous row (a clock of its own, not aligned with PART).
DETPART_k (docs/spec/clocks.md §detail, `DetailClock`) follows the step that *ends* in [t_sta_det,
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

The checkpoint for ``--resume`` (`pysph_driver.run.checkpoint`) is taken at the
start, at the first output step at least ``checkpoint_interval`` wall seconds
after the previous one, and at the end or stop: copying the kernel state at
every PART output cost about half of Python's share of the wall time.
``run.log`` (`pysph_driver.run.runlog`) gets the progress lines and messages.
"""

from __future__ import annotations

import time as _time
from dataclasses import asdict
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .. import __version__
from ..errors import Interrupted
from ..legacy.bodies_out import format_history_rows, write_body_history, write_floating_bodies_restart
from ..legacy.indat import Indat
from ..legacy.particles_io import write_particle_file
from ..legacy.text_outputs import DtLog, EnergyLog, Restart, write_dt, write_energy, write_restart, write_vort
from ..paraview.series import VtkSeries
from ..particles import ParticleSet
from ..solver.core import SolverConfig, get_num_threads, set_num_threads
from ..solver.numerics import preset_of
from .checkpoint import CHECKPOINT, Checkpoint, LoopState, write_checkpoint
from .controls import CheckpointClock
from .detail import DetailClock
from .legacy_restart import LegacyRestart
from .progress import Progress
from .rundir import Manifest
from .setup import RunSetup, start_solver
from .summary import RunSummary, write_summary
from .threads import KernelThread, OutputWriter, StopSignals

if TYPE_CHECKING:  # netCDF4 is imported only by runs with gauges
    from ..netcdf.gauge_writer import GaugeRecorder

__all__ = ["BODIES_RESTART", "BODY_HISTORY", "solve"]

BODIES_RESTART = "Floating_Bodies.RESTART"
BODY_HISTORY = "MovingBodyHistory.out"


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
        ``sphdrive-checkpoint.npz`` at the start, on the checkpoint clock and at the end or stop): the
        run goes on bit-identically to the uninterrupted one, appending to its files.
    legacy
        An SPHysics restart (``i_restartRun`` 1 or 3, `pysph_driver.run.legacy_restart`):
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
    controls = setup.controls
    log = setup.log
    if threads is not None:
        set_num_threads(threads)
    tmax = indat.tmax if tmax is None else float(tmax)
    out = controls.interval(indat.out)
    gauge_dt = controls.gauge_step(indat.out)
    config = SolverConfig.from_indat(indat, **setup.config_overrides)
    kernel_thread = KernelThread(get_num_threads())
    try:
        solver, loop = start_solver(config, particles, setup, run_dir, resume=resume, legacy=legacy)
    except BaseException:
        kernel_thread.close()
        raise
    settle_steps = resume.settle_steps if resume is not None else setup.settle_steps
    history = [loop.body_history]  # MovingBodyHistory.out so far
    summary = RunSummary.at_start(
        run_dir,
        particles,
        tmax,
        controls,
        loop,
        threads=get_num_threads(),
        resumed_from=resume.time if resume is not None else None,
        settle_steps=settle_steps,
        still_water_level=getattr(getattr(setup.gauge_recorder, "sampler", None), "still_water_level", None),
        numerics_preset=preset_of(asdict(config)),
        numerics=asdict(config),
    )
    manifest = Manifest(run_dir)
    manifest.add(["run.json", "ENERGY", CHECKPOINT])
    summary.write(run_dir / "run.json")
    dt_rows: list[tuple[float, ...]] = [tuple(row) for row in loop.dt_rows]
    energy_rows: list[np.ndarray] = [np.asarray(row) for row in loop.energy_rows] or [solver.energy()]
    write_energy(run_dir / "ENERGY", EnergyLog(*np.array(energy_rows).T))
    if dt_rows:  # a resumed run: DT as at the checkpoint (a stop's EPART row is dropped)
        write_dt(run_dir / "DT", DtLog(*np.array(dt_rows).T))
    recorder = setup.gauge_recorder
    bar = Progress(tmax, enabled=progress, log=log.line if log is not None else None)
    writer = OutputWriter()
    vtk = VtkSeries(run_dir, [(float(t), str(n)) for t, n in loop.vtk], manifest.add)  # particles.pvd
    if setup.vtk and resume is None and legacy is None:  # the initial state: IPART's values, at t = 0
        writer.add(vtk.task("IPART", solver.time, particles))
    # The gauge files start with the initial state (IPART, or RESTART's particles), which is
    # not on the gauge clock: record k of the clock is record k + 1 of the files.
    initial_records = 1 if recorder is not None else 0
    gauge_last: list[float | None] = [None]  # time of the last gauge record (main thread)

    def gauge_recorded(t: float) -> None:  # a record submitted to the gauge files at time t
        summary.gauge_records += 1
        gauge_last[0] = t

    if recorder is not None and resume is None:

        def record_initial(gauges: GaugeRecorder = recorder, t: float = solver.time) -> None:
            gauges.record(t, particles, "IPART" if legacy is None else "RESTART")

        writer.add(record_initial)
        gauge_recorded(solver.time)
    writer.flush()
    stop = StopSignals(solver.request_stop)
    wall0 = _time.perf_counter()
    kernel = [0.0]  # wall time inside the Fortran time loop
    if log is not None:
        what = f"resumed from t = {resume.time:.6g} s" if resume is not None else "started"
        log.line(
            f"sphdrive {__version__}: run {what}, {particles.np} particles, {summary.threads} "
            f"thread(s), to t = {tmax:g} s; PART every {out:g} s"
            + ("" if controls.part_files else " (not written: --no-part)")
            + (f", gauges every {gauge_dt:g} s" if recorder is not None else "")
        )

    def timed_advance(t_end: float, max_steps: int = 2**31 - 1) -> int:
        t0 = _time.perf_counter()
        try:
            return kernel_thread.call(solver.advance, t_end, max_steps)
        finally:
            kernel[0] += _time.perf_counter() - t0

    def progress_update() -> dict:
        summary.sim_time, summary.steps, summary.particles_lost = solver.time, solver.itime, solver.nlost
        return asdict(summary)

    def record(name: str, ngrab: int, frame: ParticleSet | None = None) -> None:
        # Copies of everything the files need are taken now (the kernel goes on
        # meanwhile); the files are written by the writer thread, in order.
        frame = solver.particles() if frame is None else frame
        time_now, itime, dt_next = solver.time, solver.itime, solver.dt
        dt_rows.append((time_now, *solver.dt_record))
        dt_log = DtLog(*np.array(dt_rows).T)
        bodies = solver.body_state() if setup.bodies is not None else None
        if bodies is not None:
            history[0] += format_history_rows(time_now, bodies[:, :6])
        history_text = history[0]
        vort = None
        if indat.i_vort == 1 and name.startswith("PART_"):
            vort = solver.compute_vorticity()
        summary.files.append(name)
        summary.last_output, summary.last_output_time = name, time_now
        progress_record = progress_update()
        part = name.startswith("PART_")
        final = name == "EPART"
        vtk_due = setup.vtk and (part or final) and vtk.last_time != time_now  # a stop right after a PART
        write_vtk = vtk.task(name, time_now, frame, vort) if vtk_due else None
        # The final state is the gauge files' last record, unless a record was taken at that time.
        # It comes after the final checkpoint, which does not count it: a resumed run replaces it.
        final_gauges = final and recorder is not None and gauge_last[0] != time_now
        if final_gauges:
            gauge_recorded(time_now)

        def write() -> None:
            vort_name = [f"VORT_{ngrab:04d}"] if vort is not None else []
            manifest.add([name, "DT"] + (["RESTART"] if part else []) + vort_name)
            write_particle_file(run_dir / name, frame)
            write_dt(run_dir / "DT", dt_log)
            if part:  # as in SPHysics, RESTART names the last PART file (never EPART)
                write_restart(run_dir / "RESTART", Restart(itime, time_now, ngrab, dt_next))
            if vort is not None:
                write_vort(run_dir / f"VORT_{ngrab:04d}", vort)
            if bodies is not None:  # rewritten at every output, as the original does (formats.md below)
                manifest.add([BODIES_RESTART, BODY_HISTORY])  # docs/spec/formats.md §misc-outputs
                write_floating_bodies_restart(run_dir / BODIES_RESTART, setup.bodies, bodies)
                write_body_history(run_dir / BODY_HISTORY, history_text)
            if final_gauges:
                recorder.record(time_now, frame, name)  # type: ignore[union-attr]
            if write_vtk is not None:
                write_vtk()
            write_summary(run_dir / "run.json", progress_record)

        writer.add(write)

    def record_gauges(frame: ParticleSet, output: str = "") -> None:
        # ``output``: the PART file of the same step, if any (the gauge files' ``output`` label).
        time_now = solver.time
        gauge_recorded(time_now)
        progress_record = progress_update()

        def write() -> None:
            recorder.record(time_now, frame, output)  # type: ignore[union-attr]
            write_summary(run_dir / "run.json", progress_record)

        writer.add(write)

    def take_checkpoint() -> None:
        # The whole run state between two steps, with the output loop's state (no EPART row).
        state = solver.checkpoint()
        after = LoopState(
            ngrab=ngrab,
            t_energy=t_energy,
            dt_rows=[list(map(float, r)) for r in dt_rows],
            energy_rows=[list(map(float, row)) for row in energy_rows],
            files=[f for f in summary.files if f.startswith("PART_")],
            gauge_records=summary.gauge_records,
            body_history=history[0],
            detail=[detail.t_last, detail.count, detail.last_step],
            vtk=[[t, n] for t, n in vtk.entries],
        )
        checkpoint = Checkpoint(
            real=state[0],
            integer=state[1],
            loop=after,
            config=asdict(config),
            time=solver.time,
            itime=solver.itime,
            tmax=tmax,
            gauge_file=setup.gauge_file,
            still_water_level=summary.still_water_level,
            vtk=setup.vtk,
            controls=controls.to_dict(),
            settle_steps=settle_steps,
        )
        summary.checkpoints += 1
        clock.mark()
        writer.add(lambda: write_checkpoint(run_dir / CHECKPOINT, checkpoint))

    ngrab = loop.ngrab
    t_energy = loop.t_energy  # time of the last ENERGY row
    clock = CheckpointClock(controls.checkpoint_interval)
    detail = DetailClock(indat.dtrec_det, indat.t_sta_det, indat.t_end_det, t_last=solver.time)
    if loop.detail:  # a resumed run: the detailed-recording clock as at the checkpoint
        t_last, count, last_step = loop.detail
        detail.t_last, detail.count, detail.last_step = t_last, int(count), int(last_step)

    def record_detail() -> None:
        # DETPART comes after the step's PART, filter and ENERGY (docs/spec/clocks.md §loop items 4-7).
        if detail.due(solver.time, solver.itime):
            solver.apply_pending_filter()
            record(detail.mark(solver.time, solver.itime), ngrab)

    try:
        with stop.installed():
            try:
                if resume is None:  # a run killed before its first checkpoint resumes from here
                    take_checkpoint()
                    writer.flush()
                while solver.time < tmax:
                    t_part = indat.trec_ini + (ngrab + 1) * out if controls.part_files else np.inf
                    t_gauge = (
                        indat.trec_ini + (summary.gauge_records - initial_records + 1) * gauge_dt
                        if recorder is not None
                        else np.inf
                    )
                    t_energy_next = t_energy + out
                    t_stop = min(t_part, t_gauge, np.nextafter(t_energy_next, np.inf), tmax)
                    t_detail = detail.target(solver.time)
                    if t_detail >= t_stop or solver.time >= t_stop:
                        timed_advance(t_stop)
                    elif t_detail > solver.time:
                        timed_advance(t_detail)  # to the step that ends at or after t_detail
                    else:
                        timed_advance(np.inf, 1)  # DETPART every step (dtrec_det below dt)
                    bar.update(solver.time, solver.itime)
                    record_detail()
                    writer.flush()
                    if solver.time >= tmax or stop.signal_name:
                        break  # the last step started before the next output time: no output
                    # The step that starts at or after an output time is that output's step.
                    part_due = solver.time >= t_part
                    gauge_due = solver.time >= t_gauge
                    energy_due = solver.time > t_energy_next
                    if not (part_due or energy_due or gauge_due):
                        continue  # stopped for a DETPART only
                    if timed_advance(np.inf, 1) == 0:
                        break  # stopped before that step: the stop state is written below
                    if energy_due:  # first, so that a checkpoint of this step holds the row
                        t_energy = solver.time
                        energy_rows.append(solver.energy())
                    frame = solver.particles() if part_due or gauge_due else None
                    if part_due:
                        ngrab += 1
                        record(f"PART_{ngrab:04d}", ngrab, frame)
                        summary.n_part_files = ngrab
                    if gauge_due:
                        assert frame is not None  # taken above for a gauge step
                        record_gauges(frame, f"PART_{ngrab:04d}" if part_due else "")
                    if energy_due:
                        energy_log = EnergyLog(*np.array(energy_rows).T)
                        writer.add(partial(write_energy, run_dir / "ENERGY", energy_log))
                    if clock.due():
                        take_checkpoint()
                    record_detail()
                    writer.flush()  # the files of this step, written while the kernel goes on
                    bar.update(solver.time, solver.itime)
                take_checkpoint()  # the end state, or the exact state at a stop
                record("EPART", ngrab)
                writer.flush()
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
            summary.finish(solver, _time.perf_counter() - wall0, kernel[0], resume)
            summary.write(run_dir / "run.json")
            if log is not None:
                log.line(f"run {summary.status}" + (f": {summary.error}" if summary.error else ""))
                log.line(summary.describe())
    return summary
