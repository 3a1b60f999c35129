"""External geometry (``i_geometry = 3``): the particles of INI_POS_VEL, set up as SPHYSICSgen2D does.

docs/spec/generator.md §other-inputs: every particle gets rho0, p = 0 and m = vnorm rho0 dx dz;
the boundary particles are hydrostatic below the highest of them, with m = rho dx dz;
iBC = 1 gets default normal chains. The dam break's own generated particles, written as
an INI_POS_VEL file, must come back with those values, and the case must run.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from pysph_driver.casefile import parse_case_file
from pysph_driver.cli import main
from pysph_driver.constants import G
from pysph_driver.generator import generate_all
from pysph_driver.generator.lattice import GAMMA, RHO0, tait_b

from .conftest import REPO

DAMBREAK = REPO / "inputs" / "dambreak.txt"


def external_case(tmp_path: Path, ibc: int = 2) -> tuple[Path, object]:
    """The dam break as an external geometry: its case file's main lines and its particles."""
    reference = generate_all(parse_case_file(DAMBREAK))
    p = reference.particles
    rows = [f"{p.np} {p.nb} {p.nbf}", "0.005 0.005", "1"]
    for x, z, u, w in zip(p.x, p.z, p.u, p.w, strict=True):
        rows.append(f"{float(x)!r} {float(z)!r} {float(u)!r} {float(w)!r}")
    (tmp_path / "INI_POS_VEL").write_text("\n".join(rows) + "\n")
    lines = DAMBREAK.read_text().splitlines()
    lines[12] = f"{ibc} \t\t\tBoundary Conditions"
    main_lines = lines[:14] if ibc == 2 else lines[:13] + ["1.0e-5 \t\t\tWall viscosity"]
    case = tmp_path / "external.txt"
    case.write_text("\n".join([*main_lines, "3 \t\t\tGeometry: 3 external", *lines[30:]]) + "\n")
    return case, p


def test_particles_and_indat_as_the_original_sets_them(tmp_path: Path) -> None:
    case, ref = external_case(tmp_path)
    gen = generate_all(parse_case_file(case))
    p, indat = gen.particles, gen.indat
    assert (p.np, p.nb, p.nbf) == (ref.np, ref.nb, ref.nbf)
    for col in ("x", "z", "u", "w"):
        assert np.array_equal(getattr(p, col), getattr(ref, col))
    nb = p.nb
    assert np.all(p.rho[nb:] == RHO0) and np.all(p.p[nb:] == 0.0)
    np.testing.assert_allclose(p.mass[nb:], RHO0 * 0.005 * 0.005, rtol=1e-7)  # SC: vnorm = 1
    # boundaries hydrostatic below the highest boundary particle (Tait), mass rho dx dz
    depth = p.z[:nb].max() - p.z[:nb]
    b = tait_b(10.0, 0.2)
    np.testing.assert_allclose(p.rho[:nb], RHO0 * (1 + RHO0 * G * depth / b) ** (1 / GAMMA), rtol=1e-7)
    np.testing.assert_allclose(p.mass[:nb], p.rho[:nb] * 0.005 * 0.005, rtol=1e-6)
    assert indat.h == pytest.approx(0.92 * math.hypot(0.005, 0.005))
    assert (indat.np, indat.nb, indat.nbf) == (ref.np, ref.nb, ref.nbf)
    assert indat.vlx == pytest.approx(p.x.max()) and indat.vlz == pytest.approx(p.z.max())


def test_repulsive_walls_get_default_normal_chains(tmp_path: Path) -> None:
    case, ref = external_case(tmp_path, ibc=1)
    gen = generate_all(parse_case_file(case))
    n = gen.normals
    assert n is not None
    i = np.arange(1, ref.nb + 1)  # 1-based pointers
    expect_minus, expect_plus = i - 1, i + 1
    expect_minus[0], expect_plus[ref.nbf - 1] = 1, ref.nbf
    if ref.nb > ref.nbf:
        expect_minus[ref.nbf], expect_plus[ref.nb - 1] = ref.nbf + 1, ref.nb
    assert np.array_equal(n.i_minus1, expect_minus) and np.array_equal(n.i_plus1, expect_plus)


def test_check_counts_from_the_header_and_the_case_runs(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    case, ref = external_case(tmp_path)
    assert main(["check", str(case)]) == 0
    assert f"particles: {ref.np}" in capsys.readouterr().out
    assert main(["run", str(case), "-o", str(tmp_path / "run"), "--tmax", "0.02", "-q"]) == 0
    assert "particles lost: 0" in capsys.readouterr().out
    assert (tmp_path / "run" / "EPART").exists()


def test_a_bad_ini_pos_vel_is_one_line_naming_its_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    case, ref = external_case(tmp_path)
    ini = tmp_path / "INI_POS_VEL"
    rows = ini.read_text().splitlines()
    ini.write_text("\n".join(rows[:-5]) + "\n")  # five rows short
    assert main(["generate", str(case), "-o", str(tmp_path / "g")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"np = {ref.np} rows of x z u w" in err
    rows[10] = "0.1 nan 0 0"
    ini.write_text("\n".join(rows) + "\n")
    assert main(["generate", str(case), "-o", str(tmp_path / "g")]) == 2
    assert "INI_POS_VEL:11: expected x z u w" in capsys.readouterr().err
    ini.unlink()
    assert main(["check", str(case)]) == 2
    assert "INI_POS_VEL" in capsys.readouterr().err
