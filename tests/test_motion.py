"""Prescribed boundary motion: paddles and gates follow their formulas (docs/spec/motion.md §paddles,
docs/spec/motion.md §gate).

The positions are functions of time from the initial positions (no accumulated
increments), so they must match the closed forms to round-off at any time:
``rtol = 1e-13`` (a few ulp of sin/cos/tanh in gfortran's libm against numpy's)
with an absolute floor of 1e-15 m or m/s for values that pass through zero.
"""

from __future__ import annotations

import numpy as np
import pytest

from pysph_driver.errors import SolverError
from pysph_driver.particles import ParticleSet
from pysph_driver.solver.core import Solver
from pysph_driver.solver.motion import FLAP, PISTON, TABLE, GateMotion, PaddleMotion

from .conftest import solver_config

DX = 0.01
NCOL = 10  # boundary particles in the moving column (1-based 1..NCOL)
X0 = 0.05
RTOL, ATOL = 1e-13, 1e-15


def column_particles() -> ParticleSet:
    """A vertical column of NCOL forced-moving boundary particles at x = X0 and a few fluid particles."""
    zb = DX * np.arange(1, NCOL + 1)
    xf, zf = np.meshgrid(0.5 + DX * np.arange(4), DX * np.arange(1, 5), indexing="ij")
    x = np.concatenate([np.full(NCOL, X0), xf.ravel()])
    z = np.concatenate([zb, zf.ravel()])
    n = len(x)
    rho = np.full(n, 1000.0)
    mass = rho * DX * DX
    mass[:NCOL] *= 0.5
    return ParticleSet(x, z, np.zeros(n), np.zeros(n), rho, np.zeros(n), mass, nb=NCOL, nbf=0, nbfm=NCOL)


def make(paddle: PaddleMotion | None = None, gate: GateMotion | None = None, **cfg: float) -> Solver:
    return Solver(solver_config(dx=DX, g=0.0, **cfg), column_particles(), paddle=paddle, gate=gate)


def state_at(s: Solver, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    s.place_boundaries_at(t)
    sel = slice(0, NCOL)
    return (
        s.field("x")[sel].copy(),
        s.field("z")[sel].copy(),
        s.field("u")[sel].copy(),
        s.field("w")[sel].copy(),
    )


def piston_formula(t: float, a: float, period: float) -> tuple[float, float]:
    om = 2.0 * np.pi / period
    return X0 + a * np.sin(om * t), om * a * np.cos(om * t)


TIMES = (0.0, 0.013, 0.37, 0.5, 1.0, 1.234567, 2.75, 10.1, 123.4)


@pytest.mark.parametrize("t", TIMES)
def test_piston_follows_the_sine(t: float) -> None:
    a, period = 0.03, 1.3
    s = make(PaddleMotion(PISTON, 1, NCOL, amplitude=(a,), period=(period,), twinitial=(0.0,)))
    x, z, u, w = state_at(s, t)
    xe, ue = piston_formula(t, a, period)
    np.testing.assert_allclose(x, xe, rtol=RTOL, atol=ATOL)
    np.testing.assert_allclose(u, ue, rtol=RTOL, atol=ATOL)
    # only x and u are prescribed: z and w stay as built
    np.testing.assert_array_equal(z, DX * np.arange(1, NCOL + 1))
    np.testing.assert_array_equal(w, 0.0)


MULTI = dict(amplitude=(0.02, 0.01, 0.03), period=(1.0, 0.5, 0.8), twinitial=(0.0, 5.0, 10.0))
# switches at the mid-times 2.5 s and 7.5 s; the blend width is a tenth of a period
# (<= 0.1 s), so 20 widths away from a switch the tanh window equals 1 (or 0) to < 1e-16.


@pytest.mark.parametrize(
    ("t", "n"), [(0.3, 0), (0.45, 0), (0.0, 0), (4.0, 1), (5.3, 1), (9.6, 2), (12.0, 2), (40.7, 2)]
)
def test_multi_frequency_piston_reduces_to_its_components_away_from_the_switches(t: float, n: int) -> None:
    s = make(PaddleMotion(PISTON, 1, NCOL, **MULTI))
    x, _, u, _ = state_at(s, t)
    xe, ue = piston_formula(t, MULTI["amplitude"][n], MULTI["period"][n])
    np.testing.assert_allclose(x, xe, rtol=RTOL, atol=1e-14)
    np.testing.assert_allclose(u, ue, rtol=RTOL, atol=1e-14)


def test_multi_frequency_piston_is_continuous_and_its_velocity_is_the_derivative() -> None:
    # Sample across both switches every 1e-4 s. Continuity: no jump larger than
    # max|u| dt (with 1 % slack). Consistency: the central difference of x equals u to
    # O(dt^2 x''') ~ 1e-8 m/s here (blend curvature ~ 1/tau^2 = 100 /s^2 times 0.03 m);
    # the tolerance 1e-5 m/s is 0.03 % of the paddle speed and far below a missing
    # window-derivative term (amplitude/tau ~ 0.3 m/s).
    s = make(PaddleMotion(PISTON, 1, NCOL, **MULTI))
    dt = 1e-4
    for centre in (2.5, 7.5):
        ts = centre + dt * np.arange(-3000, 3001)
        xs, us = np.empty(ts.size), np.empty(ts.size)
        for k, t in enumerate(ts):
            x, _, u, _ = state_at(s, float(t))
            xs[k], us[k] = x[0], u[0]
        assert np.max(np.abs(np.diff(xs))) <= 1.01 * np.max(np.abs(us)) * dt
        fd = (xs[2:] - xs[:-2]) / (2 * dt)
        np.testing.assert_allclose(fd, us[1:-1], atol=1e-5)
        # the blend really happens: the paddle is not simply one component on both sides
        assert np.max(np.abs(us)) > 0.05


@pytest.mark.parametrize("t", TIMES)
def test_flap_follows_the_schaffer_law(t: float) -> None:
    stroke, period, d, flap = 0.04, 1.7, 0.08, 0.03
    s = make(
        PaddleMotion(
            FLAP,
            1,
            NCOL,
            amplitude=(0.0,),
            period=(period,),
            twinitial=(0.0,),
            paddle_swl=d,
            flap_length=flap,
            stroke=stroke,
        )
    )
    x, z, u, _ = state_at(s, t)
    z0 = DX * np.arange(1, NCOL + 1)
    om = 2 * np.pi / period
    zf = 1.0 + (z0 - d) / (d + flap)
    np.testing.assert_allclose(x, X0 + zf * 0.5 * stroke * (np.cos(om * t) - 1.0), rtol=RTOL, atol=ATOL)
    np.testing.assert_allclose(u, -om * zf * 0.5 * stroke * np.sin(om * t), rtol=RTOL, atol=ATOL)
    np.testing.assert_array_equal(z, z0)
    if t == 0.0:  # the flap starts at full extension, where it was built
        np.testing.assert_array_equal(x, X0)


TABLE_ROWS = np.array(
    [[0.0, 0.10, 0.0], [0.5, 0.12, 0.08], [1.0, 0.15, 0.05], [2.0, 0.13, -0.02], [3.0, 0.09, -0.04]]
)


@pytest.mark.parametrize("t", (0.0, 0.1, 0.5, 0.75, 1.0, 1.5, 2.0, 2.999, 3.0, 4.5, -1.0))
def test_table_paddle_interpolates_linearly(t: float) -> None:
    s = make(PaddleMotion(TABLE, 1, NCOL, table=TABLE_ROWS))
    x, _, u, _ = state_at(s, t)
    tt, xx, uu = TABLE_ROWS.T
    xe = X0 + np.interp(t, tt, xx) - xx[0]
    # t in (t_{k-1}, t_k] follows the table (t = 3.0 included, as in SPHysics); outside it
    # the paddle stays where the table ends, at rest
    ue = np.interp(t, tt, uu) if tt[0] < t <= tt[-1] else 0.0
    np.testing.assert_allclose(x, xe, rtol=RTOL, atol=ATOL)
    np.testing.assert_allclose(u, ue, rtol=RTOL, atol=ATOL)


# Times that restart, as Case7's FocusWavePaddle.dat (0-20 s, then again from 0.40 s): rows
# 1-4 cover 0-1.5 s, rows 5-8 restart at 0.5 s with repeated times.
RESTART_ROWS = np.array(
    [
        [0.0, 0.10, 0.0],
        [0.5, 0.12, 0.08],
        [1.0, 0.15, 0.05],
        [1.5, 0.14, -0.02],
        [0.5, 0.20, 0.30],
        [0.5, 0.21, 0.31],
        [1.0, 0.25, 0.10],
        [1.0, 0.26, 0.11],
    ]
)


@pytest.mark.parametrize(
    ("t", "xe", "ue"),
    [
        (0.25, 0.11, 0.04),  # only rows 1-2 hold t
        (0.5, 0.12, 0.08),  # (0, 0.5] of rows 1-2; the equal times of rows 5-6 hold nothing
        (0.75, 0.23, 0.205),  # rows 2-3 and rows 6-7 hold t: the later interval, 6-7, is used
        (1.0, 0.25, 0.10),  # (0.5, 1] of rows 6-7 (rows 7-8 have equal times)
        (1.25, 0.145, 0.015),  # only rows 3-4 hold t
        (2.0, 0.14, 0.0),  # past the largest time: where the table is at 1.5 s, at rest
        (-1.0, 0.10, 0.0),  # before the first row: the first row, at rest
    ],
)
def test_table_paddle_with_restarting_times_is_read_as_sphysics_does(t: float, xe: float, ue: float) -> None:
    s = make(PaddleMotion(TABLE, 1, NCOL, table=RESTART_ROWS))
    x, _, u, _ = state_at(s, t)
    np.testing.assert_allclose(x, X0 + xe - 0.10, rtol=RTOL, atol=1e-14)
    np.testing.assert_allclose(u, ue, rtol=RTOL, atol=1e-14)


def test_case7_paddle_table_is_read_whole(tmp_path) -> None:  # noqa: ANN001 - pytest fixture
    from pysph_driver.solver.motion import read_paddle_table

    from .conftest import REPO

    demo = REPO / "tests" / "data" / "legacy_sphysics" / "demo_cases"
    table = read_paddle_table(demo / "FocusWavePaddle.dat")
    assert table.shape == (20000, 3)
    assert table[400, 0] == 20.0 and table[401, 0] == 0.40 and table[-1, 0] == 20.0
    bad = tmp_path / "bad.dat"
    bad.write_text("0.0 0.1 0.0\n0.05 0.1\n")
    with pytest.raises(Exception, match="expected 3 values"):
        read_paddle_table(bad)


@pytest.mark.parametrize("t", (0.0, 0.2, 0.25, 0.3, 0.8, 1.5, 3.0))
def test_gate_moves_at_constant_speed_after_t0_and_stops_rising_at_zmax(t: float) -> None:
    vx, vz, t0, zmax = 0.05, 0.2, 0.25, 0.2
    s = make(gate=GateMotion(1, NCOL, vx, vz, t0, zmax))
    x, z, u, w = state_at(s, t)
    z0 = DX * np.arange(1, NCOL + 1)
    tg = max(t - t0, 0.0)
    np.testing.assert_allclose(x, X0 + vx * tg, rtol=RTOL, atol=ATOL)
    np.testing.assert_allclose(z, np.minimum(z0 + vz * tg, zmax), rtol=RTOL, atol=ATOL)
    if t < t0:
        np.testing.assert_array_equal(u, 0.0)
        np.testing.assert_array_equal(w, 0.0)
    else:
        np.testing.assert_array_equal(u, vx)
        # a particle that reached zmax stops rising (w = 0); the others move at vz
        np.testing.assert_array_equal(w, np.where(z0 + vz * tg >= zmax, 0.0, vz))


def test_gate_without_vertical_speed_slides_sideways() -> None:
    s = make(gate=GateMotion(1, NCOL, -0.3, 0.0, 0.0, 0.0))
    x, z, u, w = state_at(s, 0.4)
    np.testing.assert_allclose(x, X0 - 0.12, rtol=RTOL)
    np.testing.assert_array_equal(z, DX * np.arange(1, NCOL + 1))  # zmax below z0 does not pull it down
    np.testing.assert_array_equal(u, -0.3)
    np.testing.assert_array_equal(w, 0.0)


@pytest.mark.parametrize("algorithm", [1, 2, 3, 4])
def test_boundaries_follow_the_formula_while_stepping(algorithm: int) -> None:
    # Every integrator leaves the paddle where the formula puts it at the end of each step.
    a, period = 0.02, 0.4
    s = make(
        PaddleMotion(PISTON, 1, NCOL, amplitude=(a,), period=(period,), twinitial=(0.0,)),
        i_algorithm=algorithm,
        ivar_dt=0,
        dt=1e-3,
    )
    for _ in range(5):
        s.step(7)
        xe, ue = piston_formula(s.time, a, period)
        np.testing.assert_allclose(s.field("x")[:NCOL], xe, rtol=1e-12)
        np.testing.assert_allclose(s.field("u")[:NCOL], ue, rtol=1e-12, atol=1e-14)
    assert s.time == pytest.approx(0.035, rel=1e-12)


def test_invalid_motion_parameters_are_solver_errors() -> None:
    with pytest.raises(SolverError, match="unknown paddle type 7"):
        make(PaddleMotion(7, 1, NCOL, amplitude=(0.1,), period=(1.0,), twinitial=(0.0,)))
    with pytest.raises(SolverError, match="paddle periods must be positive"):
        make(PaddleMotion(PISTON, 1, NCOL, amplitude=(0.1,), period=(0.0,), twinitial=(0.0,)))
    with pytest.raises(SolverError, match="are not boundary particles"):
        make(PaddleMotion(PISTON, 1, NCOL + 1, amplitude=(0.1,), period=(1.0,), twinitial=(0.0,)))
    with pytest.raises(SolverError, match="gate particles 0..3 are not boundary particles"):
        make(gate=GateMotion(0, 3, 0.1, 0.0, 0.0, 1.0))
    with pytest.raises(SolverError, match="flap paddle"):
        make(
            PaddleMotion(
                FLAP,
                1,
                NCOL,
                amplitude=(0.0,),
                period=(1.0,),
                twinitial=(0.0,),
                paddle_swl=0.1,
                flap_length=-0.2,
                stroke=0.1,
            )
        )
