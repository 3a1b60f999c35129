"""Tests of the full generator (BEACH, objects, NORMALS.init, object files) against legacy SPHysics files."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from pysph_driver.casefile import parse_case_file, parse_case_text
from pysph_driver.errors import CaseFileError, UnsupportedOptionError
from pysph_driver.generator import generate_all
from pysph_driver.legacy import (
    read_floating_bodies,
    read_gate,
    read_indat,
    read_matlabin,
    read_normals,
    read_obstacle,
    read_tsunami_landslide,
    read_wavemaker,
)
from pysph_driver.legacy.indat import INDAT_FIELDS
from tests.helpers.generator import read_ipart, same

from .conftest import LEGACY

ROOT = Path(__file__).resolve().parents[1]
CASE1 = LEGACY / "case1_dambreak"
CASE3 = LEGACY / "case3_flap_beach"
DEMO = LEGACY / "demo_cases"


@pytest.fixture(scope="module")
def case3():
    return generate_all(parse_case_file(CASE3 / "Case3.txt"))


def test_case3_counts_and_ipart(case3) -> None:
    p = case3.particles
    ref = read_ipart(CASE3 / "IPART")
    assert (p.np, p.nb, p.nbf, p.nbfm) == (4063, 418, 387, 418) and ref.shape == (4063, 7)
    table = p.as_table()
    rel = np.abs(table - ref) / np.maximum(np.abs(ref), 1e-30)
    rel[ref == 0] = np.abs(table - ref)[ref == 0]
    assert rel[:, [0, 1, 2, 3, 4, 6]].max() < 2e-7  # positions, velocities, densities, masses
    # fluid pressures to the printed digit; boundary pressures within one float32 ulp of rho
    assert rel[418:, 5].max() < 1e-7
    assert np.abs(table[:418, 5] - ref[:418, 5]).max() < 0.01


def test_case3_layout(case3) -> None:
    p = case3.particles
    assert (p.x[0], p.z[0]) == (3.75, pytest.approx(0.20))  # right wall first (a paddle, no left wall)
    assert (p.x[11], p.z[11], p.x[111]) == (0.0, 0.0, pytest.approx(1.0))  # flat bed 12..112
    assert (p.x[112], p.z[112]) == (pytest.approx(1.01), 0.0)  # slope starts one dx later
    # paddle at full extension, one column from z = 0 to 0.30
    zf = 1 + (np.arange(31) * 0.01 - 0.15) / 0.2844
    np.testing.assert_allclose(p.x[387:418], 0.13 + 0.5 * 0.2422 * zf)
    assert np.all(p.x[418:] > np.interp(p.z[418:], p.z[387:418], p.x[387:418]) + 0.005)
    corrected = np.flatnonzero(p.rho[:418] > 1000)
    assert len(corrected) == 209 and corrected[0] == 146 and corrected[-1] == 354  # last fill's box


def test_case3_indat(case3) -> None:
    ref = read_indat(CASE3 / "INDAT")
    for name, _ in INDAT_FIELDS:
        if name == "tmax":  # edited by hand in the reference (0.15)
            continue
        assert getattr(case3.indat, name) == pytest.approx(getattr(ref, name), rel=1e-6, abs=1e-30), name


def test_case3_normals(case3) -> None:
    ref = read_normals(CASE3 / "NORMALS.init", nb=418)
    n = case3.normals
    assert n is not None and len(n) == 418
    for col in ("iabs", "irank", "i_minus1", "i_plus1"):
        np.testing.assert_array_equal(getattr(n, col), getattr(ref, col), err_msg=col)
    np.testing.assert_allclose(n.x, ref.x, atol=1e-7)
    np.testing.assert_allclose(n.z, ref.z, atol=1e-7)
    # slope and walls to the float32 noise of the original; the paddle rows within 1.2e-6
    assert np.abs(n.xnb - ref.xnb).max() < 1e-6
    assert np.abs(n.znb[:387] - ref.znb[:387]).max() < 1e-6
    assert np.abs(n.znb - ref.znb).max() < 1.2e-6


def test_case3_object_files(case3) -> None:
    assert same(case3.wavemaker, read_wavemaker(CASE3 / "wavemaker"))
    assert same(case3.gate, read_gate(CASE3 / "gate"))
    assert same(case3.obstacle, read_obstacle(CASE3 / "obstacle"))
    assert same(case3.floating_bodies, read_floating_bodies(CASE3 / "Floating_Bodies.txt"))
    assert same(case3.tsunami, read_tsunami_landslide(CASE3 / "Tsunami_Landslide.txt"))
    assert same(case3.matlabin, read_matlabin(CASE3 / "matlabin"))


def test_case1_object_files() -> None:
    g = generate_all(parse_case_file(CASE1 / "Case1.txt"))
    assert g.normals is None and g.particles.nbfm == 801
    assert same(g.wavemaker, read_wavemaker(CASE1 / "wavemaker"))
    assert same(g.gate, read_gate(CASE1 / "gate"))
    assert same(g.obstacle, read_obstacle(CASE1 / "obstacle"))
    assert same(g.floating_bodies, read_floating_bodies(CASE1 / "Floating_Bodies.txt"))
    assert same(g.tsunami, read_tsunami_landslide(CASE1 / "Tsunami_Landslide.txt"))
    assert same(g.matlabin, read_matlabin(CASE1 / "matlabin"))


@pytest.mark.parametrize(
    ("name", "np_", "nb", "nbf", "nbfm"),
    [
        ("Case1", 5123, 801, 801, 801),
        ("Case2", 8022, 996, 931, 996),
        ("Case3", 4063, 418, 387, 418),
        ("Case4", 6608, 317, 281, 317),
        ("Case6", 5856, 602, 487, 518),
        ("Case7", 8604, 753, 717, 753),
        ("Case8", 5583, 1128, 1054, 1054),
    ],
)
def test_demo_case_counts(name: str, np_: int, nb: int, nbf: int, nbfm: int) -> None:
    """The original's counts (Case2, 4, 6-8 splits also in tests/test_generator_side_by_side.py)."""
    g = generate_all(parse_case_file(DEMO / f"{name}.txt"))
    p = g.particles
    assert (p.np, p.nb, p.nbf, p.nbfm) == (np_, nb, nbf, nbfm)
    assert g.indat.np == np_ and g.indat.nb == nb and g.indat.nbf == nbf
    assert g.floating_bodies.nbfm == nbfm
    assert (g.normals is not None) == (g.indat.iBC == 1)
    if g.normals is not None:
        assert np.allclose(np.hypot(g.normals.xnb, g.normals.znb), 1.0, atol=1e-6)


def test_case2_gate() -> None:
    g = generate_all(parse_case_file(DEMO / "Case2.txt"))
    assert (g.gate.iopt_gate, g.gate.ngate_ini, g.gate.ngate_end) == (1, 932, 996)
    assert (g.gate.VXgate, g.gate.VZgate, g.gate.tgate) == (0.0, 1.5, 0.0)
    p = g.particles
    assert np.all(p.x[931:996:2] == 0.388) and np.all(p.x[932:996:2] == pytest.approx(0.3905))


def test_case6_floating_bodies() -> None:
    g = generate_all(parse_case_file(DEMO / "Case6.txt"))
    fb = g.floating_bodies
    assert fb.iopt_FloatingBodies == 1 and [b.nb_FB for b in fb.bodies] == [546, 574, 602]
    b1 = fb.bodies[0]
    assert b1.bigMass == pytest.approx(1000 * 0.06 * 0.06, rel=1e-6)
    assert b1.bigInertiaYY == pytest.approx(3.6 * (2 * 0.06**2) / 12, rel=1e-6)
    assert (b1.Box_XC, b1.Box_ZC) == (pytest.approx(2.41), pytest.approx(0.19))
    p = g.particles
    third = slice(574, 602)  # Omega = 10 about (3.59, 0.25)
    np.testing.assert_allclose(p.u[third], -10 * (p.z[third] - 0.25), atol=1e-6)
    np.testing.assert_allclose(p.w[third], 10 * (p.x[third] - 3.59), atol=1e-6)
    # no fluid within 0.99 dx of a body
    fx, fz = p.x[p.nb :], p.z[p.nb :]
    assert not np.any((fx > 2.38 - 0.0099) & (fx < 2.44 + 0.0099) & (fz > 0.16 - 0.0099))


def test_case7_prescribed_paddle_and_trapezoid() -> None:
    g = generate_all(parse_case_file(DEMO / "Case7.txt"))
    wm = g.wavemaker
    assert (wm.i_paddleType, wm.paddle_fileName, wm.nwavemaker_ini, wm.nwavemaker_end) == (
        3, "FocusWavePaddle.dat", 718, 753,
    )  # fmt: skip
    first_x = float((DEMO / "FocusWavePaddle.dat").read_text().split()[1])
    p = g.particles
    assert np.all(p.x[717:753] == first_x) and g.paddle_file == DEMO / "FocusWavePaddle.dat"
    assert g.obstacle.iopt_obst == 1 and g.obstacle.obstacles == ()  # trapezoids are not listed
    fx, fz = p.x[p.nb :], p.z[p.nb :]
    over = (fx >= 9.605) & (fx <= 10.62)
    top = np.interp(fx[over], [9.605, 10.065, 10.28, 10.62], [0.40625, 0.6085, 0.6085, 0.457])
    assert np.all(fz[over] > top)


def test_case4_wedge() -> None:
    # The original's Case4 (Raichlen wedge, docs/spec/motion.md §wedge): every IPART row, the object files and
    # the
    # wedge's initial positions as written by SPHYSICSgen2D; NORMALS.init differs only in the
    # last wedge particle's i_plus1 (the original's points to particle nb + 1, a fluid particle).
    ref = LEGACY / "case4_wedge"
    g = generate_all(parse_case_file(ref / "Case4.txt"))  # the demo case with tmax, out shortened
    assert g.tsunami.iopt_RaichlenWedge == 1 and g.tsunami.bslope == pytest.approx(0.5, rel=1e-6)
    assert same(g.tsunami, read_tsunami_landslide(ref / "Tsunami_Landslide.txt"))
    p = g.particles
    indat = read_indat(ref / "INDAT")
    assert (p.np, p.nb, p.nbf, p.nbfm) == (indat.np, indat.nb, indat.nbf, indat.nb) == (6608, 317, 281, 317)
    table = read_ipart(ref / "IPART")
    ours = np.column_stack([p.x, p.z, p.u, p.w, p.rho, p.p, p.mass])
    np.testing.assert_allclose(ours[:, :2], table[:, :2], rtol=0, atol=1e-6)
    np.testing.assert_allclose(ours[:, 4], table[:, 4], rtol=2e-7)
    np.testing.assert_allclose(ours[:, 5], table[:, 5], rtol=1e-4, atol=1e-2)  # p: float32 power
    np.testing.assert_allclose(ours[:, 6], table[:, 6], rtol=2e-7)
    for f in dataclasses.fields(indat):
        assert same(getattr(g.indat, f.name), getattr(indat, f.name)), f.name
    assert g.wedge_positions == (ref / "Benchmark_4_initialPositions.dat").read_text()
    wx, wz = p.x[p.nbf : p.nbfm], p.z[p.nbf : p.nbfm]
    assert (np.sum(wx == 8.0), wz.min(), wz.max(), wx.max()) == (13, pytest.approx(2.88), pytest.approx(3.32),
                                                                 pytest.approx(8.92))  # fmt: skip
    n = read_normals(ref / "NORMALS.init")
    assert np.array_equal(g.normals.i_minus1, n.i_minus1)
    differ = np.nonzero(g.normals.i_plus1 != n.i_plus1)[0]
    assert differ.tolist() == [316] and n.i_plus1[316] == 318 and g.normals.i_plus1[316] == 317
    assert g.wavemaker.iopt_wavemaker == 0 and p.x[0] == 0.0  # left wall built


def test_case8_obstacle_file() -> None:
    g = generate_all(parse_case_file(DEMO / "Case8.txt"))
    (ob,) = g.obstacle.obstacles
    assert (ob.XXmin, ob.XXmax, ob.ZZinf, ob.ZZmax) == (1.0, 2.0, pytest.approx(0.03), 2.0)
    assert ob.slope == pytest.approx(np.pi / 2)
    assert g.indat.i_periodicOBs_x == 1 and g.particles.x[: g.particles.nbf].min() == 0.015


def _case3_text() -> list[str]:
    return (CASE3 / "Case3.txt").read_text().splitlines()


def test_dynamic_beach_two_layers() -> None:
    lines = _case3_text()
    lines[12:14] = ["2\tiBC", "1\tndt_DBCPerform"]
    g = generate_all(parse_case_text("\n".join(lines) + "\n", "dbc.txt"))
    p = g.particles
    assert g.normals is None and g.indat.iBC == 2
    # paddle: inner column k dz > ZZmin (30) plus the staggered column (30)
    assert p.nbfm - p.nbf == 60
    assert np.all(p.mass[: p.nbf][p.rho[: p.nbf] == 1000] == np.float32(0.5 * 1000 * 1e-4))
    assert p.z[: p.nbf].min() == pytest.approx(-0.005)


def test_second_wavemaker_is_refused() -> None:
    lines = _case3_text()
    i = next(k for k, ln in enumerate(lines) if "another wavemaker" in ln)
    second = ["1", "1", "0.5", "0.0,0.3", "0", "1", "0.05", "1.4", "0", "0", "0"]
    text = "\n".join(lines[:i] + second + lines[i + 1 :]) + "\n"
    with pytest.raises(UnsupportedOptionError, match=r"second wavemaker .*\(w2.txt:\d+\)"):
        generate_all(parse_case_text(text, "w2.txt"))


def test_missing_paddle_file(tmp_path: Path) -> None:
    case_file = tmp_path / "Case7.txt"
    case_file.write_bytes((DEMO / "Case7.txt").read_bytes())
    with pytest.raises(CaseFileError, match=r"Case7.txt:31: expected paddle motion file"):
        generate_all(parse_case_file(case_file))


def _bcc_beach(k: str):
    ref = LEGACY / f"beach_bcc_dx025_{k}"
    return ref, generate_all(parse_case_file(ref / "case.txt"))


def test_bcc_beach_a_is_the_original_ipart() -> None:
    # BCC over a beach (8 m flume, 3.5 deg slope, piston at x = 0.12 m, iBC = 1): every row as
    # the original. Two rules are the original's: a BCC point is kept clear of the paddle by
    # its SC partner's test (no BCC column at x = 0.1375 m), and with BCC the boundary
    # densities are hydrostatic from dz/2 below the last fill's ZZmin (bed z >= 0.0125 m).
    ref, g = _bcc_beach("a")
    p = g.particles
    table = read_ipart(ref / "IPART")
    indat = read_indat(ref / "INDAT")
    assert (p.np, p.nb, p.nbf) == (indat.np, indat.nb, indat.nbf) == (4019, 355, 330)
    ours = np.column_stack([p.x, p.z, p.u, p.w, p.rho, p.p, p.mass])
    np.testing.assert_allclose(ours[:, :2], table[:, :2], rtol=0, atol=1e-7)
    np.testing.assert_allclose(ours[:, 4], table[:, 4], rtol=2e-7)  # rho, single precision
    np.testing.assert_allclose(ours[:, 5], table[:, 5], rtol=5e-5, atol=1e-3)  # p = B((rho/rho0)^7 - 1)
    np.testing.assert_allclose(ours[:, 6], table[:, 6], rtol=2e-7)
    assert not np.any((p.x[p.nb :] > 0.13) & (p.x[p.nb :] < 0.14))
    assert same(g.wavemaker, read_wavemaker(ref / "wavemaker"))
    assert same(g.matlabin, read_matlabin(ref / "matlabin"))
    n = read_normals(ref / "NORMALS.init")
    assert np.array_equal(g.normals.i_minus1, n.i_minus1) and np.array_equal(g.normals.i_plus1, n.i_plus1)


def test_bcc_beach_b_keeps_fluid_off_the_right_wall() -> None:
    # 7 m flume, 2 deg slope: the inclined fill reaches the right wall at x = 7 m above the
    # bed's end. The original puts fluid particles 3933, 3934 exactly on wall particles 2, 3
    # (its overlap check misses them); sphdrive keeps fluid 0.1 dx short of the wall, so it
    # generates the case with those two fewer and every other row as the original.
    ref, g = _bcc_beach("b")
    p = g.particles
    table = read_ipart(ref / "IPART")
    indat = read_indat(ref / "INDAT")
    assert (indat.np, indat.nb, indat.nbf) == (3934, 323, 298)
    assert (p.np, p.nb, p.nbf) == (3932, 323, 298)
    on_wall = [3932, 3933]  # 0-based rows of the original's two fluid particles on the wall
    np.testing.assert_allclose(table[on_wall, :2], table[[1, 2], :2], atol=1e-9)  # = wall BPs 2, 3
    kept = np.delete(table, on_wall, axis=0)
    ours = np.column_stack([p.x, p.z, p.u, p.w, p.rho, p.p, p.mass])
    np.testing.assert_allclose(ours[:, :2], kept[:, :2], rtol=0, atol=1e-7)
    np.testing.assert_allclose(ours[:, 4], kept[:, 4], rtol=2e-7)
    np.testing.assert_allclose(ours[:, 6], kept[:, 6], rtol=2e-7)
    assert p.x[p.nb :].max() < 7.0 - 0.1 * 0.025
    n = read_normals(ref / "NORMALS.init")
    assert np.array_equal(g.normals.i_minus1, n.i_minus1) and np.array_equal(g.normals.i_plus1, n.i_plus1)
    assert same(g.wavemaker, read_wavemaker(ref / "wavemaker"))
