"""Tait equation of state (seed Eq. 8; docs/spec/numerics.md §eos)."""

from __future__ import annotations

import numpy as np
import pytest

from pysph_driver.solver.core import Solver

from .conftest import fluid_particles, solver_config


@pytest.fixture
def solver() -> Solver:
    cfg = solver_config()
    return Solver(cfg, fluid_particles([0.0, 0.01], [0.0, 0.0], 0.01))


def test_pressure_vanishes_at_reference_density(solver: Solver) -> None:
    p, cs = solver.eos(np.array([1000.0]))
    assert p[0] == 0.0
    # c0 = sqrt(gamma B / rho0) = coef sqrt(g h_SWL)
    assert cs[0] == pytest.approx(10.0 * np.sqrt(9.81 * 0.2), rel=1e-14)


def test_tait_formula_and_sound_speed(solver: Solver) -> None:
    rho = np.linspace(990.0, 1030.0, 41)
    p, cs = solver.eos(rho)
    b = solver.config.b_tait
    np.testing.assert_allclose(p, b * ((rho / 1000.0) ** 7 - 1.0), rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(cs, 10.0 * np.sqrt(9.81 * 0.2) * (rho / 1000.0) ** 3, rtol=1e-13)
    # c^2 = dp/drho exactly for gamma = 7 (cs = c0 (rho/rho0)^((gamma-1)/2))
    dpdrho = np.gradient(p, rho)
    np.testing.assert_allclose(cs[1:-1] ** 2, dpdrho[1:-1], rtol=2e-3)


def test_density_recovered_from_pressure(solver: Solver) -> None:
    rho = np.array([995.0, 1000.0, 1001.5, 1010.0, 1050.0])
    p, _ = solver.eos(rho)
    np.testing.assert_allclose(solver.eos_density(p), rho, rtol=1e-13)


def test_initialisation_recomputes_pressure_from_density() -> None:
    cfg = solver_config()
    parts = fluid_particles([0.0, 0.01], [0.0, 0.0], 0.01)
    parts.rho[:] = [1000.0, 1005.0]
    parts.p[:] = [123.0, -7.0]  # ignored, as SPHysics ignores the p column of IPART
    s = Solver(cfg, parts)
    p = s.field("p")
    assert p[0] == 0.0
    assert p[1] == pytest.approx(cfg.b_tait * (1.005**7 - 1), rel=1e-12)
