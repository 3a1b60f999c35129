"""The Raichlen sliding wedge in the solver (docs/spec/motion.md §wedge, docs/spec/motion.md §gate,
docs/spec/formats.md §external)."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from pysph_driver.casefile import parse_case_file
from pysph_driver.check.support import check_case_supported, check_directory_supported
from pysph_driver.errors import LegacyFormatError
from pysph_driver.legacy import read_dt, read_indat, read_normals, read_particle_file
from pysph_driver.run.runner import solve_directory
from pysph_driver.solver.core import Solver, SolverConfig
from pysph_driver.solver.motion import WedgeMotion, read_wedge_table, wedge_from_directory
from tests.conftest import LEGACY

CASE4 = LEGACY / "case4_wedge"
TABLE = LEGACY / "demo_cases" / "Benchmark_4_run30.txt"


def test_table_is_read_in_metres() -> None:
    t = read_wedge_table(TABLE)
    assert t.shape == (601, 2) and t[0].tolist() == [0.0, 0.0]
    assert t[1, 0] == 0.005 and t[1, 1] == pytest.approx(0.052307143e-2)  # cm -> m
    assert np.all(np.diff(t[:, 0]) > 0)


def test_bad_tables(tmp_path: Path) -> None:
    (tmp_path / "short.txt").write_text("3\n0 0\n0.1 1\n")
    with pytest.raises(LegacyFormatError, match="needs 3 rows"):
        read_wedge_table(tmp_path / "short.txt")
    (tmp_path / "back.txt").write_text("3\n0 0\n0.1 1\n0.05 2\n")
    with pytest.raises(LegacyFormatError, match="increase"):
        read_wedge_table(tmp_path / "back.txt")


def test_wedge_is_no_longer_refused(tmp_path: Path) -> None:
    check_case_supported(parse_case_file(LEGACY / "demo_cases" / "Case4.txt"))
    check_directory_supported(CASE4, read_indat(CASE4 / "INDAT"))
    for f in ("Tsunami_Landslide.txt", "INDAT"):
        shutil.copy(CASE4 / f, tmp_path / f)
    with pytest.raises(LegacyFormatError, match="Benchmark_4_run30.txt"):
        wedge_from_directory(tmp_path, 281, 317)  # the table is needed to run


@pytest.fixture(scope="module")
def solver() -> tuple[Solver, WedgeMotion]:
    indat = read_indat(CASE4 / "INDAT")
    particles = read_particle_file(CASE4 / "IPART", indat.nb, indat.nbf)
    wedge = wedge_from_directory(CASE4, indat.nbf, indat.nb)
    assert wedge is not None and (wedge.first, wedge.last) == (282, 317)
    s = Solver(
        SolverConfig.from_indat(indat), particles, normals=read_normals(CASE4 / "NORMALS.init"), wedge=wedge
    )
    return s, wedge


@pytest.mark.parametrize("t", [0.0, 0.0025, 0.005, 0.0123, 0.2501, 1.0, 2.99, 3.5])
def test_wedge_follows_its_table(solver: tuple[Solver, WedgeMotion], t: float) -> None:
    s, wedge = solver
    x0 = read_particle_file(CASE4 / "IPART")[wedge.first - 1 : wedge.last, :2]
    s.place_boundaries_at(t)
    j = slice(wedge.first - 1, wedge.last)
    x, z, u, w = (s.field(n)[j] for n in ("x", "z", "u", "w"))
    tt, xx = wedge.table[:, 0], wedge.table[:, 1]
    big_x = np.interp(t, tt, xx)  # X(t), constant outside the table
    k = np.searchsorted(tt, t)  # t in (t_{k-1}, t_k]
    rate = (xx[k] - xx[k - 1]) / (tt[k] - tt[k - 1]) if 0 < k < len(tt) else 0.0
    np.testing.assert_allclose(x, x0[:, 0] - big_x, rtol=0, atol=1e-12)
    np.testing.assert_allclose(z, x0[:, 1] - big_x * wedge.slope, rtol=0, atol=1e-12)
    np.testing.assert_allclose(u, -rate, rtol=0, atol=1e-12)
    np.testing.assert_allclose(w, -rate * wedge.slope, rtol=0, atol=1e-12)
    # the whole block translates: its shape is unchanged
    np.testing.assert_allclose(np.diff(x), np.diff(x0[:, 0]), atol=1e-12)
    s.place_boundaries_at(0.0)


@pytest.mark.slow
@pytest.mark.parametrize("compat", [False, True])
def test_run_moves_the_wedge_as_the_table(tmp_path: Path, compat: bool) -> None:
    for f in (
        "INDAT",
        "IPART",
        "NORMALS.init",
        "wavemaker",
        "gate",
        "Floating_Bodies.txt",
        "Tsunami_Landslide.txt",
        "Benchmark_4_run30.txt",
    ):
        shutil.copy(CASE4 / f, tmp_path / f)
    indat = read_indat(CASE4 / "INDAT")
    summary = solve_directory(tmp_path, tmax=0.016, progress=False, sphysics_compat=compat)
    assert summary.completed and summary.particles_lost == 0
    t_part = read_dt(tmp_path / "DT").time[0]
    part = read_particle_file(tmp_path / "PART_0001")
    x0 = read_particle_file(CASE4 / "IPART")
    table = read_wedge_table(TABLE)
    big_x = np.interp(t_part, table[:, 0], table[:, 1])
    j = slice(indat.nbf, indat.nb)
    np.testing.assert_allclose(part[j, 0], x0[j, 0] - big_x, atol=1e-7)  # printed to 8 digits
    np.testing.assert_allclose(part[j, 1], x0[j, 1] - 0.5 * big_x, atol=1e-6)
    ref = read_particle_file(CASE4 / "PART_0001")  # the original lags one step (docs/spec/formats.md §PART)
    assert np.abs(part[j, 0] - ref[j, 0]).max() < 1e-4
