"""Riemann-solver SPH (``iRiemannSolver`` 1 conservative/Vila, 2 non-conservative/Parshikov;
docs/spec/riemann.md §riemann): the HLLC solver and the beta-minmod limiter against hand-computed
values, the refusals, a still tank, a dam break against Martin & Moyce, and thread-count
independence.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from pysph_driver.casefile import parse_case_text
from pysph_driver.generator import generate_all
from pysph_driver.solver import core as library
from pysph_driver.solver.core import Solver, SolverConfig, _call, _data
from tests.helpers.dambreak import A, best_shift

from .conftest import REPO, VALIDATION_DATA, read_validation_csv

G, RHO0 = 9.81, 1000.0


def riemann(
    i_eos: int, b: float, rho0: float, gamma: float, left: list[float], right: list[float], xi: float = 0.0
) -> tuple[np.ndarray, int]:
    """The kernel's HLLC at one pair-frame problem: states (rho, u_n, u_t, e); returns
    (rho_A, u_n, u_t, e_A, p_A, u*, p*, S_L, S_R) and ok."""
    out = np.zeros((9, 1), order="F")
    ok = np.zeros(1, dtype=np.int32)
    _call(
        _data.riemann_values,
        i_eos,
        b,
        rho0,
        gamma,
        1,
        np.asfortranarray(np.reshape(left, (4, 1))),
        np.asfortranarray(np.reshape(right, (4, 1))),
        np.array([xi]),
        out,
        ok,
    )
    return out[:, 0], int(ok[0])


# ---------------------------------------------------------------- HLLC, hand-computed

# Tait with B = 10^5/7 Pa, rho0 = 1000, gamma = 7, so c0 = sqrt(7 B / rho0) = 10 m/s exactly.
# Two streams colliding: L rho = 1001, u_n = +0.5; R rho = 1000, u_n = -0.5 (u_t = 0.1 on the left).
#   c_L = 10 * 1.001^3 = 10.03003001, c_R = 10
#   u* = (0.5 - 0.5)/2 + (c_L - c_R)/6 = 0.005005001667
#   c* = (c_L + c_R)/2 + (6/4)(0.5 + 0.5) = 11.515015005
#   rho* = 1000 (c*/10)^(1/3) = 1048.14532773, p* = B((rho*/1000)^7 - 1) = 5568.48968 Pa
#   p* > p_K but rho* > rho_K on both sides, so q_K = 1: S_L = 0.5 - c_L = -9.53003001, S_R = 9.5
#   sampled at xi = 0: S_L < 0 <= u*, the left star state:
#   rho_A = 1001 (S_L - 0.5)/(S_L - u*) = 1052.96519916, u_n = u*, u_t = 0.1 (unchanged),
#   p_A = B((rho_A/1000)^7 - 1) = 6216.46774 Pa (the pressure of rho_A, not p*)
B_TAIT = 1.0e5 / 7.0


def test_hllc_tait_collision_star_state_by_hand() -> None:
    out, ok = riemann(1, B_TAIT, RHO0, 7.0, [1001.0, 0.5, 0.1, 0.0], [1000.0, -0.5, 0.0, 0.0])
    assert ok == 1
    rho_a, un_a, ut_a, _, p_a, ustar, pstar, sl, sr = out
    assert ustar == pytest.approx(0.005005001666666, rel=1e-12)
    assert pstar == pytest.approx(5568.489680905912, rel=1e-11)
    assert sl == pytest.approx(-9.530030009999997, rel=1e-13)
    assert sr == pytest.approx(9.5, rel=1e-13)
    assert rho_a == pytest.approx(1052.9651991550536, rel=1e-12)
    assert un_a == pytest.approx(ustar, rel=1e-13)
    assert ut_a == pytest.approx(0.1, rel=1e-13)
    assert p_a == pytest.approx(6216.467735195727, rel=1e-11)


def test_hllc_samples_every_wave_region() -> None:
    # The same problem sampled at xi beyond each wave: U_L left of S_L, the right star state
    # between u* and S_R, U_R right of S_R.
    left, right = [1001.0, 0.5, 0.1, 0.0], [1000.0, -0.5, 0.0, 0.0]
    out, _ = riemann(1, B_TAIT, RHO0, 7.0, left, right, xi=-9.6)
    assert out[0] == 1001.0 and out[1] == 0.5 and out[2] == 0.1
    out, _ = riemann(1, B_TAIT, RHO0, 7.0, left, right, xi=5.0)
    # rho = rho_R (S_R - u_R)/(S_R - u*) = 1000 * 10 / (9.5 - 0.005005001667)
    assert out[0] == pytest.approx(1000.0 * 10.0 / (9.5 - 0.005005001666666), rel=1e-12)
    assert out[1] == pytest.approx(0.005005001666666, rel=1e-12) and out[2] == 0.0
    out, _ = riemann(1, B_TAIT, RHO0, 7.0, left, right, xi=9.6)
    assert out[0] == 1000.0 and out[1] == -0.5


def test_hllc_morris_acoustic_estimate_by_hand() -> None:
    # Morris p = c0^2 (rho - rho0), c0 = 10: L rho = 1000.5 (p_L = 50 Pa), R rho = 1000 (p_R = 0), at rest.
    #   Z_L = 10005, Z_R = 10000; u* = (p_L - p_R)/(Z_L + Z_R) = 50/20005 = 0.00249937516
    #   p* = (Z_L p_R + Z_R p_L)/(Z_L + Z_R) = 500000/20005 = 24.99375156 Pa; p* < p_L, so
    #   S_L = -10; at xi = 0 the left star state rho_A = 1000.5 * 10/(10 + u*) = 1000.25006,
    #   p_A = 100 (rho_A - 1000) = 25.006 Pa.
    out, ok = riemann(3, B_TAIT, RHO0, 7.0, [1000.5, 0.0, 0.0, 0.0], [1000.0, 0.0, 0.0, 0.0])
    assert ok == 1
    assert out[5] == pytest.approx(50.0 / 20005.0, rel=1e-12)
    assert out[6] == pytest.approx(500000.0 / 20005.0, rel=1e-12)
    assert out[7] == pytest.approx(-10.0, rel=1e-13) and out[8] == pytest.approx(10.0, rel=1e-13)
    rho_a = 1000.5 * 10.0 / (10.0 + 50.0 / 20005.0)
    assert out[0] == pytest.approx(rho_a, rel=1e-13)
    assert out[4] == pytest.approx(100.0 * (rho_a - 1000.0), rel=1e-9)


def test_hllc_ideal_gas_sod_by_hand() -> None:
    # Sod's states, gamma = 1.4: L rho = 1, p = 1 (e = 2.5); R rho = 0.125, p = 0.1 (e = 2).
    #   c_L = sqrt(1.4), c_R = sqrt(1.12); acoustic u* = (p_L - p_R)/(Z_L + Z_R), p* as above;
    #   p* > p_R: rho*_R = rho_R (p*/p_R)^(1/1.4), q_R = sqrt((p_R - p*)/((rho_R/rho*_R - 1) 1.4 p_R))
    cl, cr = np.sqrt(1.4), np.sqrt(1.12)
    zl, zr = cl, 0.125 * cr
    ustar = 0.9 / (zl + zr)
    pstar = (zl * 0.1 + zr * 1.0) / (zl + zr)
    rsr = 0.125 * (pstar / 0.1) ** (1 / 1.4)
    qr = np.sqrt((0.1 - pstar) / ((0.125 / rsr - 1.0) * 1.4 * 0.1))
    out, ok = riemann(2, 1.0, 1.0, 1.4, [1.0, 0.0, 0.0, 2.5], [0.125, 0.0, 0.0, 2.0])
    assert ok == 1
    assert out[5] == pytest.approx(ustar, rel=1e-12) and out[6] == pytest.approx(pstar, rel=1e-12)
    assert out[7] == pytest.approx(-cl, rel=1e-13)
    assert out[8] == pytest.approx(cr * qr, rel=1e-12)
    # sampled at 0: the left star state; its energy from Toro Eq. 10.39
    sl = -cl
    rho_a = 1.0 * sl / (sl - ustar)
    en_l = 1.0 * 2.5
    en_a = rho_a * (en_l / 1.0 + ustar * (ustar + 1.0 / (1.0 * sl)))
    e_a = en_a / rho_a - 0.5 * ustar**2
    assert out[0] == pytest.approx(rho_a, rel=1e-13)
    assert out[3] == pytest.approx(e_a, rel=1e-12)
    assert out[4] == pytest.approx(rho_a * 0.4 * e_a, rel=1e-12)


def test_hllc_reports_a_nan_state() -> None:
    _, ok = riemann(1, B_TAIT, RHO0, 7.0, [np.nan, 0.0, 0.0, 0.0], [1000.0, 0.0, 0.0, 0.0])
    assert ok == 0


# ---------------------------------------------------------------- the beta-minmod limiter

# (beta, D_i, D_j, D = phi_j - phi_i) -> (s_i, s_j), worked by hand from docs/spec/riemann.md §muscl
LIMITER_CASES = [
    (1.3, 0.1, 0.12, 0.5, 0.12, 0.12),  # D_j > 0: s = max(0, min(.13, .12), min(.1, .156)) = .12 <= D
    (1.3, -0.1, 0.2, 0.3, 0.0, 0.0),  # opposite signs: s = 0
    (1.3, 0.4, 0.3, 0.2, 0.1, 0.0),  # s = .39 > D, D_i > D_j: (D/2, 0)
    (1.3, 0.3, 0.4, 0.2, 0.0, 0.1),  # s = .39 > D, D_i < D_j: (0, D/2)
    (1.3, -0.1, -0.12, -0.5, -0.12, -0.12),  # D_j <= 0: s = min(0, max(-.13, -.12), max(-.1, -.156)) = -.12
    (1.3, -0.4, -0.3, -0.2, -0.1, 0.0),  # s = -.39 < D, D_i < D_j: (D/2, 0)
    (1.3, -0.3, -0.4, -0.2, 0.0, -0.1),  # s = -.39 < D, D_i > D_j: (0, D/2)
    (1.3, 0.2, 0.0, 0.1, 0.0, 0.0),  # D_j = 0 (second case): s = min(0, .26, .2) = 0
    (1.0, 0.1, 0.2, 1.0, 0.1, 0.1),  # beta = 1 is minmod
    (2.0, 0.1, 0.3, 1.0, 0.2, 0.2),  # beta = 2 is superbee: max(min(.2, .3), min(.1, .6))
]


@pytest.mark.parametrize(("beta", "di", "dj", "d", "si", "sj"), LIMITER_CASES)
def test_beta_minmod_limiter(beta: float, di: float, dj: float, d: float, si: float, sj: float) -> None:
    out_i, out_j = np.zeros(1), np.zeros(1)
    _call(_data.limiter_values, beta, 1, np.array([di]), np.array([dj]), np.array([d]), out_i, out_j)
    assert out_i[0] == pytest.approx(si, abs=1e-15) and out_j[0] == pytest.approx(sj, abs=1e-15)


# ---------------------------------------------------------------- cases


def box_case(
    riemann_solver: int,
    *,
    algorithm: int = 3,
    tvd: int = 1,
    lx: float = 0.4,
    lz: float = 0.4,
    dx: float = 0.02,
    fill: tuple[float, float, float, float] = (0.02, 0.38, 0.02, 0.3),
    depth: float = 0.3,
    coef: float = 10.0,
    tmax: float = 1.0,
    viscos: int = 2,
) -> str:
    """A BOX case with repulsive walls, the cubic kernel and laminar viscosity (nu = 1e-6)."""
    x0, x1, z0, z1 = fill
    verlet = ["40"] if algorithm == 2 else []
    lines = [
        "0",
        "3",
        str(algorithm),
        *verlet,
        "0",
        "0",
        str(viscos),
        "1.0e-6",
        "0",
        "1",
        str(depth),
        str(coef),
        "1",
        "0.0",
        "1",
        "1",
        f"{lx},{lz}",
        f"{dx},{dx}",
        "0",
        "0,0,0",
        "0",
        "0",
        "0",
        "0",
        "0",
        "2",
        "1",
        f"{x0},{x1}",
        f"{z0},{z1}",
        "0",
        f"{tmax},0.05",
        "0.0",
        "0.0005,1.0,-1.0",
        "0.0001,1",
        "0.2",
        "0.92",
        str(riemann_solver),
        f"{tvd},1.3",
        "1",
        "2",
    ]
    return "\n".join(lines) + "\n"


def start(text: str, **overrides: float) -> tuple[Solver, int, float]:
    gen = generate_all(parse_case_text(text, "<riemann case>"))
    config = dataclasses.replace(SolverConfig.from_indat(gen.indat), **overrides)
    return Solver(config, gen.particles, normals=gen.normals), gen.indat.nb, gen.indat.dx


@pytest.mark.slow
@pytest.mark.parametrize("solver_kind", [1, 2], ids=["conservative", "nonconservative"])
def test_still_tank_stays_hydrostatic(solver_kind: int) -> None:
    # 0.36 m x 0.28 m of water at dx = 0.02 m, repulsive walls, MUSCL (beta = 1.3), symplectic,
    # nu = 1e-6 (almost inviscid: the particles keep rearranging, so rows are not kept and the
    # check is on all particles), 1 s (about 3000 steps, 25 acoustic periods of the tank),
    # positions and pressures time-averaged over the last 0.2 s, particles at least 3h below
    # the surface H = top row + dx/2:
    # - the vertical pressure gradient (least squares) within 5 % of rho0 g (measured +2.6 %
    #   conservative, +2.8 % non-conservative);
    # - the bed row's pressure within 3 % of rho0 g (H - z) (measured -0.6 %, -0.9 %);
    # - the RMS deviation from rho0 g (H - z) below 7 % of rho0 g H (measured 3.9 %, 4.4 %);
    # - the largest speed below 5 % of sqrt(g H) (measured 3.1 %, 2.9 %); nothing lost.
    # The conservative formulation also keeps the total mass: each particle solves its pair
    # problems from its own side, and the two solutions of a pair agree to rounding only, so
    # the sum drifts at round-off level per step (measured 2.6e-11 after 3000 steps; 1e-9 allowed).
    s, nb, dx = start(box_case(solver_kind))
    top = s.field("z")[nb:].max()
    m0 = s.field("mass")[nb:].sum()
    s.advance(0.8)
    zs, ps, speed = [], [], []
    for t in np.arange(0.82, 1.0001, 0.02):
        s.advance(t)
        zs.append(s.field("z")[nb:])
        ps.append(s.field("p")[nb:])
        speed.append(np.hypot(s.field("u")[nb:], s.field("w")[nb:]).max())
    z, p = np.mean(zs, axis=0), np.mean(ps, axis=0)
    h = 0.92 * np.sqrt(2) * dx
    surface = top + 0.5 * dx
    deep = surface - z > 3 * h
    slope = np.polyfit(z[deep], p[deep], 1)[0] / (-RHO0 * G)
    resid = (p[deep] - RHO0 * G * (surface - z[deep])) / (RHO0 * G * top)
    bed = z < 1.5 * dx
    bed_err = p[bed].mean() / (RHO0 * G * (surface - z[bed].mean())) - 1.0
    rms = float(np.sqrt(np.mean(resid**2)))
    print(
        f"still tank, Riemann solver {solver_kind}: gradient {slope - 1:+.2%}, bed {bed_err:+.2%}, "
        f"RMS {rms:.2%} of rho0 g H, max speed {max(speed) / np.sqrt(G * top):.2%} of sqrt(gH)"
    )
    assert abs(slope - 1.0) < 0.05
    assert abs(bed_err) < 0.03
    assert rms < 0.07
    assert max(speed) < 0.05 * np.sqrt(G * top)
    assert s.nlost == 0
    if solver_kind == 1:
        assert s.field("mass")[nb:].sum() == pytest.approx(m0, rel=1e-9)


@pytest.mark.slow
def test_dam_break_front_follows_martin_moyce() -> None:
    # Martin & Moyce's n^2 = 2 column (a = 0.1 m, 2a high) at dx = a/20 as tests/test_dambreak.py,
    # with repulsive walls and the conservative Riemann solver with MUSCL (Case7's options:
    # symplectic, cubic kernel, laminar viscosity). The same measure as that test: the front
    # in Z = x_f/a, T = t sqrt(2g/a), the best single time shift in [0, 0.5] for the gate
    # delay, and a largest relative front error below 10 % for 1.4 <= T <= 3 (measured in the
    # comment of the assertion).
    text = box_case(1, lx=0.6, lz=0.3, dx=0.005, fill=(0.005, 0.1, 0.005, 0.2), depth=0.2, tmax=0.3)
    s, nb, _ = start(text)
    t_unit = np.sqrt(A / (2 * G))
    times, fronts = [], []
    for tk in np.arange(0.1, 3.31, 0.1):
        s.advance(tk * t_unit)
        active = s.field("iflag")[nb:] == 1
        times.append(s.time / t_unit)
        fronts.append(s.field("x")[nb:][active].max() / A)
    assert s.nlost == 0
    t, z = np.array(times), np.array(fronts)
    exp = read_validation_csv(VALIDATION_DATA / "martin_moyce_1952_n2_2_a2.25in_table_surge.csv")
    shift, err = best_shift(t, z, exp)
    print(f"Riemann dam break: best time shift dT = {shift:.2f}, max relative front error {err:.1%}")
    assert err < 0.10
    assert np.all(z <= 1.0 + 2.0 * t + 0.05)
    assert z[-1] > 3.0


@pytest.fixture
def restore_threads():  # noqa: ANN201 - a fixture
    before = library.get_num_threads()
    yield
    library.set_num_threads(before)


@pytest.mark.parametrize(
    ("solver_kind", "algorithm"),
    [(1, 1), (1, 3), (2, 1), (2, 2), (2, 3), (2, 4)],
    ids=["C-PC", "C-symplectic", "NC-PC", "NC-Verlet", "NC-symplectic", "NC-Beeman"],
)
def test_two_threads_give_the_same_bits_as_one(
    solver_kind: int, algorithm: int, restore_threads: None
) -> None:
    # A sloshing start (u = 0.3 m/s) so that the Riemann states, the limiter and the wall
    # force all act; 60 steps cross several list rebuilds and reorders. Every integrator the
    # original allows for that formulation.
    results = []
    for threads in (1, 2):
        library.set_num_threads(threads)
        # Verlet's leapfrog is unstable with the Riemann solver's upwind dissipation unless its
        # Euler step comes often (measured: blows up within 30 steps with ndt_VerletPerform = 40,
        # stable with 2), as for any centred scheme with a damping term
        extra = dict(ndt_verlet=2) if algorithm == 2 else {}
        s, nb, _ = start(box_case(solver_kind, algorithm=algorithm), **extra)
        u = s.field("u")
        u[nb:] = 0.3
        s.set_field("u", u)
        s.step(60)
        results.append({k: s.field(k) for k in ("x", "z", "u", "w", "rho", "p", "mass")} | {"t": s.time})
    for key in results[0]:
        assert np.array_equal(results[0][key], results[1][key]), f"{key} differs between 1 and 2 threads"


# ---------------------------------------------------------------- what is refused or forced


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        (dict(i_viscos=1), "artificial viscosity"),
        (dict(i_riemann=1, i_viscos=3), "SPS"),
        (dict(i_riemann=1, i_algorithm=2), "predictor-corrector or symplectic"),
        (dict(i_riemann=1, i_algorithm=4), "predictor-corrector or symplectic"),
        (dict(i_density_filter=1, ndt_filter=30), "density filter"),
    ],
)
def test_the_kernel_refuses_what_sphysics_refuses(overrides: dict, message: str) -> None:
    with pytest.raises(Exception, match=message):
        start(box_case(2), **overrides)


def test_indat_with_a_filter_runs_the_riemann_solver_without_it() -> None:
    gen = generate_all(parse_case_text(box_case(1), "<riemann case>"))
    indat = dataclasses.replace(gen.indat, i_densityFilter=1, ndt_FilterPerform=30)
    assert SolverConfig.from_indat(indat).i_density_filter == 0


def test_a_repulsive_case_with_sps_runs_nonconservative_and_is_refused_conservative() -> None:
    from pysph_driver.casefile.validate import validate_case
    from pysph_driver.errors import CaseFileError

    validate_case(parse_case_text(box_case(2, viscos=3), "<nc>"))
    with pytest.raises(CaseFileError, match="SPS"):
        validate_case(parse_case_text(box_case(1, viscos=3), "<c>"))


def test_case7_is_checked_and_supported(capsys: pytest.CaptureFixture[str]) -> None:
    from pysph_driver.cli import main

    case7 = REPO / "tests" / "data" / "legacy_sphysics" / "demo_cases" / "Case7.txt"
    assert main(["check", str(case7)]) == 0
    assert "every option of this case is supported" in capsys.readouterr().out


@pytest.mark.parametrize(("solver_kind", "algorithm"), [(1, 3), (2, 1)], ids=["C-symplectic", "NC-PC"])
def test_a_restored_checkpoint_continues_bit_identically(solver_kind: int, algorithm: int) -> None:
    # The checkpoint carries the evolved volume and mass and the lagged MUSCL gradients
    # (sph_checkpoint version 3): a run restored half-way must continue exactly.
    def sloshing() -> tuple[Solver, int]:
        s, nb, _ = start(box_case(solver_kind, algorithm=algorithm))
        u = s.field("u")
        u[nb:] = 0.3
        s.set_field("u", u)
        return s, nb

    a, _ = sloshing()
    a.step(30)
    buffers = a.checkpoint()
    a.step(30)
    b, _ = sloshing()
    b.restore(*buffers)
    b.step(30)
    for key in ("x", "z", "u", "w", "rho", "p", "mass", "vol"):
        assert np.array_equal(a.field(key), b.field(key)), key
    assert a.time == b.time and a.itime == b.itime
