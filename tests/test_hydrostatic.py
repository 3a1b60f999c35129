"""Hydrostatic tank: after settling, p = rho0 g (H - z) and the water is at rest.

Case: ``tests/cases/hydrostatic_tank.txt`` (0.4 m wide, 0.3 m deep, dx = 0.02 m,
dynamic boundaries, Wendland kernel, artificial viscosity 0.3, 2 s).
"""

from __future__ import annotations

import numpy as np
import pytest

from pysph_driver.casefile import parse_case_file
from pysph_driver.generator import generate
from pysph_driver.solver.core import Solver, SolverConfig

from .conftest import REPO

G, RHO0 = 9.81, 1000.0


@pytest.fixture(scope="module")
def settled() -> dict:
    indat, parts = generate(parse_case_file(REPO / "tests" / "cases" / "hydrostatic_tank.txt"))
    nb = parts.nb
    top = parts.z[nb:].max()
    s = Solver(SolverConfig.from_indat(indat), parts)
    mass0 = s.field("mass").copy()
    s.advance(1.5)
    z, p, speed = [], [], []
    for t in np.arange(1.5, 2.0, 0.01):  # time average over 0.5 s, about 7 acoustic periods
        s.advance(t)
        z.append(s.field("z")[nb:].copy())
        p.append(s.field("p")[nb:].copy())
        speed.append(np.hypot(s.field("u")[nb:], s.field("w")[nb:]).max())
    return dict(
        z=np.mean(z, axis=0),
        p=np.mean(p, axis=0),
        speed=np.array(speed),
        top=top,
        dx=indat.dx,
        h=indat.h,
        solver=s,
        mass0=mass0,
        nlost=s.nlost,
    )


@pytest.mark.slow
def test_pressure_is_hydrostatic_away_from_the_surface(settled: dict) -> None:
    # The SPH free surface lies half a spacing above the top particle row, so the
    # hydrostatic reference is p = rho0 g (H - z) with H = top row + dz/2. Layers are
    # averaged over each particle row. Tolerance 3 % (issue 2), checked for rows at least
    # 3h below the surface and above the first row next to the bed (there the truncated
    # support of the two-layer dynamic boundary gives -4 to -5 % at this resolution).
    z, p, dx, h = settled["z"], settled["p"], settled["dx"], settled["h"]
    surface = settled["top"] + 0.5 * dx
    rows = np.round(z / dx).astype(int)
    checked = 0
    for r in np.unique(rows):
        sel = rows == r
        zr = z[sel].mean()
        depth = surface - zr
        if depth < 3 * h or zr < 1.5 * dx:
            continue
        exact = RHO0 * G * depth
        assert p[sel].mean() == pytest.approx(exact, rel=0.03), f"row z = {zr:.3f} m"
        checked += 1
    assert checked >= 8


@pytest.mark.slow
def test_water_is_nearly_at_rest_and_nothing_is_lost(settled: dict) -> None:
    # After settling the largest particle speed stays below 2 % of sqrt(g H) (a WCSPH
    # tank with dynamic boundaries keeps a small acoustic jitter; 0.6 % is typical here).
    assert settled["speed"].max() < 0.02 * np.sqrt(G * settled["top"])
    assert settled["nlost"] == 0
    np.testing.assert_array_equal(settled["solver"].field("mass"), settled["mass0"])
    # the free surface stays where it was, within half a spacing
    assert abs(np.sort(settled["z"])[-10:].mean() - settled["top"]) < 0.5 * settled["dx"]
