"""Dam break (n^2 = 2 column) against Martin & Moyce (1952).

``inputs/dambreak.txt``: column a = 0.1 m wide, 0.2 m high, dx = a/20. The surge
front x_f (the furthest fluid particle) is compared in Martin & Moyce's variables
Z = x_f/a, T = t sqrt(2g/a) with their tabulated a = 2.25 in experiment, after the
customary single time shift for the experiment's gate-opening delay: the shift dT in
[0, 0.5] that minimises the largest relative error for 1.4 <= T <= 3.
"""

from __future__ import annotations

import numpy as np
import pytest

from pysph_driver.casefile import parse_case_file
from pysph_driver.generator import generate
from pysph_driver.solver.core import Solver, SolverConfig
from tests.helpers.dambreak import A, best_shift

from .conftest import REPO, VALIDATION_DATA, read_validation_csv

G = 9.81


def surge_front() -> tuple[np.ndarray, np.ndarray]:
    indat, parts = generate(parse_case_file(REPO / "inputs" / "dambreak.txt"))
    s = Solver(SolverConfig.from_indat(indat), parts)
    t_unit = np.sqrt(A / (2 * G))
    times, fronts = [], []
    for tk in np.arange(0.1, 3.31, 0.1):
        s.advance(tk * t_unit)
        active = s.field("iflag")[parts.nb :] == 1
        times.append(s.time / t_unit)
        fronts.append(s.field("x")[parts.nb :][active].max() / A)
    assert s.nlost == 0
    return np.array(times), np.array(fronts)


@pytest.mark.slow
def test_surge_front_matches_martin_moyce() -> None:
    path = VALIDATION_DATA / "martin_moyce_1952_n2_2_a2.25in_table_surge.csv"
    exp = read_validation_csv(path)
    t, z = surge_front()
    shift, err = best_shift(t, z, exp)
    print(f"dam break: best time shift dT = {shift:.2f}, max relative front error {err:.1%}")
    assert err < 0.10
    assert 0.0 <= shift <= 0.5
    # the front never outruns Ritter's dry-bed solution Z = 1 + 2T
    assert np.all(z <= 1.0 + 2.0 * t)
    # and it does move: Z(T = 3) well above the initial column
    assert z[-1] > 3.0
