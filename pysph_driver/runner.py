"""Running a case: case file -> legacy input files -> in-process solve -> legacy outputs.

The output timing follows SPHysics (``sphysics_reference.md`` §1.3, §5.1):
there is no PART file at t = 0 (IPART plays that role); PART_k is written at
the end of the first step that *starts* at or after ``trec_ini + k*out``; DT
gets one line per PART file and one for EPART; RESTART is rewritten after
every PART. ENERGY gets a row at t = 0 and one with every PART file (SPHysics
writes it on its own, unaligned clock).
"""

from __future__ import annotations

import json
import shutil
import time as _time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from . import __version__
from .errors import RunDirectoryError
from .legacy._common import atomic_write_text
from .legacy.indat import Indat, read_indat, write_indat
from .legacy.particles_io import read_particle_file, write_particle_file
from .legacy.text_outputs import DtLog, EnergyLog, Restart, write_dt, write_energy, write_restart
from .library import Solver, SolverConfig, get_num_threads, set_num_threads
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
    version: str = __version__
    completed: bool = False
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
            f"{self.wall_s_per_sim_s:.1f} s per simulated s)\n"
            f"particles lost: {self.particles_lost}"
        )


def prepare_run_dir(run_dir: Path, overwrite: bool) -> Path:
    """Create an empty run directory; refuse to touch an existing one unless ``overwrite``."""
    run_dir = Path(run_dir)
    if run_dir.exists():
        if not overwrite:
            raise RunDirectoryError(f"{run_dir} exists; choose another directory or pass --overwrite")
        if run_dir.is_dir():
            shutil.rmtree(run_dir)
        else:
            run_dir.unlink()
    run_dir.mkdir(parents=True)
    return run_dir


def solve(
    indat: Indat,
    particles: ParticleSet,
    run_dir: Path,
    *,
    tmax: float | None = None,
    threads: int | None = None,
    progress: bool | None = None,
    config_overrides: dict | None = None,
) -> RunSummary:
    """Run the solver on ``particles`` and write PART/EPART/DT/ENERGY/RESTART into ``run_dir``.

    Parameters
    ----------
    indat
        Solver parameters in INDAT form (``tmax`` may be overridden).
    particles
        Initial particles (IPART).
    run_dir
        Existing directory for the outputs.
    tmax
        Simulated end time [s]; defaults to ``indat.tmax``.
    threads
        OpenMP threads; default: the OpenMP default (``OMP_NUM_THREADS``).
    progress
        Progress bar on a terminal, plain lines otherwise; ``False`` for silence.
    config_overrides
        Extra `SolverConfig` fields (e.g. the safety limits).

    Returns
    -------
    RunSummary
    """
    run_dir = Path(run_dir)
    if threads is not None:
        set_num_threads(threads)
    tmax = indat.tmax if tmax is None else float(tmax)
    config = SolverConfig.from_indat(indat, **(config_overrides or {}))
    solver = Solver(config, particles)
    summary = RunSummary(
        run_dir=str(run_dir), np=particles.np, nb=particles.nb, n_fluid=particles.n_fluid,
        threads=get_num_threads(), tmax=tmax,
    )
    dt_rows: list[tuple[float, float, float, float]] = []
    energy_rows: list[np.ndarray] = [solver.energy()]
    write_energy(run_dir / "ENERGY", EnergyLog(*np.array(energy_rows).T))
    bar = Progress(tmax, enabled=progress)
    wall0 = _time.perf_counter()

    def record(name: str, ngrab: int) -> None:
        write_particle_file(run_dir / name, solver.particles())
        dt_rows.append((solver.time, *solver.dt_record))
        write_dt(run_dir / "DT", DtLog(*np.array(dt_rows).T))
        write_restart(run_dir / "RESTART", Restart(solver.itime, solver.time, ngrab, solver.dt))
        summary.files.append(name)

    def finish() -> None:
        summary.sim_time = solver.time
        summary.steps = solver.itime
        summary.particles_lost = solver.nlost
        summary.wall_time_s = _time.perf_counter() - wall0
        if summary.wall_time_s > 0:
            summary.particle_steps_per_s = solver.np * solver.itime / summary.wall_time_s
        if solver.time > 0:
            summary.wall_s_per_sim_s = summary.wall_time_s / solver.time
        summary.write(run_dir / "run.json")

    ngrab = 0
    try:
        while solver.time < tmax:
            target = indat.trec_ini + (ngrab + 1) * indat.out
            solver.advance(min(target, tmax))
            bar.update(solver.time, solver.itime)
            if solver.time >= tmax:
                break  # the last step started before the output time: no PART
            # The step that starts at or after the output time is the output step.
            solver.step(1)
            ngrab += 1
            record(f"PART_{ngrab:04d}", ngrab)
            energy_rows.append(solver.energy())
            write_energy(run_dir / "ENERGY", EnergyLog(*np.array(energy_rows).T))
            summary.n_part_files = ngrab
            bar.update(solver.time, solver.itime)
        record("EPART", ngrab)
        summary.completed = True
    finally:
        bar.close()
        finish()
    return summary


def solve_directory(
    case_dir: Path,
    *,
    tmax: float | None = None,
    threads: int | None = None,
    progress: bool | None = None,
) -> RunSummary:
    """Run the solver in an existing legacy case directory holding INDAT and IPART."""
    case_dir = Path(case_dir)
    indat = read_indat(case_dir / "INDAT")
    particles = read_particle_file(case_dir / "IPART", nb=indat.nb, nbf=indat.nbf)
    return solve(indat, particles, case_dir, tmax=tmax, threads=threads, progress=progress)


def run_case(
    case_file: Path | str,
    run_dir: Path | str | None = None,
    *,
    tmax: float | None = None,
    threads: int | None = None,
    overwrite: bool = False,
    progress: bool | None = None,
) -> RunSummary:
    """Parse and generate a case file, write the legacy inputs, solve, write the outputs.

    Parameters
    ----------
    case_file
        An SPHysics case file (SPHYSICSgen2D input).
    run_dir
        Output directory; default ``runs/<case name>``. It must not exist unless ``overwrite``.
    tmax
        Override the case's end time [s] (e.g. a short run).
    threads
        OpenMP threads.
    overwrite
        Replace an existing run directory.
    progress
        See `solve`.
    """
    from .casefile import parse_case_file, validate_case
    from .generator import generate

    case_file = Path(case_file)
    case = parse_case_file(case_file)
    validate_case(case)
    indat, particles = generate(case)
    run_dir = prepare_run_dir(Path(run_dir) if run_dir else Path("runs") / case_file.stem, overwrite)
    shutil.copyfile(case_file, run_dir / case_file.name)
    write_indat(indat, run_dir / "INDAT")
    write_particle_file(run_dir / "IPART", particles)
    return solve(indat, particles, run_dir, tmax=tmax, threads=threads, progress=progress)
