"""``sphdrive convert``: PART files of any SPHysics run directory -> CF NetCDF gauge files."""

from __future__ import annotations

import os
from pathlib import Path

from .gauges import GaugeSampler, read_gauges, still_water_sampler
from .legacy import read_run_directory
from .motion import paddle_mean_x
from .netcdf_out import GaugeRecorder

__all__ = ["convert_run", "profile_path_for"]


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
        from .errors import LegacyFormatError

        raise LegacyFormatError(Path(run_dir), 0, "no PART_#### files to convert")
    gauges = read_gauges(gauges_path, paddle_x=paddle_mean_x(Path(run_dir)))
    ipart = Path(run_dir) / "IPART"
    if still_water_level is None and ipart.is_file():
        from .runner import read_ipart

        sampler = still_water_sampler(gauges, run.indat, read_ipart(Path(run_dir), run.indat))
        still_water_level = sampler.still_water_level
    sampler = GaugeSampler(gauges, run.indat, run.frames[0][1], still_water_level=still_water_level)
    eta_path = Path(out_path)
    prof_path = profile_path_for(eta_path)
    history = f"sphdrive convert {Path(run_dir)} --gauges {Path(gauges_path)} -o {eta_path}"
    with GaugeRecorder(eta_path, prof_path, sampler, run.indat, history=history) as recorder:
        for time, particles in run.frames:
            recorder.record(time, particles)
    return eta_path, prof_path
