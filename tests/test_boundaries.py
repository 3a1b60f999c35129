"""Boundary conditions: still tanks with repulsive (iBC = 1) and dynamic (iBC = 2) walls,
and the X-periodic channel (docs/spec/numerics.md §dbc, docs/spec/numerics.md §repulsive,
docs/spec/numerics.md §periodic).
"""

from __future__ import annotations

import numpy as np
import pytest

from pysph_driver.particles import ParticleSet
from pysph_driver.solver.core import Solver
from tests.helpers.tanks import tank, tank_config

from .conftest import solver_config

RHO0, G = 1000.0, 9.81


@pytest.mark.slow
@pytest.mark.parametrize(("ibc", "kernel"), [(1, 2), (2, 5)], ids=["repulsive-quadratic", "dynamic-wendland"])
def test_still_tank_keeps_every_particle_inside_for_10_s(ibc: int, kernel: int) -> None:
    # 0.3 x 0.2 m of water at dx = 0.02 m, c0 = 10 sqrt(g h) = 14 m/s, alpha = 0.1, 10 s
    # (~28000 steps). The walls are the lines x = 0, x = 0.3 m and z = 0 (the inner layer).
    # Checked every 0.1 s: no particle lost, every fluid particle at least dx/4 inside
    # every wall (measured: >= 0.55 dx for the repulsive, >= 0.7 dx for the dynamic walls,
    # the fluid starts 1 dx away), and the water ends nearly at rest (max speed below
    # 10 % of sqrt(g H); measured 0.7 % and 0.4 %).
    parts, normals, b = tank(ibc)
    nb, dx, lx = parts.nb, 0.02, 0.3
    s = Solver(tank_config(ibc, b, i_kernel=kernel), parts, normals=normals)
    n_fluid = parts.n_fluid
    closest = np.inf
    for t in np.arange(0.1, 10.0 + 1e-9, 0.1):
        s.advance(t)
        x, z = s.field("x")[nb:], s.field("z")[nb:]
        assert s.nlost == 0 and np.all(s.field("iflag")[nb:] == 1), f"particles lost by t = {t:.1f} s"
        closest = min(closest, x.min(), lx - x.max(), z.min())
    assert s.time >= 10.0 and s.np - nb == n_fluid
    assert closest > 0.25 * dx, f"a particle came within {closest / dx:.2f} dx of a wall"
    assert np.hypot(s.field("u")[nb:], s.field("w")[nb:]).max() < 0.1 * np.sqrt(G * 0.2)


def near_wall_rates(g: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Rates of the water of the iBC = 1 tank at rest with rho = rho0 (no pressure), and
    masks of the fluid particles next to the left wall, right wall and bed."""
    parts, normals, b = tank(1)
    nb = parts.nb
    parts.rho[:] = RHO0
    s = Solver(tank_config(1, b, i_kernel=2, g=g), parts, normals=normals)
    s.evaluate_rates()
    x, z = s.field("x")[nb:], s.field("z")[nb:]
    dx = 0.02
    left = np.isclose(x, dx) & (z > 3 * dx)
    right = np.isclose(x, 0.3 - dx) & (z > 3 * dx)
    bottom = np.isclose(z, dx) & (x > 3 * dx) & (x < 0.3 - 3 * dx)
    assert left.any() and right.any() and bottom.any()
    return s.field("dudt")[nb:].copy(), s.field("dwdt")[nb:].copy() + g, left, right, bottom


def test_repulsive_wall_normals_point_into_the_water() -> None:
    # The layout convention of `tank`: the chain order makes every normal point inwards,
    # so a particle next to each wall is pushed away from it (there is no pressure, and
    # the gravity is taken out of dw/dt).
    ax, az, left, right, bottom = near_wall_rates(G)
    assert np.all(ax[left] > 0) and np.all(ax[right] < 0) and np.all(az[bottom] > 0)


def test_repulsive_wall_force_is_finite_without_gravity() -> None:
    # g = 0 is a valid configuration (the free-patch tests use it). The wall force must
    # stay finite and the same as with gravity, apart from the depth factor's dynamic
    # term |v_BP|^2 / (2 g h_SWL), which is 0 for walls at rest.
    ax, az, left, right, bottom = near_wall_rates(0.0)
    assert np.all(np.isfinite(ax)) and np.all(np.isfinite(az)), (
        f"{np.sum(~np.isfinite(ax))} non-finite du/dt next to the walls with g = 0"
    )
    ax_g, az_g, *_ = near_wall_rates(G)
    np.testing.assert_allclose(ax, ax_g, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(az, az_g, rtol=1e-12, atol=1e-9)


# -- X-periodic channel ---------------------------------------------------------------


def periodic_bed(nx: int, dx: float) -> tuple[np.ndarray, np.ndarray]:
    """Two staggered bed layers (i dx, 0) and ((i + 1/2) dx, -dz/2), i < nx; with the BCC
    container rule (lattice = 2) the period is max bed x + dx/2 - min x = nx dx."""
    i = np.arange(nx)
    return (np.concatenate([i * dx, (i + 0.5) * dx]), np.concatenate([np.zeros(nx), np.full(nx, -0.5 * dx)]))


def channel(
    nx: int, rows: int, dx: float, z0: float, u0: float, seed: int | None = None, hydrostatic: bool = False
) -> tuple[ParticleSet, float]:
    bx, bz = periodic_bed(nx, dx)
    fx, fz = np.meshgrid(np.arange(nx) * dx + 0.25 * dx, z0 + np.arange(rows) * dx, indexing="ij")
    x = np.concatenate([bx, fx.ravel()])
    z = np.concatenate([bz, fz.ravel()])
    nb, n = bx.size, x.size
    depth = z0 + (rows - 0.5) * dx
    b = 100.0 * RHO0 * G * depth / 7.0
    rho = np.full(n, RHO0)
    if hydrostatic:
        rho = RHO0 * (1.0 + RHO0 * G * np.maximum(depth - z, 0.0) / b) ** (1.0 / 7.0)
    u = np.zeros(n)
    w = np.zeros(n)
    u[nb:] = u0
    if seed is not None:
        rng = np.random.default_rng(seed)
        u[nb:] += rng.normal(0.0, 0.05, n - nb)
        w[nb:] += rng.normal(0.0, 0.05, n - nb)
        rho[nb:] *= 1.0 + 0.002 * rng.standard_normal(n - nb)
    mass = np.full(n, RHO0 * dx * dx)
    mass[:nb] *= 0.5
    return ParticleSet(x, z, u, w, rho, np.zeros(n), mass, nb=nb, nbf=nb), b


def seam_slab() -> tuple[Solver, ParticleSet, np.ndarray]:
    """A slab of 9 x 6 particles on a lattice, far above the bed, in a 0.09 m period
    (3 cells of 2h); returns the solver, the particles and each fluid particle's row."""
    dx, nx = 0.01, 9
    parts, b = channel(nx, 6, dx, z0=0.1, u0=0.0)
    s = Solver(solver_config(dx=dx, g=0.0, i_periodic_x=1, lattice=2, b_tait=b), parts)
    rows = np.round((parts.z[parts.nb :] - 0.1) / dx).astype(int)
    return s, parts, rows


def test_periodic_pair_loop_wraps_across_the_seam() -> None:
    # With u = S z the SPH gradient du/dz of a particle depends only on its row when the
    # pair loop wraps: the particles next to the seam see the same stencil as those in
    # the middle (to round-off, 1e-12 relative).
    s, parts, rows = seam_slab()
    nb = parts.nb
    u = s.field("u")
    u[nb:] = 0.5 * s.field("z")[nb:]
    s.set_field("u", u)
    s.compute_vorticity()
    dudz = s.field("dudz")[nb:]
    for r in np.unique(rows):
        sel = dudz[rows == r]
        np.testing.assert_allclose(sel, sel.mean(), rtol=1e-12, err_msg=f"row {r}")
    # the interior rows see the whole stencil: du/dz = S to the lattice-sum error of the
    # Wendland kernel at h = 1.3 dx (-2.6 %), checked to 5 %
    assert dudz[rows == 3].mean() == pytest.approx(0.5, rel=0.05)


def test_neighbour_pairs_wrap_across_the_seam() -> None:
    # `Solver.neighbour_pairs` promises all pairs closer than 2h from the solver's cell
    # list; in an X-periodic domain that distance is the minimum-image one, as in the
    # pair loop. Every particle of a row then has the same count, 20 in the interior
    # rows (the lattice points within 2h = 2.6 dx).
    s, parts, rows = seam_slab()
    counts = np.bincount(s.neighbour_pairs().ravel(), minlength=parts.np)[parts.nb :]
    for r in np.unique(rows):
        assert np.unique(counts[rows == r]).size == 1, f"row {r}: neighbour counts {counts[rows == r]}"
    assert counts[rows == 3][0] == 20


@pytest.mark.parametrize("algorithm", [1, 2, 3, 4], ids=["pc", "verlet", "symplectic", "beeman"])
def test_periodic_slab_wraps_and_conserves_momentum_to_round_off(algorithm: int) -> None:
    # A fluid slab moving at u = 1 m/s plus random velocities and density noise, 2h clear
    # of the bed (so only fluid-fluid forces act, all pairwise antisymmetric, also across
    # the seam) with g = 0. After every batch of steps all particles must lie in
    # [0, period) (the container is [min x, max bed x + dx/2) = [0, 0.09) m), give or
    # take the last step's displacement (the wrap happens at the next evaluation), so
    # within dx/2 of it; the slab travels ~2 periods. Momentum changes by round-off
    # only: 1e-12 of sum m|v| per component (measured ~1e-15).
    dx, nx = 0.01, 9
    parts, b = channel(nx, 5, dx, z0=0.06, u0=1.0, seed=3)
    s = Solver(
        solver_config(
            dx=dx, g=0.0, i_periodic_x=1, lattice=2, b_tait=b, i_algorithm=algorithm, viscos_val=0.05
        ),
        parts,
    )
    nb = parts.nb
    m = s.field("mass")[nb:].copy()
    p0 = np.array([np.sum(m * s.field("u")[nb:]), np.sum(m * s.field("w")[nb:])])
    scale = np.sum(m * np.hypot(s.field("u")[nb:], s.field("w")[nb:]))
    period = nx * dx
    x_start = s.field("x")[nb:].copy()
    travelled = np.zeros(parts.n_fluid)
    while s.time < 0.18:
        s.step(20)
        x = s.field("x")[nb:]
        assert x.min() > -0.5 * dx and x.max() < period + 0.5 * dx, (
            f"fluid x in [{x.min():.4f}, {x.max():.4f}] m after step {s.itime}: "
            f"not wrapped into [0, {period}) m"
        )
        d = x - x_start
        travelled += d - period * np.round(d / period)
        x_start = x.copy()
    assert travelled.min() > period  # every particle crossed the seam at least once
    assert s.nlost == 0
    p1 = np.array([np.sum(m * s.field("u")[nb:]), np.sum(m * s.field("w")[nb:])])
    assert np.all(np.abs(p1 - p0) < 1e-12 * scale), (p1 - p0) / scale
    assert s.field("z")[nb:].min() > 2.6 * dx  # the slab never touched the bed


@pytest.mark.slow
@pytest.mark.parametrize("algorithm", [1, 2, 3, 4], ids=["pc", "verlet", "symplectic", "beeman"])
def test_periodic_channel_on_a_bed_keeps_its_particles_and_momentum(algorithm: int) -> None:
    # Water 8 rows deep on the bed, hydrostatic, g = 9.81, u = 0.1 m/s, alpha = 0.001,
    # 1.5 s (the water travels 1.9 periods). Particle count and mass are exact, none
    # lost, all inside the period (within dx/2, as above) and above the bed. The
    # x-momentum changes only by the bed drag (the dynamic boundary is a no-slip wall;
    # pressure forces of the resting bed on a uniform stream average out): bounded by
    # 3 % (measured 0.7 % over 1.5 s with Verlet and Beeman; the laminar Stokes-layer
    # estimate 2 U sqrt(nu t / pi) / H with the artificial nu = alpha h c0 / 8 gives
    # ~7 %). The vertical momentum is not checked: gravity and the bed reaction do not
    # balance exactly while the column settles.
    dx, nx = 0.01, 8
    parts, b = channel(nx, 8, dx, z0=dx, u0=0.1, hydrostatic=True)
    nb = parts.nb
    s = Solver(
        solver_config(
            dx=dx, i_periodic_x=1, lattice=2, b_tait=b, viscos_val=0.001, h_swl=0.085, i_algorithm=algorithm
        ),
        parts,
    )
    m = s.field("mass").copy()
    px0 = np.sum(m[nb:] * s.field("u")[nb:])
    for t in np.arange(0.25, 1.5 + 1e-9, 0.25):
        s.advance(t)
        x = s.field("x")[nb:]
        assert s.nlost == 0
        assert x.min() > -0.5 * dx and x.max() < nx * dx + 0.5 * dx, (
            f"t = {t}: fluid x in [{x.min():.4f}, {x.max():.4f}] m"
        )
        assert s.field("z")[nb:].min() > 0.25 * dx
    assert s.np == parts.np
    np.testing.assert_array_equal(s.field("mass"), m)
    px = np.sum(m[nb:] * s.field("u")[nb:])
    assert abs(px - px0) < 0.03 * px0, (px - px0) / px0
