"""The kernel's results do not depend on the thread count: bit for bit.

Every particle gathers its own sums over its own neighbour list in a fixed order, the
list is built in a fixed order, and the global reductions are maxima, minima or integer
sums (sph_neighbours, sph_ac, sph_timestep). So a run on 2 threads must give exactly the
same particles, step count and time as on 1 thread, for every case of the regression net
(each one exercises a different option set, the cell reorder and several list rebuilds).
This holds on any machine with at least one core: OpenMP runs 2 threads on 1 core too.
"""

from __future__ import annotations

import numpy as np
import pytest
from cases import CASES, run

from pysph_driver.solver import core as library

pytestmark = pytest.mark.regression


@pytest.fixture
def restore_threads():  # noqa: ANN201 - a fixture
    """Leave the thread count as it was."""
    before = library.get_num_threads()
    yield
    library.set_num_threads(before)


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(CASES))
def test_two_threads_give_the_same_bits_as_one(name: str, restore_threads: None) -> None:
    library.set_num_threads(1)
    one = run(CASES[name])
    library.set_num_threads(2)
    two = run(CASES[name])
    assert library.get_num_threads() == 2
    for key, value in one.items():
        assert np.array_equal(value, two[key]), f"{name}: {key} differs between 1 and 2 threads"
