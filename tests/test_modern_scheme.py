"""The low-dissipation scheme (fortran/sph_ac_modern.f90, `pysph_driver.solver.numerics`).

Density diffusion (delta-SPH, Molteni & Colagrossi 2009 with the hydrostatic correction of
Fourtakas et al. 2019) and the symmetric corrected pressure gradient with its free-surface
fallback, each against an exact property:

* the diffusion term is antisymmetric per pair, so sum_i V_i D_i = 0 (the Eulerian mass) to
  round-off, and particle masses never change;
* it nearly vanishes, pair by pair, on a hydrostatic density field (Fourtakas' rho^H is
  the linearised profile), and adds no motion to a still tank;
* it damps a random density perturbation (measured reduction, see the test);
* on a regular lattice the corrected gradient gives -grad p / rho of a linear pressure
  field to round-off in the bulk (the plain SPHysics sum does not), with L = I at the
  patch's edge; on a disordered one only the difference form (i_pressure_gradient = 2) does;
* the symmetric form's pair force stays antisymmetric: linear momentum is conserved to
  round-off.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from pysph_driver.options import DensityDiffusion, PressureGradient
from pysph_driver.solver.core import Solver, get_num_threads, set_num_threads
from pysph_driver.solver.numerics import MODERN, modern_config, numerics_overrides, preset_of

from .conftest import fluid_particles, solver_config
from .helpers.tanks import tank, tank_config


def lattice(n: int, dx: float, jitter: float = 0.0, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """An n x n square lattice of spacing dx, each point moved by up to jitter*dx."""
    rng = np.random.default_rng(seed)
    k = np.arange(n) * dx
    xx, zz = np.meshgrid(k, k, indexing="ij")
    x = xx.ravel() + rng.uniform(-jitter, jitter, xx.size) * dx
    z = zz.ravel() + rng.uniform(-jitter, jitter, xx.size) * dx
    return x, z


def diffusion_rate(solver_on: Solver, solver_off: Solver) -> np.ndarray:
    """D_i: drho/dt with the diffusion minus without, at rest (continuity then adds exact zeros)."""
    solver_on.evaluate_rates()
    solver_off.evaluate_rates()
    return solver_on.field("drhodt") - solver_off.field("drhodt")


def test_diffusion_conserves_the_eulerian_mass_exactly() -> None:
    # A jittered patch at rest with a random density: D_i is large, but every pair adds
    # +X to i and -X to j (times V_i, V_j), so sum V_i D_i is round-off of sum V_i |D_i|.
    dx = 0.01
    x, z = lattice(20, dx, jitter=0.1, seed=3)
    parts = fluid_particles(x, z, dx)
    parts.rho[:] *= 1.0 + 0.01 * np.random.default_rng(4).standard_normal(parts.np)
    base = solver_config(dx=dx, g=9.81, i_kernel=5, h=1.3 * np.sqrt(2) * dx)
    on = Solver(dataclasses.replace(base, i_density_diffusion=DensityDiffusion.FOURTAKAS), parts)
    off = Solver(base, parts)
    d = diffusion_rate(on, off)
    vol = on.field("mass") / on.field("rho")
    assert np.sum(vol * np.abs(d)) > 0.0
    assert abs(np.sum(vol * d)) < 1e-13 * np.sum(vol * np.abs(d))
    m0 = on.field("mass").copy()
    on.step(20)
    np.testing.assert_array_equal(on.field("mass"), m0)


def test_diffusion_vanishes_on_the_hydrostatic_field() -> None:
    # The tank's hydrostatic densities: the pair terms cancel to the difference between
    # Fourtakas' rho^H (exact for the linearised profile) and the Tait profile,
    # (1/gamma - 1) b (H - z) of the pair's rho_j - rho_i, b = rho0 g / B ~ 0.35 1/m here:
    # <= 7 % of the pure Molteni-Colagrossi term. Tolerance: D_i below 10 % of the
    # uncorrected term's scale 2 delta h c0 |grad rho| / dx (the term a rho-gradient of one
    # lattice step would give), everywhere including the surface rows.
    parts, normals, b = tank(1)
    cfg = dataclasses.replace(tank_config(1, b), i_kernel=5, h=1.3 * np.sqrt(2) * 0.02)
    on = Solver(
        dataclasses.replace(cfg, i_density_diffusion=DensityDiffusion.FOURTAKAS), parts, normals=normals
    )
    off = Solver(cfg, parts, normals=normals)
    d = diffusion_rate(on, off)[parts.nb :]
    c0 = np.sqrt(7.0 * b / 1000.0)
    grad_rho = 1000.0 * 1000.0 * 9.81 / (7.0 * b)  # |d rho / dz| of the hydrostatic column
    scale = 2 * 0.1 * cfg.h * c0 * grad_rho / 0.02
    assert np.max(np.abs(d)) < 0.1 * scale


@pytest.mark.slow
def test_density_diffusion_adds_no_motion_to_a_still_tank() -> None:
    # The tank of the boundary tests (0.3 m x 0.2 m, 15 x 10 particles, repulsive walls,
    # Wendland, laminar nu = 1e-6, no filter) for 0.5 s, with and without the diffusion. At
    # this size and viscosity neither settles to rest (ladder V0 asks max |v| < 1 % of
    # sqrt(g d) = 0.014 m/s): the generated column's start-up keeps an rms speed of 0.049 m/s
    # without and 0.043 m/s with the diffusion (measured). Asserted: the diffusion does not add
    # motion (rms within 1.2x of the run without it) and loses no particle.
    parts, normals, b = tank(1)
    base = dataclasses.replace(
        tank_config(1, b), i_kernel=5, h=1.3 * np.sqrt(2) * 0.02, i_viscos=2, viscos_val=1e-6
    )
    rms = []
    for dd in (DensityDiffusion.NONE, DensityDiffusion.FOURTAKAS):
        s = Solver(dataclasses.replace(base, i_density_diffusion=dd), parts, normals=normals)
        s.advance(0.5)
        nb = parts.nb
        rms.append(float(np.sqrt(np.mean(s.field("u")[nb:] ** 2 + s.field("w")[nb:] ** 2))))
        assert s.nlost == 0
    assert rms[1] < 1.2 * rms[0], rms


def test_diffusion_removes_density_noise() -> None:
    # A regular patch without gravity, densities perturbed by 0.5 % white noise: in 200
    # steps (0.05 s) the diffusion removes the particle-scale density noise; without it the
    # noise only spreads as sound. Measured std of the inner densities after / before:
    # 0.043 with delta = 0.1, 0.68 without. Bounds 0.15 (3x the measured: the rate depends
    # on delta h c0 / dx^2 only) and 0.5 (a run without diffusion keeps over half).
    dx = 0.01
    x, z = lattice(24, dx)
    parts = fluid_particles(x, z, dx)
    parts.rho[:] *= 1.0 + 0.005 * np.random.default_rng(9).standard_normal(parts.np)
    base = solver_config(
        dx=dx, g=0.0, i_kernel=5, h=1.3 * np.sqrt(2) * dx, i_viscos=2, viscos_val=1e-6, eps=0.0
    )
    ratios = []
    for dd in (DensityDiffusion.NONE, DensityDiffusion.FOURTAKAS):
        s = Solver(dataclasses.replace(base, i_density_diffusion=dd), parts)
        inner = (np.abs(x - x.mean()) < 0.07) & (np.abs(z - z.mean()) < 0.07)
        s0 = np.std(s.field("rho")[inner])
        s.step(200)
        ratios.append(np.std(s.field("rho")[inner]) / s0)
    assert ratios[1] < 0.15
    assert ratios[0] > 0.5


def _linear_pressure(pgrad: int, jitter: float = 0.0) -> tuple[Solver, np.ndarray, np.ndarray]:
    """A patch at rest with rho = rho0 and p = p0 + 300 x - 9810 z (set, not from the EoS)."""
    dx = 0.01
    x, z = lattice(24, dx, jitter=jitter, seed=5)
    parts = fluid_particles(x, z, dx)
    cfg = solver_config(dx=dx, g=0.0, i_kernel=5, h=1.3 * np.sqrt(2) * dx, i_pressure_gradient=pgrad)
    s = Solver(cfg, parts)
    s.set_field("p", 2000.0 + 300.0 * x - 9810.0 * z)
    s.evaluate_rates()
    bulk = (np.abs(x - x.mean()) < 0.05) & (np.abs(z - z.mean()) < 0.05)  # >= 2 supports from the edge
    return s, bulk, np.array([-300.0, 9810.0]) / 1000.0


def test_corrected_gradient_is_exact_for_a_linear_pressure_in_the_bulk() -> None:
    # Regular lattice: sum_j V_j grad W_ij = 0 there and L M = I, so the symmetric
    # corrected sum is -grad p / rho to round-off (tolerance 1e-9 of |grad p| / rho: the sum
    # of ~40 terms of size p/rho/dx ~ 1e2 m/s^2 each). The plain sum is off by M - I.
    s, bulk, exact = _linear_pressure(PressureGradient.CORRECTED)
    a = np.column_stack([s.field("dudt"), s.field("dwdt")])[bulk]
    assert np.max(np.abs(a - exact)) < 1e-9 * np.linalg.norm(exact)
    plain, _, _ = _linear_pressure(PressureGradient.STANDARD)
    b = np.column_stack([plain.field("dudt"), plain.field("dwdt")])[bulk]
    assert np.max(np.abs(b - exact)) > 1e-4 * np.linalg.norm(exact)


def test_corrected_gradient_falls_back_at_the_surface() -> None:
    # The patch's outer row (det M ~ 0.35, below grad_det_lo = 0.5): L = I exactly; the
    # bulk: L = M^-1 != I.
    s, bulk, _ = _linear_pressure(PressureGradient.CORRECTED)
    x, z = s.field("x"), s.field("z")
    edge = (x == x.min()) | (x == x.max()) | (z == z.min()) | (z == z.max())
    for name, one in (("l11", 1.0), ("l12", 0.0), ("l21", 0.0), ("l22", 1.0)):
        np.testing.assert_array_equal(s.field(name)[edge], one)
    assert np.all(np.abs(s.field("l11")[bulk] - 1.0) > 1e-6)


def test_only_the_difference_form_is_exact_on_a_disordered_lattice() -> None:
    # With 10 % jitter sum_j V_j grad W_ij != 0: both symmetric forms keep the zeroth-order
    # error 2 p_i sum_j V_j (L) grad W (the background pressure p0 = 2 kPa dominates).
    # Measured rms errors 0.45 (plain) and 0.52 (symmetric corrected) of |grad p|/rho: the
    # symmetric correction does not help here. The difference form (NCPress), which sums
    # (p_j - p_i), is exact to round-off (1e-9, as on the regular lattice).
    errors = []
    for pgrad in PressureGradient:
        s, bulk, exact = _linear_pressure(pgrad, jitter=0.1)
        a = np.column_stack([s.field("dudt"), s.field("dwdt")])[bulk]
        errors.append(np.max(np.abs(a - exact)) / np.linalg.norm(exact))
    assert errors[0] > 0.1 and errors[1] > 0.1
    assert errors[2] < 1e-9


def test_modern_scheme_conserves_linear_momentum() -> None:
    # Random velocities and densities on a jittered patch, no gravity, no walls, the preset:
    # every pair force (corrected pressure with (L_i + L_j)/2, laminar viscosity) is
    # antisymmetric, so the momentum changes by round-off (1e-12 of sum m |v|).
    dx = 0.01
    x, z = lattice(16, dx, jitter=0.1, seed=11)
    parts = fluid_particles(x, z, dx)
    rng = np.random.default_rng(12)
    parts.u[:] = rng.normal(0.0, 0.3, parts.np)
    parts.w[:] = rng.normal(0.0, 0.3, parts.np)
    parts.rho[:] *= 1.0 + 0.002 * rng.standard_normal(parts.np)
    cfg = modern_config(solver_config(dx=dx, g=0.0, i_kernel=5, h=1.3 * np.sqrt(2) * dx))
    s = Solver(cfg, parts)
    m = s.field("mass").copy()
    p0 = np.array([np.sum(m * s.field("u")), np.sum(m * s.field("w"))])
    scale = np.sum(m * np.hypot(s.field("u"), s.field("w")))
    s.step(100)
    p1 = np.array([np.sum(m * s.field("u")), np.sum(m * s.field("w"))])
    assert np.all(np.abs(p1 - p0) < 1e-12 * scale), (p1 - p0) / scale
    assert np.max(np.abs(s.field("l11") - 1.0)) > 1e-3  # the correction was active


def test_the_preset_fields_and_its_name() -> None:
    cfg = modern_config(solver_config())
    assert cfg.i_density_diffusion == DensityDiffusion.FOURTAKAS
    assert cfg.i_pressure_gradient == PressureGradient.CORRECTED
    assert cfg.viscos_val == 1e-6 and cfg.visc_wall == 0.0 and cfg.i_density_filter == 0
    assert preset_of(dataclasses.asdict(cfg)) == "modern"
    assert preset_of(dataclasses.asdict(solver_config())) == "sphysics"
    assert numerics_overrides("sphysics") == {}
    assert numerics_overrides("modern") == MODERN
    with pytest.raises(ValueError, match="unknown numerics preset 'fast'"):
        numerics_overrides("fast")


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        ({"i_density_diffusion": 2}, "unknown density diffusion i_density_diffusion = 2"),
        ({"i_pressure_gradient": 3}, "unknown pressure gradient i_pressure_gradient = 3"),
        ({"i_pressure_gradient": 1, "i_kernel_correction": 2}, "replaces KGC"),
        ({"i_density_diffusion": 1, "i_eos": 2}, "needs the Tait or Morris"),
        ({"i_density_diffusion": 1, "delta_sph": -0.1}, "delta_sph must lie in"),
        ({"i_pressure_gradient": 1, "grad_det_lo": 0.9}, "free-surface thresholds"),
    ],
)
def test_bad_modern_settings_are_refused(overrides: dict, message: str) -> None:
    dx = 0.01
    x, z = lattice(6, dx)
    with pytest.raises(Exception, match=message):
        Solver(solver_config(dx=dx, **overrides), fluid_particles(x, z, dx))


def test_modern_terms_are_bit_identical_for_any_thread_count() -> None:
    # Gather-only pair sums (CONTRIBUTING): each particle writes its own L and rates, so
    # one and two threads give the same bits (the preset and the difference form, 30 steps).
    dx = 0.01
    x, z = lattice(16, dx, jitter=0.1, seed=21)
    parts = fluid_particles(x, z, dx)
    parts.rho[:] *= 1.0 + 0.002 * np.random.default_rng(22).standard_normal(parts.np)
    before = get_num_threads()
    try:
        for pgrad in (PressureGradient.CORRECTED, PressureGradient.DIFFERENCE):
            cfg = modern_config(solver_config(dx=dx, i_kernel=5, h=1.3 * np.sqrt(2) * dx))
            cfg = dataclasses.replace(cfg, i_pressure_gradient=pgrad)
            fields = []
            for n in (1, 2):
                set_num_threads(n)
                s = Solver(cfg, parts)
                s.step(30)
                fields.append([s.field(k).copy() for k in ("x", "z", "u", "w", "rho", "l11", "l12")])
            for a, b in zip(*fields, strict=True):
                assert np.array_equal(a, b)
    finally:
        set_num_threads(before)
