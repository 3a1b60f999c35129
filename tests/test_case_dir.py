"""Tests of pysph_driver.run.case_dir and pysph_driver.check.describe."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from pysph_driver.casefile import parse_case_file, parse_case_text
from pysph_driver.check.describe import describe_case
from pysph_driver.errors import CaseFileError, RunDirectoryError
from pysph_driver.generator import generate_all
from pysph_driver.legacy import (
    read_indat,
    read_normals,
    read_particle_table,
    read_restart,
    read_wavemaker,
)
from pysph_driver.run.case_dir import generate_case_directory, write_case_directory
from pysph_driver.run.rundir import MANIFEST

from .conftest import LEGACY

ROOT = Path(__file__).resolve().parents[1]
CASE1 = LEGACY / "case1_dambreak"
CASE3 = LEGACY / "case3_flap_beach"
DEMO = LEGACY / "demo_cases"
DAMBREAK = ROOT / "inputs" / "dambreak.txt"

OBJECT_FILES = {"wavemaker", "gate", "obstacle", "matlabin", "Floating_Bodies.txt", "Tsunami_Landslide.txt"}


def test_case1_directory_ipart_is_byte_identical(tmp_path: Path) -> None:
    gen = generate_case_directory(CASE1 / "Case1.txt", tmp_path / "run")
    names = {p.name for p in (tmp_path / "run").iterdir()}
    assert names == {"INDAT", "IPART", MANIFEST} | OBJECT_FILES  # no NORMALS.init for iBC = 2
    assert (tmp_path / "run" / "IPART").read_bytes() == (CASE1 / "IPART").read_bytes()
    assert read_indat(tmp_path / "run" / "INDAT") == gen.indat


def test_case3_directory(tmp_path: Path) -> None:
    out = tmp_path / "case3"
    gen = generate_case_directory(CASE3 / "Case3.txt", out)
    assert {p.name for p in out.iterdir()} == {"INDAT", "IPART", "NORMALS.init", MANIFEST} | OBJECT_FILES
    table = read_particle_table(out / "IPART", 4063)
    np.testing.assert_allclose(table, gen.particles.as_table(), rtol=1e-7)
    normals = read_normals(out / "NORMALS.init", nb=418)
    ref = read_normals(CASE3 / "NORMALS.init", nb=418)
    np.testing.assert_array_equal(normals.i_minus1, ref.i_minus1)
    np.testing.assert_array_equal(normals.i_plus1, ref.i_plus1)
    assert read_wavemaker(out / "wavemaker") == gen.wavemaker  # exact round trip
    ref_wm = read_wavemaker(CASE3 / "wavemaker")
    assert (ref_wm.nwavemaker_ini, ref_wm.nwavemaker_end) == (gen.wavemaker.nwavemaker_ini, 418)
    for name in ("gate", "obstacle", "Floating_Bodies.txt", "Tsunami_Landslide.txt"):
        assert (out / name).read_text() == (CASE3 / name).read_text(), name


def test_refuses_non_empty_directory(tmp_path: Path) -> None:
    out = tmp_path / "run"
    out.mkdir()
    (out / "old").write_text("x")
    with pytest.raises(RunDirectoryError, match="not empty"):
        generate_case_directory(CASE1 / "Case1.txt", out)
    # --overwrite never touches a file sphdrive did not write: refused, nothing deleted
    with pytest.raises(RunDirectoryError, match=r"did not write \(old\)"):
        generate_case_directory(CASE1 / "Case1.txt", out, overwrite=True)
    assert sorted(p.name for p in out.iterdir()) == ["old"]
    (out / "old").unlink()
    generate_case_directory(CASE1 / "Case1.txt", out)
    generate_case_directory(CASE1 / "Case1.txt", out, overwrite=True)  # its own files: replaced
    assert (out / "IPART").is_file() and (out / "sphdrive-manifest.json").is_file()
    (tmp_path / "file").write_text("x")
    with pytest.raises(RunDirectoryError):
        generate_case_directory(CASE1 / "Case1.txt", tmp_path / "file", overwrite=True)


def test_paddle_file_is_copied(tmp_path: Path) -> None:
    gen = generate_case_directory(DEMO / "Case7.txt", tmp_path / "c7")
    copied = tmp_path / "c7" / "FocusWavePaddle.dat"
    assert copied.read_bytes() == (DEMO / "FocusWavePaddle.dat").read_bytes()
    assert read_wavemaker(tmp_path / "c7" / "wavemaker").paddle_fileName == "FocusWavePaddle.dat"
    assert gen.paddle_file == DEMO / "FocusWavePaddle.dat"
    lone = tmp_path / "lone"
    lone.mkdir()
    (lone / "Case7.txt").write_bytes((DEMO / "Case7.txt").read_bytes())
    with pytest.raises(CaseFileError, match="FocusWavePaddle.dat"):
        generate_case_directory(lone / "Case7.txt", tmp_path / "c7b")
    assert not (tmp_path / "c7b").exists()


def test_restart_file_for_checkpointing(tmp_path: Path) -> None:
    text = DAMBREAK.read_text().splitlines()
    text[0] = "2\t\tnew run with checkpointing"
    gen = generate_all(parse_case_text("\n".join(text) + "\n", "ck.txt"))
    files = write_case_directory(gen, tmp_path)
    assert tmp_path / "RESTART" in files
    restart = read_restart(tmp_path / "RESTART")
    assert (restart.itime, restart.time, restart.ngrab) == (0, 0.0, 0)
    assert restart.dt == pytest.approx(gen.indat.dt)
    plain = generate_all(parse_case_file(DAMBREAK))
    assert not any(p.name == "RESTART" for p in write_case_directory(plain, tmp_path / "plain"))


def test_describe_case3() -> None:
    case = parse_case_file(CASE3 / "Case3.txt")
    text = describe_case(case, generate_all(case))
    for expected in (
        "Case3.txt",
        "beach 3.75 x 0.3 m, flat length 1 m, slope 4.2364 deg",
        "particles: 4063 (3645 fluid, 418 boundary: 387 fixed, 31 moving, 0 floating)",
        "kernel: cubic spline",
        "time integrator: symplectic",
        "density filter: Shepard every 30 steps",
        "viscosity: laminar + SPS, nu = 1e-06 m2/s",
        "boundaries: repulsive force, wall viscosity 1e-05",
        "EoS: Tait, c0 = 22.4 m/s (coefficient 16 x sqrt(g h_SWL))",
        "dt = 4.5e-05 s (variable), CFL = 0.2",
        "tmax = 0.15 s, output every 0.05 s",
        "h = 0.0130108 m",
        "wavemaker: piston-flap at x = 0.13 m",
        "period 1.4 s, stroke 0.2422 m",
    ):
        assert expected in text, expected


def test_describe_objects_and_warnings() -> None:
    text = describe_case(parse_case_file(DEMO / "Case2.txt"))
    assert "gate: x = 0.388 m, z 0..0.16 m, velocity (0, 1.5) m/s from t = 0 s" in text
    assert "viscosity: artificial, alpha = 0.08" in text
    assert "boundaries: dynamic, density correction every 1 steps" in text
    assert "warning:" in text and "compiler line" in text
    assert "particles:" not in text
    text8 = describe_case(parse_case_file(DEMO / "Case8.txt"))
    assert "obstacle: rectangle (walls) x 1..2 m, z 0.03..2 m" in text8 and "periodic: X" in text8
    assert text8.count("floating body: square 0.25 x 0.25 m") == 2
    bad = parse_case_file(DAMBREAK)
    bad = dataclasses.replace(bad, run=dataclasses.replace(bad.run, CFL_number=0.0))
    assert "invalid:" in describe_case(bad)
