"""Running a case: case file -> legacy input files -> in-process solve -> legacy and NetCDF outputs."""

from __future__ import annotations

import shutil
import warnings
from pathlib import Path

from .check import case_warnings
from .errors import InputPathError, SphdriveWarning
from .legacy.indat import Indat, read_indat
from .legacy.normals import read_normals
from .legacy.objects import read_gate, read_wavemaker
from .legacy.particles_io import read_particle_file
from .motion import gate_from_record, paddle_from_wavemaker, paddle_mean_x, wedge_from_directory
from .particles import ParticleSet
from .rundir import Manifest, prepare_output_dir, remove_outputs, require_input_dir
from .solve import RunSetup, RunSummary, solve

GAUGE_SUFFIX = ".gauges.csv"

# The legacy inputs of a case directory that `solve -o` copies into the new run directory.
_CASE_INPUTS = ("INDAT", "IPART", "NORMALS.init", "wavemaker", "gate", "obstacle", "matlabin",
                "Floating_Bodies.txt", "Tsunami_Landslide.txt", "Benchmark_4_run30.txt")


def _copy_into(source: Path, run_dir: Path, manifest: Manifest) -> Path:
    """Copy ``source`` into ``run_dir`` (atomically) and record it in the manifest."""
    target = run_dir / source.name
    tmp = target.with_name(f".{target.name}.copy.tmp")
    with open(source, "rb") as src, open(tmp, "wb") as dst:  # also from a pipe (<(...))
        shutil.copyfileobj(src, dst)
    tmp.replace(target)
    manifest.add([target.name])
    return target


def check_case_size(case: object, max_particles: int | None = None) -> object:
    """The `CaseEstimate` of ``case``, or `CaseTooLargeError` above the limits (see `run_case`)."""
    from .estimate import check_size

    return check_size(case) if max_particles is None else check_size(case, max_particles, None)


def default_gauges(case_file: Path) -> Path | None:
    """``<case>.gauges.csv`` next to the case file, if it exists."""
    candidate = case_file.with_name(case_file.stem + GAUGE_SUFFIX)
    return candidate if candidate.exists() else None


def gauge_sampler(
    gauges_path: Path, indat: Indat, particles: ParticleSet, paddle_x: float | None,
    still_water_level: float | None = None,
) -> object:
    """The `GaugeSampler` of a gauge file; raises `GaugeError` for gauges outside the flume."""
    from .gauges import GaugeSampler, read_gauges

    gauges = read_gauges(gauges_path, paddle_x=paddle_x)
    return GaugeSampler(gauges, indat, particles, still_water_level=still_water_level)


def gauge_recorder(sampler: object, indat: Indat, run_dir: Path) -> object:
    """An in-situ `GaugeRecorder` writing ``gauges.nc`` and ``gauges_profiles.nc`` in ``run_dir``."""
    from .netcdf_out import GaugeRecorder, metadata_from

    return GaugeRecorder(run_dir / "gauges.nc", run_dir / "gauges_profiles.nc", sampler, metadata_from(indat))


def _setup_for_directory(case_dir: Path, indat: Indat, zmax: float) -> RunSetup:
    normals = read_normals(case_dir / "NORMALS.init", nb=indat.nb) if indat.iBC == 1 else None
    paddle = gate = None
    if (case_dir / "wavemaker").exists():
        paddle = paddle_from_wavemaker(read_wavemaker(case_dir / "wavemaker"), case_dir)
    if (case_dir / "gate").exists():
        gate = gate_from_record(read_gate(case_dir / "gate"), zmax)
    wedge = wedge_from_directory(case_dir, indat.nbf, _nbfm(case_dir, indat))
    return RunSetup(normals=normals, paddle=paddle, gate=gate, wedge=wedge)


def _nbfm(case_dir: Path, indat: Indat) -> int:
    """The last forced-moving particle: ``nb`` less the floating bodies' particles (§1.2)."""
    from .legacy.objects import read_floating_bodies

    path = case_dir / "Floating_Bodies.txt"
    if path.exists():
        fb = read_floating_bodies(path)
        if fb.iopt_FloatingBodies == 1:
            return fb.nbfm
    return indat.nb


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
    """
    from .support import check_directory_supported

    case_dir = require_input_dir(case_dir, ("INDAT", "IPART"))
    if output is not None:
        run_dir = prepare_output_dir(Path(output), overwrite, protect=[case_dir / "INDAT"])
        manifest = Manifest(run_dir)
        for name in _CASE_INPUTS:
            if (case_dir / name).is_file():
                _copy_into(case_dir / name, run_dir, manifest)
        wavemaker = case_dir / "wavemaker"
        if wavemaker.is_file():  # a type-3 paddle's motion file travels with its case
            record = read_wavemaker(wavemaker)
            if record.iopt_wavemaker == 1 and record.i_paddleType == 3:
                _copy_into(case_dir / record.paddle_fileName, run_dir, manifest)
        case_dir = run_dir
    else:
        remove_outputs(case_dir, overwrite)
    indat = read_indat(case_dir / "INDAT")
    check_directory_supported(case_dir, indat)
    nbfm = indat.nbf
    if (case_dir / "Floating_Bodies.txt").exists():
        from .legacy.objects import read_floating_bodies

        nbfm = read_floating_bodies(case_dir / "Floating_Bodies.txt").nbfm or indat.nbf
    particles = read_particle_file(case_dir / "IPART", nb=indat.nb, nbf=indat.nbf, nbfm=max(nbfm, indat.nbf),
                                   n_particles=indat.np)
    setup = _setup_for_directory(case_dir, indat, zmax=indat.vlz)
    setup.config_overrides["i_compat"] = int(sphysics_compat)
    if gauges is not None:
        sampler = gauge_sampler(Path(gauges), indat, particles, paddle_mean_x(case_dir), still_water_level)
        setup.gauge_recorder = gauge_recorder(sampler, indat, case_dir)
    return solve(indat, particles, case_dir, setup, tmax=tmax, threads=threads, progress=progress)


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
) -> RunSummary:
    """Parse and generate a case file, write the legacy inputs, solve, write the outputs.

    Parameters
    ----------
    case_file
        An SPHysics case file (SPHYSICSgen2D input).
    run_dir
        Output directory; default ``runs/<case name>``. It must be missing or empty, unless
        ``overwrite`` (see `pysph_driver.rundir.prepare_output_dir` for what that may remove).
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
        Still-water level for the gauges [m]; default h_SWL.
    progress
        See `solve`.
    max_particles
        Refuse a case estimated to need more particles (`CaseTooLargeError`, before anything
        is built); default `pysph_driver.estimate.DEFAULT_MAX_PARTICLES` and half the
        machine's memory; a value given here lifts the memory limit.
    sphysics_compat
        See `solve_directory`.

    Warns
    -----
    SphdriveWarning
        For settings that run but look inconsistent (`pysph_driver.check.case_warnings`).
    """
    from .case_dir import write_case_directory
    from .casefile import parse_case_file
    from .generator import generate_all
    from .support import check_case_supported

    case_file = Path(case_file)
    case = parse_case_file(case_file)
    check_case_supported(case)
    estimate = check_case_size(case, max_particles)
    for text in case_warnings(case, estimate):
        warnings.warn(text, SphdriveWarning, stacklevel=2)
    generated = generate_all(case)
    gauges_path = Path(gauges) if gauges is not None else default_gauges(case_file)
    if gauges_path is not None and not gauges_path.is_file():
        what = "is not a regular file" if gauges_path.exists() else "no such gauge file"
        raise InputPathError(f"{gauges_path}: {what}")
    sampler = None
    if gauges_path is not None:  # checked before anything is written
        wm = generated.wavemaker
        paddle_x = wm.X_PaddleCentre if wm.iopt_wavemaker == 1 else None
        sampler = gauge_sampler(gauges_path, generated.indat, generated.particles, paddle_x,
                                still_water_level)
    protect = [p for p in (case_file, gauges_path, generated.paddle_file) if p is not None]
    run_dir = prepare_output_dir(Path(run_dir) if run_dir else Path("runs") / case_file.stem, overwrite,
                                 protect=protect)
    manifest = Manifest(run_dir)
    _copy_into(case_file, run_dir, manifest)
    manifest.add(write_case_directory(generated, run_dir))
    setup = _setup_for_directory(run_dir, generated.indat, zmax=generated.indat.vlz)
    setup.config_overrides["i_compat"] = int(sphysics_compat)
    if gauges_path is not None:
        _copy_into(gauges_path, run_dir, manifest)
        setup.gauge_recorder = gauge_recorder(sampler, generated.indat, run_dir)
    return solve(generated.indat, generated.particles, run_dir, setup, tmax=tmax, threads=threads,
                 progress=progress)
