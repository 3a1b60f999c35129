"""convert_run on real SPHysics run directories (tests/data/legacy_sphysics)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from pysph_driver.errors import LegacyFormatError, SphdriveWarning
from pysph_driver.gauges import Gauge, write_gauges
from pysph_driver.legacy import INDAT_FIELDS, read_run_directory
from pysph_driver.run.convert import convert_run, profile_path_for
from tests.helpers.netcdf import assert_cf_compliant

from .conftest import LEGACY

CASE1 = LEGACY / "case1_dambreak"
CASE3 = LEGACY / "case3_flap_beach"


def test_profile_path_naming(tmp_path: Path) -> None:
    assert profile_path_for(tmp_path / "OUT.nc") == tmp_path / "OUT_profiles.nc"
    assert profile_path_for(tmp_path / "OUT") == tmp_path / "OUT_profiles.nc"


def test_convert_case3_flap_beach(tmp_path: Path) -> None:
    # Case3: paddle at x = 0.13, flat bed to x ~ 1.01, then a 4.2364 deg beach; water filled to z = 0.18
    gauges = write_gauges([Gauge("WG1", 0.6), Gauge("WG2", 1.5), Gauge("WG3", 2.5)], tmp_path / "g.csv")
    eta_path, prof_path = convert_run(CASE3, gauges, tmp_path / "case3.nc", still_water_level=0.18)
    assert prof_path == tmp_path / "case3_profiles.nc"
    run = read_run_directory(CASE3)
    with xr.open_dataset(eta_path, decode_times=False) as ds:
        # IPART (t = 0), PART_0001/2 (t = 0.05, 0.10 s) and the final state EPART (t = 0.15 s)
        np.testing.assert_allclose(ds.time.values, [0.0, *run.times, run.epart_time])
        assert list(ds.output.values) == ["IPART", "PART_0001", "PART_0002", "EPART"]
        slope = np.tan(np.radians(4.2364))
        np.testing.assert_allclose(ds.bed_elevation.values, [0.0, 0.49 * slope, 1.49 * slope], atol=0.01)
        eta = ds.eta.values
        assert np.all(np.isfinite(eta)) and np.all(np.abs(eta) < 0.02), eta
        assert ds.attrs["gauge_still_water_level"] == 0.18
        for name, _ in INDAT_FIELDS:  # every INDAT parameter as provenance
            assert f"case_{name}" in ds.attrs, name
        assert ds.attrs["case_i_kernel"] == 3
    with xr.open_dataset(prof_path) as ds:
        u = ds.u.isel(gauge=0).values  # WG1
        z = ds.z.values
        wet = z < 0.17
        assert np.all(np.isfinite(u[:, wet & (z > 1.5 * run.indat.h)]))
        assert np.all(np.isnan(u[:, z > 0.2])), "points in air must be fill, not 0"
        assert np.nanmax(np.abs(u)) < 0.5 and np.nanmax(np.abs(ds.w.values)) < 0.5
        p = ds.p.isel(gauge=0).isel(time=2).values  # PART_0002 (after IPART and PART_0001)
        deep = np.isfinite(p) & (z < 0.1)
        np.testing.assert_allclose(p[deep], 1000 * 9.81 * (0.18 - z[deep]), rtol=0.25, atol=150)


@pytest.mark.filterwarnings("ignore::DeprecationWarning")
def test_convert_case1_dambreak(tmp_path: Path) -> None:
    # Case1: a 1 m wide, 2 m high water column released at t = 0; frames at t = 0.02, 0.04 s
    gauges = write_gauges([Gauge("column", 0.5), Gauge("mid", 2.0), Gauge("far", 3.5)], tmp_path / "g.csv")
    # by default the filled water level: the column's top row (BCC, dz = 0.03 m) is at 1.995 m,
    # 5 mm below h_SWL = 2.0 m, which a warning says; the scan reads a top row to O(dz/10)
    with pytest.warns(SphdriveWarning, match="filled water level z = 1.9950 m, -5.0 mm"):
        eta_path, prof_path = convert_run(CASE1, gauges, tmp_path / "case1.nc")
    with xr.open_dataset(eta_path) as ds:
        level = float(ds.attrs["gauge_still_water_level"])
        assert level == pytest.approx(1.995, abs=0.1 * 0.03)
        eta = ds.eta.values
        assert np.all(np.abs(eta[:, 0]) < 0.03), eta  # the column top has barely moved
        assert np.all(np.isnan(eta[:, 1:])), "dry gauges report fill"
        np.testing.assert_allclose(ds.still_water_depth.values, level - ds.bed_elevation.values)
    with xr.open_dataset(prof_path) as ds:
        assert np.all(np.isnan(ds.u.values[:, 1:, :]))
        column = ds.u.values[:, 0, :]
        assert np.isfinite(column).sum() > 100
        # the column accelerates outwards (+x) from rest at mid height
        mid = (ds.z.values > 0.5) & (ds.z.values < 1.5)
        assert np.all(np.abs(column[:, mid]) < 0.5)
    assert_cf_compliant(eta_path, prof_path)


def test_convert_errors(tmp_path: Path) -> None:
    g = write_gauges([Gauge("outside", 50.0)], tmp_path / "g.csv")
    with pytest.raises(ValueError, match="outside"):
        convert_run(CASE3, g, tmp_path / "x.nc")
    with pytest.raises(FileNotFoundError):
        convert_run(tmp_path, g, tmp_path / "y.nc")
    empty = tmp_path / "empty"
    empty.mkdir()
    for name in ("INDAT", "DT"):
        (empty / name).write_bytes((CASE3 / name).read_bytes())
    with pytest.raises(LegacyFormatError, match="no PART"):
        convert_run(empty, g, tmp_path / "z.nc")
