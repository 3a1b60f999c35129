"""The dynamic Smagorinsky SPS model (``i_sps = 1``, fortran/sph_sps_dynamic.f90; issue 16).

Fields are set with `Solver.set_field` and evaluated once (`Solver.evaluate_rates`): the
coefficient C (``sps_cdyn``; nu_t = C dl^2 |S|, static C_s^2 = 0.0144) is computed from the
velocity gradient of that evaluation. "Interior": particles more than 6h from the edge of
the patch (the gradient needs 2h, the test filter 2h more, the averaging of L:M and M:M 2h
more), where a linear velocity field has an exact (lattice) or corrected (KGC) gradient.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from pysph_driver.casefile import parse_case_text
from pysph_driver.errors import SolverError
from pysph_driver.experiments.standing_wave import StandingWaveCase
from pysph_driver.generator import generate_all
from pysph_driver.options import SpsModel, sps_code
from pysph_driver.solver.core import Solver, SolverConfig, get_num_threads, set_num_threads
from pysph_driver.solver.energy_budget import interval, read_budget
from tests.helpers.sps_dynamic import CD_MAX, SPS_CS, germano

from .conftest import fluid_particles, solver_config

DX = 0.01
H = 0.92 * np.sqrt(2.0) * DX
CS2 = SPS_CS**2  # the static coefficient C_s^2 in the same convention as C


def lattice(n: int, jitter: float = 0.0, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """An n x n lattice of spacing DX (optionally jittered by +-jitter DX) and its interior."""
    rng = np.random.default_rng(seed)
    k = np.arange(n) * DX
    xx, zz = np.meshgrid(k, k, indexing="ij")
    x = xx.ravel() + rng.uniform(-jitter, jitter, xx.size) * DX
    z = zz.ravel() + rng.uniform(-jitter, jitter, xx.size) * DX
    edge, margin = (n - 1) * DX, 6.0 * H + jitter * DX
    interior = (x > margin) & (x < edge - margin) & (z > margin) & (z < edge - margin)
    return x, z, interior


def evaluated(x: np.ndarray, z: np.ndarray, u: np.ndarray, w: np.ndarray, **cfg: float) -> Solver:
    values: dict[str, float] = dict(dx=DX, g=0.0, i_viscos=3, viscos_val=1e-6, i_sps=1, i_kernel=2)
    values.update(cfg)
    s = Solver(solver_config(**values), fluid_particles(x, z, DX))
    s.set_field("u", u)
    s.set_field("w", w)
    s.evaluate_rates()
    return s


def shear_layer(n: int, seed: int, rel: float) -> tuple[np.ndarray, ...]:
    """u = (1 m/s / 2) tanh((z - L/2) / 0.1 L) plus divergence-free random fluctuations
    (300 Fourier modes of a stream function, wavenumbers log-uniform from 2 pi / L to the
    lattice's pi / dx, energy spectrum ~ k^-5/3) confined to the layer by a Gaussian envelope
    of half-width 0.2 L and scaled to an rms of ``rel`` times the 1 m/s velocity jump.
    Returns x, z, u, w and the mask of the interior particles within 0.15 L of the layer."""
    x, z, interior = lattice(n)
    size = (n - 1) * DX
    rng = np.random.default_rng(seed)
    pu, pw = np.zeros_like(x), np.zeros_like(x)
    k0, k1 = 2 * np.pi / size, np.pi / DX
    for _ in range(300):
        k = np.exp(rng.uniform(np.log(k0), np.log(k1)))
        th = rng.uniform(0, 2 * np.pi)
        a = k ** (-1.0 / 3.0) * rng.standard_normal() / k  # |u_k|^2 k ~ k E(k), E ~ k^-5/3
        arg = k * np.cos(th) * x + k * np.sin(th) * z + rng.uniform(0, 2 * np.pi)
        pu += a * k * np.sin(th) * np.cos(arg)  # u = d psi / dz
        pw -= a * k * np.cos(th) * np.cos(arg)  # w = -d psi / dx
    env = np.exp(-(((z - size / 2) / (0.2 * size)) ** 2))
    scale = rel / np.sqrt(np.mean((pu**2 + pw**2)[interior]))
    u = 0.5 * np.tanh((z - size / 2) / (0.1 * size)) + scale * env * pu
    band = interior & (np.abs(z - size / 2) < 0.15 * size)
    return x, z, u, scale * env * pw, band


# -- laminar flows: no eddy viscosity ------------------------------------------------------


@pytest.mark.parametrize("arrangement", ["lattice", "jittered + KGC"])
@pytest.mark.parametrize("flow", ["uniform", "rigid rotation", "simple shear"])
def test_no_eddy_viscosity_in_a_laminar_flow(flow: str, arrangement: str) -> None:
    # In each flow the interior gradient is exact (lattice symmetry; KGC on a jittered
    # lattice), and C is zero to round-off (1e-12 asserted, C_s^2 = 0.0144; measured <= 1e-18):
    # - uniform: every velocity difference is 0, so L = M = 0 and C = 0 exactly;
    # - rigid rotation u = -W z, w = W x: S = 0, so M is round-off; the deviatoric L is
    #   not zero on a jittered lattice, but <M:M> is below 1e-6 of its scale built from
    #   |grad u|^2 = 2 W^2, and C = 0;
    # - simple shear u = G z: S_xz = G/2, S_xx = S_zz = 0 at every particle, so the test
    #   filter gives S^ = S and (|S|S)^ = |S| S: M = 2 dl^2 (1 - alpha^2) |S| S is purely
    #   off-diagonal. The Leonard stress of a linear u is L_ab = G^2 cov(z, z) for ab = xx
    #   and 0 for xz and zz (w = 0), so L is diagonal (the covariance of the filter's
    #   weights). The Germano contraction L_d:M_d = (L_xx - L_zz)(M_xx - M_zz)/2 +
    #   2 L_xz M_xz = (G^2 var z) * 0 / 2 + 2 * 0 * M_xz = 0: no eddy viscosity, where the
    #   static model has nu_t = C_s^2 dl^2 G.
    jitter, kgc = (0.0, 0) if arrangement == "lattice" else (0.1, 2)
    x, z, interior = lattice(40, jitter, seed=3)
    u, w = {
        "uniform": (np.full_like(x, 0.3), np.full_like(x, -0.2)),
        "rigid rotation": (-40.0 * z, 40.0 * x),
        "simple shear": (40.0 * z, np.zeros_like(x)),
    }[flow]
    s = evaluated(x, z, u, w, i_kernel_correction=kgc)
    c = s.field("sps_cdyn")[interior]
    assert np.max(np.abs(c)) <= 1e-12, flow
    assert np.max(np.abs(s.field("sps_xz")[interior])) <= 1e-12 * CS2 * 0.5 * DX**2 * 40.0**2 / 1000.0
    if flow == "simple shear":  # the static model does give an eddy viscosity here
        static = evaluated(x, z, u, w, i_kernel_correction=kgc, i_sps=0)
        assert np.all(static.field("sps_xz")[interior] > 0.0)
        assert np.all(static.field("sps_cdyn") == 0.0)  # the field is the dynamic model's only


# -- a randomly perturbed shear layer ------------------------------------------------------


@pytest.mark.slow
def test_perturbed_shear_layer_gives_a_positive_coefficient_of_the_static_order() -> None:
    # Band: the mean applied C over the layer within 0.1-3 C_s^2, more than 30 % of the
    # particles positive, under 5 % at the cap. Measured (4 seeds, rms 10 % of the jump):
    # 0.25-0.57 C_s^2, 36-73 % positive, <= 1 % capped. Why the order and not the value:
    # the dynamic C follows the resolved fluctuations (0.05 / 0.1 / 0.3 rms: seed means
    # 0.18 / 0.44 / 0.88 C_s^2, asserted increasing), and in 2-D the leading (Clark) term
    # of the Leonard stress, sigma^2 grad u grad u^T, has a deviatoric part
    # Omega S - S Omega that is orthogonal to S, so the fit comes from the finer scales and
    # its local sign fluctuates: the unclipped least-squares value over the whole layer is
    # -0.1 to 0.5 C_s^2 and the clipping at 0 makes the applied mean positive.
    means = []
    for rel in (0.05, 0.1, 0.3):
        per_seed = []
        for seed in range(4):
            x, z, u, w, band = shear_layer(64, seed, rel)
            c = evaluated(x, z, u, w).field("sps_cdyn")[band]
            per_seed.append(c.mean())
            if rel == 0.1:
                assert 0.1 * CS2 < c.mean() < 3.0 * CS2, (seed, c.mean() / CS2)
                assert np.mean(c > 0.0) > 0.3, seed
                assert np.mean(c >= CD_MAX) < 0.05, seed
        means.append(np.mean(per_seed))
    assert means[0] < means[1] < means[2], np.array(means) / CS2


@pytest.mark.parametrize("kernel", [2, 5], ids=["quadratic", "Wendland"])
def test_coefficient_is_the_germano_lilly_formula(kernel: int) -> None:
    # The kernel's C against the NumPy re-implementation of tests/helpers/sps_dynamic.py
    # (the module's formulas on the pairs of Solver.neighbour_pairs): 1e-12 absolute
    # (C ~ 1e-2; measured 2e-15), for every particle, edges included; and the stress is the
    # static formula with C in place of C_s^2 (and C_I scaled by C / C_s^2), to 1e-12.
    x, z, u, w, _ = shear_layer(40, seed=5, rel=0.2)
    s = evaluated(x, z, u, w, i_kernel=kernel)
    c = s.field("sps_cdyn")
    ref = germano(s)
    np.testing.assert_allclose(c, ref.c, rtol=0, atol=1e-12)
    assert np.mean(c > 0) > 0.2
    dudx, dudz, dwdx, dwdz = (s.field(n) for n in ("dudx", "dudz", "dwdx", "dwdz"))
    sxz = 0.5 * (dudz + dwdx)
    smag = np.sqrt(2.0 * (dudx**2 + dwdz**2 + 2.0 * sxz**2))
    dl2 = 0.5 * DX**2
    nut = c * dl2 * smag
    blin = 2.0 / 3.0 * 0.0066 * (c / CS2) * dl2 * smag**2
    rho = s.field("rho")
    np.testing.assert_allclose(s.field("sps_xz") * rho, 2 * nut * sxz, rtol=1e-12, atol=1e-18)
    div = dudx + dwdz
    np.testing.assert_allclose(
        s.field("sps_xx") * rho, 2 * nut * (dudx - div / 3) - blin, rtol=1e-12, atol=1e-18
    )


def test_clipping_of_negative_and_of_too_large_coefficients() -> None:
    # Where Lilly's ratio <L:M>/<M:M> is negative (backscatter) the applied C is exactly 0,
    # where it exceeds the cap (2 C_s)^2 exactly the cap; both happen in this field.
    x, z, u, w, _ = shear_layer(40, seed=7, rel=0.4)
    s = evaluated(x, z, u, w)
    c = s.field("sps_cdyn")
    ref = germano(s)
    raw = ref.raw
    negative, above = raw < 0.0, raw > CD_MAX
    assert negative.sum() > 50 and above.sum() > 5
    assert np.all(c[negative] == 0.0)
    assert np.all(c[above] == CD_MAX)
    inside = ~negative & ~above
    np.testing.assert_allclose(c[inside], raw[inside], rtol=1e-10, atol=1e-14)
    assert np.all((c >= 0.0) & (c <= CD_MAX))


# -- options, threads, checkpoint, energy budget -------------------------------------------


def test_option_codes_and_refusals() -> None:
    assert sps_code("static") == SpsModel.STATIC == 0 and sps_code("Dynamic") == SpsModel.DYNAMIC == 1
    assert SolverConfig.__dataclass_fields__["i_sps"].default == SpsModel.STATIC
    with pytest.raises(SolverError, match="unknown SPS model 'smart'"):
        sps_code("smart")
    x, z, _ = lattice(6)
    with pytest.raises(SolverError, match="unknown SPS model i_sps = 2"):
        Solver(solver_config(dx=DX, i_viscos=3, i_sps=2), fluid_particles(x, z, DX)).evaluate_rates()
    with pytest.raises(SolverError, match="dynamic SPS model needs i_viscos = 3"):
        Solver(solver_config(dx=DX, i_viscos=2, i_sps=1), fluid_particles(x, z, DX)).evaluate_rates()


def test_thread_count_and_checkpoint_give_identical_results() -> None:
    # Gather-only pair sums: 1 and 2 threads give the same bits. A checkpoint after 5 steps,
    # restored into a fresh solver, goes on to the same state and coefficient bit for bit.
    x, z, u, w, _ = shear_layer(30, seed=2, rel=0.2)
    before = get_num_threads()
    fields = []
    try:
        for threads in (1, 2):
            set_num_threads(threads)
            s = evaluated(x, z, u, w)
            s.step(3)
            fields.append([s.field(n) for n in ("sps_cdyn", "sps_xz", "u", "w")])
    finally:
        set_num_threads(before)
    for a, b in zip(*fields, strict=True):
        np.testing.assert_array_equal(a, b)
    s = evaluated(x, z, u, w)
    s.step(5)
    r, iv = s.checkpoint()
    t = evaluated(x, z, u, w)
    t.restore(r, iv)
    np.testing.assert_array_equal(t.field("sps_cdyn"), s.field("sps_cdyn"))
    s.step(4)
    t.step(4)
    for name in ("sps_cdyn", "sps_xx", "u", "x"):
        np.testing.assert_array_equal(s.field(name), t.field(name), name)
    assert np.any(s.field("sps_cdyn") > 0.0)


@pytest.mark.slow
def test_energy_budget_closes_with_the_dynamic_model() -> None:
    # The standing wave of tests/test_energy_budget.py (dx = 0.04 m, repulsive bed, PC,
    # laminar + SPS) with random velocity fluctuations (rms 0.05 m/s) so that the dynamic
    # model gives an eddy viscosity: the budget closes within 1 % as for the static model
    # (the SPS work uses the stored lagged stress, whichever model wrote it; measured
    # 1.2e-4, the same as the static model on this start), and the SPS term dissipates
    # (negative work; here twice the static model's: white-noise fluctuations give C ~ 1.7 C_s^2).
    case = StandingWaveCase(dx=0.04, viscosity=3)
    gen = generate_all(parse_case_text(case.case_text(), "<standing wave>"))
    parts, nb = gen.particles, gen.indat.nb
    rng = np.random.default_rng(0)
    parts.u[nb:] = 0.05 * rng.standard_normal(parts.np - nb)
    parts.w[nb:] = 0.05 * rng.standard_normal(parts.np - nb)
    config = dataclasses.replace(SolverConfig.from_indat(gen.indat), i_budget=1, i_sps=1)
    s = Solver(config, parts, normals=gen.normals)
    a = read_budget(s)
    s.advance(0.1)
    b = read_budget(s)
    iv = interval(a, b)
    assert b.steps > 50 and b.mismatch < 1e-10
    assert abs(iv.delta_energy) > 1e-3
    assert iv.closure < 0.01, (iv.delta_energy, iv.residual)
    assert iv.work["sps"] < 0.0
    assert np.any(s.field("sps_cdyn") > 0.0)
