"""Still water and start-up: the gauges' still-water level, the settled start, analyze's flag.

* The still-water level defaults to the filled water level: SPHysics' Case3 fills to
  0.18 m with h_SWL = 0.2 m, and read eta = -20 mm at rest with h_SWL as the level.
* A settled start (``--settle T``) relaxes the generated particles with the paddle at rest,
  then starts the clock at 0; the run resumes bit for bit like any other.
* ``analyze`` says whether the record had a settled start and warns when its window
  includes the start-up of a run without one.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from pysph_driver.analysis import analyze
from pysph_driver.errors import InputPathError, SphdriveWarning
from pysph_driver.gauges import Gauge, filled_water_level, still_water_sampler
from pysph_driver.legacy.indat import read_indat
from pysph_driver.netcdf import cf
from pysph_driver.run.case_dir import generate_case_directory
from pysph_driver.run.controls import RunControls
from pysph_driver.run.convert import convert_run
from pysph_driver.run.runner import resume_run, run_case
from pysph_driver.run.settle import settle
from pysph_driver.run.setup import RunSetup, read_ipart

from .conftest import LEGACY, REPO

CASES = REPO / "tests" / "regression" / "cases"


def still_flume(tmp_path: Path, tmax: float, out: float) -> Path:
    """sf2005_mini with its piston at zero amplitude (a still tank) and its own tmax, out."""
    lines = (CASES / "sf2005_mini.txt").read_text().splitlines()
    for k, line in enumerate(lines):
        if "Input the tmax and out" in line:
            lines[k] = f"{tmax},{out}\t\tInput the tmax and out [s]"
        if "piston amplitude" in line:
            lines[k] = "0.0\t\tfrequency 1: piston amplitude [m]"
    path = tmp_path / "still.txt"
    path.write_text("\n".join(lines) + "\n")
    (tmp_path / "g.csv").write_text("name,x\nG1,0.1\nG2,0.3\n")
    return path


def test_the_still_water_level_defaults_to_the_filled_level(tmp_path: Path) -> None:
    case3 = LEGACY / "case3_flap_beach"
    indat = read_indat(case3 / "INDAT")
    ipart = read_ipart(case3, indat)
    gauges = [Gauge("A", 0.5), Gauge("B", 1.0), Gauge("C", 1.5)]
    with pytest.warns(SphdriveWarning, match=r"filled water level z = 0\.1800 m, -20\.0 mm from h_SWL"):
        sampler = still_water_sampler(gauges, indat, ipart)
    # the top fluid row is at 0.18 m; the calibrated scan reads a still lattice's top row to O(dz/10)
    assert sampler.still_water_level == pytest.approx(0.18, abs=0.1 * indat.dz)
    assert np.all(np.abs(sampler.sample(ipart)["eta"]) < 0.1 * indat.dz)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # an explicit level: no warning, the old reading
        old = still_water_sampler(gauges, indat, ipart, still_water_level=indat.h_SWL)
    np.testing.assert_allclose(old.sample(ipart)["eta"], -0.020, atol=0.1 * indat.dz)
    # convert takes the level of the directory's IPART too
    (tmp_path / "g.csv").write_text("name,x\nA,0.5\nB,1.0\n")
    with pytest.warns(SphdriveWarning, match="filled water level"):
        eta_nc, _ = convert_run(case3, tmp_path / "g.csv", tmp_path / "c3.nc")
    with xr.open_dataset(eta_nc, decode_times=False) as ds:
        assert float(ds.attrs["gauge_still_water_level"]) == pytest.approx(0.18, abs=0.1 * indat.dz)


def test_water_that_is_not_level_keeps_h_swl() -> None:
    case2 = LEGACY / "case2_gate"  # a wet-bed dam break: 0.15 m behind the gate, 0.02 m in front
    indat = read_indat(case2 / "INDAT")
    ipart = read_ipart(case2, indat)
    gauges = [Gauge("up", 0.2), Gauge("down", 1.0)]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sampler = still_water_sampler(gauges, indat, ipart)
    assert filled_water_level(sampler, ipart) is None
    assert sampler.still_water_level == pytest.approx(indat.h_SWL)


def test_settling_holds_the_paddle_and_moves_the_fluid(tmp_path: Path) -> None:
    case = still_flume(tmp_path, tmax=0.02, out=0.01)
    generated = generate_case_directory(case, tmp_path / "gen").particles
    indat = read_indat(tmp_path / "gen" / "INDAT")
    setup = RunSetup.from_directory(tmp_path / "gen", indat)
    assert setup.paddle is not None
    setup.controls = RunControls(settle_time=0.02)
    settled, steps = settle(indat, generated, setup, progress=False)
    assert steps > 10
    paddle = slice(setup.paddle.first - 1, setup.paddle.last)
    np.testing.assert_array_equal(settled.x[paddle], generated.x[paddle])  # held exactly
    np.testing.assert_array_equal(settled.u[paddle], 0.0)
    fluid = slice(generated.nb, None)
    assert np.max(np.abs(settled.z[fluid] - generated.z[fluid])) > 1e-6  # the lattice relaxed
    setup.bodies = type("Bodies", (), {"iopt_FloatingBodies": 1})()
    with pytest.raises(InputPathError, match="floating bodies"):
        settle(indat, generated, setup, progress=False)


def test_a_settled_start_resets_the_clock_and_resumes_bit_for_bit(tmp_path: Path) -> None:
    case = still_flume(tmp_path, tmax=0.03, out=0.01)
    gauges = tmp_path / "g.csv"
    controls = RunControls(settle_time=0.02)
    with pytest.warns(SphdriveWarning, match="settled water level"):
        whole = run_case(case, tmp_path / "whole", gauges=gauges, progress=False, controls=controls)
    plain = run_case(case, tmp_path / "plain", gauges=gauges, progress=False)
    assert whole.settle_time == 0.02 and whole.settle_steps > 10
    record = json.loads((tmp_path / "whole" / "run.json").read_text())
    assert record["settle_time"] == 0.02 and record["settle_steps"] == whole.settle_steps
    assert record["controls"]["settle_time"] == 0.02
    # the clock starts at 0 after settling: the first PART ends the first step after t = out
    first = float((tmp_path / "whole" / "DT").read_text().splitlines()[1].split()[0])
    assert 0.01 <= first < 0.011
    # the gauges' level is that of the settled water, which differs from the filled one
    assert whole.still_water_level != plain.still_water_level
    with xr.open_dataset(tmp_path / "whole" / "gauges.nc", decode_times=False) as ds:
        assert float(ds.attrs["case_settle_time"]) == 0.02
    log = (tmp_path / "whole" / "run.log").read_text()
    assert "settling: 0.02 s with the paddle, gate and wedge at rest" in log
    with pytest.warns(SphdriveWarning):
        run_case(case, tmp_path / "parts", tmax=0.015, gauges=gauges, progress=False, controls=controls)
    resumed = resume_run(tmp_path / "parts", tmax=0.03, progress=False)
    assert resumed.settle_steps == whole.settle_steps  # from the checkpoint: no second settling
    a, b = tmp_path / "whole", tmp_path / "parts"
    parts = sorted(p.name for p in a.glob("PART_*"))
    assert parts == sorted(p.name for p in b.glob("PART_*")) and parts
    for name in (*parts, "EPART", "DT", "ENERGY", "RESTART"):
        assert (a / name).read_bytes() == (b / name).read_bytes(), name
    with (
        xr.open_dataset(a / "gauges.nc", decode_times=False) as da,
        xr.open_dataset(b / "gauges.nc", decode_times=False) as db,
    ):
        np.testing.assert_array_equal(da.eta.values, db.eta.values)


def _record(settle_time: float | None) -> xr.Dataset:
    """A gauge file (in memory) of a 1-s regular wave over 8 periods at two gauges."""
    t = (np.arange(8 * 40) + 1) / 40
    eta = 0.01 * np.cos(2 * np.pi * (t[:, None] - np.array([0.0, 0.2])[None, :]))
    attrs = {"Conventions": "CF-1.8", "featureType": "timeSeries", "title": "t", "history": "test"}
    if settle_time is not None:
        attrs["case_settle_time"] = settle_time
    return xr.Dataset(
        {
            "eta": (("time", "gauge"), eta),
            "gauge_name": ("gauge", ["A", "B"]),
            "bed_elevation": ("gauge", np.zeros(2)),
            "still_water_depth": ("gauge", np.full(2, 0.3)),
        },
        coords={"time": xr.Variable(("time",), t, {"units": cf.TIME_UNITS}), "x": ("gauge", [1.0, 1.5])},
        attrs=attrs,
    )


def test_analyze_flags_the_start_up() -> None:
    with pytest.warns(SphdriveWarning, match="within the 3-period start-up"):
        early = analyze(_record(None), period=1.0, t_start=0.025, n_periods=4)
    assert int(early.attrs["analysis_settled_start"]) == 0
    assert "no settled start" in early.attrs["analysis_start_up"]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        late = analyze(_record(None), period=1.0)  # the default window skips the start-up
        settled = analyze(_record(0.5), period=1.0, t_start=0.025, n_periods=4)
    assert int(late.attrs["analysis_settled_start"]) == 0 and "within" not in late.attrs["analysis_start_up"]
    assert int(settled.attrs["analysis_settled_start"]) == 1
    assert "relaxed for 0.5 s" in settled.attrs["analysis_start_up"]
