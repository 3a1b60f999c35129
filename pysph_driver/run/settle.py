"""Settled start: let the generated particles relax with every prescribed boundary at rest.

The generator places the fluid on a lattice with hydrostatic densities; left to
itself the lattice adjusts during the first tenths of a second (in SF2005 the
surface rises by 3-5 mm at every gauge), and a run that starts the paddle at
once records that adjustment as if it were wave set-up. With a settled start
(``sphdrive run/solve --settle T``, `RunControls.settle_time`) a solver without
paddle, gate or wedge motion (their particles stay where the generator put them)
first runs for T simulated seconds; its particles are then the initial state of
the run proper, whose clock starts at 0 with the paddle at its start position.
The gauges' default still-water level is then read from the settled particles
(`pysph_driver.gauges.still_water`), so a still tank reads eta = 0 at t = 0.
``run.json`` records ``settle_time`` and ``settle_steps``; ``gauges.nc`` records
``settle_time`` as the global attribute ``case_settle_time`` (with INDAT's values).

The settling is not part of the record: no output is written while it runs,
and the legacy inputs (IPART) stay the generated ones. A resumed run does not
settle again (its checkpoint holds the state). Floating bodies are refused
(their state in Floating_Bodies.txt would no longer match the particles).
"""

from __future__ import annotations

from ..errors import InputPathError, Interrupted
from ..legacy.indat import Indat
from ..particles import ParticleSet
from ..solver.core import Solver, SolverConfig, get_num_threads
from .progress import Progress
from .setup import RunSetup
from .threads import KernelThread, StopSignals

__all__ = ["settle"]


def settle(
    indat: Indat,
    particles: ParticleSet,
    setup: RunSetup,
    *,
    threads: int | None = None,
    progress: bool | None = None,
) -> tuple[ParticleSet, int]:
    """The particles after ``setup.controls.settle_time`` simulated seconds with the boundaries at rest.

    Parameters
    ----------
    indat, particles
        The run's parameters and generated particles.
    setup
        Its set-up (normals, config overrides, the controls, the run log).
    threads
        OpenMP threads (default: the OpenMP default).
    progress
        As for `pysph_driver.run.loop.solve`.

    Returns
    -------
    (ParticleSet, int)
        The settled particles and the steps the settling took.

    Raises
    ------
    InputPathError
        For floating bodies, which cannot be settled.
    Interrupted
        SIGINT or SIGTERM during the settling (nothing is written).
    """
    settle_time, log = setup.controls.settle_time, setup.log
    if setup.bodies is not None and getattr(setup.bodies, "iopt_FloatingBodies", 0) == 1:
        raise InputPathError(
            "a settled start (--settle) is not supported with floating bodies: their "
            "state in Floating_Bodies.txt would no longer match the settled particles"
        )
    if log is not None:
        log.line(f"settling: {settle_time:g} s with the paddle, gate and wedge at rest")
    config = SolverConfig.from_indat(indat, **setup.config_overrides)
    kernel_thread = KernelThread(get_num_threads() if threads is None else threads)
    bar = Progress(
        settle_time, enabled=progress, log=log.line if log is not None else None, label="settling: "
    )
    try:
        settler = Solver(config, particles, normals=setup.normals)
        stop = StopSignals(settler.request_stop)
        with stop.installed():
            kernel_thread.call(settler.advance, settle_time)
        bar.update(settler.time, settler.itime)
    finally:
        bar.close()
        kernel_thread.close()
    if stop.signal_name:
        raise Interrupted(stop.signal_name)  # nothing written yet: no state to keep
    if settler.nlost and log is not None:
        log.line(f"settling: {settler.nlost} particle(s) left the domain")
    return settler.particles(), settler.itime
