"""Particle shifting (fortran/sph_shift.f90; `pysph_driver.solver.shifting`; issue 16 item 2).

The shift alone is applied with `shift_once` (the pass of the time step, outside it) to a
square block of 30 x 30 fluid particles at dx = 0.01 m (Wendland kernel, h = 1.3 dx, no
gravity) moving with u = 1 m/s, for a step dt = 1e-3 s: D = A h |u| dt = 2.6e-5 m^2, so
that a perturbed particle reaches the cap 0.1 dx in one pass. Its "inner" particles lie
more than 4h inside the block (full support, no band within 2h). The nearest-neighbour
distance of the inner particles is the uniformity metric.

Measured (the tolerances below are set from these): uniform lattice, inner shift exactly
0 (the symmetric sums cancel); perturbed by +-0.2 dx, 60 passes take the standard deviation
of the nearest-neighbour distance from 0.095 dx to 0.018 dx and its minimum from 0.61 dx
to 0.94 dx; with the surface treatment, 20 passes move the top row by 2.6e-5 dx on average
(3.9e-4 dx at most, the corners), without it (shift_fs = 0) by 1.22 dx outwards.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from pysph_driver.casefile import parse_case_file
from pysph_driver.errors import SolverError
from pysph_driver.generator import generate
from pysph_driver.options import Shifting
from pysph_driver.solver import core as library
from pysph_driver.solver.core import Solver, SolverConfig
from pysph_driver.solver.energy_budget import interval, read_budget
from pysph_driver.solver.shifting import BAND, BULK, ISOLATED, shift_once

from .conftest import REPO, fluid_particles, solver_config

DX = 0.01
N = 30
DT = 1e-3
G, RHO0 = 9.81, 1000.0


def _lattice() -> tuple[np.ndarray, np.ndarray]:
    k = np.arange(N) * DX
    xx, zz = np.meshgrid(k, k, indexing="ij")
    return xx.ravel(), zz.ravel()


def _block(perturbation: float = 0.0, seed: int = 1, **overrides: float) -> tuple[Solver, np.ndarray]:
    """The block (module docstring) with shifting on; returns it and the inner particles."""
    x0, z0 = _lattice()
    rng = np.random.default_rng(seed)
    x = x0 + rng.uniform(-perturbation, perturbation, x0.size) * DX
    z = z0 + rng.uniform(-perturbation, perturbation, x0.size) * DX
    parts = fluid_particles(x, z, DX)
    parts.u[:] = 1.0
    values = {"i_shifting": int(Shifting.ALE), **overrides}
    cfg = solver_config(dx=DX, g=0.0, h=1.3 * DX, **values)
    s = Solver(cfg, parts)
    margin = 4 * cfg.h
    top = (N - 1) * DX
    inner = (x0 > margin) & (x0 < top - margin) & (z0 > margin) & (z0 < top - margin)
    return s, inner


def _nearest(x: np.ndarray, z: np.ndarray) -> np.ndarray:
    d = np.hypot(x[:, None] - x[None, :], z[:, None] - z[None, :])
    np.fill_diagonal(d, np.inf)
    return d.min(axis=1)


def test_a_uniform_lattice_is_not_shifted() -> None:
    s, inner = _block()
    x, z = s.field("x").copy(), s.field("z").copy()
    flags = shift_once(s, DT)
    moved = np.hypot(s.field("x") - x, s.field("z") - z)
    # the inner sums of a perfect lattice cancel: round-off only (measured: exactly 0)
    assert moved[inner].max() < 1e-12 * DX
    # the classes: the outer three rows (within 2h = 2.6 dx of the edge) form the band
    assert np.count_nonzero(flags == BAND) == N * N - (N - 6) ** 2
    assert np.all(flags[inner] == BULK)


def test_a_perturbed_lattice_becomes_more_uniform() -> None:
    s, inner = _block(perturbation=0.2)
    d0 = _nearest(s.field("x"), s.field("z"))[inner]
    for _ in range(60):
        shift_once(s, DT)
    d1 = _nearest(s.field("x"), s.field("z"))[inner]
    # measured: std 0.095 -> 0.018 dx, minimum 0.61 -> 0.94 dx; asserted with margin:
    # the spread falls by at least 60 %, the closest pair opens to at least 0.85 dx
    assert d0.std() > 0.08 * DX and d0.min() < 0.7 * DX
    assert d1.std() < 0.4 * d0.std()
    assert d1.min() > 0.85 * DX


def test_the_shift_is_capped() -> None:
    s, _ = _block(perturbation=0.2, shift_max=0.05)
    x, z = s.field("x").copy(), s.field("z").copy()
    shift_once(s, DT)
    moved = np.hypot(s.field("x") - x, s.field("z") - z)
    assert moved.max() == pytest.approx(0.05 * DX, rel=1e-9)  # the raw shift exceeds the cap here


@pytest.mark.parametrize("mode", [Shifting.ALE, Shifting.PLAIN])
def test_mass_and_momentum_are_conserved_by_the_shift(mode: Shifting) -> None:
    # Uniform velocity: the ALE correction (du . grad) u is exactly zero (u_j - u_i = 0), so
    # both modes leave every velocity, and the momentum, bit for bit; the mass is carried by
    # the particles and never touched.
    s, _ = _block(perturbation=0.2, i_shifting=int(mode))
    m, u, w = s.field("mass").copy(), s.field("u").copy(), s.field("w").copy()
    x = s.field("x").copy()
    for _ in range(5):
        shift_once(s, DT)
    assert np.max(np.abs(s.field("x") - x)) > 0.1 * DX  # it moved
    np.testing.assert_array_equal(s.field("mass"), m)
    np.testing.assert_array_equal(s.field("u"), u)
    np.testing.assert_array_equal(s.field("w"), w)


def test_positions_only_conserve_momentum_in_a_free_patch_with_random_velocities() -> None:
    # The dynamic version of tests/test_conservation.py (no walls, no gravity, random
    # velocities) with shifting after every step: with positions only (PLAIN) the momentum
    # changes by round-off as without shifting (1e-12 of sum m|u|, as there). With the ALE
    # correction u += (dr . grad) u the change is second order in the shift (not a flux form,
    # see sph_shift): measured 2.7e-4 of sum m|u| over the 200 steps, bounded here by 1e-3.
    rng = np.random.default_rng(7)
    k = np.arange(24)
    xx, zz = np.meshgrid(k * DX, k * DX, indexing="ij")
    x = xx.ravel() + rng.uniform(-0.1, 0.1, xx.size) * DX
    z = zz.ravel() + rng.uniform(-0.1, 0.1, xx.size) * DX
    u, w = rng.normal(0.0, 0.3, x.size), rng.normal(0.0, 0.3, x.size)
    drift = {}
    for mode in (Shifting.PLAIN, Shifting.ALE):
        parts = fluid_particles(x, z, DX)
        parts.u[:], parts.w[:] = u, w
        s = Solver(solver_config(dx=DX, g=0.0, i_kernel=3, i_shifting=int(mode)), parts)
        m = s.field("mass").copy()
        p0 = np.array([np.sum(m * u), np.sum(m * w)])
        scale = np.sum(m * np.hypot(u, w))
        s.step(200)
        np.testing.assert_array_equal(s.field("mass"), m)
        p1 = np.array([np.sum(m * s.field("u")), np.sum(m * s.field("w"))])
        drift[mode] = np.abs(p1 - p0).max() / scale
    assert drift[Shifting.PLAIN] < 1e-12
    assert drift[Shifting.ALE] < 1e-3


def test_free_surface_particles_are_not_shifted_outwards() -> None:
    top_row = _lattice()[1] == (N - 1) * DX
    lift = {}
    for fs in (1.5, 0.0):  # 0: no particle is a surface particle (the control)
        s, _ = _block(shift_fs=fs)
        z0 = s.field("z").copy()
        for _ in range(20):
            shift_once(s, DT)
        lift[fs] = (s.field("z") - z0)[top_row]
    # measured: mean 2.6e-5 dx, max 3.9e-4 dx (corners); without the treatment 1.22 dx
    assert abs(lift[1.5].mean()) < 1e-3 * DX
    assert np.abs(lift[1.5]).max() < 1e-2 * DX
    assert lift[0.0].mean() > 0.5 * DX  # the control shows that the test can fail


def test_an_isolated_particle_is_not_shifted() -> None:
    x0, z0 = _lattice()
    x = np.append(x0, (N - 1) * DX + 2.0 * 1.3 * DX)  # just inside 2h of the block's edge
    z = np.append(z0, 0.5 * (N - 1) * DX + 0.3 * DX)
    parts = fluid_particles(x, z, DX)
    parts.u[:] = 1.0
    s = Solver(solver_config(dx=DX, g=0.0, h=1.3 * DX, i_shifting=1), parts)
    flags = shift_once(s, DT)
    assert flags[-1] == ISOLATED
    assert s.field("x")[-1] == x[-1] and s.field("z")[-1] == z[-1]


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        ({"i_shifting": 3}, "unknown particle shifting i_shifting = 3"),
        ({"i_shifting": 1, "shift_max": 2.0}, "shift cap shift_max"),
        ({"i_shifting": 1, "shift_n": 0}, "shift_n"),
        ({"i_shifting": 1, "shift_a": -1.0}, "shift_a"),
        ({"i_shifting": 1, "shift_fs": 3.0}, "shift_fs"),
    ],
)
def test_bad_shifting_settings_are_refused(overrides: dict, message: str) -> None:
    x0, z0 = _lattice()
    with pytest.raises(SolverError, match=message):
        Solver(solver_config(dx=DX, g=0.0, **overrides), fluid_particles(x0, z0, DX))


def test_shift_once_needs_shifting_on() -> None:
    x0, z0 = _lattice()
    s = Solver(solver_config(dx=DX, g=0.0), fluid_particles(x0, z0, DX))
    with pytest.raises(SolverError, match="shifting is off"):
        shift_once(s, DT)


def _dambreak(**overrides: float) -> Solver:
    """A small dam break in a DBC box 0.39 m wide (column 0.2 x 0.2 m, dx = 0.01 m), shifting on."""
    k = np.arange(-2, 41)
    wall = [(i * DX, j * DX) for i in k for j in range(-2, 41) if not (0 <= i <= 38 and 0 <= j)]
    fluid = [(i * DX, j * DX) for i in range(20) for j in range(20)]
    pts = np.array(wall + fluid)
    parts = fluid_particles(pts[:, 0], pts[:, 1], DX, nb=len(wall))
    values = {"i_shifting": 1, **overrides}
    return Solver(solver_config(dx=DX, **values), parts)


def _fields(s: Solver) -> dict[str, np.ndarray]:
    out = {n: s.field(n).copy() for n in ("x", "z", "u", "w", "rho", "p")}
    out["clock"] = np.array([s.time, s.itime, s.dt])
    return out


def test_shifting_changes_the_run_and_restores_bit_identically() -> None:
    ref = _dambreak()
    ref.step(30)
    buffers = ref.checkpoint()
    ref.step(30)
    plain = _dambreak(i_shifting=0)
    plain.step(60)
    assert np.max(np.abs(plain.field("x") - ref.field("x"))) > 1e-6  # shifting did something
    resumed = _dambreak()
    resumed.restore(*buffers)
    resumed.step(30)
    a, b = _fields(ref), _fields(resumed)
    for key in a:
        assert np.array_equal(a[key], b[key]), key


def test_shifting_is_thread_count_bit_identical() -> None:
    before = library.get_num_threads()
    try:
        out = []
        for threads in (1, 2):
            library.set_num_threads(threads)
            s = _dambreak()
            s.step(60)
            out.append(_fields(s))
    finally:
        library.set_num_threads(before)
    for key in out[0]:
        assert np.array_equal(out[0][key], out[1][key]), key


@pytest.mark.slow
def test_hydrostatic_tank_stays_at_rest_with_shifting() -> None:
    # tests/cases/hydrostatic_tank.txt (as tests/test_hydrostatic.py) with shifting on: after
    # 1.5 s of settling the largest speed stays below 2 % of sqrt(g H) (the bound of
    # test_hydrostatic), the free surface within half a spacing of the filled level
    # (shifting must not lift it), and the time-averaged pressure of the particles at least
    # 3h below the surface and 1.5 dx above the bed, fitted with a straight line in z, has
    # the slope rho0 g and the bed value rho0 g H within 3 % (the tolerance of issue 2; the
    # rows of test_hydrostatic are not used: shifting moves the particles off their rows).
    # Measured: slope 1.004 rho0 g (1.006 without shifting), p(0) = 1.004 rho0 g H; with the
    # dynamic boundary's support left uncorrected (shifts into the walls allowed) the slope
    # was 1.065 rho0 g.
    indat, parts = generate(parse_case_file(REPO / "tests" / "cases" / "hydrostatic_tank.txt"))
    nb = parts.nb
    top = parts.z[nb:].max()
    cfg = dataclasses.replace(SolverConfig.from_indat(indat), i_shifting=1)
    s = Solver(cfg, parts)
    s.advance(1.5)
    speed, zs, ps = [], [], []
    for t in np.arange(1.51, 2.0, 0.01):
        s.advance(t)
        speed.append(np.hypot(s.field("u")[nb:], s.field("w")[nb:]).max())
        zs.append(s.field("z")[nb:].copy())
        ps.append(s.field("p")[nb:].copy())
    assert s.nlost == 0
    assert max(speed) < 0.02 * np.sqrt(G * top)
    z, p = np.mean(zs, axis=0), np.mean(ps, axis=0)
    assert abs(np.sort(z)[-10:].mean() - top) < 0.5 * indat.dx
    surface = top + 0.5 * indat.dx
    sel = (surface - z >= 3 * indat.h) & (z >= 1.5 * indat.dx)
    slope, p_bed = np.polyfit(z[sel], p[sel], 1)
    assert -slope == pytest.approx(RHO0 * G, rel=0.03)
    assert p_bed == pytest.approx(RHO0 * G * surface, rel=0.03)


def test_energy_budget_closes_with_shifting() -> None:
    # The dam break with the budget on: the shift's jump of E is its own term ("shift"), so the
    # budget closes as it does without shifting (the PC residual O(dt^2) per step; 1 % as in
    # tests/test_energy_budget.py). Measured over these 150 steps: dE = -0.0105 J/m, shift
    # +0.0018 J/m (17 % of |dE|: without the term the budget would miss that much), closure
    # 4.3e-4 (3.7e-4 without shifting).
    s = _dambreak(i_budget=1)
    a = read_budget(s)
    s.step(150)
    iv = interval(a, read_budget(s))
    assert abs(iv.work["shift"]) > 0.05 * abs(iv.delta_energy)
    assert iv.closure < 0.01, iv.closure
