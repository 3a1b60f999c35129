"""SPHysics' own restarts: ``i_restartRun`` 1 and 3 (and a resubmitted mode 2).

As the original does it (docs/spec/clocks.md §legacy-restart): RESTART gives itime,
time, ngrab and dt; when itime > 0 the particles come from PART_<ngrab>, else
from IPART; the run goes on from that time with that dt, PART files numbered on
from ngrab + 1, the filter phase from itime; e is reset to 0 and p, c are
recomputed from rho, the Verlet previous values are the current ones and the
Beeman histories zero; DT is appended to (modes 1 and 3; the earlier run's EPART
line stays) or recreated (mode 2), and ENERGY is recreated from the restart time.

PART files hold 8 significant digits, so such a restart reproduces an
uninterrupted run to about output precision, as in the original; for a
bit-identical continuation use ``sphdrive run --resume`` instead.

One defect of the original is corrected by default: it takes the boundary
particles' reference positions from the restart positions, so a piston paddle's
displacement A sin(wt_r) is applied twice. sphdrive keeps IPART's reference
positions and places the moving boundaries at the restart time; with
``i_compat = 1`` (``--sphysics-compat``) a piston paddle is displaced twice, as
in the original (flap and prescribed paddles are absolute there, and the gate
moves incrementally: they are right in the original too). Floating bodies are restored
at the restart time (`pysph_driver.run.restart_bodies`; under ``i_compat = 1`` from
``Floating_Bodies.RESTART``, whose time may be later, as in the original).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputPathError, RunDirectoryError
from ..legacy.indat import Indat
from ..legacy.particles_io import read_particle_file
from ..legacy.text_outputs import Restart, read_dt, read_restart
from ..options import StartMode
from ..particles import ParticleSet

__all__ = ["LegacyRestart", "legacy_restart", "restart_particles"]


@dataclass
class LegacyRestart:
    """Where a legacy restart continues from."""

    record: Restart  #: the RESTART file
    dt_rows: list[list[float]]  #: DT rows kept (modes 1 and 3), in order


def legacy_restart(case_dir: Path, indat: Indat, overwrite: bool) -> LegacyRestart | None:
    """The restart a solve in ``case_dir`` continues, or ``None`` for a new run.

    Modes 1 and 3 always restart (a missing RESTART is an error, as in the
    original); mode 2 restarts when its RESTART records steps (a resubmitted
    job), unless ``overwrite`` asks for a new run.

    Raises
    ------
    InputPathError
        Mode 1 or 3 without a RESTART file, or without the PART file it names.
    RunDirectoryError
        Mode 1 or 3 with ``overwrite``: a restart continues the earlier outputs.
    """
    mode = indat.i_restartRun
    path = case_dir / "RESTART"
    if mode in (StartMode.RESTART, StartMode.RESTART_CHECKPOINTING):
        if overwrite:
            raise RunDirectoryError(
                f"{case_dir}: i_restartRun = {mode} continues the earlier run's outputs; "
                "--overwrite would remove them (set i_restartRun to 0 for a new run)"
            )
        if not path.is_file():
            raise InputPathError(
                f"{case_dir}: i_restartRun = {mode} needs the RESTART file of an earlier run"
            )
    elif mode != StartMode.NEW_CHECKPOINTING or overwrite or not path.is_file():
        return None
    record = read_restart(path)
    if mode == StartMode.NEW_CHECKPOINTING and record.itime == 0:
        return None  # the generator's zero RESTART: a new run
    if record.itime > 0 and not (case_dir / f"PART_{record.ngrab:04d}").is_file():
        raise InputPathError(
            f"{case_dir}: RESTART names PART_{record.ngrab:04d} (step {record.itime}), which is missing"
        )
    rows: list[list[float]] = []
    if mode in (StartMode.RESTART, StartMode.RESTART_CHECKPOINTING) and (case_dir / "DT").is_file():
        log = read_dt(case_dir / "DT")
        rows = [list(map(float, r)) for r in zip(log.time, log.dt1, log.dt2, log.dt_new, strict=True)]
    return LegacyRestart(record=record, dt_rows=rows)


def restart_particles(
    case_dir: Path, indat: Indat, ipart: ParticleSet, restart: LegacyRestart, compat_piston: bool
) -> ParticleSet:
    """The particles a restart starts from: PART_<ngrab> (itime > 0) or IPART.

    The boundary particles keep IPART's positions as their reference (the moving
    ones are placed at the restart time by the solver), unless ``compat_piston``
    reproduces the original's double displacement of a piston paddle.
    """
    rec = restart.record
    if rec.itime == 0:
        return ipart
    part = read_particle_file(
        case_dir / f"PART_{rec.ngrab:04d}", nb=ipart.nb, nbf=ipart.nbf, nbfm=ipart.nbfm, n_particles=indat.np
    )
    if compat_piston:
        return part
    cols = {c: np.array(getattr(part, c)) for c in ("x", "z", "u", "w", "rho", "p", "mass")}
    moving = slice(ipart.nbf, ipart.nbfm)  # forced-moving boundaries: reference positions of IPART
    cols["x"][moving] = ipart.x[moving]
    cols["z"][moving] = ipart.z[moving]
    return ParticleSet(**cols, nb=ipart.nb, nbf=ipart.nbf, nbfm=ipart.nbfm)
