"""CF NetCDF gauge files: CF checker, attribute spelling, xarray decoding, incremental writes."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import netCDF4
import numpy as np
import pytest
import xarray as xr

from pysph_driver import __version__
from pysph_driver.gauges import GaugeSampler
from pysph_driver.netcdf import cf
from pysph_driver.netcdf.gauge_writer import GaugeRecorder
from tests.helpers.flume import GAUGES, params
from tests.helpers.netcdf import DEPTH, assert_cf_compliant, frames

# Attribute names of CF-1.8 (Appendix A) and of the NetCDF User Guide that sphdrive may use,
# plus its own global ones; ``case_*`` and ``gauge_*`` are sphdrive's provenance attributes.
ALLOWED_ATTRIBUTES = {
    "Conventions",
    "featureType",
    "title",
    "institution",
    "source",
    "history",
    "references",
    "comment",
    "units",
    "long_name",
    "standard_name",
    "axis",
    "positive",
    "calendar",
    "cf_role",
    "coordinates",
    "_FillValue",
    "_Encoding",
    "sphdrive_version",
}


@pytest.fixture(scope="module")
def written(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path, list]:
    d = tmp_path_factory.mktemp("nc")
    fr = frames()
    sampler = GaugeSampler(GAUGES, params(DEPTH), fr[0][1])
    samples = []
    meta = {"dx": 0.01, "i_kernel": 3, "name": "unit test", "flag": True, "big": 2**40, "missing": None}
    with GaugeRecorder(d / "g.nc", d / "g_profiles.nc", sampler, meta, history="pytest") as rec:
        for t, ps in fr:
            samples.append(rec.record(t, ps))
    return d / "g.nc", d / "g_profiles.nc", samples


@pytest.mark.filterwarnings("ignore::DeprecationWarning")
def test_cf_checker_reports_no_issues(written: tuple[Path, Path, list]) -> None:
    assert_cf_compliant(*written[:2])


def test_attributes_are_cf_spelled_and_every_data_variable_has_units_and_long_name(
    written: tuple[Path, Path, list],
) -> None:
    for path, feature in zip(written[:2], ("timeSeries", "timeSeriesProfile"), strict=True):
        with netCDF4.Dataset(path) as ds:
            assert ds.featureType == feature and ds.Conventions == "CF-1.8"
            assert ds.sphdrive_version == __version__ and ds.history.endswith("pytest")
            assert "Stansby" in ds.references and "Computers & Geosciences 48" in ds.references
            names = set(ds.ncattrs())
            for var in ds.variables.values():
                names |= set(var.ncattrs())
                assert "long_name" in var.ncattrs(), var.name
                if var.dtype != np.dtype("S1"):
                    assert "units" in var.ncattrs(), var.name
            own = ("case_", "gauge_", "paddle_")
            assert not {n for n in names if n not in ALLOWED_ATTRIBUTES and not n.startswith(own)}
            assert ds["gauge"].cf_role == "timeseries_id"  # named after its dimension: xarray's index
            assert ds["time"].axis == "T" and "since" in ds["time"].units
            assert ds.case_dx == 0.01 and ds.case_flag == 1 and ds.case_name == "unit test"
            assert ds.case_big == 2.0**40 and "case_missing" not in names


def test_cf_module_declares_units_and_long_name_for_every_variable() -> None:
    for spec in cf.ETA_VARIABLES + cf.PROFILE_VARIABLES:
        assert "long_name" in spec.attrs, spec.name
        assert spec.dtype == "S1" or "units" in spec.attrs, spec.name
        assert set(spec.attrs) <= ALLOWED_ATTRIBUTES, spec.name
    profile = {s.name: s for s in cf.PROFILE_VARIABLES}
    assert profile["z"].attrs["positive"] == "up" and profile["z"].attrs["axis"] == "Z"
    assert profile["u"].attrs["standard_name"] == "sea_water_x_velocity"
    assert profile["w"].attrs["standard_name"] == "upward_sea_water_velocity"


def test_xarray_decodes_both_files(written: tuple[Path, Path, list]) -> None:
    eta_path, prof_path, samples = written
    with xr.open_dataset(eta_path) as ds:
        assert ds.sizes == {"time": 2, "gauge": 5}
        assert list(ds.gauge.values) == [g.name for g in GAUGES]
        assert np.issubdtype(ds.time.dtype, np.datetime64)
        np.testing.assert_allclose(ds.eta.values, np.stack([s["eta"] for s in samples]))
        np.testing.assert_allclose(ds.x.values, [g.x for g in GAUGES])
        np.testing.assert_allclose(ds.still_water_depth.values, DEPTH)
    with xr.open_dataset(prof_path, decode_times=False) as ds:
        np.testing.assert_allclose(ds.time.values, [0.0, 0.05])
        assert ds.u.dims == ("time", "gauge", "z") and ds.z.attrs["positive"] == "up"
        u = ds.u.values
        np.testing.assert_array_equal(np.isnan(u), np.isnan(samples_u := np.stack([s["u"] for s in samples])))
        assert np.isnan(u).any() and np.isfinite(u).any()
        np.testing.assert_allclose(u, samples_u)
        for name in ("w", "p", "vorticity"):
            np.testing.assert_allclose(ds[name].values, np.stack([s[name] for s in samples]))
    with netCDF4.Dataset(prof_path) as raw:  # fill values, not zeros, on disk
        raw.set_auto_mask(False)
        assert np.sum(raw["u"][:] == cf.FILL_VALUE) == np.isnan(u).sum()


def test_file_is_valid_while_being_written(tmp_path: Path) -> None:
    fr = frames()
    sampler = GaugeSampler(GAUGES, params(DEPTH), fr[0][1])
    rec = GaugeRecorder(tmp_path / "a.nc", tmp_path / "a_profiles.nc", sampler, {"dx": 0.01})
    try:
        for t, ps in fr:
            rec.record(t, ps)
        for path in (tmp_path / "a.nc", tmp_path / "a_profiles.nc"):
            with xr.open_dataset(path, decode_times=False) as ds:
                np.testing.assert_allclose(ds.time.values, [0.0, 0.05])
        rec.record(0.1, fr[1][1])
        with xr.open_dataset(tmp_path / "a.nc", decode_times=False) as ds:
            assert ds.sizes["time"] == 3
    finally:
        rec.close()
    rec.close()  # idempotent
    with pytest.raises(ValueError, match="closed"):
        rec.write(0.2, {})


def test_file_survives_a_crash_without_close(tmp_path: Path) -> None:
    script = textwrap.dedent(
        f"""
        import os, sys
        sys.path.insert(0, {str(Path(__file__).parents[1])!r})
        from tests.helpers.flume import GAUGES, params
        from tests.helpers.netcdf import DEPTH, frames
        from pysph_driver.gauges import GaugeSampler
        from pysph_driver.netcdf.gauge_writer import GaugeRecorder
        fr = frames()
        rec = GaugeRecorder({str(tmp_path / "c.nc")!r}, {str(tmp_path / "c_profiles.nc")!r},
                            GaugeSampler(GAUGES, params(DEPTH), fr[0][1]), {{}})
        for t, ps in fr:
            rec.record(t, ps)
        os._exit(1)  # die without closing the files
        """
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert done.returncode == 1, done.stderr
    for name in ("c.nc", "c_profiles.nc"):
        with xr.open_dataset(tmp_path / name, decode_times=False) as ds:
            np.testing.assert_allclose(ds.time.values, [0.0, 0.05])
            assert np.isfinite(ds["eta" if name == "c.nc" else "u"].values).any()
