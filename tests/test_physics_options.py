"""Physics options: SPS turbulence, density filters, kernel corrections, vorticity,
the Morris and ideal-gas equations of state, and every option code
(docs/spec/options.md §codes, docs/spec/numerics.md §pairs, docs/spec/numerics.md §eos,
docs/spec/numerics.md §dbc, docs/spec/numerics.md §corrections, docs/spec/numerics.md §filters).
"""

from __future__ import annotations

import numpy as np
import pytest

from pysph_driver.errors import SolverError
from pysph_driver.particles import ParticleSet
from pysph_driver.solver.core import Solver, kernel_values
from tests.helpers.tanks import tank, tank_config

from .conftest import fluid_particles, solver_config

DX = 0.01
RHO0 = 1000.0
H = 0.92 * np.sqrt(2.0) * DX  # conftest's h (1.30 dx)
SPS_CS, SPS_CI = 0.12, 0.0066


def patch(n: int = 20, jitter: float = 0.0, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """An n x n lattice (spacing DX, optionally jittered by +-jitter DX) and the mask of
    the particles more than 2h from its edge (full kernel support)."""
    rng = np.random.default_rng(seed)
    k = np.arange(n) * DX
    xx, zz = np.meshgrid(k, k, indexing="ij")
    x = xx.ravel() + rng.uniform(-jitter, jitter, xx.size) * DX
    z = zz.ravel() + rng.uniform(-jitter, jitter, xx.size) * DX
    edge = (n - 1) * DX
    margin = 2.0 * H + jitter * DX
    interior = (x > margin) & (x < edge - margin) & (z > margin) & (z < edge - margin)
    return x, z, interior


def patch_solver(x: np.ndarray, z: np.ndarray, **cfg: float) -> Solver:
    values: dict[str, float] = dict(dx=DX, g=0.0)
    values.update(cfg)
    return Solver(solver_config(**values), fluid_particles(x, z, DX))


# -- SPS (i_viscos = 3) ------------------------------------------------------------------


def sps_expected(s_rate: float) -> tuple[float, float]:
    """tau_xz / rho and tau_xx / rho = tau_zz / rho of a simple shear du/dz = S (|S| = S)."""
    dl2 = 0.25 * (DX**2 + DX**2)
    nut = SPS_CS**2 * dl2 * s_rate
    return nut * s_rate, -2.0 / 3.0 * SPS_CI * dl2 * s_rate**2


@pytest.mark.parametrize("correction", [0, 2], ids=["plain", "kgc"])
def test_sps_stress_of_a_simple_shear(correction: int) -> None:
    # u = S z on a lattice: in the interior the SPH gradient is du/dz = S times the lattice
    # sum of the kernel (-2.6 % for the Wendland kernel at h = 1.3 dx; exact with KGC).
    # Both stresses scale as S^2, so the stored tau/rho^2 matches the hand values within
    # 8 % (plain; measured 5.1 % = 1 - 0.974^2) / 1e-9 (KGC), and it is exactly the
    # formula of the gradient the evaluation stored (1e-12).
    s_rate = 40.0
    x, z, interior = patch()
    s = patch_solver(x, z, i_viscos=3, viscos_val=1e-6, i_kernel_correction=correction)
    s.set_field("u", s_rate * z)
    s.evaluate_rates()
    rho = s.field("rho")[interior]
    txz, txx = sps_expected(s_rate)
    rtol = 1e-9 if correction == 2 else 0.08
    np.testing.assert_allclose(s.field("sps_xz")[interior] * rho, txz, rtol=rtol)
    np.testing.assert_allclose(s.field("sps_xx")[interior] * rho, txx, rtol=rtol)
    np.testing.assert_allclose(s.field("sps_zz")[interior] * rho, txx, rtol=rtol)
    # consistency with the stored gradient, for every particle
    dudx, dudz, dwdx, dwdz = (s.field(n).copy() for n in ("dudx", "dudz", "dwdx", "dwdz"))
    sxz = 0.5 * (dudz + dwdx)
    smag = np.sqrt(2.0 * (dudx**2 + dwdz**2 + 2.0 * sxz**2))
    dl2 = 0.5 * DX**2
    nut = SPS_CS**2 * dl2 * smag
    div = dudx + dwdz
    blin = 2.0 / 3.0 * SPS_CI * dl2 * smag**2
    rho = s.field("rho")
    np.testing.assert_allclose(s.field("sps_xz") * rho, 2 * nut * sxz, rtol=1e-12, atol=1e-18)
    np.testing.assert_allclose(
        s.field("sps_xx") * rho, 2 * nut * (dudx - div / 3) - blin, rtol=1e-12, atol=1e-18
    )
    np.testing.assert_allclose(
        s.field("sps_zz") * rho, 2 * nut * (dwdz - div / 3) - blin, rtol=1e-12, atol=1e-18
    )


def test_sps_adds_nothing_without_strain() -> None:
    # First a shear gives a non-zero SPS stress, which the next evaluation uses (the
    # stress lags by one evaluation) and which changes the rates. Then a uniform velocity:
    # all velocity differences are exactly 0, so the gradient and the stress are exactly
    # 0 and, one evaluation later, the rates equal those of laminar viscosity alone, bit
    # for bit. Density noise makes the pressure forces non-zero, so the comparison is not
    # between zeros.
    x, z, _ = patch(jitter=0.1, seed=1)
    rho = RHO0 * (1.0 + 0.001 * np.random.default_rng(2).standard_normal(x.size))
    rates = {}
    for visc in (2, 3):
        s = patch_solver(x, z, i_viscos=visc, viscos_val=1e-6)
        s.set_field("rho", rho)
        p_new, cs_new = s.eos(rho)
        s.set_field("p", p_new)
        s.set_field("cs", cs_new)
        s.set_field("u", 40.0 * z)
        s.evaluate_rates()
        s.evaluate_rates()  # now with the stress of the shear
        sheared = s.field("dudt").copy()
        s.set_field("u", 0.3)
        s.set_field("w", -0.2)
        s.evaluate_rates()
        if visc == 3:
            for name in ("sps_xx", "sps_xz", "sps_zz", "dudx", "dudz", "dwdx", "dwdz"):
                assert np.all(s.field(name) == 0.0), name
        s.evaluate_rates()
        rates[visc] = (sheared, *(s.field(n).copy() for n in ("dudt", "dwdt", "drhodt", "dtedt")))
    assert np.max(np.abs(rates[3][0] - rates[2][0])) > 1e-6  # the SPS stress of the shear acted
    for a, b in zip(rates[2][1:], rates[3][1:], strict=True):
        np.testing.assert_array_equal(a, b)
    assert np.max(np.abs(rates[2][1])) > 1.0  # pressure forces are there


def test_sps_of_a_rigid_rotation_is_negligible() -> None:
    # u = -W z, w = W x has no strain: with KGC the SPH gradient is exact, so |S| is
    # round-off and the SPS stress is < 1e-12 of that of a shear with S = W.
    x, z, interior = patch(jitter=0.1, seed=4)
    s = patch_solver(x, z, i_viscos=3, viscos_val=1e-6, i_kernel_correction=2)
    s.set_field("u", -40.0 * z)
    s.set_field("w", 40.0 * x)
    s.evaluate_rates()
    txz, _ = sps_expected(40.0)
    for name in ("sps_xx", "sps_xz", "sps_zz"):
        assert np.max(np.abs(s.field(name)[interior] * RHO0)) < 1e-12 * txz, name


# -- vorticity and kernel corrections ----------------------------------------------------


@pytest.mark.parametrize("kernel", [1, 2, 3, 5])
def test_vorticity_of_a_simple_shear(kernel: int) -> None:
    # u = S z: the interior vorticity dw/dx - du/dz is -S, to the lattice-sum error of
    # the kernel on a regular lattice at h = 1.3 dx (bound 6 %, measured +2.0 % quadratic,
    # +1.1 % cubic, -2.6 % Wendland; 10 % for the Gaussian, cut off at 2h: -8.2 %), and
    # exactly (1e-10) with KGC.
    x, z, interior = patch()
    s = patch_solver(x, z, i_kernel=kernel)
    s.set_field("u", 2.5 * z)
    vort = s.compute_vorticity()
    np.testing.assert_allclose(vort[interior], -2.5, rtol=0.10 if kernel == 1 else 0.06)
    np.testing.assert_allclose(s.field("vort")[interior], vort[interior], rtol=0, atol=0)
    s = patch_solver(x, z, i_kernel=kernel, i_kernel_correction=2)
    s.set_field("u", 2.5 * z)
    np.testing.assert_allclose(s.compute_vorticity()[interior], -2.5, rtol=1e-10)


def linear_velocity(x: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    a, b, c, d, e, f = 0.3, 1.7, -2.2, -0.1, 0.9, 0.4
    return a + b * x + c * z, d + e * x + f * z, np.array([[b, c], [e, f]])


def gradient_error(x: np.ndarray, z: np.ndarray, interior: np.ndarray, correction: int) -> float:
    s = patch_solver(x, z, i_kernel_correction=correction)
    u, w, grad = linear_velocity(x, z)
    s.set_field("u", u)
    s.set_field("w", w)
    vort = s.compute_vorticity()
    got = np.stack([[s.field("dudx"), s.field("dudz")], [s.field("dwdx"), s.field("dwdz")]])[..., interior]
    np.testing.assert_allclose(vort[interior], got[1, 0] - got[0, 1], rtol=1e-13, atol=1e-13)
    return float(np.max(np.abs(got - grad[..., None])) / np.max(np.abs(grad)))


def test_kgc_reproduces_a_linear_velocity_field_exactly() -> None:
    # On a lattice jittered by +-0.1 dx, KGC (L = G^-1) makes the SPH gradient of a
    # linear field exact in the interior (1e-10 of the largest gradient component;
    # measured 2e-15); without it the error is > 1 % (measured 13 %).
    x, z, interior = patch(jitter=0.1, seed=7)
    assert interior.sum() > 100
    assert gradient_error(x, z, interior, 2) < 1e-10
    assert gradient_error(x, z, interior, 0) > 0.01


def test_kgc_matrices_are_the_inverse_of_the_moment_matrix() -> None:
    # The stored L is G^-1 with G_ba = sum_j V_j (r_j - r_i)_a dW/dx_b (1e-10), checked
    # against a Python sum over the solver's own neighbour pairs; where the full support
    # is not there (the patch corners) L = I or L is still G^-1.
    x, z, interior = patch(jitter=0.1, seed=8)
    s = patch_solver(x, z, i_kernel_correction=2)
    s.compute_vorticity()
    pairs = s.neighbour_pairs()
    i, j = np.concatenate([pairs[:, 0], pairs[:, 1]]), np.concatenate([pairs[:, 1], pairs[:, 0]])
    rx, rz = x[i] - x[j], z[i] - z[j]
    _, gx, gz = kernel_values(5, H, rx, rz)
    vol = DX * DX
    g = np.zeros((x.size, 2, 2))
    for b_idx, grad in enumerate((gx, gz)):
        for a_idx, r in enumerate((rx, rz)):
            np.add.at(g[:, b_idx, a_idx], i, -vol * r * grad)
    lmat = np.stack([[s.field("l11"), s.field("l12")], [s.field("l21"), s.field("l22")]]).transpose(2, 0, 1)
    prod = np.einsum("nij,njk->nik", lmat[interior], g[interior])
    np.testing.assert_allclose(prod, np.broadcast_to(np.eye(2), prod.shape), atol=1e-10)


def test_kernel_correction_normalises_xsph() -> None:
    # KC divides the XSPH velocity by sum_j V_j W_ij + W(0) V_i (when that is >= 0.1):
    # checked to 1e-12 against a Python sum over the solver's neighbour pairs; at the
    # patch edge the sum is well below 1, so KC really changes xcor there.
    x, z, _ = patch(n=12, jitter=0.1, seed=9)
    u = np.random.default_rng(10).normal(0.0, 0.1, x.size)
    xcor = {}
    for kc in (0, 1):
        s = patch_solver(x, z, i_kernel_correction=kc, i_kernel=3)
        s.set_field("u", u)
        s.evaluate_rates()
        xcor[kc] = s.field("xcor").copy()
        pairs = s.neighbour_pairs()
    w, _, _ = kernel_values(3, H, x[pairs[:, 0]] - x[pairs[:, 1]], z[pairs[:, 0]] - z[pairs[:, 1]])
    w0, _, _ = kernel_values(3, H, np.zeros(1), np.zeros(1))
    vol = DX * DX
    wsum = np.full(x.size, w0[0] * vol)
    np.add.at(wsum, pairs[:, 0], vol * w)
    np.add.at(wsum, pairs[:, 1], vol * w)
    assert wsum.min() < 0.8 and wsum.max() > 0.95
    np.testing.assert_allclose(xcor[1], xcor[0] / wsum, rtol=1e-12, atol=1e-15)


# -- density filters ----------------------------------------------------------------------


def filtered(x: np.ndarray, z: np.ndarray, rho: np.ndarray, i_filter: int, kernel: int = 5) -> np.ndarray:
    """Apply the filter once to particles of volume dx^2 (m = rho dx^2) and density rho."""
    parts = fluid_particles(x, z, DX)
    parts.rho[:] = rho
    parts.mass[:] = rho * DX * DX
    s = Solver(solver_config(dx=DX, g=0.0, i_density_filter=i_filter, i_kernel=kernel), parts)
    s.density_filter()
    out = s.field("rho").copy()
    # the filter also updates the pressure through the EoS
    np.testing.assert_allclose(s.field("p"), s.eos(out)[0], rtol=1e-12, atol=1e-9)
    return out


def linear_density(x: np.ndarray, z: np.ndarray) -> np.ndarray:
    return RHO0 * (1.0 + 0.3 * x - 0.5 * z)  # +-10 % over the patch


@pytest.mark.parametrize("kernel", [2, 3, 5])
def test_mls_reproduces_a_linear_density_field(kernel: int) -> None:
    # First-order MLS is exact for linear fields: to 1e-10 relative in the interior of a
    # jittered lattice (measured 7e-16, at the edge too).
    x, z, interior = patch(jitter=0.1, seed=11)
    rho = linear_density(x, z)
    out = filtered(x, z, rho, 2, kernel)
    np.testing.assert_allclose(out[interior], rho[interior], rtol=1e-10)


def test_shepard_reproduces_a_constant_but_not_a_linear_field() -> None:
    # Shepard is a normalised average: a constant field is kept to round-off (1e-13); a
    # linear one is not on a jittered lattice (interior error > 1e-5 relative, measured
    # 4e-4) and worse at the edge (> 1e-3, measured 2.5e-3), where MLS is still exact.
    x, z, interior = patch(jitter=0.1, seed=11)
    const = np.full(x.size, 1003.0)
    np.testing.assert_allclose(filtered(x, z, const, 1), 1003.0, rtol=1e-13)
    np.testing.assert_allclose(filtered(x, z, const, 2), 1003.0, rtol=1e-12)
    rho = linear_density(x, z)
    err = np.abs(filtered(x, z, rho, 1) / rho - 1.0)
    assert err[interior].max() > 1e-5
    assert err[~interior].max() > 1e-3


def test_density_filter_runs_every_ndt_filter_steps() -> None:
    # With ndt_filter = 5 the filter is due after step 5 (SPHysics applies it after that
    # step's outputs, so sphdrive may apply it at the start of the next step): a density
    # spike of one particle is intact after 4 steps and smoothed after 6.
    x, z, _ = patch(n=10)
    spike = 45
    after = {}
    for nsteps in (4, 6):
        parts = fluid_particles(x, z, DX)
        parts.rho[spike] = 1010.0
        s = Solver(solver_config(dx=DX, g=0.0, i_density_filter=1, ndt_filter=5, ivar_dt=0, dt=1e-6), parts)
        s.step(nsteps)
        after[nsteps] = s.field("rho")[spike]
    assert after[4] > 1009.9  # 4 tiny steps barely change it
    assert after[6] < 1005.0  # the Shepard average with its ~20 neighbours at rho0 (1003.2)


# -- equations of state ---------------------------------------------------------------------


def test_morris_equation_of_state() -> None:
    # i_EoS = 3: p = c0^2 (rho - rho0), cs = c0 = sqrt(gamma B / rho0): p(rho0) = 0 and
    # c^2 = dp/drho exactly (linear), for the particle state (to 1e-12) and for
    # Solver.eos ("the configured EoS"), also after steps.
    x, z, _ = patch(n=10)
    parts = fluid_particles(x, z, DX)
    rng = np.random.default_rng(12)
    parts.rho[:] = RHO0 * (1.0 + 0.002 * rng.standard_normal(x.size))
    cfg = solver_config(dx=DX, g=0.0, i_eos=3)
    c0 = np.sqrt(cfg.gamma * cfg.b_tait / cfg.rho0)
    s = Solver(cfg, parts)
    for _ in range(2):
        rho = s.field("rho")
        np.testing.assert_allclose(s.field("p"), c0**2 * (rho - RHO0), rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(s.field("cs"), c0, rtol=1e-14)
        s.step(10)
    dens = np.array([990.0, 1000.0, 1003.0, 1020.0])
    p, cs = s.eos(dens)
    np.testing.assert_allclose(p, c0**2 * (dens - RHO0), rtol=1e-12, atol=1e-9)
    assert p[1] == 0.0
    np.testing.assert_allclose(cs, c0, rtol=1e-14)
    np.testing.assert_allclose(np.gradient(p, dens), cs**2, rtol=1e-12)


def test_ideal_gas_equation_of_state() -> None:
    # i_EoS = 2: rho0 = 1, gamma = 1.4, e = te0 at the start; p = rho (gamma - 1) e and
    # cs = sqrt(gamma p / rho) for every particle (1e-12), before and after steps (the
    # thermal energy then varies with the compression work).
    x, z, _ = patch(n=10)
    n = x.size
    rho = 1.0 + 0.01 * np.random.default_rng(13).standard_normal(n)
    parts = ParticleSet(x, z, np.zeros(n), np.zeros(n), rho, np.zeros(n), rho * DX * DX, nb=0, nbf=0)
    te0 = 2.5e5
    # c = 374 m/s: start with dt = 0.1 h / c (the first step uses the configured dt)
    cfg = solver_config(
        dx=DX,
        g=0.0,
        i_eos=2,
        rho0=1.0,
        gamma=1.4,
        te0=te0,
        b_tait=1e5,
        dt=3e-6,
        rho_min_ratio=0.1,
        rho_max_ratio=10.0,
    )
    s = Solver(cfg, parts)
    np.testing.assert_array_equal(s.field("te"), te0)
    for k in range(2):
        rho, te = s.field("rho"), s.field("te")
        p = s.field("p")
        np.testing.assert_allclose(p, rho * 0.4 * te, rtol=1e-12)
        np.testing.assert_allclose(s.field("cs"), np.sqrt(1.4 * p / rho), rtol=1e-12)
        if k == 0:
            np.testing.assert_allclose(p, 1e5 * rho, rtol=1e-12)
            s.step(5)
    assert np.ptp(s.field("te")) > 0.0


# -- every option value runs; invalid codes are rejected --------------------------------

BASE = dict(i_kernel=5, i_algorithm=1, i_viscos=1, i_density_filter=0, i_kernel_correction=0, i_eos=1, ibc=2)
OPTIONS = {
    "i_kernel": [1, 2, 3, 5],
    "i_algorithm": [1, 2, 3, 4],
    "i_viscos": [1, 2, 3],
    "i_density_filter": [0, 1, 2],
    "i_kernel_correction": [0, 1, 2],
    "i_eos": [1, 3],
    "ibc": [1, 2],
}
# one option at a time from BASE, plus a few mixed combinations
CASES = (
    [dict(BASE, **{k: v}) for k, vals in OPTIONS.items() for v in vals if BASE[k] != v]
    + [BASE]
    + [
        dict(
            i_kernel=3, i_algorithm=3, i_viscos=3, i_density_filter=2, i_kernel_correction=2, i_eos=1, ibc=1
        ),
        dict(
            i_kernel=1, i_algorithm=4, i_viscos=2, i_density_filter=1, i_kernel_correction=1, i_eos=3, ibc=2
        ),
        dict(
            i_kernel=2, i_algorithm=2, i_viscos=3, i_density_filter=2, i_kernel_correction=2, i_eos=3, ibc=1
        ),
        dict(
            i_kernel=5, i_algorithm=3, i_viscos=1, i_density_filter=1, i_kernel_correction=1, i_eos=1, ibc=1
        ),
    ]
)


def case_id(c: dict) -> str:
    return "-".join(f"{k.replace('i_', '')}{v}" for k, v in c.items())


@pytest.mark.parametrize("options", CASES, ids=[case_id(c) for c in CASES])
def test_every_option_runs_a_dam_break(options: dict) -> None:
    # A 0.3 x 0.2 m tank at dx = 0.02 m with the water column against the left wall
    # (the right half removed): 30 steps (filter every 10) run, the state stays finite,
    # nothing is lost and the water starts to fall and spread.
    options = dict(options)
    ibc = int(options.pop("ibc"))
    parts, normals, b = tank(ibc)
    nb = parts.nb
    keep = np.ones(parts.np, dtype=bool)
    keep[nb:] = parts.x[nb:] < 0.12
    parts = ParticleSet(
        *(getattr(parts, c)[keep] for c in ("x", "z", "u", "w", "rho", "p", "mass")), nb=nb, nbf=nb
    )
    viscos = 0.1 if options["i_viscos"] == 1 else 1e-6
    s = Solver(tank_config(ibc, b, viscos_val=viscos, ndt_filter=10, **options), parts, normals=normals)
    z0 = s.field("z")[nb:].copy()
    assert s.step(30) == 30
    for name in ("x", "z", "u", "w", "rho", "p"):
        assert np.all(np.isfinite(s.field(name))), name
    assert s.nlost == 0
    assert s.field("w")[nb:].min() < -0.01  # the column falls
    assert np.all(s.field("z")[nb:] > 0.0) and np.max(np.abs(s.field("z")[nb:] - z0)) < 0.02


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("i_algorithm", 5, "unknown time integrator i_algorithm = 5"),
        ("i_algorithm", 0, "unknown time integrator i_algorithm = 0"),
        ("i_viscos", 4, "unknown viscosity treatment i_viscos = 4"),
        ("i_viscos", 0, "unknown viscosity treatment i_viscos = 0"),
        ("i_eos", 4, "unknown equation of state i_EoS = 4"),
        ("ibc", 3, "unknown boundary condition iBC = 3"),
        ("i_density_filter", 3, "unknown density filter i_densityFilter = 3"),
        ("i_kernel_correction", 3, "unknown kernel correction i_kernelcorrection = 3"),
        ("i_kernel", 4, "unknown kernel i_kernel = 4"),
        ("i_periodic_x", 2, "i_periodicOBs\\(1\\) must be 0 or 1, got 2"),
    ],
)
def test_invalid_option_codes_are_solver_errors(field: str, value: int, message: str) -> None:
    with pytest.raises(SolverError, match=message):
        Solver(solver_config(**{field: value}), fluid_particles([0.0, 0.01], [0.0, 0.0], DX))


def test_inconsistent_options_are_solver_errors() -> None:
    with pytest.raises(SolverError, match="ndt_FilterPerform must be >= 1, got 0"):
        Solver(solver_config(i_density_filter=1, ndt_filter=0), fluid_particles([0.0], [0.0], DX))
    with pytest.raises(SolverError, match="X-periodic domain needs boundary particles"):
        Solver(solver_config(i_periodic_x=1), fluid_particles([0.0], [0.0], DX))
    parts, _, b = tank(1)
    with pytest.raises(SolverError, match="repulsive boundary needs the NORMALS.init neighbour pointers"):
        Solver(tank_config(1, b), parts)  # no normals
    with pytest.raises(SolverError, match="time step dt must be positive"):
        Solver(solver_config(dt=0.0), fluid_particles([0.0], [0.0], DX))


def test_option_table_covers_every_code() -> None:
    # The parametrised run above uses every value of every option at least once (the
    # ideal gas, i_EoS = 2, needs a gas set-up and is stepped in its own test above).
    for key, values in OPTIONS.items():
        used = {c[key] for c in CASES}
        assert used == set(values), key
    assert len({case_id(c) for c in CASES}) == len(CASES)
