"""Bed friction of floating bodies under repulsive walls (docs/spec/bodies.md §friction; issue 12 item 2).

A square body B x H = 0.2 x 0.1 m (specific weight 1, M = 20 kg/m) rests on the flat bed of the
closed tank of test_floating_tank (iBC = 1, dx = 0.02 m, a small water block far to the right, so
that the body is dry) and starts sliding with U0 = 0.3 m/s. While it slides (|u| well above the
static band 2e-4 cs0 = 3.5 mm/s) each contact pair takes the kinetic friction chi mu F_n m_i with
chi = 1 - |xi|/db; on a bed of the body's spacing chi and the force's raised cosine are both
partitions of unity, so the friction sum is mu times the normal force, M g: Coulomb's
deceleration mu g. Tested for mu = 0.1 and 0.3 within 10 % (measured: within 0.1 %), and the
body stops where Coulomb puts it, U0^2 / (2 mu g), within 15 % (measured 3-9 % short), then
moves at less than 1 % of U0 (it creeps at 1-2 mm/s, see below); mu = 0 does not decelerate;
1 and 2 threads give the same bits.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pysph_driver.legacy.bodies_out import read_body_history
from pysph_driver.run.runner import run_case
from pysph_driver.solver import core as library
from tests.helpers.tanks import tank_case

G, U0 = 9.81, 0.3


def slide_case(path: Path, mu: float, tmax: float) -> Path:
    """The tank with a dry body on the bed, sliding at U0, friction coefficient mu."""
    tank_case(path, ibc=1, tmax=tmax)
    lines = path.read_text().split("\n")

    def setv(key: str, value: str, nth: int = 0) -> None:
        hits = [i for i, line in enumerate(lines) if key in line]
        i = hits[nth]
        lines[i] = value + "\t\t\t" + lines[i].split("\t", 1)[1].lstrip("\t")

    setv("Maximum Depth", "0.09")  # the water block's depth + dz/2: cs0 = 10 sqrt(g 0.09)
    setv("Enter specific Weight", "1.0")
    setv("Bottom Left Corner", "0.2,0.02")
    setv("initial U,W velocity", f"{U0},0.0")
    setv("coefficient of Friction", f"{mu}")
    setv("XMin, Xmax", "0.9,1.18")
    setv("ZMin, Zmax", "0.02,0.08")
    setv("tmax and out", f"{tmax},0.005")
    path.write_text("\n".join(lines))
    return path


def slide(tmp_path: Path, mu: float, tmax: float) -> np.ndarray:
    summary = run_case(slide_case(tmp_path / "Slide.txt", mu, tmax), tmp_path / "run", progress=False)
    assert summary.completed
    return read_body_history(tmp_path / "run" / "MovingBodyHistory.out").of_body(1)


@pytest.mark.slow
@pytest.mark.parametrize("mu", [0.1, 0.3])
def test_sliding_body_decelerates_as_coulomb(mu: float, tmp_path: Path) -> None:
    t_stop = U0 / (mu * G)
    h = slide(tmp_path, mu, 1.5 * t_stop + 0.05)
    t, x, u = h[:, 0], h[:, 1], h[:, 3]
    sliding = (u > 0.2 * U0) & (u < 0.8 * U0)
    slope = np.polyfit(t[sliding], u[sliding], 1)[0]
    travel = x[-1] - x[0]
    print(
        f"mu {mu}: deceleration {-slope:.3f} m/s^2 (mu g = {mu * G:.3f}), travel {travel * 100:.2f} cm "
        f"(Coulomb {U0**2 / (2 * mu * G) * 100:.2f} cm), final u {u[-1]:.2e} m/s"
    )
    assert abs(-slope - mu * G) < 0.1 * mu * G
    assert abs(travel - U0**2 / (2 * mu * G)) < 0.15 * U0**2 / (2 * mu * G)
    # It then creeps at ~1.6 mm/s (mu = 0.3; 0.9 mm/s for mu = 0.1), below 1 % of U0 but not 0:
    # inside the static band |u_par| < 1e-4 cs0 (0.94 mm/s) the friction is capped at the
    # tangential non-friction force per contact, which is zero on a flat bed, and the predictor's
    # half step (dt/2 ~ 2.8e-4 s, the dt of a dry case) takes the contact's slip (2.3 mm/s) into
    # that band, so the corrector's evaluation sees no friction and the step ends unchanged.
    late = t > t_stop + 0.02
    assert np.all(np.abs(u[late]) < 0.01 * U0)


@pytest.mark.slow
def test_friction_two_threads_same_bits(tmp_path: Path) -> None:
    before = library.get_num_threads()
    try:
        out = []
        for threads in (1, 2):
            case = slide_case(tmp_path / f"S{threads}.txt", 0.2, 0.05)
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
def test_no_friction_keeps_sliding(tmp_path: Path) -> None:
    h = slide(tmp_path, 0.0, 0.1)
    u = h[:, 3]
    print(f"mu 0: u from {u[0]:.4f} to {u[-1]:.4f} m/s")
    assert u[-1] > 0.97 * U0
