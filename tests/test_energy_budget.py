"""The energy budget diagnostic (`pysph_driver.solver.energy_budget`, fortran/sph_budget.f90).

Cases: the periodic standing wave of `pysph_driver.experiments.standing_wave` at dx = 0.04 m (a coarse
channel, 61 x 8 fluid particles, a few seconds per test), followed for 0.15 s from its start
(the repulsive bed lifts the generated column and the wave moves: |dE| = 4-10 J/m).

Tolerances, from what was measured:
- the terms add up to the kernel's rates to round-off: measured mismatch 1e-13 -> 1e-10;
- closure |dE - sum W| / |dE|: measured 5e-6 (repulsive bed, PC, with AV, laminar or SPS),
  2e-6 (symplectic, MLS), 2e-3 (dynamic bed; Wendland with KGC) over this interval; with
  the modern preset (density diffusion, its term `diffusion`; corrected pressure gradient)
  7e-6 (repulsive bed) and 1.2e-3 (dynamic bed, difference form), and the diffusion
  removes energy (-0.24 and -3.0 J/m over the interval: it smooths the densities, and
  the elastic energy is convex in rho). The
  residual is the O(dt^2) per step of the elastic energy (the works use the half-step
  rates), so it is bounded, not zero: 1 % asserted, 5x below the issue's 5 % and far
  above the measured values;
- a term that is off is exactly zero (the pair terms are added only when on);
- switching the budget on does not change the solution: bit-identical fields;
- the filter's jump is the change of the elastic energy across the filter, to round-off.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from pysph_driver.casefile import parse_case_text
from pysph_driver.errors import SphdriveError
from pysph_driver.experiments.standing_wave import StandingWaveCase, _mode, dispersion
from pysph_driver.generator import generate_all
from pysph_driver.solver.core import Solver, SolverConfig
from pysph_driver.solver.energy_budget import TERMS, interval, read_budget, restart_budget
from pysph_driver.solver.numerics import MODERN

ON = {"i_budget": 1}


def _solver(case: StandingWaveCase, **overrides: float) -> Solver:
    """The standing wave of ``case`` started as in `run_standing_wave`, ready to advance."""
    gen = generate_all(parse_case_text(case.case_text(), "<standing wave>"))
    parts, nb = gen.particles, gen.indat.nb
    period = float(np.ptp(parts.x[:nb]) + case.dx)
    k = 2 * np.pi / period
    omega, _ = dispersion(period, case.depth)
    z_bed = float(parts.z[:nb].max())
    speed = case.amplitude * 9.81 * k / (omega * np.cosh(k * case.depth))
    mu, mw, _, _ = _mode(k, parts.x[nb:], parts.z[nb:] - z_bed)
    parts.u[nb:] = speed * mu
    parts.w[nb:] = speed * mw
    config = dataclasses.replace(SolverConfig.from_indat(gen.indat), **overrides)
    return Solver(config, parts, normals=gen.normals)


def _run(case: StandingWaveCase, t: float = 0.15, **overrides: float):  # noqa: ANN202
    s = _solver(case, **overrides)
    a = read_budget(s)
    s.advance(t)
    return s, a, read_budget(s)


COARSE = StandingWaveCase(dx=0.04, viscosity=2)


@pytest.mark.parametrize(
    "name, case, overrides",
    [
        ("repulsive bed, laminar, Shepard (PC)", COARSE, ON),
        ("laminar + SPS", dataclasses.replace(COARSE, viscosity=3), ON),
        ("artificial viscosity", dataclasses.replace(COARSE, viscosity=1), {**ON, "viscos_val": 0.01}),
        ("dynamic bed", dataclasses.replace(COARSE, boundary=2), ON),
        ("symplectic, MLS", dataclasses.replace(COARSE, density_filter=2), {**ON, "i_algorithm": 3}),
        (
            "Wendland, KGC",
            dataclasses.replace(COARSE, kernel=5, h_coefficient=1.3),
            {**ON, "i_kernel_correction": 2},
        ),
        pytest.param(
            "Wendland, the modern preset",
            dataclasses.replace(COARSE, kernel=5, h_coefficient=1.3),
            {**ON, **MODERN},
            marks=pytest.mark.slow,
        ),
        pytest.param(
            "dynamic bed, diffusion and the difference form",
            dataclasses.replace(COARSE, kernel=5, h_coefficient=1.3, boundary=2),
            {**ON, **MODERN, "i_pressure_gradient": 2},
            marks=pytest.mark.slow,
        ),
    ],
)
def test_budget_closes(name: str, case: StandingWaveCase, overrides: dict) -> None:
    _, a, b = _run(case, **overrides)
    iv = interval(a, b)
    assert b.steps > 50
    assert b.mismatch < 1e-10 and b.mismatch_rho < 1e-10, name
    assert abs(iv.delta_energy) > 1e-3, name  # something to close
    assert iv.closure < 0.01, (name, iv.delta_energy, iv.residual)
    if overrides.get("i_density_diffusion"):
        assert iv.work["diffusion"] < 0.0, name


def test_terms_that_are_off_do_no_work() -> None:
    # laminar viscosity with nu = 0, no SPS, repulsive bed without wall viscosity, no filter
    _, a, b = _run(dataclasses.replace(COARSE, density_filter=0), **ON, viscos_val=0.0, visc_wall=0.0)
    w = interval(a, b).work
    off = (
        "laminar",
        "sps",
        "artificial",
        "wall_viscosity",
        "filter",
        "pressure_wall",
        "compression_wall",
        "compression_bound",
        "wall_friction",
        "moving_force",
        "clamp",
        "tensile",
        "diffusion",
    )
    for term in off:
        assert w[term] == 0.0, term
    # a repulsive bed without wall viscosity still pushes (and stores energy)
    assert w["wall_force"] != 0.0
    # and the terms that are on do: nu = 1e-6 dissipates (negative work)
    _, a, b = _run(COARSE, **ON)
    w = interval(a, b).work
    assert w["laminar"] < 0.0 and w["wall_viscosity"] < 0.0 and w["filter"] != 0.0


def test_artificial_viscosity_dissipates() -> None:
    _, a, b = _run(dataclasses.replace(COARSE, viscosity=1), **ON, viscos_val=0.01)
    w = interval(a, b).work
    assert w["artificial"] < 0.0
    assert w["laminar"] == 0.0 and w["sps"] == 0.0


def test_budget_does_not_change_the_run() -> None:
    runs = []
    for flag in (0, 1):
        s = _solver(COARSE, i_budget=flag)
        s.advance(0.05)
        runs.append([s.field(n) for n in ("x", "z", "u", "w", "rho")])
    for off, on in zip(*runs, strict=True):
        np.testing.assert_array_equal(off, on)


def test_filter_jump_is_the_elastic_energy_change() -> None:
    s = _solver(COARSE, **ON)
    s.advance(0.02)
    a = read_budget(s)
    s.density_filter()
    b = read_budget(s)
    iv = interval(a, b)
    assert iv.work["filter"] != 0.0
    assert iv.work["filter"] == pytest.approx(iv.delta_parts["Eel"], rel=1e-9, abs=1e-12)
    assert sum(abs(v) for k, v in iv.work.items() if k != "filter") == 0.0


def test_restart_and_checkpoint() -> None:
    s = _solver(COARSE, **ON)
    s.advance(0.02)
    r, iv = s.checkpoint()
    w = read_budget(s).work
    t = _solver(COARSE, **ON)
    t.restore(r, iv)
    assert read_budget(t).work == w  # the accumulators travel with the checkpoint
    restart_budget(s)
    b = read_budget(s)
    assert b.t0 == pytest.approx(s.time) and b.steps == 0 and all(v == 0.0 for v in b.work.values())


def test_budget_off_by_default_and_refused_where_unsupported() -> None:
    s = _solver(COARSE)
    assert s.config.i_budget == 0
    with pytest.raises(ValueError, match="energy budget is off"):
        read_budget(s)
    with pytest.raises(SphdriveError, match="predictor-corrector or symplectic"):
        _solver(COARSE, i_budget=1, i_algorithm=2)
    assert len(TERMS) == len(set(TERMS)) and "pressure" in TERMS and "filter" in TERMS


def test_budget_closes_with_a_moving_boundary() -> None:
    """A dynamic-boundary piston (12 particles, docs/spec/motion.md §paddles) pushing a 10 x 10
    block of fluid without gravity: the paddle's pressure work is the energy input. Two far
    fixed particles widen the container (its extent at t = 0): a particle that leaves it
    takes its energy, which the budget does not count. Measured closure 7e-4 (the DBC's
    O(dt^2)); 1 % asserted."""
    from pysph_driver.solver.motion import PISTON, PaddleMotion

    from .conftest import solver_config

    dx = 0.01
    zb = dx * np.arange(1, 13)
    xf, zf = np.meshgrid(0.012 + dx * np.arange(10), dx * np.arange(2, 12), indexing="ij")
    x = np.concatenate([[-0.5, 1.0], np.zeros(12), xf.ravel()])
    z = np.concatenate([[-0.5, 1.0], zb, zf.ravel()])
    n = x.size
    rho = np.full(n, 1000.0)
    from pysph_driver.particles import ParticleSet

    zero = np.zeros(n)
    parts = ParticleSet(x, z, zero, zero, rho, zero, rho * dx * dx, nb=14, nbf=2, nbfm=14)
    paddle = PaddleMotion(
        paddle_type=PISTON, first=3, last=14, amplitude=(0.02,), period=(0.5,), twinitial=(0.0,)
    )
    s = Solver(solver_config(dx=dx, g=0.0, i_budget=1), parts, paddle=paddle)
    a = read_budget(s)
    s.advance(0.05)
    b = read_budget(s)
    assert s.nlost == 0
    iv = interval(a, b)
    assert b.mismatch < 1e-10
    assert iv.work["pressure_moving"] > 0.0  # the piston pushes the water
    assert iv.delta_energy > 0.0
    assert iv.closure < 0.01, (iv.delta_energy, iv.residual)
