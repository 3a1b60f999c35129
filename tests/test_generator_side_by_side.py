"""The generator side by side with the original SPHYSICSgen2D for Case2, Case6, Case7 and Case8.

Each fixture (``tests/data/legacy_sphysics/<case>/``) holds the demo case file (tmax/out
shortened, compiler 1) and what the original generator wrote for it. ``generate_all``
must give the same INDAT values, IPART rows, object files and NORMALS.init. Tolerances:
positions 1e-6 m (the original accumulates the body and trapezoid faces in single
precision: up to 3e-7 m in Case8), velocities 1e-6 m/s (float32 spin velocities),
densities and masses 2e-7 relative (float32), pressures 1e-6 relative or 1e-3 Pa.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from pysph_driver.casefile import parse_case_file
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
from tests.helpers.generator import read_ipart, same

from .conftest import LEGACY

CASES = {
    "case2_gate": ("Case2.txt", (8022, 996, 931, 996)),
    "case6_floating_riemann": ("Case6.txt", (5856, 602, 487, 518)),
    "case7_riemann_paddle": ("Case7.txt", (8604, 753, 717, 753)),
    "case8_periodic_floating": ("Case8.txt", (5583, 1128, 1054, 1054)),
}
OBJECT_FILES = {
    "Floating_Bodies.txt": (read_floating_bodies, "floating_bodies"),
    "gate": (read_gate, "gate"),
    "wavemaker": (read_wavemaker, "wavemaker"),
    "matlabin": (read_matlabin, "matlabin"),
    "obstacle": (read_obstacle, "obstacle"),
    "Tsunami_Landslide.txt": (read_tsunami_landslide, "tsunami"),
}


@pytest.fixture(scope="module", params=sorted(CASES))
def case(request: pytest.FixtureRequest):
    name = request.param
    ref = LEGACY / name
    return name, ref, generate_all(parse_case_file(ref / CASES[name][0]))


def test_counts_and_indat(case) -> None:
    name, ref, g = case
    p = g.particles
    indat = read_indat(ref / "INDAT")
    assert (p.np, p.nb, p.nbf, p.nbfm) == CASES[name][1]
    assert (indat.np, indat.nb, indat.nbf) == CASES[name][1][:3]
    for f in dataclasses.fields(indat):
        assert same(getattr(g.indat, f.name), getattr(indat, f.name)), f.name


def test_ipart_rows(case) -> None:
    _, ref, g = case
    table = read_ipart(ref / "IPART")
    ours = g.particles.as_table()
    assert ours.shape == table.shape
    np.testing.assert_allclose(ours[:, :4], table[:, :4], rtol=0, atol=1e-6)
    np.testing.assert_allclose(ours[:, 4], table[:, 4], rtol=2e-7)
    np.testing.assert_allclose(ours[:, 5], table[:, 5], rtol=1e-6, atol=1e-3)
    np.testing.assert_allclose(ours[:, 6], table[:, 6], rtol=2e-7)


def test_object_files_and_normals(case) -> None:
    _, ref, g = case
    for name, (read, attr) in OBJECT_FILES.items():
        assert same(getattr(g, attr), read(ref / name)), name
    if g.indat.iBC != 1:
        assert g.normals is None
        return
    n = read_normals(ref / "NORMALS.init")
    for f in dataclasses.fields(n):
        ours, theirs = np.asarray(getattr(g.normals, f.name)), np.asarray(getattr(n, f.name))
        if ours.dtype.kind in "iu":
            assert np.array_equal(ours, theirs), f.name
        else:
            np.testing.assert_allclose(ours, theirs, rtol=0, atol=2e-6, err_msg=f.name)


def test_layout_details() -> None:
    """The rules these fixtures showed (see the generator modules' docstrings)."""
    g = generate_all(parse_case_file(LEGACY / "case2_gate" / "Case2.txt"))
    gx, gz = g.particles.x[931:996], g.particles.z[931:996]  # gate: columns alternate
    assert np.all(gx[0::2] == 0.388) and np.allclose(gx[1::2], 0.3905) and np.all(np.diff(gz) > 0)
    g = generate_all(parse_case_file(LEGACY / "case8_periodic_floating" / "Case8.txt"))
    x = g.particles.x
    assert x[0] == pytest.approx(0.03) and x[132] == pytest.approx(3.99)  # periodic floor: i = 1..N
    assert (x[1054], g.particles.z[1054]) == (pytest.approx(3.51), pytest.approx(0.51))  # body on the lattice
    g = generate_all(parse_case_file(LEGACY / "case7_riemann_paddle" / "Case7.txt"))
    corner = (g.particles.x[663], g.particles.z[663])  # trapezoid start snapped to the x grid
    assert corner == (pytest.approx(9.60), pytest.approx(0.4040518, abs=2e-7))
    assert g.particles.rho[508] > 1000.0  # bed BP at x = 9.92, the column of XXmax = 9.915
