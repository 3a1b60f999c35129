"""The four time integrators (docs/spec/numerics.md §integrators; validation_reference.md §6.5).

Case: a free 16 x 16 patch of water (dx = 0.01 m, no walls, g = 0) set spinning as
one cell of a Taylor-Green vortex, u = U sin(pi x / L) cos(pi z / L),
w = -U cos(pi x / L) sin(pi z / L), U = 0.1 m/s, with a little artificial viscosity
(alpha = 0.01) and XSPH off (eps = 0: the thermal-energy equation assumes the particles
move with their own velocity). The Wendland kernel has no tensile correction, whose
work is not in the thermal energy. Every pair term then conserves
E = Ek + TE exactly in continuous time (the viscous work is heat), so the change of E
is the integrator's error. Fixed dt = 1e-4 s (CFL number 0.11 for c0 = 14 m/s).
"""

from __future__ import annotations

import numpy as np
import pytest

from pysph_driver.particles import ParticleSet
from pysph_driver.solver.core import Solver

from .conftest import fluid_particles, solver_config

DX = 0.01
N = 16
NAMES = {1: "predictor-corrector", 2: "verlet", 3: "symplectic", 4: "beeman"}


def vortex_particles() -> ParticleSet:
    k = np.arange(N)
    xx, zz = np.meshgrid(k * DX, k * DX, indexing="ij")
    x, z = xx.ravel(), zz.ravel()
    length = N * DX
    parts = fluid_particles(x, z, DX)
    parts.u[:] = 0.1 * np.sin(np.pi * x / length) * np.cos(np.pi * z / length)
    parts.w[:] = -0.1 * np.cos(np.pi * x / length) * np.sin(np.pi * z / length)
    return parts


def vortex_solver(algorithm: int, dt: float, ivar_dt: int = 0) -> Solver:
    cfg = solver_config(
        dx=DX,
        g=0.0,
        i_kernel=5,
        viscos_val=0.01,
        eps=0.0,
        ivar_dt=ivar_dt,
        dt=dt,
        i_algorithm=algorithm,
        ndt_verlet=40,
        cfl=0.2,
    )
    return Solver(cfg, vortex_particles())


def energy_history(algorithm: int, dt: float, t_end: float = 0.05) -> tuple[float, np.ndarray, np.ndarray]:
    """Ek(0), and E - E(0) and TE every 10 steps up to t_end."""
    s = vortex_solver(algorithm, dt)
    e = s.energy()
    ek0, total0 = e[1], e[1] + e[2] + e[3]
    drift, heat = [], []
    for _ in range(int(round(t_end / dt)) // 10):
        s.step(10)
        e = s.energy()
        drift.append(e[1] + e[2] + e[3] - total0)
        heat.append(e[3])
    assert s.nlost == 0
    return ek0, np.array(drift), np.array(heat)


# Bound on |E(t) - E(0)| / Ek(0) over 500 steps: second-order schemes 5e-5 (measured
# 6.5e-6 for both); Verlet and Beeman 3e-4 (measured 4.7e-5 and 4.8e-5; both integrate
# the thermal energy with a first-order Euler update, and Verlet's every-40th-step
# Euler step is first order too).
DRIFT_BOUND = {1: 5e-5, 2: 3e-4, 3: 5e-5, 4: 3e-4}


@pytest.mark.parametrize("algorithm", [1, 2, 3, 4], ids=NAMES.values())
def test_total_energy_is_conserved_while_viscosity_heats_the_water(algorithm: int) -> None:
    ek0, drift, heat = energy_history(algorithm, 1e-4)
    assert np.max(np.abs(drift)) < DRIFT_BOUND[algorithm] * ek0, np.max(np.abs(drift)) / ek0
    # the check is not vacuous: 1.5 % of the kinetic energy became heat (thermal plus
    # compression energy), 30 to 300 times the bound
    assert heat[-1] > 0.01 * ek0


@pytest.mark.parametrize(
    ("algorithm", "min_ratio"),
    [(1, 3.0), (3, 3.0), (2, 1.5), (4, 1.5)],
    ids=["predictor-corrector", "symplectic", "verlet", "beeman"],
)
def test_energy_error_shrinks_with_the_time_step(algorithm: int, min_ratio: float) -> None:
    # Halving dt to the same end time cuts the largest energy error by at least 3x for the
    # second-order schemes (measured 6.8x) and 1.5x for Verlet and Beeman (measured 2.0x:
    # first order, see DRIFT_BOUND).
    ek0, coarse, _ = energy_history(algorithm, 1e-4)
    _, fine, _ = energy_history(algorithm, 5e-5)
    ratio = np.max(np.abs(coarse)) / np.max(np.abs(fine))
    assert ratio > min_ratio, ratio


def test_the_integrators_are_different_schemes() -> None:
    # Same start, 50 steps of 1e-4 s: every pair of integrators ends in a different state.
    # The closest pair, predictor-corrector and symplectic, differs in x by O(dt^3) per
    # step (dt^2/2 (a^{n+1/2} - a^n)) and in rho by the symplectic density update:
    # measured 7e-9 m in x and 2.5e-6 kg/m3 in rho (the other pairs differ by >= 1e-8 m
    # and >= 1e-3 kg/m3); the thresholds 1e-10 m and 1e-8 kg/m3 are far below that and
    # far above round-off (~1e-17 m, ~1e-13 kg/m3).
    states = {}
    for a in NAMES:
        s = vortex_solver(a, 1e-4)
        s.step(50)
        assert s.itime == 50 and s.time == pytest.approx(5e-3, rel=1e-12)
        states[a] = (s.field("x").copy(), s.field("rho").copy())
    for a in NAMES:
        for b in NAMES:
            if a < b:
                dxm = np.max(np.abs(states[a][0] - states[b][0]))
                drho = np.max(np.abs(states[a][1] - states[b][1]))
                assert dxm > 1e-10 and drho > 1e-8, (
                    f"{NAMES[a]} and {NAMES[b]}: dx {dxm:.2e}, drho {drho:.2e}"
                )


@pytest.mark.parametrize("algorithm", [1, 2, 3, 4], ids=NAMES.values())
def test_momentum_and_mass_are_conserved(algorithm: int) -> None:
    # Pairwise antisymmetric forces: momentum to round-off (1e-12 of sum m|v|) with every
    # integrator, mass exactly.
    s = vortex_solver(algorithm, 1e-4)
    s.field("u")[:] += 0.05
    m = s.field("mass").copy()
    p0 = np.array([np.sum(m * s.field("u")), np.sum(m * s.field("w"))])
    scale = np.sum(m * np.hypot(s.field("u"), s.field("w")))
    s.step(100)
    p1 = np.array([np.sum(m * s.field("u")), np.sum(m * s.field("w"))])
    assert np.all(np.abs(p1 - p0) < 1e-12 * scale), (p1 - p0) / scale
    np.testing.assert_array_equal(s.field("mass"), m)


@pytest.mark.parametrize("algorithm", [1, 2, 3, 4], ids=NAMES.values())
def test_variable_time_step_follows_the_cfl_condition(algorithm: int) -> None:
    # ivar_dt = 1: after each step the next dt is CFL * min(dt1, dt2) of the last
    # evaluation (the predictor-corrector, symplectic and Beeman schemes take the smaller
    # of their two evaluations'; so dt <= CFL min(dt1, dt2) of the last one, with equality
    # for Verlet), and here the sound-speed limit h / c0 decides.
    s = vortex_solver(algorithm, 1e-5)
    times = [0.0]
    for _ in range(5):
        s.step(1)
        times.append(s.time)
    # fixed dt: the clock advances by exactly dt per step
    np.testing.assert_allclose(np.diff(times), 1e-5, rtol=1e-12)
    s = vortex_solver(algorithm, 1e-5, ivar_dt=1)
    for _ in range(5):
        s.step(1)
        dt1, dt2, dt_new = s.dt_record
        assert dt_new == pytest.approx(0.2 * min(dt1, dt2), rel=1e-12)
        assert s.dt <= dt_new * (1 + 1e-12)
        if algorithm == 2:
            assert s.dt == dt_new
    cfg = s.config
    c0 = np.sqrt(cfg.gamma * cfg.b_tait / cfg.rho0)
    assert s.dt == pytest.approx(0.2 * cfg.h / c0, rel=0.05)
