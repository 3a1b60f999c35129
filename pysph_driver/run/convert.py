"""``sphdrive convert``: PART files of any SPHysics run directory -> CF NetCDF gauge files."""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Any

from ..gauges import GaugeSampler, read_gauges, still_water_sampler
from ..legacy import RunDirectory, read_run_directory, read_wavemaker
from ..netcdf import cf
from ..netcdf.gauge_writer import GaugeRecorder
from ..particles import ParticleSet

__all__ = ["convert_run", "convert_vtk", "paddle_metadata", "profile_path_for"]


def profile_path_for(out_path: str | os.PathLike[str]) -> Path:
    """The profile file next to ``out_path``: ``OUT.nc`` -> ``OUT_profiles.nc``."""
    out = Path(out_path)
    suffix = out.suffix or ".nc"
    return out.with_name(f"{out.stem if out.suffix else out.name}_profiles{suffix}")


def convert_run(
    run_dir: str | os.PathLike[str],
    gauges_path: str | os.PathLike[str],
    out_path: str | os.PathLike[str],
    *,
    still_water_level: float | None = None,
) -> tuple[Path, Path]:
    """Sample every PART frame of a run directory at the gauges and write the two CF files.

    Works for directories written by sphdrive or by the original SPHysics (INDAT,
    DT and PART_#### are needed). The bed under each gauge comes from the first
    frame; the gauge code is the one used in-situ (:class:`GaugeSampler`).

    Parameters
    ----------
    run_dir
        The run directory.
    gauges_path
        Gauge CSV file (see :func:`pysph_driver.gauges.read_gauges`).
    out_path
        The eta (timeSeries) file, e.g. ``OUT.nc``; the profiles go to ``OUT_profiles.nc``.
    still_water_level
        z of the still water [m]; default the filled water level of the directory's IPART
        (`pysph_driver.gauges.still_water`; a `SphdriveWarning` where it is not INDAT's
        ``h_SWL``, which SPHysics uses as the depth for the sound speed), or ``h_SWL``
        without an IPART.

    Returns
    -------
    (eta_path, profile_path)

    Raises
    ------
    LegacyFormatError
        For malformed legacy files or a directory without PART files.
    GaugeFileError
        For a malformed gauge file.
    ValueError
        If a gauge lies outside the flume (no boundary particles under it).
    """
    run = read_run_directory(run_dir)
    if not run.frames:
        from ..errors import LegacyFormatError

        raise LegacyFormatError(Path(run_dir), 0, "no PART_#### files to convert")
    paddle = paddle_metadata(Path(run_dir))
    gauges = read_gauges(gauges_path, paddle_x=paddle.get("paddle_x_mean"))
    ipart = Path(run_dir) / "IPART"
    if still_water_level is None and ipart.is_file():
        from .setup import read_ipart

        sampler = still_water_sampler(gauges, run.indat, read_ipart(Path(run_dir), run.indat))
        still_water_level = sampler.still_water_level
    sampler = GaugeSampler(gauges, run.indat, run.frames[0][1], still_water_level=still_water_level)
    eta_path = Path(out_path)
    prof_path = profile_path_for(eta_path)
    history = f"sphdrive convert {Path(run_dir)} --gauges {Path(gauges_path)} -o {eta_path}"
    with GaugeRecorder(
        eta_path, prof_path, sampler, run.indat, history=history, attributes=paddle
    ) as recorder:
        for name, time, particles in _records(Path(run_dir), run):
            recorder.record(time, particles, name)
    return eta_path, prof_path


def paddle_metadata(run_dir: Path) -> dict[str, Any]:
    """The ``paddle_*`` attributes of a run: from its ``wavemaker`` file, else from its ``gauges.nc``.

    So a run directory whose legacy object files are gone still converts (gauge positions
    ``x_from_paddle``) and analyses (the paddle period): the gauge file carries the paddle.
    """
    wavemaker = run_dir / "wavemaker"
    if wavemaker.is_file():
        return cf.paddle_attributes(read_wavemaker(wavemaker))
    nc = run_dir / "gauges.nc"
    if nc.is_file():
        import netCDF4

        try:
            with netCDF4.Dataset(nc) as ds:
                return {k: ds.getncattr(k) for k in ds.ncattrs() if k.startswith("paddle_")}
        except OSError:
            return {}
    return {}


def _records(run_dir: Path, run: RunDirectory) -> list[tuple[str, float, ParticleSet]]:
    """The outputs of a run directory in time order: IPART (t = 0, if present), PART_####, EPART."""
    from ..legacy.particles_io import read_particle_file

    first = run.frames[0][1]
    out: list[tuple[str, float, ParticleSet]] = []
    if (run_dir / "IPART").is_file() and run.frames[0][0] > 0:
        out.append(
            (
                "IPART",
                0.0,
                read_particle_file(
                    run_dir / "IPART", first.nb, first.nbf, n_particles=first.np, nbfm=first.nbfm
                ),
            )
        )
    out += [
        (path.name, time, particles)
        for (time, particles), path in zip(run.frames, run.part_files, strict=True)
    ]
    if run.epart is not None and run.epart_time is not None and run.epart_time > out[-1][1]:
        out.append(("EPART", run.epart_time, run.epart))
    return out


_VTK_NAMES = re.compile(r"(IPART|PART_\d{4,}|EPART)\.vtp|particles\.pvd")


def convert_vtk(
    run_dir: str | os.PathLike[str], out_dir: str | os.PathLike[str], *, overwrite: bool = False
) -> Path:
    """Write the ParaView series of a run directory's particles: IPART, PART_#### and EPART as VTP.

    Works for directories written by sphdrive or by the original SPHysics (INDAT, DT
    and PART_#### are needed; IPART, EPART and VORT_#### are used when present). The
    values are those of the legacy files (`pysph_driver.paraview.series` gives the layout).

    Parameters
    ----------
    run_dir
        The run directory.
    out_dir
        Where the VTP files and ``particles.pvd`` go: a new or empty directory (or, with
        ``overwrite``, one of sphdrive's), or ``run_dir`` itself, where only earlier VTK
        files of sphdrive are replaced (with ``overwrite``).

    Returns
    -------
    Path
        The PVD collection (open it in ParaView).

    Raises
    ------
    MissingDependencyError
        The vtk package is not installed.
    LegacyFormatError
        Malformed legacy files, or no PART files.
    RunDirectoryError
        ``out_dir`` is refused (see `pysph_driver.run.rundir.prepare_output_dir`).
    """
    from ..errors import LegacyFormatError, RunDirectoryError
    from ..legacy.text_outputs import read_vort
    from ..paraview.series import PVD_NAME, VtkSeries, require_vtk
    from .rundir import Manifest, prepare_output_dir, require_input_dir

    require_vtk()
    source = require_input_dir(Path(run_dir), ("INDAT", "DT"))
    run = read_run_directory(source)
    if not run.frames:
        raise LegacyFormatError(source, 0, "no PART_#### files to convert")
    out = Path(out_dir)
    if out.is_dir() and out.resolve() == source.resolve():  # in place: only our own VTK files go
        old = sorted(n for n in os.listdir(out) if _VTK_NAMES.fullmatch(n))
        if old and not overwrite:
            raise RunDirectoryError(
                f"{out} holds the VTK files of an earlier convert ({', '.join(old[:3])}"
                f"{' ...' if len(old) > 3 else ''}); pass --overwrite to replace them"
            )
        for name in old:
            (out / name).unlink()
    else:
        prepare_output_dir(out, overwrite, protect=[source / "INDAT"])
    series = VtkSeries(out, record=Manifest(out).add)
    for name, time, particles in _records(source, run):
        vort_path = source / f"VORT_{name[5:]}"
        vort = (
            read_vort(vort_path, n_particles=particles.np)
            if name.startswith("PART_") and vort_path.is_file()
            else None
        )
        series.task(name, time, particles, vort)()
    return out / PVD_NAME
