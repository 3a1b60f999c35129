"""What a run did: `RunSummary`, written to ``run.json`` in the run directory.

``run.json`` is written when the run starts, after every output (``"status": "running"``) and at
the end, so that even a killed run says how far it got.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from .. import __version__
from ..legacy._common import atomic_write_text

if TYPE_CHECKING:
    from ..particles import ParticleSet
    from ..solver.core import Solver
    from .checkpoint import Checkpoint, LoopState
    from .controls import RunControls

__all__ = ["RunSummary", "write_summary"]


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
    controls: dict = field(default_factory=dict)  # RunControls of the run (output clocks, settling)
    settle_time: float = 0.0  # simulated seconds of settling before t = 0 (RunControls.settle_time)
    settle_steps: int = 0  # the steps that settling took
    still_water_level: float | None = None  # the gauges' still-water level [m]
    gauge_records: int = 0
    checkpoints: int = 0  # checkpoints written in this session
    numerics_preset: str = "sphysics"  # the --numerics preset (pysph_driver.solver.numerics)
    numerics: dict = field(default_factory=dict)  # every SolverConfig field of the run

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
            + (
                f"\nsettled start : {self.settle_time:g} s ({self.settle_steps} steps) before t = 0"
                if self.settle_time > 0
                else ""
            )
        )

    @classmethod
    def at_start(
        cls,
        run_dir: Path,
        particles: ParticleSet,
        tmax: float,
        controls: RunControls,
        loop: LoopState,
        *,
        threads: int,
        resumed_from: float | None,
        settle_steps: int,
        still_water_level: float | None,
        numerics_preset: str = "sphysics",
        numerics: dict | None = None,
    ) -> RunSummary:
        """The summary of a run that starts (or resumes with the output loop's state ``loop``)."""
        return cls(
            run_dir=str(run_dir),
            np=particles.np,
            nb=particles.nb,
            n_fluid=particles.n_fluid,
            threads=threads,
            tmax=tmax,
            resumed_from=resumed_from,
            files=list(loop.files),
            n_part_files=loop.ngrab if controls.part_files else 0,
            gauge_records=loop.gauge_records,
            controls=controls.to_dict(),
            settle_time=controls.settle_time,
            settle_steps=settle_steps,
            still_water_level=still_water_level,
            numerics_preset=numerics_preset,
            numerics=dict(numerics or {}),
        )

    def finish(
        self, solver: Solver, wall_time_s: float, kernel_time_s: float, resume: Checkpoint | None
    ) -> None:
        """The end state of ``solver`` and the rates of this session (after the checkpoint, if resumed)."""
        self.sim_time = solver.time
        self.steps = solver.itime
        self.particles_lost = solver.nlost
        self.wall_time_s = wall_time_s
        self.kernel_time_s = kernel_time_s
        steps0, time0 = (resume.itime, resume.time) if resume is not None else (0, 0.0)
        if wall_time_s > 0:
            self.particle_steps_per_s = solver.np * (solver.itime - steps0) / wall_time_s
            self.python_share = max(wall_time_s - kernel_time_s, 0.0) / wall_time_s
        if solver.time > time0:
            self.wall_s_per_sim_s = wall_time_s / (solver.time - time0)


def write_summary(path: Path, data: dict) -> None:
    """Write a `RunSummary` (as a dict) to ``path`` as JSON, atomically."""
    atomic_write_text(path, json.dumps(data, indent=2) + "\n")
