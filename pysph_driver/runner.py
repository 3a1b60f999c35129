"""Running a case: case file -> legacy input files -> in-process solve -> legacy and NetCDF outputs."""

from __future__ import annotations

import shutil
from pathlib import Path

from .errors import RunDirectoryError
from .legacy.indat import Indat, read_indat
from .legacy.normals import read_normals
from .legacy.objects import read_gate, read_wavemaker
from .legacy.particles_io import read_particle_file
from .motion import gate_from_record, paddle_from_wavemaker, paddle_mean_x
from .particles import ParticleSet
from .solve import RunSetup, RunSummary, solve

GAUGE_SUFFIX = ".gauges.csv"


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


def default_gauges(case_file: Path) -> Path | None:
    """``<case>.gauges.csv`` next to the case file, if it exists."""
    candidate = case_file.with_name(case_file.stem + GAUGE_SUFFIX)
    return candidate if candidate.exists() else None


def gauge_recorder(
    gauges_path: Path, indat: Indat, particles: ParticleSet, run_dir: Path,
    still_water_level: float | None = None,
) -> object:
    """An in-situ `GaugeRecorder` writing ``gauges.nc`` and ``gauges_profiles.nc`` in ``run_dir``."""
    from .gauges import GaugeSampler, read_gauges
    from .netcdf_out import GaugeRecorder, metadata_from

    gauges = read_gauges(gauges_path, paddle_x=paddle_mean_x(run_dir))
    sampler = GaugeSampler(gauges, indat, particles, still_water_level=still_water_level)
    return GaugeRecorder(run_dir / "gauges.nc", run_dir / "gauges_profiles.nc", sampler, metadata_from(indat))


def _setup_for_directory(case_dir: Path, indat: Indat, zmax: float) -> RunSetup:
    normals = read_normals(case_dir / "NORMALS.init", nb=indat.nb) if indat.iBC == 1 else None
    paddle = gate = None
    if (case_dir / "wavemaker").exists():
        paddle = paddle_from_wavemaker(read_wavemaker(case_dir / "wavemaker"), case_dir)
    if (case_dir / "gate").exists():
        gate = gate_from_record(read_gate(case_dir / "gate"), zmax)
    return RunSetup(normals=normals, paddle=paddle, gate=gate)


def solve_directory(
    case_dir: Path | str,
    *,
    tmax: float | None = None,
    threads: int | None = None,
    gauges: Path | str | None = None,
    still_water_level: float | None = None,
    progress: bool | None = None,
) -> RunSummary:
    """Run the solver in an existing legacy case directory.

    The directory holds INDAT and IPART (and NORMALS.init for iBC = 1,
    wavemaker, gate and a paddle file if the case has them), e.g. as written
    by the original SPHYSICSgen2D or by ``sphdrive generate``. The outputs are
    written into the same directory, as the original solver does.
    """
    from .support import check_directory_supported

    case_dir = Path(case_dir)
    indat = read_indat(case_dir / "INDAT")
    check_directory_supported(case_dir, indat)
    nbfm = indat.nbf
    if (case_dir / "Floating_Bodies.txt").exists():
        from .legacy.objects import read_floating_bodies

        nbfm = read_floating_bodies(case_dir / "Floating_Bodies.txt").nbfm or indat.nbf
    particles = read_particle_file(case_dir / "IPART", nb=indat.nb, nbf=indat.nbf, nbfm=max(nbfm, indat.nbf))
    setup = _setup_for_directory(case_dir, indat, zmax=indat.vlz)
    if gauges is not None:
        setup.gauge_recorder = gauge_recorder(Path(gauges), indat, particles, case_dir, still_water_level)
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
    gauges
        Gauge CSV (``name,x``) for in-situ NetCDF gauges; default ``<case>.gauges.csv``
        next to the case file if it exists.
    still_water_level
        Still-water level for the gauges [m]; default h_SWL.
    progress
        See `solve`.
    """
    from .case_dir import write_case_directory
    from .casefile import parse_case_file
    from .generator import generate_all
    from .support import check_case_supported

    case_file = Path(case_file)
    case = parse_case_file(case_file)
    check_case_supported(case)
    generated = generate_all(case)
    gauges_path = Path(gauges) if gauges is not None else default_gauges(case_file)
    run_dir = prepare_run_dir(Path(run_dir) if run_dir else Path("runs") / case_file.stem, overwrite)
    shutil.copyfile(case_file, run_dir / case_file.name)
    write_case_directory(generated, run_dir)
    setup = _setup_for_directory(run_dir, generated.indat, zmax=generated.indat.vlz)
    if gauges_path is not None:
        shutil.copyfile(gauges_path, run_dir / gauges_path.name)
        setup.gauge_recorder = gauge_recorder(gauges_path, generated.indat, generated.particles, run_dir,
                                              still_water_level)
    return solve(generated.indat, generated.particles, run_dir, setup, tmax=tmax, threads=threads,
                 progress=progress)
