"""Running a case: case file -> generated case -> in-process solve -> legacy and NetCDF outputs.

`run_case` sets the solver up from the generated case in memory (`RunSetup.from_generated`); the
legacy input files it writes into the run directory are the run's record (and what ``solve`` and
``--resume`` start from), never read back. `solve_directory` and `resume_run` read a legacy case
directory (`RunSetup.from_directory`).
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from ..check.case import case_warnings
from ..errors import InputPathError, SphdriveWarning, UnsupportedOptionError
from ..legacy.indat import Indat, read_indat
from ..legacy.objects import read_wavemaker
from ..legacy.text_outputs import Restart, write_restart
from ..options import PaddleType, StartMode, sps_code
from ..paraview.series import require_vtk
from ..particles import ParticleSet
from ..solver.numerics import apply_preset, check_preset
from ..solver.shifting import shifting_overrides
from .controls import RunControls
from .legacy_restart import legacy_restart, restart_particles
from .loop import solve
from .refusals import OptionSource, refusals_located
from .restart_bodies import restart_bodies
from .rundir import CASE_INPUTS, Manifest, copy_into, prepare_output_dir, remove_outputs, require_input_dir
from .runlog import RUN_LOG, RunLog, held_warnings
from .setup import GaugeRequest, RunSetup, default_gauges, gauge_recorder, gauge_sampler, read_ipart
from .summary import RunSummary

if TYPE_CHECKING:  # the gauge code (netCDF4) is imported only by runs with gauges
    from ..casefile.model import Case
    from ..check.estimate import CaseEstimate


def check_case_size(case: Case, max_particles: int | None = None) -> CaseEstimate:
    """The `CaseEstimate` of ``case``, or `CaseTooLargeError` above the limits (see `run_case`)."""
    from ..check.estimate import check_size

    return check_size(case) if max_particles is None else check_size(case, max_particles, None)


def _start(
    indat: Indat,
    particles: ParticleSet,
    run_dir: Path,
    setup: RunSetup,
    *,
    threads: int | None,
    progress: bool | None,
) -> ParticleSet:
    """Settle (if asked), then the gauges: the initial particles of a new run; completes ``setup``."""
    from .settle import settle

    settle_time, request = setup.controls.settle_time, setup.gauges
    if settle_time > 0:
        particles, setup.settle_steps = settle(indat, particles, setup, threads=threads, progress=progress)
        if request is not None:  # the still-water level of the settled water
            request.sampler = gauge_sampler(
                request.path, indat, particles, setup.paddle_x, request.level, what="settled"
            )
    if request is not None:
        setup.still_water_level = request.sampler.still_water_level
        setup.gauge_recorder = gauge_recorder(
            request.sampler, indat, run_dir, settle_time=settle_time, wavemaker=setup.wavemaker
        )
    return particles


def _solve_logged(
    run_dir: Path,
    manifest: Manifest,
    early: list,
    call: Callable[[RunLog], RunSummary],
    options: tuple[OptionSource, dict],
) -> RunSummary:
    """``call(log)`` with ``run.log`` of ``run_dir`` open (appended), the ``early`` warnings first.

    ``options``: where the case's options were set and the run's overrides, to name the line
    of a combination the kernel refuses (`pysph_driver.run.refusals`).
    """
    manifest.add([RUN_LOG])
    with RunLog(run_dir / RUN_LOG) as log, log.warnings_logged(), refusals_located(*options):
        for w in early:
            log.line(f"warning: {w.message}")
        return call(log)  # solve logs how the run ended


def solve_directory(
    case_dir: Path | str,
    *,
    tmax: float | None = None,
    threads: int | None = None,
    gauges: Path | str | None = None,
    still_water_level: float | None = None,
    progress: bool | None = None,
    output: Path | str | None = None,
    overwrite: bool = False,
    sphysics_compat: bool = False,
    shifting: bool = False,
    numerics: str = "sphysics",
    vtk: bool = False,
    controls: RunControls | None = None,
    sps: str = "static",
) -> RunSummary:
    """Run the solver in an existing legacy case directory.

    The directory holds INDAT and IPART (and NORMALS.init for iBC = 1,
    wavemaker, gate and a paddle file if the case has them), e.g. as written
    by the original SPHYSICSgen2D or by ``sphdrive generate``. The outputs are
    written into the same directory, as the original solver does, or into
    ``output``.

    Parameters
    ----------
    output
        A new run directory for the outputs (the inputs are copied into it);
        the same rules as for `run_case` apply.
    overwrite
        In place: remove the outputs of an earlier run first (without it, a
        directory holding PART_####, DT, ... of an earlier run is refused, so
        that no stale output survives). With ``output``: replace that directory's
        sphdrive files.
    sphysics_compat
        Reproduce the original SPHysics' recorded defects (config ``i_compat = 1``), for
        side-by-side comparisons; the default is the corrected behaviour.
    shifting
        Particle shifting after every step (config ``i_shifting = 1``,
        `pysph_driver.solver.shifting`); off by default.
    sps
        The SPS model of ``i_viscos = 3`` (config ``i_sps``, `pysph_driver.options.SpsModel`):
        ``"static"`` (C_s = 0.12, SPHysics) or ``"dynamic"`` (Germano-Lilly).
    numerics
        ``"sphysics"`` (the case's numerics) or ``"modern"``: the low-dissipation preset
        (`pysph_driver.solver.numerics`), recorded in run.json; not with ``sphysics_compat``.
    vtk
        Also write the ParaView series (`pysph_driver.paraview.series`): IPART.vtp, PART_####.vtp,
        EPART.vtp and particles.pvd, from the output thread.
    controls
        Output clocks, output choice, checkpoint clock and settled start (`RunControls`).
    """
    from ..check.support import check_directory_supported

    check_preset(numerics, sphysics_compat)
    if vtk:
        require_vtk()
    case_dir = require_input_dir(case_dir, ("INDAT", "IPART"))
    if output is not None:
        run_dir = prepare_output_dir(Path(output), overwrite, protect=[case_dir / "INDAT"])
        manifest = Manifest(run_dir)
        for name in CASE_INPUTS:
            if (case_dir / name).is_file():
                copy_into(case_dir / name, run_dir, manifest)
        wavemaker = case_dir / "wavemaker"
        if wavemaker.is_file():  # a type-3 paddle's motion file travels with its case
            record = read_wavemaker(wavemaker)
            if record.iopt_wavemaker == 1 and record.i_paddleType == PaddleType.TABLE:
                copy_into(case_dir / record.paddle_fileName, run_dir, manifest)
        case_dir = run_dir
    indat = read_indat(case_dir / "INDAT")
    check_directory_supported(case_dir, indat)
    if (
        indat.i_restartRun in (StartMode.RESTART, StartMode.RESTART_CHECKPOINTING)
        and output is None
        and controls is not None
        and controls.settle_time > 0
    ):
        raise InputPathError(
            "a settled start (--settle) cannot be combined with an SPHysics restart (i_restartRun 1 or 3)"
        )
    restart = legacy_restart(case_dir, indat, overwrite) if output is None else None
    if output is None and restart is None:
        remove_outputs(case_dir, overwrite)
        # a new run with checkpointing: a zero RESTART
        if overwrite and indat.i_restartRun == StartMode.NEW_CHECKPOINTING:
            write_restart(case_dir / "RESTART", Restart(0, 0.0, 0, indat.dt))
    particles = read_ipart(case_dir, indat)
    setup = RunSetup.from_directory(case_dir, indat)
    setup.config_overrides["i_compat"] = int(sphysics_compat)
    setup.config_overrides.update(shifting_overrides(shifting))
    setup.config_overrides["i_sps"] = sps_code(sps)
    apply_preset(setup.config_overrides, numerics, sphysics_compat)
    setup.vtk = vtk
    generated = particles  # IPART: the still water of the gauges' default level
    if restart is not None:
        piston = setup.paddle is not None and setup.paddle.paddle_type == PaddleType.PISTON
        particles = restart_particles(
            case_dir, indat, particles, restart, compat_piston=sphysics_compat and piston
        )
        if setup.bodies is not None and setup.bodies.iopt_FloatingBodies == 1 and restart.record.itime > 0:
            br = restart_bodies(case_dir, indat, setup.bodies, generated, particles, sphysics_compat)
            setup.bodies, setup.body_angles = br.bodies, br.angles
    setup.controls = controls or RunControls()
    gauges_path = Path(gauges) if gauges is not None else None
    settling = setup.controls.settle_time > 0
    with held_warnings() as early:
        if gauges_path is not None:  # checked now; a settled start reads its still-water level later
            level = indat.h_SWL if settling and still_water_level is None else still_water_level
            sampler = gauge_sampler(gauges_path, indat, generated, setup.paddle_x, level)
            setup.gauges = GaugeRequest(gauges_path, sampler, still_water_level)
    if gauges_path is not None:
        if gauges_path.resolve() != (case_dir / gauges_path.name).resolve():
            copy_into(gauges_path, case_dir, Manifest(case_dir))  # kept with the run (for --resume)
        setup.gauge_file = gauges_path.name

    def call(log: RunLog) -> RunSummary:
        setup.log = log
        start = _start(indat, particles, case_dir, setup, threads=threads, progress=progress)
        return solve(
            indat, start, case_dir, setup, tmax=tmax, threads=threads, progress=progress, legacy=restart
        )

    source = OptionSource.of_indat(case_dir / "INDAT")
    return _solve_logged(case_dir, Manifest(case_dir), early, call, (source, setup.config_overrides))


def run_case(
    case_file: Path | str,
    run_dir: Path | str | None = None,
    *,
    tmax: float | None = None,
    threads: int | None = None,
    overwrite: bool = False,
    gauges: Path | str | None = None,
    still_water_level: float | None = None,
    progress: bool | None = None,
    max_particles: int | None = None,
    sphysics_compat: bool = False,
    shifting: bool = False,
    numerics: str = "sphysics",
    vtk: bool = False,
    controls: RunControls | None = None,
    sps: str = "static",
) -> RunSummary:
    """Parse and generate a case file, write the legacy inputs, solve, write the outputs.

    Parameters
    ----------
    case_file
        An SPHysics case file (SPHYSICSgen2D input).
    run_dir
        Output directory; default ``runs/<case name>``. It must be missing or empty, unless
        ``overwrite`` (see `pysph_driver.run.rundir.prepare_output_dir` for what that may remove).
    tmax
        Override the case's end time [s] (e.g. a short run).
    threads
        OpenMP threads.
    overwrite
        Replace an existing run directory: only files sphdrive wrote there are removed, and a
        directory holding anything else, the current directory or the case file is refused.
    gauges
        Gauge CSV (``name,x``) for in-situ NetCDF gauges; default ``<case>.gauges.csv``
        next to the case file if it exists.
    still_water_level
        Still-water level for the gauges [m]; default the filled water level of the
        generated particles (`pysph_driver.gauges.still_water`; a `SphdriveWarning` where
        it differs from h_SWL).
    progress
        See `solve`.
    max_particles
        Refuse a case estimated to need more particles (`CaseTooLargeError`, before anything
        is built); default `pysph_driver.check.estimate.DEFAULT_MAX_PARTICLES` and half the
        machine's memory; a value given here lifts the memory limit.
    sphysics_compat, shifting, numerics, vtk, sps
        See `solve_directory`.
    controls
        Output clocks (``out`` override, gauge interval), output choice (no PART files),
        checkpoint clock and settled start (`pysph_driver.run.controls.RunControls`).

    Warns
    -----
    SphdriveWarning
        For settings that run but look inconsistent (`pysph_driver.check.case.case_warnings`).
    """
    from ..casefile import parse_case_file
    from ..check.support import check_case_supported
    from ..generator import generate_all
    from .case_dir import write_case_directory

    check_preset(numerics, sphysics_compat)
    if vtk:
        require_vtk()
    case_file = Path(case_file)
    case = parse_case_file(case_file)
    check_case_supported(case)
    if case.numerics.i_restartRun in (StartMode.RESTART, StartMode.RESTART_CHECKPOINTING):
        raise UnsupportedOptionError(
            case_file,
            case.line_of("i_restartRun"),
            (
                f"i_restartRun = {case.numerics.i_restartRun} restarts an earlier run in its own directory: "
                "set it in that run's INDAT and use `sphdrive solve RUNDIR` "
                "(or `sphdrive run --resume RUNDIR`)"
            ),
        )
    estimate = check_case_size(case, max_particles)
    with held_warnings() as early:
        for text in case_warnings(case, estimate):
            warnings.warn(text, SphdriveWarning, stacklevel=2)
        generated = generate_all(case, sphysics_compat=sphysics_compat)
        setup = RunSetup.from_generated(generated)  # from memory: the files below are its record
        gauges_path = Path(gauges) if gauges is not None else default_gauges(case_file)
        if gauges_path is not None and not gauges_path.is_file():
            what = "is not a regular file" if gauges_path.exists() else "no such gauge file"
            raise InputPathError(f"{gauges_path}: {what}")
        settling = controls is not None and controls.settle_time > 0
        if gauges_path is not None:  # checked before anything is written
            level = generated.indat.h_SWL if settling and still_water_level is None else still_water_level
            sampler = gauge_sampler(gauges_path, generated.indat, generated.particles, setup.paddle_x, level)
            setup.gauges = GaugeRequest(gauges_path, sampler, still_water_level)
    protect = [p for p in (case_file, gauges_path, generated.paddle_file) if p is not None]
    run_dir = prepare_output_dir(
        Path(run_dir) if run_dir else Path("runs") / case_file.stem, overwrite, protect=protect
    )
    manifest = Manifest(run_dir)
    copy_into(case_file, run_dir, manifest)
    manifest.add(write_case_directory(generated, run_dir))  # provenance, and for solve / --resume
    setup.config_overrides["i_compat"] = int(sphysics_compat)
    setup.config_overrides.update(shifting_overrides(shifting))
    setup.config_overrides["i_sps"] = sps_code(sps)
    apply_preset(setup.config_overrides, numerics, sphysics_compat)
    setup.vtk = vtk
    setup.controls = controls or RunControls()
    if gauges_path is not None:
        copy_into(gauges_path, run_dir, manifest)
        setup.gauge_file = gauges_path.name

    def call(log: RunLog) -> RunSummary:
        setup.log = log
        indat = generated.indat
        start = _start(indat, generated.particles, run_dir, setup, threads=threads, progress=progress)
        return solve(indat, start, run_dir, setup, tmax=tmax, threads=threads, progress=progress)

    return _solve_logged(run_dir, manifest, early, call, (OptionSource.of_case(case), setup.config_overrides))


def resume_run(
    run_dir: Path | str,
    *,
    tmax: float | None = None,
    threads: int | None = None,
    progress: bool | None = None,
) -> RunSummary:
    """Continue an interrupted or finished run from its checkpoint, bit-identically.

    ``run_dir`` is a run directory of `run_case` or `solve_directory`: its last
    checkpoint (``sphdrive-checkpoint.npz``, written at the start, on the wall clock of
    `RunControls.checkpoint_interval` and at the end or stop) is restored, and the run
    goes on to ``tmax`` (default: an interrupted run's own tmax, or the case's tmax of INDAT for a run that
    finished) exactly as if it had never stopped: the same steps, PART
    files numbered on, DT, ENERGY and the NetCDF gauges appended without gaps or
    duplicate times. Outputs written after the checkpoint (by a run killed
    between two checkpoints) are replaced.

    Raises
    ------
    InputPathError
        ``run_dir`` is not a run directory or has no checkpoint.
    RunDirectoryError
        Its inputs changed since the checkpoint, or the run already reached ``tmax``.
    """
    from ..check.support import check_directory_supported
    from ..errors import RunDirectoryError
    from .checkpoint import CHECKPOINT, read_checkpoint, resumed_overrides

    run_dir = require_input_dir(run_dir, ("INDAT", "IPART"))
    cp = read_checkpoint(run_dir / CHECKPOINT)
    indat = read_indat(run_dir / "INDAT")
    if tmax is None:  # an interrupted run goes on to its own end, a finished one to the case's tmax
        tmax = cp.tmax if cp.time < cp.tmax else indat.tmax
    tmax = float(tmax)
    if not tmax > cp.time:
        raise RunDirectoryError(
            f"{run_dir}: the run already reached t = {cp.time:.6g} s "
            f"(tmax {cp.tmax:g} s); give a larger --tmax to continue it"
        )
    check_directory_supported(run_dir, indat)
    particles = read_ipart(run_dir, indat)
    setup = RunSetup.from_directory(run_dir, indat)
    setup.config_overrides.update(resumed_overrides(cp.config, indat))  # the run's options
    setup.vtk = cp.vtk
    if cp.vtk:
        require_vtk()
    setup.controls = RunControls.from_dict(cp.controls)
    if cp.gauge_file is not None:
        sampler = gauge_sampler(
            run_dir / cp.gauge_file, indat, particles, setup.paddle_x, cp.still_water_level
        )
        setup.gauge_file, setup.still_water_level = cp.gauge_file, cp.still_water_level
        setup.gauge_recorder = gauge_recorder(
            sampler,
            indat,
            run_dir,
            append_after=cp.loop.gauge_records,
            settle_time=setup.controls.settle_time,
            wavemaker=setup.wavemaker,
        )
    later = [
        p
        for p in run_dir.iterdir()
        if p.name in ("EPART", "EPART.vtp")
        or (
            p.name[:5] in ("PART_", "VORT_")
            and p.name[5:].removesuffix(".vtp").isdigit()
            and int(p.name[5:].removesuffix(".vtp")) > cp.loop.ngrab
        )
    ]
    for path in later:  # outputs of the earlier run after its checkpoint
        path.unlink()

    def call(log: RunLog) -> RunSummary:
        setup.log = log
        return solve(
            indat, particles, run_dir, setup, tmax=tmax, threads=threads, progress=progress, resume=cp
        )

    source = OptionSource.of_indat(run_dir / "INDAT")
    return _solve_logged(run_dir, Manifest(run_dir), [], call, (source, setup.config_overrides))
