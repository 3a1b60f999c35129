"""Conservation without gravity: mass exactly, momentum to round-off."""

from __future__ import annotations

import numpy as np

from pysph_driver.solver.core import Solver

from .conftest import fluid_particles, solver_config


def patch(n: int, dx: float, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    k = np.arange(n)
    xx, zz = np.meshgrid(k * dx, k * dx, indexing="ij")
    x = xx.ravel() + rng.uniform(-0.1, 0.1, xx.size) * dx
    z = zz.ravel() + rng.uniform(-0.1, 0.1, xx.size) * dx
    u = rng.normal(0.0, 0.3, x.size)
    w = rng.normal(0.0, 0.3, x.size)
    return x, z, u, w


def test_free_patch_conserves_mass_and_momentum() -> None:
    # A patch of fluid with random velocities, no walls, no gravity: every pair force is
    # antisymmetric (pressure, artificial viscosity, tensile term), so the total momentum
    # changes only by round-off, ~1e-16 of the momentum scale per step.
    dx = 0.01
    cfg = solver_config(dx=dx, g=0.0, i_kernel=3, i_density_filter=1, ndt_filter=10)
    x, z, u, w = patch(24, dx, 7)
    parts = fluid_particles(x, z, dx)
    parts.u[:] = u
    parts.w[:] = w
    parts.rho[:] *= 1.0 + 0.002 * np.random.default_rng(3).standard_normal(parts.np)
    s = Solver(cfg, parts)
    m = s.field("mass").copy()
    p0 = np.array([np.sum(m * s.field("u")), np.sum(m * s.field("w"))])
    scale = np.sum(m * np.hypot(s.field("u"), s.field("w")))
    s.step(200)
    assert s.nlost == 0
    np.testing.assert_array_equal(s.field("mass"), m)  # mass is carried by particles: exact
    p1 = np.array([np.sum(m * s.field("u")), np.sum(m * s.field("w"))])
    assert np.all(np.abs(p1 - p0) < 1e-12 * scale), (p1 - p0) / scale
    # the run did something: velocities changed a lot
    assert np.max(np.abs(s.field("u") - u)) > 0.05


def test_laminar_viscosity_conserves_momentum() -> None:
    dx = 0.01
    cfg = solver_config(dx=dx, g=0.0, i_viscos=2, viscos_val=1e-3, i_kernel=2)
    x, z, u, w = patch(16, dx, 11)
    parts = fluid_particles(x, z, dx)
    parts.u[:] = u
    parts.w[:] = w
    s = Solver(cfg, parts)
    m = s.field("mass").copy()
    p0 = np.array([np.sum(m * u), np.sum(m * w)])
    scale = np.sum(m * np.hypot(u, w))
    s.step(100)
    p1 = np.array([np.sum(m * s.field("u")), np.sum(m * s.field("w"))])
    assert np.all(np.abs(p1 - p0) < 1e-12 * scale)
