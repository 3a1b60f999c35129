"""The original's BCC factor on the repulsive wall force with floating bodies (compat only).

docs/spec/bodies.md §body-forces: when a case has floating bodies, SPHysics multiplies every
fluid-boundary repulsive force (fixed walls and paddle included, and so its reaction on the
body particles) by the lattice's mass factor vnorm_mass, 0.5 for BCC. sphdrive does not by
default; under ``i_compat = 1`` it does. Checked on one evaluation of Case6 made BCC with plain
SPH (no Riemann solver) at t = 0: away from the paddle, whose start velocity makes the compat
attraction of a separating particle differ, compat rates equal the default's except at the
particles in reach of a boundary particle, where the difference is half the wall force; the
lattice only matters for that factor (compat with the lattice declared SC equals the default
exactly), and the pair force on each body halves.
"""

from __future__ import annotations

import numpy as np

from pysph_driver.casefile import parse_case_text
from pysph_driver.generator import generate_all
from pysph_driver.run.setup import RunSetup
from pysph_driver.solver.core import Solver, SolverConfig
from tests.conftest import LEGACY

CASE6 = LEGACY / "case6_floating_riemann" / "Case6.txt"


def bcc_case6() -> tuple:
    lines = CASE6.read_text().split("\n")
    for key, value in (("Initial Fluid Particle Structure", "2"), ("Use of Riemann Solver", "0")):
        n = next(i for i, line in enumerate(lines) if key in line)
        lines[n] = value + "\t\t\t" + lines[n].split("\t", 1)[1]
    g = generate_all(parse_case_text("\n".join(lines), "Case6_bcc.txt"))
    assert g.indat.lattice == 2 and g.indat.iRiemannSolver == 0 and g.indat.iBC == 1
    return g, RunSetup.from_generated(g)


def rates(g, setup: RunSetup, **overrides: int) -> tuple[np.ndarray, np.ndarray]:
    cfg = SolverConfig.from_indat(g.indat, **overrides)
    s = Solver(cfg, g.particles, normals=setup.normals, paddle=setup.paddle, bodies=setup.bodies)
    s.evaluate_rates()
    return s.field("dudt"), s.field("dwdt")


def test_compat_halves_the_wall_force_on_a_bcc_lattice_with_bodies() -> None:
    g, setup = bcc_case6()
    p, nb = g.particles, g.particles.nb
    u_d, w_d = rates(g, setup)
    u_c, w_c = rates(g, setup, i_compat=1)
    u_s, w_s = rates(g, setup, i_compat=1, lattice=1)
    fluid = np.arange(p.x.size) >= nb
    away = fluid & (p.x > 0.6)  # clear of the paddle (X_PaddleCentre 0.23, stroke 0.2)
    # the lattice enters only through the factor
    np.testing.assert_array_equal(u_s[away], u_d[away])
    np.testing.assert_array_equal(w_s[away], w_d[away])
    # the compat difference only where a boundary particle is within 2h, and there 0.5 f
    bx, bz = p.x[:nb], p.z[:nb]
    d2 = (p.x[away, None] - bx[None, :]) ** 2 + (p.z[away, None] - bz[None, :]) ** 2
    near = (d2 < (2.0 * g.indat.h) ** 2).any(axis=1)
    du, dw = u_d[away] - u_c[away], w_d[away] - w_c[away]
    assert np.all(du[~near] == 0.0) and np.all(dw[~near] == 0.0)
    changed = (du != 0.0) | (dw != 0.0)
    assert changed.sum() > 200, changed.sum()
    # above the flat bed (z < 2 dz, clear of the bodies) the bed pushes up: 0.5 f_z > 0
    xs, zs = p.x[away], p.z[away]
    bed = changed & (zs < 2.0 * g.indat.dz) & (xs < 1.9)
    assert bed.sum() > 50 and np.all(dw[bed] > 0.0)
    # the fluid's force on each body particle (the reaction; dudt, dwdt hold forces) halves too:
    # no body particle is near a wall at t = 0, so there is no contact force
    fb = slice(p.nbfm, nb)
    np.testing.assert_allclose(u_c[fb], 0.5 * u_d[fb], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(w_c[fb], 0.5 * w_d[fb], rtol=1e-12, atol=1e-15)
    assert np.abs(w_d[fb]).sum() > 1.0
