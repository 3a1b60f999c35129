"""The output loop of a run: the solver advances in Fortran, Python writes the files.

The output timing follows SPHysics (``sphysics_reference.md`` §1.3, §5.1):
there is no PART file at t = 0 (IPART plays that role); PART_k is written at
the end of the first step that *starts* at or after ``trec_ini + k*out``; DT
gets one line per PART file and one for EPART; RESTART is rewritten after
every PART; VORT_k follows PART_k when ``i_vort = 1``. ENERGY gets a row at
t = 0 and then, as in SPHysics, at the end of the first step that starts more
than ``out`` after the previous row (a clock of its own, not aligned with PART).
The density filter of a step runs after that step's outputs. Every file is
written atomically, so an interrupted or failed run leaves valid outputs;
gauge NetCDF files are appended and synced per record. The files of an output
are written by one background thread from copies taken at the output step,
while the kernel (which releases the GIL) computes the next interval; a run
ends, normally or not, only after every submitted file is written.
"""

from __future__ import annotations

import json
import time as _time
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from . import __version__
from .legacy._common import atomic_write_text
from .legacy.indat import Indat
from .legacy.normals import Normals
from .legacy.particles_io import write_particle_file
from .legacy.text_outputs import DtLog, EnergyLog, Restart, write_dt, write_energy, write_restart, write_vort
from .library import Solver, SolverConfig, get_num_threads, set_num_threads
from .motion import GateMotion, PaddleMotion
from .particles import ParticleSet
from .progress import Progress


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
    completed: bool = False
    error: str = ""
    files: list[str] = field(default_factory=list)

    def write(self, path: Path) -> None:
        """Write the summary as JSON, atomically."""
        atomic_write_text(path, json.dumps(asdict(self), indent=2) + "\n")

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


class OutputWriter:
    """One background thread that writes the output files in submission order.

    The kernel releases the GIL while it advances, so the files of one output
    are written while the next interval is computed. At most one task waits: a
    submit first waits for the previous task, and re-raises its error here.
    """

    def __init__(self) -> None:
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="sphdrive-output")
        self._pending: Future[None] | None = None

    def submit(self, task: Callable[[], None]) -> None:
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
    gauge_recorder: object | None = None  # GaugeRecorder: .record(time, particles), .close()
    config_overrides: dict = field(default_factory=dict)


def solve(
    indat: Indat,
    particles: ParticleSet,
    run_dir: Path,
    setup: RunSetup | None = None,
    *,
    tmax: float | None = None,
    threads: int | None = None,
    progress: bool | None = None,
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

    Returns
    -------
    RunSummary
        Also written to ``run.json``, including when the run fails (``error``).
    """
    setup = setup or RunSetup()
    run_dir = Path(run_dir)
    if threads is not None:
        set_num_threads(threads)
    tmax = indat.tmax if tmax is None else float(tmax)
    config = SolverConfig.from_indat(indat, **setup.config_overrides)
    solver = Solver(config, particles, normals=setup.normals, paddle=setup.paddle, gate=setup.gate)
    summary = RunSummary(
        run_dir=str(run_dir), np=particles.np, nb=particles.nb, n_fluid=particles.n_fluid,
        threads=get_num_threads(), tmax=tmax,
    )
    dt_rows: list[tuple[float, float, float, float]] = []
    energy_rows: list[np.ndarray] = [solver.energy()]
    write_energy(run_dir / "ENERGY", EnergyLog(*np.array(energy_rows).T))
    recorder = setup.gauge_recorder
    bar = Progress(tmax, enabled=progress)
    writer = OutputWriter()
    wall0 = _time.perf_counter()
    kernel = [0.0]  # wall time inside the Fortran time loop

    def timed_advance(t_end: float, max_steps: int = 2**31 - 1) -> None:
        t0 = _time.perf_counter()
        try:
            solver.advance(t_end, max_steps)
        finally:
            kernel[0] += _time.perf_counter() - t0

    def record(name: str, ngrab: int) -> None:
        # Copies of everything the files need are taken now (the kernel goes on
        # meanwhile); the files are written by the writer thread, in order.
        frame = solver.particles()
        time_now, itime, dt_next = solver.time, solver.itime, solver.dt
        dt_rows.append((time_now, *solver.dt_record))
        dt_log = DtLog(*np.array(dt_rows).T)
        vort = None
        if indat.i_vort == 1 and name.startswith("PART_"):
            vort = solver.compute_vorticity()
        summary.files.append(name)

        def write() -> None:
            write_particle_file(run_dir / name, frame)
            write_dt(run_dir / "DT", dt_log)
            write_restart(run_dir / "RESTART", Restart(itime, time_now, ngrab, dt_next))
            if vort is not None:
                write_vort(run_dir / f"VORT_{ngrab:04d}", vort)
            if recorder is not None and name.startswith("PART_"):
                recorder.record(time_now, frame)

        writer.submit(write)

    ngrab = 0
    t_energy = 0.0  # time of the last ENERGY row

    try:
        while solver.time < tmax:
            t_part = indat.trec_ini + (ngrab + 1) * indat.out
            t_energy_next = t_energy + indat.out
            timed_advance(min(t_part, np.nextafter(t_energy_next, np.inf), tmax))
            bar.update(solver.time, solver.itime)
            if solver.time >= tmax:
                break  # the last step started before the next output time: no output
            # The step that starts at or after an output time is that output's step.
            part_due = solver.time >= t_part
            energy_due = solver.time > t_energy_next
            timed_advance(np.inf, 1)
            if part_due:
                ngrab += 1
                record(f"PART_{ngrab:04d}", ngrab)
                summary.n_part_files = ngrab
            if energy_due:
                t_energy = solver.time
                energy_rows.append(solver.energy())
                energy_log = EnergyLog(*np.array(energy_rows).T)
                writer.submit(lambda log=energy_log: write_energy(run_dir / "ENERGY", log))
            bar.update(solver.time, solver.itime)
        record("EPART", ngrab)
        writer.wait()
        summary.completed = True
    except BaseException as exc:
        summary.error = str(exc) or type(exc).__name__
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
            if summary.wall_time_s > 0:
                summary.particle_steps_per_s = solver.np * solver.itime / summary.wall_time_s
                summary.python_share = max(summary.wall_time_s - kernel[0], 0.0) / summary.wall_time_s
            if solver.time > 0:
                summary.wall_s_per_sim_s = summary.wall_time_s / solver.time
            summary.write(run_dir / "run.json")
    return summary
