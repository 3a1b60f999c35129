"""Tests of the particle generator (pysph_driver.generator) against the legacy SPHysics Case1 output."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from pysph_driver.casefile import BoxGeometry, parse_case_file, parse_case_text
from pysph_driver.errors import CaseFileError, UnsupportedOptionError
from pysph_driver.generator import check_overlap, generate
from pysph_driver.legacy.indat import INDAT_FIELDS

from .conftest import LEGACY

ROOT = Path(__file__).resolve().parents[1]
CASE1 = LEGACY / "case1_dambreak"
DEMO = LEGACY / "demo_cases"
DAMBREAK = ROOT / "inputs" / "dambreak.txt"


def read_ipart(path: Path) -> np.ndarray:
    """IPART rows: 7 fixed 16-character columns (format 7e16.8)."""
    return np.genfromtxt(path, delimiter=[16] * 7, dtype=np.float64)


def edit(path: Path, line: int, text: str) -> str:
    lines = path.read_text().splitlines()
    lines[line - 1] = text
    return "\n".join(lines) + "\n"


def test_case1_reproduces_reference_ipart() -> None:
    indat, particles = generate(parse_case_file(CASE1 / "Case1.txt"))
    ref = read_ipart(CASE1 / "IPART")
    ref_indat = [float(v) for v in (CASE1 / "INDAT").read_text().split()]
    assert particles.np == 5123 == ref.shape[0]
    assert particles.nb == 801 and particles.nbf == int(ref_indat[27]) == 801 and particles.nbfm == 801
    table = particles.as_table()
    np.testing.assert_allclose(table, ref, rtol=1e-6, atol=0)
    # The lattice itself is exact (positions are double precision in the generator).
    np.testing.assert_allclose(table[:, :2], ref[:, :2], rtol=0, atol=1e-12)


def test_case1_indat_values() -> None:
    indat, _ = generate(parse_case_file(CASE1 / "Case1.txt"))
    ref = [float(v) for v in (CASE1 / "INDAT").read_text().split()]
    assert len(ref) == len(INDAT_FIELDS) == 47
    for (name, kind), expected in zip(INDAT_FIELDS, ref, strict=True):
        value = getattr(indat, name)
        assert isinstance(value, kind), name
        assert value == pytest.approx(expected, rel=1e-6, abs=1e-30), name
    assert indat.ndt_DBCPerform == 15 and indat.visc_wall == 0.0 and indat.B == pytest.approx(280285.714285)


def test_case1_layout_order() -> None:
    _, p = generate(parse_case_file(CASE1 / "Case1.txt"))
    # left wall inner/outer, right wall inner/outer (134 each), floor inner (132) and outer (133).
    assert (p.x[0], p.z[0], p.x[133], p.z[133]) == (0.0, 0.0, 0.0, pytest.approx(3.99))
    assert (p.x[134], p.z[134]) == (-0.015, -0.015)
    assert (p.x[268], p.z[268]) == (pytest.approx(3.99), 0.0)
    assert (p.x[402], p.z[402]) == (pytest.approx(4.005), -0.015)
    assert (p.x[536], p.z[536]) == (pytest.approx(0.03), 0.0)
    assert (p.x[668], p.z[668]) == (pytest.approx(0.015), -0.015)
    assert (p.x[801], p.z[801]) == (pytest.approx(0.045), pytest.approx(0.015))
    assert np.all(p.mass[:801] == np.float32(0.45))


def test_dambreak_generates_the_column() -> None:
    case = parse_case_file(DAMBREAK)
    indat, p = generate(case)
    g = case.geometry
    assert isinstance(g, BoxGeometry)
    expected = round(0.1 / g.dx) * round(0.2 / g.dz)
    assert p.n_fluid == pytest.approx(expected, rel=0.02)
    fx, fz = p.x[p.nb :], p.z[p.nb :]
    assert fx.min() > 0 and fx.max() <= 0.1 + 1e-12 and fz.min() > 0 and fz.max() <= 0.2 + 1e-12
    assert indat.np == p.np and indat.nb == p.nb == p.nbf
    assert indat.lattice == 1 and indat.iBC == 2 and indat.ndt_DBCPerform == 1
    # SC mass rho dx dz, hydrostatic density increasing with depth
    np.testing.assert_allclose(p.mass[p.nb :], p.rho[p.nb :] * g.dx * g.dz, rtol=1e-6)
    deepest = np.argmin(fz)
    assert p.p[p.nb + deepest] == pytest.approx(1000 * 9.81 * (0.2 - fz[deepest]), rel=1e-3)
    assert check_overlap(p.x, p.z, g.dx, g.dz) is None


def test_repulsive_boundary_single_layer() -> None:
    text = edit(DAMBREAK, 13, "1").replace("1 \t\t\tndt_DBCPerform", "1.0e-5 \t\t\tvisc_wall", 1)
    case = parse_case_text(text, "rep.txt")
    assert case.numerics.iBC == 1 and case.numerics.visc_wall == 1.0e-5
    indat, p = generate(case)
    n, top = 120, 60
    assert p.nb == (top + 1) * 2 + (n - 1)
    assert np.all(p.mass[: p.nb] == np.float32(1000 * 0.005 * 0.005))
    assert indat.visc_wall == 1.0e-5 and indat.ndt_DBCPerform == 0


def test_bcc_and_corrected_boundary_densities() -> None:
    lines = DAMBREAK.read_text().splitlines()
    lines[15], lines[26] = "2\t\tBCC", "1\t\tCorrect pressure at boundaries"
    lines[27], lines[28] = "0.0,0.1\t\tXMin, XMax", "0.0,0.2\t\tZMin, ZMax"
    case = parse_case_text("\n".join(lines), "bcc.txt")
    _, p = generate(case)
    fluid = slice(p.nb, None)
    assert np.isclose(p.mass[fluid], 0.5 * p.rho[fluid] * 0.005**2, rtol=1e-6).all()
    assert p.n_fluid > 1500
    inside = (p.x[: p.nb] >= 0) & (p.x[: p.nb] <= 0.1) & (p.z[: p.nb] >= 0) & (p.z[: p.nb] <= 0.2)
    assert inside.any()
    b_rho = p.rho[: p.nb]
    assert np.all(b_rho[inside] >= 1000) and b_rho[inside].max() > 1009 and np.all(b_rho[~inside] == 1000)
    np.testing.assert_allclose(p.mass[: p.nb], 0.5 * b_rho * 0.005**2, rtol=1e-6)


def test_extra_wall_and_inclined_floor() -> None:
    text = edit(DAMBREAK, 21, "1 \t\tAdd wall\n0.3\t\tXwall\n0.1\t\tZwall\n0\t\tAdd another wall")
    case = parse_case_text(text, "wall.txt")
    _, p = generate(case)
    _, base = generate(parse_case_file(DAMBREAK))
    assert p.nb == base.nb + 20 + 20
    inclined = parse_case_text(edit(DAMBREAK, 19, "5.0"), "slope.txt")
    _, q = generate(inclined)
    assert q.z[: q.nb].max() == pytest.approx(0.3)
    assert check_overlap(q.x, q.z, 0.005, 0.005) is None


def test_unsupported_options_name_the_line() -> None:
    lines = DAMBREAK.read_text().splitlines()
    i = next(k for k, ln in enumerate(lines) if "Periodic" in ln)
    lines[i] = "0,0,1\t\tperiodic X, Y, Z"
    case = parse_case_text("\n".join(lines) + "\n", "perz.txt")
    with pytest.raises(UnsupportedOptionError) as info:
        generate(case)
    assert info.value.line == i + 1
    expected = f"Z-periodic boundaries is not supported by the generator yet (perz.txt:{i + 1})"
    assert str(info.value) == expected


def test_floating_body_in_box() -> None:
    text = edit(CASE1 / "Case1.txt", 25, "1\nTODO")
    body = "\n".join(["1", "0.25, 0.25", "1.0", "3.5, 0.5", "0, 0", "0.1, 0", "0, 2.0", "0.2", "0"])
    _, p = generate(parse_case_text(text.replace("TODO", body), "fb.txt"))
    assert p.nbf == p.nbfm == 801 and p.nb == 801 + 36  # 4 sides of nint(0.25/0.03) + 1 points
    fb = slice(p.nbfm, p.nb)
    assert np.all(p.mass[fb] == np.float32(1000 * 0.03 * 0.03))  # floating BPs: full rho dx dz
    # rigid rotation about the centre (3.625, 0.625): u = U - Omega (z - Zc), w = W + Omega (x - Xc)
    np.testing.assert_allclose(p.u[fb], 0.1 - 2.0 * (p.z[fb] - 0.625), atol=1e-12)
    np.testing.assert_allclose(p.w[fb], 2.0 * (p.x[fb] - 3.625), atol=1e-12)


def test_overlapping_fill_is_an_error() -> None:
    case = parse_case_text(edit(CASE1 / "Case1.txt", 28, "0.03,4.0"), "c.txt")
    with pytest.raises(CaseFileError, match=r"c.txt:28: expected particles at least 0.1 dx and 0.1 dz apart"):
        generate(case)


def test_check_overlap() -> None:
    x = np.array([0.0, 1.0, 1.0005, 2.0])
    z = np.array([0.0, 1.0, 1.0, 0.0])
    assert check_overlap(x, z, 0.01, 0.01) == 2
    assert check_overlap(x[[0, 1, 3]], z[[0, 1, 3]], 0.01, 0.01) is None


def test_generate_validates_first() -> None:
    case = parse_case_file(DAMBREAK)
    bad = dataclasses.replace(case, run=dataclasses.replace(case.run, CFL_number=0.0))
    with pytest.raises(CaseFileError, match="CFL_number"):
        generate(bad)


def _box_case(initial_lines: list[str]) -> str:
    """Case1 with its initial-condition block replaced by ``initial_lines``."""
    lines = (CASE1 / "Case1.txt").read_text().splitlines()
    start = next(i for i, ln in enumerate(lines) if "Initial conditions" in ln)
    end = next(i for i, ln in enumerate(lines) if "tmax" in ln)
    return "\n".join(lines[:start] + initial_lines + lines[end:]) + "\n"


def test_particle_set() -> None:
    # docs/spec/generator.md §other-inputs: the listed positions and velocities, rho0, 0 Pa, mass vnorm rho0
    # dx dz (BCC: 0.5)
    text = _box_case(["1", "2", "1.0, 0.5", "0.1, -0.2", "2.0, 1.0", "0.0, 0.3"])
    case = parse_case_text(text, "set.txt")
    _, p = generate(case)
    f = slice(p.nb, None)
    assert p.np - p.nb == 2
    np.testing.assert_array_equal(p.x[f], [1.0, 2.0])
    np.testing.assert_array_equal(p.w[f], [-0.2, 0.3])
    np.testing.assert_array_equal(p.rho, 1000.0)  # boundaries not corrected either
    np.testing.assert_allclose(p.mass[f], 0.5 * 1000 * case.geometry.dx * case.geometry.dz, rtol=1e-7)


def test_drop() -> None:
    # docs/spec/generator.md §other-inputs: cell centres within R, each followed (BCC) by the point half a
    # cell up and right
    text = _box_case(["3", "2.0, 2.0", "0.2", "0.5, -1.0"])
    case = parse_case_text(text, "drop.txt")
    indat, p = generate(case)
    dx = case.geometry.dx
    x, z = p.x[p.nb :], p.z[p.nb :]
    sc, bcc = slice(0, None, 2), slice(1, None, 2)
    assert np.all(np.hypot(x[sc] - 2.0, z[sc] - 2.0) <= 0.2)
    np.testing.assert_allclose(x[bcc] - x[sc], 0.5 * dx)
    n_cells = sum(
        1
        for i in range(round(1.8 / dx), round(2.2 / dx) + 1)
        for k in range(round(1.8 / dx), round(2.2 / dx) + 1)
        if math.hypot((i + 0.5) * dx - 2.0, (k + 0.5) * dx - 2.0) <= 0.2
    )
    assert len(x) == 2 * n_cells and abs(n_cells - math.pi * 0.2**2 / dx**2) < 0.05 * n_cells
    np.testing.assert_array_equal(p.u[p.nb :], 0.5)
    top = round(2.2 / dx) * dx  # hydrostatic below nint((Zc + R)/dz) dz: deeper is denser
    expected = 1000.0 * (1 + 1000.0 * 9.81 * (top - z) / indat.B) ** (1 / 7)
    np.testing.assert_allclose(p.rho[p.nb :], expected, rtol=2e-7)
    from pysph_driver.check.estimate import estimate_case

    est = estimate_case(case)
    assert est.exact and est.n_fluid == len(x)
