"""CF NetCDF gauge files, written incrementally (one record per output frame).

Two files per run (attributes from :mod:`pysph_driver.netcdf.cf`):

* ``eta_path`` (``featureType = "timeSeries"``): ``eta(time, gauge)``;
* ``profile_path`` (``featureType = "timeSeriesProfile"``): ``u, w, p, vorticity (time, gauge, z)``.

Crash safety: both files are created under their final names in the netCDF-3
64-bit-offset format with an unlimited ``time`` dimension, and synced after
every record, so at any moment (a run still going, or one that died) each file
is a valid, readable dataset holding all complete records so far; netCDF-3's
header is rewritten only on sync, so a record cut short is simply not counted.
(netCDF-4/HDF5 is not used: a crash can corrupt an HDF5 file that was open for
writing, and HDF5 file locking blocks readers while the writer is open.)
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Final

import netCDF4
import numpy as np
from numpy.typing import NDArray

from ..gauges.sampler import PROFILE_FIELDS, GaugeSampler
from ..particles import ParticleSet
from . import cf

__all__ = ["FORMAT", "GaugeRecorder", "metadata_from"]

FORMAT: Final = "NETCDF3_64BIT_OFFSET"


def metadata_from(params: Any) -> dict[str, Any]:
    """Case parameters as a flat dict, from a dataclass (e.g. ``Indat``) or a mapping."""
    if params is None:
        return {}
    if dataclasses.is_dataclass(params) and not isinstance(params, type):
        return dataclasses.asdict(params)
    return dict(params)


def _masked(a: NDArray[np.float64]) -> np.ma.MaskedArray:
    return np.ma.masked_invalid(np.asarray(a, dtype=np.float64))


class GaugeRecorder:
    """Write gauge samples to the two CF files, one record per call to :meth:`record`.

    Parameters
    ----------
    eta_path, profile_path
        The timeSeries (eta) and timeSeriesProfile files; overwritten if present.
    sampler
        The run's :class:`~pysph_driver.gauges.GaugeSampler` (gauges, bed and z levels).
    metadata
        Case/INDAT parameters (a mapping, or a dataclass such as ``Indat``), written as
        ``case_<name>`` global attributes.
    history
        Text for the ``history`` attribute (e.g. the command line).
    append_after
        Open the existing files and append after their first ``append_after`` records (a
        resumed run; records beyond are overwritten), instead of creating them.
    attributes
        Further global attributes, written as given (the paddle's, `cf.paddle_attributes`).

    Examples
    --------
    >>> with GaugeRecorder("run.nc", "run_profiles.nc", sampler, indat) as rec:  # doctest: +SKIP
    ...     for t, particles in frames:
    ...         rec.record(t, particles)
    """

    def __init__(
        self,
        eta_path: str | os.PathLike[str],
        profile_path: str | os.PathLike[str],
        sampler: GaugeSampler,
        metadata: Mapping[str, Any] | Any = None,
        *,
        history: str | None = None,
        append_after: int | None = None,
        attributes: Mapping[str, Any] | None = None,
    ) -> None:
        self.sampler = sampler
        self.eta_path = Path(eta_path)
        self.profile_path = Path(profile_path)
        if self.eta_path.resolve() == self.profile_path.resolve():
            raise ValueError(f"eta and profile files must differ: {self.eta_path}")
        meta = metadata_from(metadata)
        extra = {
            "gauge_still_water_level": sampler.still_water_level,
            "gauge_kernel_sum_threshold": sampler.threshold,
            "gauge_surface_offset": sampler.surface_offset,
            **(attributes or {}),
        }
        self._n = 0
        self.last_time: float | None = None  #: time of record ``n_records - 1``
        self._eta: netCDF4.Dataset | None = None
        self._prof: netCDF4.Dataset | None = None
        try:
            if append_after is None:
                self._eta = self._create(self.eta_path, "timeSeries", cf.ETA_VARIABLES, meta, extra, history)
                self._prof = self._create(
                    self.profile_path, "timeSeriesProfile", cf.PROFILE_VARIABLES, meta, extra, history
                )
            else:  # a resumed run: go on after record append_after - 1 (later ones are rewritten)
                self._eta = self._reopen(self.eta_path, append_after)
                self._prof = self._reopen(self.profile_path, append_after)
                self._n = append_after
        except BaseException:
            self.close()
            raise

    def _reopen(self, path: Path, n_records: int) -> netCDF4.Dataset:
        ds = netCDF4.Dataset(path, "a")
        raw = np.asarray(ds["gauge" if "gauge" in ds.variables else "gauge_name"][:])
        names = [str(n) for n in (netCDF4.chartostring(raw) if raw.ndim == 2 else raw)]
        if names != list(self.sampler.names) or ds.dimensions["time"].size < n_records:
            ds.close()
            raise ValueError(f"{path} does not hold the gauges and records of the checkpoint")
        if n_records > 0:
            self.last_time = float(ds["time"][n_records - 1])
        return ds

    # ------------------------------------------------------------------ set-up

    def _create(
        self,
        path: Path,
        feature_type: str,
        specs: tuple[cf.VariableSpec, ...],
        metadata: Mapping[str, Any],
        extra: Mapping[str, Any],
        history: str | None,
    ) -> netCDF4.Dataset:
        s = self.sampler
        ds = netCDF4.Dataset(path, "w", format=FORMAT)
        try:
            ds.setncatts(cf.global_attributes(feature_type, metadata, extra=extra, history=history))
            strlen = max(len(n) for n in s.names)
            sizes = {
                "time": None,
                "gauge": s.n_gauges,
                cf.NAME_STRLEN: strlen,
                "z": s.z.size,
                cf.OUTPUT_STRLEN: cf.OUTPUT_STRLEN_SIZE,
            }
            used = {d for spec in specs for d in spec.dims}
            for dim, size in sizes.items():
                if dim in used:
                    ds.createDimension(dim, size)
            for spec in specs:
                fill = cf.FILL_VALUE if spec.fill else None
                var = ds.createVariable(spec.name, spec.dtype, spec.dims, fill_value=fill)
                var.setncatts(dict(spec.attrs))
            ds["gauge"][:] = netCDF4.stringtochar(np.array(s.names, dtype=f"S{strlen}"))
            ds["x"][:] = s.x
            ds["bed_elevation"][:] = s.bed
            ds["still_water_depth"][:] = s.still_water_depth
            if "z" in ds.variables:
                ds["z"][:] = s.z
            ds.sync()
        except BaseException:
            ds.close()
            raise
        return ds

    # ------------------------------------------------------------------ records

    @property
    def n_records(self) -> int:
        """Number of records written so far."""
        return self._n

    def record(self, time: float, particles: ParticleSet, output: str = "") -> dict[str, NDArray[np.float64]]:
        """Sample ``particles`` at simulated ``time`` [s], append one record to both files and sync.

        ``output`` names the legacy output of the record (``IPART``, ``PART_0001``, ``EPART``).
        Returns the sample (see :meth:`GaugeSampler.sample`).
        """
        sample = self.sampler.sample(particles)
        self.write(time, sample, output)
        return sample

    def write(self, time: float, sample: Mapping[str, NDArray[np.float64]], output: str = "") -> None:
        """Append an already computed sample as record ``n_records`` and sync both files."""
        if self._eta is None or self._prof is None:
            raise ValueError("the gauge recorder is closed")
        if len(output) > cf.OUTPUT_STRLEN_SIZE:
            raise ValueError(f"output name {output!r} is longer than {cf.OUTPUT_STRLEN_SIZE} characters")
        n = self._n
        label = netCDF4.stringtochar(np.array([output], dtype=f"S{cf.OUTPUT_STRLEN_SIZE}"))[0]
        for ds in (self._eta, self._prof):
            ds["time"][n] = float(time)
            if "output" in ds.variables:  # older files (resumed runs) have no output variable
                ds["output"][n, :] = label
        self._eta["eta"][n, :] = _masked(sample["eta"])
        for name in PROFILE_FIELDS:
            self._prof[name][n, :, :] = _masked(sample[name])
        self._eta.sync()
        self._prof.sync()
        self._n = n + 1
        self.last_time = float(time)

    def close(self) -> None:
        """Close both files (idempotent)."""
        for attr in ("_eta", "_prof"):
            ds = getattr(self, attr)
            if ds is not None:
                ds.close()
                setattr(self, attr, None)

    def __enter__(self) -> GaugeRecorder:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
