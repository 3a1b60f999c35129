"""Gauge files as xarray users expect them (issue 15, items 1 and 5).

``ds.eta.sel(gauge="G1")`` with plain ``xarray.open_dataset``, the initial (t = 0) and
final states in the record, float seconds through `pysph_driver.open_gauges`, the IOOS
CF checker still clean, and the paddle described in the file, so that ``convert`` and
``analyze`` need no legacy ``wavemaker`` file.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import netCDF4
import numpy as np
import pytest
import xarray as xr

import pysph_driver
from pysph_driver.analysis import analyze_files
from pysph_driver.gauges import read_gauges, still_water_sampler
from pysph_driver.legacy import read_run_directory, read_wavemaker
from pysph_driver.legacy.particles_io import read_particle_file
from pysph_driver.legacy.text_outputs import read_dt
from pysph_driver.netcdf import cf
from pysph_driver.run.convert import convert_run
from pysph_driver.run.runner import resume_run, run_case, solve_directory

REPO = Path(__file__).resolve().parents[1]
CASE3 = REPO / "tests" / "data" / "legacy_sphysics" / "case3_flap_beach"


def small_dambreak(folder: Path) -> Path:
    """inputs/dambreak.txt at dx = 0.01 m (443 particles) and a gauge file of two gauges."""
    lines = (REPO / "inputs" / "dambreak.txt").read_text().splitlines()
    assert lines[17].startswith("0.005,0.005")
    lines[17] = "0.01,0.01" + lines[17][len("0.005,0.005") :]
    (folder / "db.txt").write_text("\n".join(lines) + "\n")
    (folder / "db.gauges.csv").write_text("name,x\nG1,0.05\nG2,0.08\n")
    return folder / "db.txt"


def assert_cf_clean(*paths: Path) -> None:
    """The IOOS compliance checker's cf:1.8 suite, strict (warnings fail too)."""
    from compliance_checker.runner import CheckSuite, ComplianceChecker

    CheckSuite().load_all_available_checkers()
    for path in paths:
        report = path.with_suffix(".cf.txt")
        passed, errors = ComplianceChecker.run_checker(
            str(path),
            ["cf:1.8"],
            verbose=1,
            criteria="strict",
            output_filename=str(report),
            output_format="text",
        )
        assert passed and not errors, report.read_text()


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("gauges")
    run_case(small_dambreak(folder), folder / "run", tmax=0.045, threads=1, progress=False)
    return folder / "run"


def test_gauge_names_are_the_index_of_plain_xarray(run: Path) -> None:
    with xr.open_dataset(run / "gauges.nc") as ds:
        assert list(ds.indexes["gauge"]) == ["G1", "G2"]
        np.testing.assert_array_equal(ds.eta.sel(gauge="G2").values, ds.eta.values[:, 1])
        assert ds.x.sel(gauge="G1") == 0.05
    with xr.open_dataset(run / "gauges_profiles.nc") as ds:
        np.testing.assert_array_equal(ds.u.sel(gauge="G1").values, ds.u.values[:, 0, :])
        assert ds["gauge"].attrs["cf_role"] == "timeseries_id"


@pytest.mark.filterwarnings("ignore::DeprecationWarning")
def test_files_stay_cf_clean(run: Path) -> None:
    assert_cf_clean(run / "gauges.nc", run / "gauges_profiles.nc")


def test_record_holds_the_initial_and_the_final_state(run: Path) -> None:
    dt = read_dt(run / "DT")  # a row per PART file, the last for EPART
    legacy = read_run_directory(run)
    ipart = read_particle_file(run / "IPART", legacy.indat.nb, legacy.indat.nbf)
    gauges = read_gauges(run / "db.gauges.csv")
    for name in ("gauges.nc", "gauges_profiles.nc"):
        ds = pysph_driver.open_gauges(run / name)
        assert ds.time.dtype == np.float64 and ds.time.values[0] == 0.0
        np.testing.assert_allclose(ds.time.values[1:], dt.time, rtol=1e-7)  # DT prints 8 digits
        assert list(ds.output.values) == ["IPART", "PART_0001", "PART_0002", "EPART"]
    ds = pysph_driver.open_gauges(run / "gauges.nc")
    # The first record is the initial state; the run samples the generated particles, IPART
    # holds them to 8 digits, so sampling the file agrees to ~1e-10 m (1e-9 m allowed).
    # (the run's default still-water level: the filled level of IPART, `gauges.still_water`)
    sampler = still_water_sampler(gauges, legacy.indat, ipart)
    first = sampler.sample(ipart)["eta"]
    np.testing.assert_allclose(ds.eta.values[0], first, rtol=0, atol=1e-9)
    # The last is the final state; EPART holds it to 8 digits, so sampling the file agrees
    # to far below a millimetre (1e-6 m: positions differ by ~1e-9 m).
    assert legacy.epart is not None
    last = sampler.sample(legacy.epart)["eta"]
    np.testing.assert_allclose(ds.eta.values[-1], last, rtol=0, atol=1e-6)


def test_convert_writes_the_same_records_as_the_run(run: Path, tmp_path: Path) -> None:
    eta, _ = convert_run(run, run / "db.gauges.csv", tmp_path / "c.nc")
    a, b = pysph_driver.open_gauges(run / "gauges.nc"), pysph_driver.open_gauges(eta)
    assert list(a.output.values) == list(b.output.values)
    np.testing.assert_allclose(a.time.values, b.time.values, rtol=1e-7)
    np.testing.assert_allclose(a.eta.values, b.eta.values, rtol=0, atol=1e-6)  # 8-digit PART files


def test_resumed_run_has_one_initial_and_one_final_record(run: Path, tmp_path: Path) -> None:
    resumed = tmp_path / "resumed"
    shutil.copytree(run, resumed)
    resume_run(resumed, tmax=0.085, threads=1, progress=False)
    folder = tmp_path / "straight"
    folder.mkdir()
    run_case(small_dambreak(folder), folder / "run", tmax=0.085, threads=1, progress=False)
    a = pysph_driver.open_gauges(resumed / "gauges.nc")
    b = pysph_driver.open_gauges(folder / "run" / "gauges.nc")
    assert list(a.output.values) == ["IPART", "PART_0001", "PART_0002", "PART_0003", "PART_0004", "EPART"]
    assert list(b.output.values) == list(a.output.values)
    np.testing.assert_array_equal(a.time.values, b.time.values)
    np.testing.assert_array_equal(a.eta.values, b.eta.values)


def test_open_gauges_reads_files_of_the_earlier_layout(tmp_path: Path) -> None:
    path = tmp_path / "old.nc"
    with netCDF4.Dataset(path, "w", format="NETCDF3_64BIT_OFFSET") as ds:
        ds.createDimension("time", None)
        ds.createDimension("gauge", 2)
        ds.createDimension("name_strlen", 3)
        ds.createVariable("time", "f8", ("time",)).setncatts({"units": cf.TIME_UNITS, "calendar": "standard"})
        names = ds.createVariable("gauge_name", "S1", ("gauge", "name_strlen"))
        names.setncatts({"cf_role": "timeseries_id", "_Encoding": "utf-8"})
        ds.createVariable("eta", "f8", ("time", "gauge"))
        names[:] = netCDF4.stringtochar(np.array(["A", "B"], dtype="S3"))
        ds["time"][0:2] = [0.5, 1.0]
        ds["eta"][0:2, :] = [[1.0, 2.0], [3.0, 4.0]]
    ds = pysph_driver.open_gauges(path)
    assert ds.eta.sel(gauge="B").values.tolist() == [2.0, 4.0]
    assert ds.time.values.tolist() == [0.5, 1.0]


def test_paddle_is_described_so_convert_needs_no_wavemaker_file(tmp_path: Path) -> None:
    (tmp_path / "g.csv").write_text("name,x_from_paddle\nWG1,0.5\nWG2,1.4\n")
    out = tmp_path / "solved"
    solve_directory(
        CASE3,
        output=out,
        tmax=0.002,
        threads=1,
        progress=False,
        gauges=tmp_path / "g.csv",
        still_water_level=0.18,
    )
    wm = read_wavemaker(CASE3 / "wavemaker")
    with netCDF4.Dataset(out / "gauges.nc") as ds:
        assert ds.paddle_type == 2 and ds.paddle_type_name == "piston-flap"
        assert ds.paddle_x_mean == wm.X_PaddleCentre
        np.testing.assert_array_equal(np.atleast_1d(ds.paddle_period), [c.Period for c in wm.components])
        amplitudes = [c.A_wavemaker for c in wm.components]
        np.testing.assert_array_equal(np.atleast_1d(ds.paddle_amplitude), amplitudes)
        assert ds.paddle_stroke == wm.stroke and ds.paddle_flap_length == wm.flap_length
        x_run = ds["x"][:].tolist()
    # PART files (here the original SPHysics run's) and that gauges.nc alone, with no wavemaker,
    # gate, ... object files: convert places x_from_paddle gauges from the file's paddle.
    bare = tmp_path / "bare"
    bare.mkdir()
    for path in CASE3.iterdir():
        if path.name in ("INDAT", "DT", "IPART", "EPART") or path.name.startswith("PART_"):
            shutil.copyfile(path, bare / path.name)
    shutil.copyfile(out / "gauges.nc", bare / "gauges.nc")
    eta, _ = convert_run(bare, tmp_path / "g.csv", tmp_path / "c.nc", still_water_level=0.18)
    with netCDF4.Dataset(eta) as ds:
        np.testing.assert_allclose(ds["x"][:], x_run, rtol=0, atol=0)
        np.testing.assert_allclose(ds["x"][:], [wm.X_PaddleCentre + 0.5, wm.X_PaddleCentre + 1.4])
        assert ds.paddle_x_mean == wm.X_PaddleCentre  # carried on into the converted file


def test_analyze_takes_the_period_from_the_gauge_file(tmp_path: Path) -> None:
    # Ten periods of a 1.2-s wave but the file says the paddle ran at 1.25 s: analyze must take
    # the file's word (as it would a wavemaker file's), not estimate 1.2 s from the record.
    t = np.arange(1, 961) * 1.2 / 48
    eta = 0.01 * np.cos(2 * np.pi * t[:, None] / 1.2 - np.array([[0.0, 0.3]]))
    ds = xr.Dataset(
        {
            "eta": (("time", "gauge"), eta),
            "bed_elevation": ("gauge", [0.0, 0.0]),
            "still_water_depth": ("gauge", [0.2, 0.2]),
        },
        coords={
            "time": ("time", t, {"units": cf.TIME_UNITS}),
            "gauge": ["G1", "G2"],
            "x": ("gauge", [1.0, 1.1]),
        },
        attrs={"featureType": "timeSeries", "paddle_period": np.array([1.25])},
    )
    ds.to_netcdf(tmp_path / "gauges.nc")
    assert not (tmp_path / "wavemaker").exists()
    result = analyze_files(tmp_path / "gauges.nc")
    assert float(result.attrs["analysis_period"]) == 1.25
    assert "gauge file" in result.attrs["analysis_period_source"]
    assert list(result.gauge_name.values) == ["G1", "G2"]
