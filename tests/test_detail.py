"""Detailed recording: DETPART_#### files (docs/spec/clocks.md §loop item 7, docs/spec/formats.md §PART,
docs/spec/clocks.md §detail)."""

from __future__ import annotations

import dataclasses
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from pysph_driver.check.support import check_indat_supported
from pysph_driver.legacy import read_dt, read_indat, read_particle_file
from pysph_driver.run.detail import DetailClock
from pysph_driver.run.runner import solve_directory
from pysph_driver.solver.core import Solver, SolverConfig
from tests.conftest import LEGACY

CASE1 = LEGACY / "case1_dambreak"
INPUTS = ("INDAT", "IPART", "wavemaker", "gate", "Floating_Bodies.txt", "Tsunami_Landslide.txt")


def test_clock_rules() -> None:
    # disabled when end < start (all demo cases)
    off = DetailClock(0.0, 1.0, -1.0)
    assert not off.enabled and off.target(0.0) == math.inf and not off.due(5.0, 3)
    # tdetail counts from the start of the run: the first file needs time >= max(t_sta, dtrec)
    c = DetailClock(0.003, 0.001, 0.01)
    assert c.target(0.0) == pytest.approx(0.003)
    assert not c.due(0.0029, 10) and c.due(0.0031, 11)
    assert c.mark(0.0031, 11) == "DETPART_0001"
    assert not c.due(0.0031, 11)  # one file per step
    assert c.target(0.0031) == pytest.approx(0.0061)
    assert not c.due(0.006, 20) and c.due(0.0062, 21)
    assert c.mark(0.0062, 21) == "DETPART_0002"
    assert not c.due(0.0105, 30)  # past the end of the window
    assert c.target(0.0105) == math.inf
    # dtrec_det = 0: every step in the window
    e = DetailClock(0.0, 0.002, 0.004)
    assert not e.due(0.0019, 1) and e.due(0.002, 2)
    e.mark(0.002, 2)
    assert e.due(0.0021, 3) and not e.due(0.0041, 4)


def test_detailed_recording_is_accepted() -> None:
    indat = dataclasses.replace(read_indat(CASE1 / "INDAT"), t_sta_det=0.001, t_end_det=0.002)
    check_indat_supported(indat, "INDAT")  # no refusal any more


def _case1(tmp: Path, dtrec: float, start: float, end: float) -> Path:
    tmp.mkdir()
    for f in INPUTS:
        shutil.copy(CASE1 / f, tmp / f)
    lines = (tmp / "INDAT").read_text().splitlines()
    lines[31] = "  0.00500000"  # out: PART every 5 ms
    lines[33:36] = [f"  {dtrec!r}", f"  {start!r}", f"  {end!r}"]  # INDAT lines 34-36
    (tmp / "INDAT").write_text("\n".join(lines) + "\n")
    return tmp


def _rows(d: Path) -> list[str]:
    return (d / "PART_0001").read_text().splitlines()


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    base = tmp_path_factory.mktemp("detail")
    out = {
        "none": _case1(base / "none", 0.0, 1.0, -1.0),
        "every": _case1(base / "every", 0.0, 0.0035, 0.0068),
        "interval": _case1(base / "interval", 0.0012, 0.0035, 0.0068),
    }
    for d in out.values():
        summary = solve_directory(d, tmax=0.0071, progress=False)
        assert summary.completed
    return out


def _detail_times(run: Path, part_time: float) -> np.ndarray:
    """The DT times of the DETPART calls: all rows but the PART_0001 row and the EPART row."""
    t = read_dt(run / "DT").time[:-1]
    return np.delete(t, np.argmin(np.abs(t - part_time)))


@pytest.mark.slow
def test_detpart_names_times_and_dt_order(runs: dict[str, Path]) -> None:
    every, interval = runs["every"], runs["interval"]
    part_time = read_dt(runs["none"] / "DT").time[0]
    # dtrec_det = 0: one file per step whose end time lies in [t_sta_det, t_end_det]
    names = sorted(p.name for p in every.glob("DETPART_*"))
    assert names == [f"DETPART_{k:04d}" for k in range(1, len(names) + 1)] and len(names) > 10
    # the DT rows are in call order (DETPART rows with PART_0001 among them, EPART last)
    t = read_dt(every / "DT").time
    assert np.all(np.diff(t) >= 0) and len(t) == len(names) + 2
    step_ends = _detail_times(every, part_time)
    assert 0.0035 <= step_ends[0] and step_ends[-1] <= 0.0068
    # consecutive steps: the steps just before and after the window were not recorded
    dts = np.diff(step_ends)
    assert np.all(dts > 0) and np.all(dts < 2e-4)
    assert step_ends[0] - 1.5 * dts[0] < 0.0035 and step_ends[-1] + 1.5 * dts[-1] > 0.0068
    # dtrec_det = 0.0012: the first step end >= t_sta_det, then the first >= previous + dtrec_det
    expected: list[float] = []
    for te in step_ends:
        if te >= (0.0035 if not expected else max(0.0035, expected[-1] + 0.0012)):
            expected.append(te)
    ours = sorted(p.name for p in interval.glob("DETPART_*"))
    assert ours == [f"DETPART_{k:04d}" for k in range(1, len(expected) + 1)] and len(ours) == 3
    np.testing.assert_allclose(_detail_times(interval, part_time), expected, rtol=0, atol=1e-12)


@pytest.mark.slow
def test_detpart_format_and_no_effect_on_the_run(runs: dict[str, Path]) -> None:
    indat = read_indat(CASE1 / "INDAT")
    first = runs["interval"] / "DETPART_0001"
    lines = first.read_text().splitlines()
    assert len(lines) == indat.np and all(len(ln) == 112 for ln in lines)  # 7E16.8, np rows
    assert read_particle_file(first).shape == (indat.np, 7)
    # recording (with the MLS filter applied before the DETPART of a filter step) leaves
    # the run unchanged: PART_0001 and EPART are identical to the run without it
    for d in ("every", "interval"):
        assert _rows(runs[d]) == _rows(runs["none"])
        assert (runs[d] / "EPART").read_text() == (runs["none"] / "EPART").read_text()
    # RESTART names PART_0001, not a DETPART
    restart = (runs["every"] / "RESTART").read_text().split()
    assert int(restart[2]) == 1


def test_pending_filter_applied_once() -> None:
    indat = read_indat(CASE1 / "INDAT")
    parts = read_particle_file(CASE1 / "IPART", indat.nb, indat.nbf)
    cfg = SolverConfig.from_indat(indat)
    a, b = Solver(cfg, parts), Solver(cfg, parts)
    for s in (a, b):
        s.step(indat.ndt_FilterPerform)  # the filter is due after this step
    rho_before = a.field("rho")
    assert a.apply_pending_filter() is True
    assert not np.array_equal(a.field("rho"), rho_before)
    assert a.apply_pending_filter() is False  # applied once
    for s in (a, b):
        s.step(3)
    np.testing.assert_array_equal(a.field("rho"), b.field("rho"))
    np.testing.assert_array_equal(a.field("x"), b.field("x"))
