"""A floating square in a still tank (issue 12 item 10): equilibrium draught, heave period, threads.

The case is the demo Case8 file turned into a closed 1.2 m tank (no obstacle, not periodic, SC
lattice, dx = dz = 0.02 m) filled to the top particle row z = 0.30 m, so that the still-water
level is SWL = 0.30 + dz/2 = 0.31 m, with one square body B x H = 0.2 x 0.1 m of specific weight
s = 0.5 (M = 1000 s B H = 10 kg/m), bottom-left corner at (0.5, 0.26). Archimedes: the draught
is s H = 0.05 m, so the body is generated at its equilibrium, centre z_eq = SWL - sH + H/2 = 0.31 m.
The settling water column excites a small heave oscillation about that position.

Heave period: hydrostatic stiffness k = rho g B = 1962 N/m per metre of width; added mass of the
semi-submerged section taken as that of the flat plate of beam B, m_a = rho pi B^2 / 8 = 15.7 kg/m
(the Lewis-form coefficient of a rectangle with B/T = 4 is close to 1); T = 2 pi sqrt((M + m_a)/k)
= 0.72 s (0.45 s without added mass). Tolerance 20 %: the added-mass estimate (~10 %) and the
SPH free surface and boundary gap, which change the effective beam and draught by about dx/2.
Measured: T = 0.76 s, mean centre 0.3102 m. The same tank under repulsive walls (iBC = 1):
see test_repulsive_walls_*.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from pysph_driver.legacy import read_particle_file
from pysph_driver.legacy.bodies_out import read_body_history
from pysph_driver.run.runner import run_case
from pysph_driver.solver import core as library
from tests.helpers.tanks import tank_case

SWL, DZ, B, H, S = 0.31, 0.02, 0.2, 0.1, 0.5


@pytest.fixture(scope="module")
def tank_history(tmp_path_factory: pytest.TempPathFactory) -> np.ndarray:
    d = tmp_path_factory.mktemp("tank")
    summary = run_case(tank_case(d / "Tank.txt"), d / "run", progress=False)
    assert summary.completed
    return read_body_history(d / "run" / "MovingBodyHistory.out").of_body(1)


@pytest.mark.slow
def test_body_stays_at_its_equilibrium_draught(tank_history: np.ndarray) -> None:
    t, x, z, th = tank_history[:, 0], tank_history[:, 1], tank_history[:, 2], tank_history[:, 6]
    z_eq = SWL - S * H + H / 2
    print(f"mean z {z.mean():.5f} (equilibrium {z_eq}), range {z.min():.4f}..{z.max():.4f}")
    assert t[-1] >= 0.99
    # the mean over the run (about one heave period) within 0.1 dx = 2 mm (4 % of the draught),
    assert abs(z.mean() - z_eq) < 0.1 * DZ
    # the settling oscillation within 0.5 dx, no sideways drift or tilt in a symmetric tank
    assert np.all(np.abs(z - z_eq) < 0.5 * DZ)
    assert np.all(np.abs(x - 0.6) < 1e-4)
    assert np.all(np.abs(th) < 1e-3)


def heave_period(t: np.ndarray, z: np.ndarray) -> float:
    """The period from the first and third crossings of the mean."""
    y = z - z.mean()
    crossings = [
        t[i] - y[i] * (t[i + 1] - t[i]) / (y[i + 1] - y[i]) for i in range(len(y) - 1) if y[i] * y[i + 1] < 0
    ]
    assert len(crossings) >= 3
    return crossings[2] - crossings[0]


@pytest.mark.slow
def test_heave_period(tank_history: np.ndarray) -> None:
    period = heave_period(tank_history[:, 0], tank_history[:, 2])
    mass, k, added = 1000 * S * B * H, 1000 * 9.81 * B, 1000 * math.pi * B**2 / 8
    expected = 2 * math.pi * math.sqrt((mass + added) / k)
    print(f"heave period {period:.3f} s, expected {expected:.3f} s")
    assert abs(period - expected) < 0.2 * expected


@pytest.fixture(scope="module")
def repulsive_tank(tmp_path_factory: pytest.TempPathFactory) -> tuple[np.ndarray, np.ndarray]:
    """The same tank under repulsive walls (iBC = 1), run for 2 s (the heave period is longer)."""
    d = tmp_path_factory.mktemp("tank_rbc")
    summary = run_case(tank_case(d / "Tank.txt", ibc=1, tmax=2.0), d / "run", progress=False)
    assert summary.completed and summary.particles_lost == 0
    return (
        read_body_history(d / "run" / "MovingBodyHistory.out").of_body(1),
        read_particle_file(d / "run" / "EPART"),
    )


@pytest.mark.slow
def test_repulsive_walls_body_floats_on_its_standoff(repulsive_tank: tuple[np.ndarray, np.ndarray]) -> None:
    # Under iBC = 1 the fluid carries the body from a standoff: the wall force keeps the first fluid
    # row a gap ~ dx below the body particles (DBC particles carry the pressure themselves). So the
    # body floats higher than the Archimedes position of the DBC test (measured: mean centre 0.3244
    # m against 0.31), and Archimedes holds for the pressure-bearing draught: still-water level (top
    # fluid row + dz/2, away from the body) less the level of the fluid row under the body, against
    # sH = 0.05 m (measured 0.0525 m, 0.13 dx). Symmetric tank: no drift, no tilt (these failed
    # before the corner fix of sph_boundary.update_normals: the body drifted 3.6 cm in 2 s).
    hist, epart = repulsive_tank
    t, x, z, th = hist[:, 0], hist[:, 1], hist[:, 2], hist[:, 6]
    assert t[-1] >= 1.99
    nb = 145
    fluid = epart[nb:]
    bottom = epart[134:145, 1].mean()  # the bottom face (original order)
    below = fluid[(np.abs(fluid[:, 0] - 0.6) < 0.08) & (fluid[:, 1] < bottom)]
    row_under = below[:, 1].max()
    away = fluid[(fluid[:, 0] < 0.45) | (fluid[:, 0] > 0.75)]
    cols = np.round(away[:, 0] / DZ)
    swl = np.mean([away[cols == c, 1].max() for c in np.unique(cols)]) + DZ / 2
    draught = swl - row_under
    late = t >= 1.0
    print(
        f"mean centre {z[late].mean():.4f} m, gap {bottom - row_under:.4f} m, SWL {swl:.4f} m, "
        f"pressure-bearing draught {draught:.4f} m (sH = {S * H})"
    )
    assert abs(draught - S * H) < 0.2 * DZ
    assert 0.0 < z[late].mean() - (SWL - S * H + H / 2) < DZ  # above the DBC equilibrium by < 1 dx
    assert np.all(np.abs(z[late] - z[late].mean()) < 0.5 * DZ)
    assert np.all(np.abs(x - 0.6) < 1e-4)
    assert np.all(np.abs(th) < 1e-3)


@pytest.mark.slow
def test_repulsive_walls_heave_period(repulsive_tank: tuple[np.ndarray, np.ndarray]) -> None:
    # The standoff is a spring in series with the hydrostatic one: the support force F = p B of the
    # fluid row under the body scales as (1 - q)/sqrt(q) (docs/spec/numerics.md §repulsive), q = gap/2h, so
    # its stiffness is
    # k_c = F (1/(2 gap) + 1/(2h (1 - q))). Measured: gap 0.019 m, k_c ~ 5.8 kN/m against
    # k = rho g B = 1.96 kN/m, expected T = 0.84 s (0.72 s without the standoff); measured 0.975 s
    # (from t = 0.3 s, after the initial rise; 0.85 s with the rise), 16 % long.
    hist, epart = repulsive_tank
    late = hist[:, 0] >= 0.3  # after the initial rise onto the standoff
    period = heave_period(hist[late, 0], hist[late, 2])
    h = 0.92 * math.sqrt(2) * DZ
    bottom = epart[134:145, 1].mean()
    fluid = epart[145:]
    gap = bottom - fluid[(np.abs(fluid[:, 0] - 0.6) < 0.08) & (fluid[:, 1] < bottom)][:, 1].max()
    q = gap / (2 * h)
    mass, k, added = 1000 * S * B * H, 1000 * 9.81 * B, 1000 * math.pi * B**2 / 8
    support = 1000 * S * B * H * 9.81  # = M g in equilibrium
    k_c = support * (1 / (2 * gap) + 1 / (2 * h * (1 - q)))
    expected = 2 * math.pi * math.sqrt((mass + added) * (1 / k + 1 / k_c))
    print(f"heave period {period:.3f} s, expected {expected:.3f} s (cushion {k_c:.0f} N/m)")
    assert abs(period - expected) < 0.2 * expected


@pytest.mark.parametrize("ibc", [2, 1])
def test_two_threads_give_the_same_bits(ibc: int, tmp_path: Path) -> None:
    before = library.get_num_threads()
    try:
        out = []
        for threads in (1, 2):
            case = tank_case(tmp_path / f"T{ibc}{threads}.txt", ibc=ibc, tmax=0.03)
            run_case(case, tmp_path / f"run{threads}", threads=threads, progress=False)
            out.append(
                [
                    (tmp_path / f"run{threads}" / f).read_bytes()
                    for f in ("EPART", "MovingBodyHistory.out", "Floating_Bodies.RESTART")
                ]
            )
        assert out[0] == out[1]
    finally:
        library.set_num_threads(before)


@pytest.mark.slow
def test_a_resumed_run_with_a_body_is_the_uninterrupted_run(tmp_path: Path) -> None:
    from pysph_driver.run.runner import resume_run

    case = tank_case(tmp_path / "Tank.txt", tmax=0.08)
    run_case(case, tmp_path / "whole", progress=False)
    run_case(case, tmp_path / "parts", tmax=0.03, progress=False)
    resume_run(tmp_path / "parts", progress=False)
    for name in ("PART_0003", "EPART", "DT", "ENERGY", "MovingBodyHistory.out", "Floating_Bodies.RESTART"):
        assert (tmp_path / "whole" / name).read_bytes() == (tmp_path / "parts" / name).read_bytes(), name
