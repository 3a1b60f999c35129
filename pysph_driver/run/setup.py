"""The set-up of a run: everything the solver and the output loop need besides INDAT and IPART.

`RunSetup.from_generated` builds it in memory from a generated case (``sphdrive run``): the
legacy files written into the run directory are its record, for provenance and for ``solve``
and ``--resume``, and are never read back. `RunSetup.from_directory` reads it from a legacy case
directory (``sphdrive solve``, ``--resume``); it and `read_ipart` are the only readers of a
run's legacy inputs (NORMALS.init, wavemaker and its paddle table, gate, Floating_Bodies.txt,
Tsunami_Landslide.txt and the wedge table). `start_solver` makes the `Solver` of a set-up;
`gauge_sampler` and `gauge_recorder` make the in-situ gauges of a run.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import RunDirectoryError
from ..legacy.indat import Indat
from ..legacy.normals import Normals, read_normals
from ..legacy.objects import FloatingBodies, Wavemaker, read_floating_bodies, read_gate, read_wavemaker
from ..legacy.particles_io import read_particle_file
from ..options import BoundaryCondition
from ..particles import ParticleSet
from ..solver.core import Solver, SolverConfig
from ..solver.motion import (
    GateMotion,
    PaddleMotion,
    WedgeMotion,
    gate_from_record,
    paddle_from_wavemaker,
    wedge_from_directory,
    wedge_from_record,
)
from ..solver.parallel import make_solver
from .checkpoint import Checkpoint, LoopState
from .controls import RunControls
from .restart_bodies import HISTORY_FILE, history_until

if TYPE_CHECKING:  # the gauge code (netCDF4) is imported only by runs with gauges
    from ..gauges import GaugeSampler
    from ..generator import Generated
    from ..netcdf.gauge_writer import GaugeRecorder
    from .legacy_restart import LegacyRestart
    from .runlog import RunLog

__all__ = [
    "GAUGE_SUFFIX",
    "GaugeRequest",
    "RunSetup",
    "default_gauges",
    "gauge_recorder",
    "gauge_sampler",
    "read_ipart",
    "start_solver",
]

GAUGE_SUFFIX = ".gauges.csv"


@dataclass
class GaugeRequest:
    """The gauges a new run asked for, checked on its initial water before anything is written."""

    path: Path  # the gauge CSV (``name,x``)
    sampler: GaugeSampler  # on the generated (or IPART) particles; rebuilt after a settled start
    level: float | None = None  # the still-water level asked for (None: the filled level)


@dataclass
class RunSetup:
    """Everything the solver needs besides INDAT and IPART (all optional)."""

    normals: Normals | None = None
    paddle: PaddleMotion | None = None
    gate: GateMotion | None = None
    gauge_recorder: GaugeRecorder | None = None  # .record(time, particles, output), .close()
    config_overrides: dict = field(default_factory=dict)
    gauge_file: str | None = None  # name of the gauge CSV in the run directory (for --resume)
    still_water_level: float | None = None
    bodies: FloatingBodies | None = None  # Floating_Bodies.txt; RESTART/history files if set
    wedge: WedgeMotion | None = None
    vtk: bool = False  # the ParaView series (IPART/PART_####/EPART.vtp + particles.pvd, `paraview`)
    controls: RunControls = field(default_factory=RunControls)
    log: RunLog | None = None  # run.log of the run directory
    settle_steps: int = 0  # the steps of a settled start (`pysph_driver.run.settle`) already taken
    wavemaker: Wavemaker | None = None  # the paddle record: gauge positions, gauges.nc attributes
    gauges: GaugeRequest | None = None  # asked for a new run, until its recorder is made
    body_angles: tuple[float, ...] | None = None  # the bodies' angles at an SPHysics restart

    @property
    def paddle_x(self) -> float | None:
        """X_PaddleCentre of the wavemaker record, if it declares a paddle (gauge positions)."""
        wm = self.wavemaker
        return wm.X_PaddleCentre if wm is not None and wm.iopt_wavemaker == 1 else None

    @classmethod
    def from_generated(cls, generated: Generated) -> RunSetup:
        """The set-up of a generated case, from its objects in memory (nothing is read back).

        The normals are the generator's (NORMALS.init holds them to 8 digits), as the
        particles are (IPART holds them to 8 digits); a type-3 paddle's table and the wedge's
        table are read from where the generator found them, beside the case file.
        """
        g, indat = generated, generated.indat
        nbfm = g.floating_bodies.nbfm if g.floating_bodies.iopt_FloatingBodies == 1 else indat.nb
        return cls(
            normals=g.normals if indat.iBC == BoundaryCondition.REPULSIVE else None,
            paddle=paddle_from_wavemaker(g.wavemaker, table_file=g.paddle_file),
            gate=gate_from_record(g.gate, indat.vlz),
            bodies=g.floating_bodies,
            wedge=wedge_from_record(g.tsunami, g.wedge_file, indat.nbf, nbfm),
            wavemaker=g.wavemaker,
        )

    @classmethod
    def from_directory(cls, case_dir: Path, indat: Indat) -> RunSetup:
        """The set-up of a legacy case directory, read from its files (those it has)."""
        normals = None
        if indat.iBC == BoundaryCondition.REPULSIVE:
            normals = read_normals(case_dir / "NORMALS.init", nb=indat.nb)
        wavemaker = read_wavemaker(case_dir / "wavemaker") if (case_dir / "wavemaker").exists() else None
        paddle = paddle_from_wavemaker(wavemaker, case_dir) if wavemaker is not None else None
        gate = None
        if (case_dir / "gate").exists():
            gate = gate_from_record(read_gate(case_dir / "gate"), indat.vlz)
        bodies = _bodies(case_dir)
        nbfm = bodies.nbfm if bodies is not None and bodies.iopt_FloatingBodies == 1 else indat.nb
        wedge = wedge_from_directory(case_dir, indat.nbf, nbfm)
        return cls(normals=normals, paddle=paddle, gate=gate, bodies=bodies, wedge=wedge, wavemaker=wavemaker)


def _bodies(case_dir: Path) -> FloatingBodies | None:
    path = case_dir / "Floating_Bodies.txt"
    return read_floating_bodies(path) if path.exists() else None


def read_ipart(case_dir: Path, indat: Indat) -> ParticleSet:
    """The IPART of a case directory, with the moving-boundary count of its Floating_Bodies.txt."""
    bodies = _bodies(case_dir)
    nbfm = (bodies.nbfm if bodies is not None else 0) or indat.nbf
    return read_particle_file(
        case_dir / "IPART", nb=indat.nb, nbf=indat.nbf, nbfm=max(nbfm, indat.nbf), n_particles=indat.np
    )


def start_solver(
    config: SolverConfig,
    particles: ParticleSet,
    setup: RunSetup,
    run_dir: Path,
    *,
    resume: Checkpoint | None = None,
    legacy: LegacyRestart | None = None,
) -> tuple[Solver, LoopState]:
    """The `Solver` of a run and the output loop's state to start from.

    A new run starts at t = 0; ``resume`` restores a checkpoint (its configuration must be
    ``config``), ``legacy`` sets an SPHysics restart's clock and places the moving boundaries
    at its time.

    Raises
    ------
    RunDirectoryError
        The inputs differ from those of the checkpoint.
    """
    solver = make_solver(  # a DistributedSolver on rank 0 of an MPI launch
        config,
        particles,
        normals=setup.normals,
        paddle=setup.paddle,
        gate=setup.gate,
        bodies=setup.bodies,
        wedge=setup.wedge,
    )
    if resume is not None:
        if resume.config != asdict(config):
            changed = sorted(k for k in resume.config if resume.config.get(k) != asdict(config).get(k))
            raise RunDirectoryError(
                f"{run_dir}: the inputs differ from those of the checkpoint "
                f"({', '.join(changed) or 'fields'}); it cannot be resumed"
            )
        solver.restore(resume.real, resume.integer)
        return solver, resume.loop
    if legacy is not None:
        rec = legacy.record
        solver.set_restart_clock(rec.time, rec.itime, rec.dt)
        if setup.body_angles is not None:
            solver.set_body_angles(setup.body_angles)
        if setup.paddle is not None or setup.gate is not None or setup.wedge is not None:
            solver.place_boundaries_at(rec.time)
        history = history_until(run_dir / HISTORY_FILE, rec.time) if setup.bodies is not None else ""
        return solver, LoopState(
            ngrab=rec.ngrab, t_energy=rec.time, dt_rows=legacy.dt_rows, body_history=history
        )
    return solver, LoopState()


def default_gauges(case_file: Path) -> Path | None:
    """``<case>.gauges.csv`` next to the case file, if it exists."""
    candidate = case_file.with_name(case_file.stem + GAUGE_SUFFIX)
    return candidate if candidate.exists() else None


def gauge_sampler(
    gauges_path: Path,
    indat: Indat,
    particles: ParticleSet,
    paddle_x: float | None,
    still_water_level: float | None = None,
    what: str = "filled",
) -> GaugeSampler:
    """The `GaugeSampler` of a gauge file; raises `GaugeError` for gauges outside the flume.

    The still-water level defaults to the filled water level of ``particles``
    (`pysph_driver.gauges.still_water`), with a `SphdriveWarning` where it is not h_SWL.
    """
    from ..gauges import read_gauges, still_water_sampler

    gauges = read_gauges(gauges_path, paddle_x=paddle_x)
    return still_water_sampler(gauges, indat, particles, still_water_level, what=what)


def gauge_recorder(
    sampler: GaugeSampler,
    indat: Indat,
    run_dir: Path,
    append_after: int | None = None,
    settle_time: float = 0.0,
    wavemaker: Wavemaker | None = None,
) -> GaugeRecorder:
    """An in-situ `GaugeRecorder` writing ``gauges.nc`` and ``gauges_profiles.nc`` in ``run_dir``.

    ``settle_time`` (a settled start, `pysph_driver.run.settle`) is written with INDAT's
    values, as the global attribute ``case_settle_time``. The paddle of ``wavemaker`` (the
    run's record, `RunSetup.wavemaker`) is described in ``paddle_*`` global attributes
    (`cf.paddle_attributes`).
    """
    from ..netcdf.cf import paddle_attributes
    from ..netcdf.gauge_writer import GaugeRecorder, metadata_from

    metadata = {**metadata_from(indat), "settle_time": float(settle_time)}
    return GaugeRecorder(
        run_dir / "gauges.nc",
        run_dir / "gauges_profiles.nc",
        sampler,
        metadata,
        append_after=append_after,
        attributes=paddle_attributes(wavemaker),
    )
